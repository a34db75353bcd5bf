//! The robot's dimensions, validated once and immutable afterwards.

use crate::error::{GeometryError, GeometryField};
use crate::fk::{self, Assembly};
use crate::math::{cos, sin, Vec3};

/// The default leg directions, radians counter-clockwise from +x: 0, 2 pi / 3, 4 pi / 3.
pub const DEFAULT_LEG_ANGLES: [f64; 3] = [
    0.0,
    2.0 * core::f64::consts::FRAC_PI_3,
    4.0 * core::f64::consts::FRAC_PI_3,
];

/// Two leg angles closer than this (radians) are taken as the same direction.
const COINCIDENT_LEGS: f64 = 1e-9;

/// The lengths a geometry accepts, metres: the kinematics square them and the condition number
/// takes their fourth and sixth powers, which must stay within the range of doubles (from a
/// nanometre-sized model to a kilometre-sized one there is room to spare).
pub const LENGTH_RANGE: [f64; 2] = [1e-30, 1e30];

/// Dimensions of a rotary Delta robot, in metres and radians.
///
/// Built only through [`Geometry::new`], which checks them, so every `Geometry` is a robot that
/// can be assembled somewhere. `r = R` is accepted: it is the architectural singularity of the
/// paper's eq. (28), reported by [`Geometry::is_architecturally_singular`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    base_radius: f64,
    platform_radius: f64,
    upper_arm: f64,
    forearm: f64,
    leg_angles: [f64; 3],
    // Derived: (cos phi_i, sin phi_i), and 1 / (2 a).
    leg_dirs: [[f64; 2]; 3],
    inverse_double_upper_arm: f64,
}

impl Geometry {
    /// Checks and builds a geometry.
    ///
    /// * `base_radius` R: |O A_i|, base centre to actuated joint, m.
    /// * `platform_radius` r: |P C_i|, platform centre to the forearm's platform joint, m.
    /// * `upper_arm` a: |A_i B_i|, m. `forearm` b: |B_i C_i|, m.
    /// * `leg_angles` phi_i: direction of O A_i, radians counter-clockwise from +x.
    ///
    /// Errors: a non-finite field, a non-positive length, two coincident legs, or dimensions
    /// with which no actuated angles close the three loops.
    pub fn new(
        base_radius: f64,
        platform_radius: f64,
        upper_arm: f64,
        forearm: f64,
        leg_angles: [f64; 3],
    ) -> Result<Geometry, GeometryError> {
        let lengths = [
            (GeometryField::BaseRadius, base_radius),
            (GeometryField::PlatformRadius, platform_radius),
            (GeometryField::UpperArm, upper_arm),
            (GeometryField::Forearm, forearm),
        ];
        for (field, value) in lengths {
            if !value.is_finite() {
                return Err(GeometryError::NotFinite { field });
            }
            if value <= 0.0 {
                return Err(GeometryError::NotPositive { field, value });
            }
            if !(LENGTH_RANGE[0]..=LENGTH_RANGE[1]).contains(&value) {
                return Err(GeometryError::OutOfRange { field, value });
            }
        }
        for (i, phi) in leg_angles.iter().enumerate() {
            if !phi.is_finite() {
                return Err(GeometryError::NotFinite {
                    field: GeometryField::LegAngle(i as u8),
                });
            }
        }
        let mut leg_dirs = [[0.0; 2]; 3];
        for (dir, phi) in leg_dirs.iter_mut().zip(leg_angles) {
            *dir = [cos(phi), sin(phi)];
        }
        for (first, second) in [(0usize, 1usize), (0, 2), (1, 2)] {
            let [c1, s1] = leg_dirs[first];
            let [c2, s2] = leg_dirs[second];
            // Angle between the two directions, from its sine and cosine.
            let angle = crate::math::atan2((c1 * s2 - s1 * c2).abs(), c1 * c2 + s1 * s2);
            if angle < COINCIDENT_LEGS {
                return Err(GeometryError::CoincidentLegs {
                    first: first as u8,
                    second: second as u8,
                });
            }
        }
        let g = Geometry {
            base_radius,
            platform_radius,
            upper_arm,
            forearm,
            leg_angles,
            leg_dirs,
            inverse_double_upper_arm: 0.5 / upper_arm,
        };
        if !g.can_be_assembled() {
            return Err(GeometryError::CannotAssemble {
                reach: upper_arm + forearm,
                offset: (base_radius - platform_radius).abs(),
            });
        }
        Ok(g)
    }

    /// [`Geometry::new`] with the legs at 0, 120 and 240 degrees.
    pub fn with_default_legs(
        base_radius: f64,
        platform_radius: f64,
        upper_arm: f64,
        forearm: f64,
    ) -> Result<Geometry, GeometryError> {
        Geometry::new(
            base_radius,
            platform_radius,
            upper_arm,
            forearm,
            DEFAULT_LEG_ANGLES,
        )
    }

    /// Whether some actuated angles close all three loops.
    ///
    /// With equal actuated angles theta the sphere centres of the direct kinematics lie on a
    /// horizontal circle of radius |R - r + a cos theta| (the circumradius of any three distinct
    /// points on it), so `a + b >= |R - r|` is sufficient. Otherwise (possible only for legs
    /// bunched on one side) a coarse search over unequal angles decides.
    fn can_be_assembled(&self) -> bool {
        let offset = (self.base_radius - self.platform_radius).abs();
        if self.upper_arm + self.forearm >= offset {
            return true;
        }
        const STEPS: usize = 36;
        let angle = |k: usize| {
            -core::f64::consts::PI + (k as f64 + 0.5) * (2.0 * core::f64::consts::PI / STEPS as f64)
        };
        for i in 0..STEPS {
            for j in 0..STEPS {
                for k in 0..STEPS {
                    if fk::position(self, [angle(i), angle(j), angle(k)], Assembly::Below).is_ok() {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// R, metres.
    pub fn base_radius(&self) -> f64 {
        self.base_radius
    }
    /// r, metres.
    pub fn platform_radius(&self) -> f64 {
        self.platform_radius
    }
    /// a, metres.
    pub fn upper_arm(&self) -> f64 {
        self.upper_arm
    }
    /// b, metres.
    pub fn forearm(&self) -> f64 {
        self.forearm
    }
    /// 1 / (2 a), 1/m.
    #[inline(always)]
    pub fn inverse_double_upper_arm(&self) -> f64 {
        self.inverse_double_upper_arm
    }

    /// phi_i, radians counter-clockwise from +x, as given.
    pub fn leg_angles(&self) -> [f64; 3] {
        self.leg_angles
    }

    /// The leg frame's horizontal axes in the base frame: `(x_i, y_i)`, with x_i along O A_i and
    /// y_i = z x x_i the shoulder axis.
    #[inline]
    pub fn leg_axes(&self, leg: usize) -> (Vec3, Vec3) {
        let [c, s] = self.leg_dirs[leg];
        ([c, s, 0.0], [-s, c, 0.0])
    }

    /// `(cos phi_i, sin phi_i)`.
    #[inline]
    pub fn leg_direction(&self, leg: usize) -> [f64; 2] {
        self.leg_dirs[leg]
    }

    /// The architectural check of eq. (28): `|R - r| <= tol * max(R, r)`.
    ///
    /// At r = R the paper's intermediate Jacobian J^p (the virtual tripod's) is singular at
    /// every pose and the closed form (29) divides by zero; the Delta's own J_p and J_theta
    /// need not be (see `docs/CONVENTIONS.md`).
    pub fn is_architecturally_singular(&self, tol: f64) -> bool {
        (self.base_radius - self.platform_radius).abs()
            <= tol * self.base_radius.max(self.platform_radius)
    }

    /// A length scale of the robot, `a + b`, used to make tolerances dimensionless.
    #[inline]
    pub fn reach(&self) -> f64 {
        self.upper_arm + self.forearm
    }
}
