//! The robot model: three general legs, validated once and immutable afterwards, and optional
//! joint limits ([`crate::limits`]).
//!
//! Leg i is described by (docs/CONVENTIONS.md, "The general leg model"):
//! * the shoulder point A_i, base frame, m;
//! * the actuator axis k_i (a unit vector; theta1_i is positive by the right-hand rule about it);
//! * the upper arm's direction u_i at theta1_i = 0, perpendicular to k_i (it carries the encoder
//!   zero);
//! * the upper-arm length a_i and the forearm (parallelogram) length b_i, m;
//! * the platform joint point c_i, platform frame (the platform translates, so C_i = p + c_i).
//!
//! From these the leg frame is (x_i, y_i, z_i) = (u_i, -k_i, u_i x -k_i): the elbow is
//! B_i = A_i + a_i (cos theta1 x_i + sin theta1 z_i), theta1 measured from x_i toward z_i as in
//! the paper, and y_i is the paper's shoulder axis. The paper's robot (R, r, a, b, leg angles
//! phi_i) is the case A_i = R u_i, u_i = (cos phi_i, sin phi_i, 0), k_i = (sin phi_i, -cos phi_i, 0),
//! c_i = r u_i, built by [`Geometry::new`]; it is not a second code path: every algorithm reads
//! only the general legs.
//!
//! This module depends on no algorithm: whether the legs can be assembled is decided with the
//! sphere intersection of [`crate::spheres`], which the direct kinematics also uses.

pub use crate::consts::LENGTH_RANGE;
use crate::error::{GeometryError, GeometryField, Reason};
use crate::frame::unit;
pub use crate::frame::LegFrame;
use crate::limits::{Checks, Limits};
use crate::math::{add, cos, cross, dot, norm, scale, sin, sub, Vec3};
use crate::spheres;

/// The default leg directions, radians counter-clockwise from +x: 0, 2 pi / 3, 4 pi / 3.
pub const DEFAULT_LEG_ANGLES: [f64; 3] = [
    0.0,
    2.0 * core::f64::consts::FRAC_PI_3,
    4.0 * core::f64::consts::FRAC_PI_3,
];

/// Two leg angles closer than this (radians) are taken as the same direction.
const COINCIDENT_LEGS: f64 = 1e-9;

/// The largest |cos| between a leg's zero direction and its axis that counts as perpendicular.
pub const PERPENDICULAR_TOLERANCE: f64 = 1e-9;

/// One leg as built: what a user measures or a calibration estimates (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leg {
    /// A_i, the shoulder point (on the actuator axis), base frame, m.
    pub shoulder: Vec3,
    /// k_i, the actuator axis (any length; normalised when the geometry is built). theta1 is
    /// positive by the right-hand rule about it.
    pub axis: Vec3,
    /// The upper arm's direction at theta1 = 0 (any length, perpendicular to `axis`).
    pub zero_direction: Vec3,
    /// a_i, |A_i B_i|, m.
    pub upper_arm: f64,
    /// b_i, |B_i C_i|, m.
    pub forearm: f64,
    /// c_i, the forearm's platform joint, platform frame (C_i = p + c_i), m.
    pub platform_joint: Vec3,
}

impl Leg {
    /// The paper's leg i: shoulder at R u, arm zero along u = (cos phi, sin phi, 0), axis
    /// (sin phi, -cos phi, 0) (so that theta1 turns the arm from u toward +z), platform joint at
    /// r u.
    pub fn ideal(
        base_radius: f64,
        platform_radius: f64,
        upper_arm: f64,
        forearm: f64,
        phi: f64,
    ) -> Leg {
        let (c, s) = (cos(phi), sin(phi));
        Leg {
            shoulder: [base_radius * c, base_radius * s, 0.0],
            axis: [s, -c, 0.0],
            zero_direction: [c, s, 0.0],
            upper_arm,
            forearm,
            platform_joint: [platform_radius * c, platform_radius * s, 0.0],
        }
    }
}

/// The paper's parameters of a geometry built by [`Geometry::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ideal {
    /// R, m.
    pub base_radius: f64,
    /// r, m.
    pub platform_radius: f64,
    /// a, m.
    pub upper_arm: f64,
    /// b, m.
    pub forearm: f64,
    /// phi_i, radians counter-clockwise from +x.
    pub leg_angles: [f64; 3],
}

/// A rotary Delta robot: three general legs (m, radians), and optional joint limits.
///
/// Built only through [`Geometry::new`] (the paper's robot) or [`Geometry::from_legs`] (any
/// legs), which check the dimensions, so every `Geometry` is a robot that can be assembled
/// somewhere. For the paper's robot `r = R` is accepted: it is the architectural singularity of
/// eq. (28), reported by [`Geometry::is_architecturally_singular`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Geometry {
    legs: [Leg; 3],
    model: Model,
    ideal: Option<Ideal>,
    limits: Limits,
}

/// What the kinematics reads of a robot: the three leg frames, the joint limits in their
/// derived form, and the length scale. A [`Geometry`] holds one (and dereferences to it); the
/// algorithms of [`crate::ik`], [`crate::fk`], [`crate::chain`] and [`crate::jacobian`] take a
/// `&Model`, so a caller that stores the derived data itself (the C ABI, whose robot structs
/// are filled once by its constructors) computes with the same code path as a `Geometry`.
///
/// A `Model` is built by [`Geometry`]'s validating constructors; one assembled from other
/// values never makes the algorithms panic, but their answers are then only as good as the
/// values (a non-finite field gives non-finite results).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Model {
    /// The leg frames and lengths.
    pub frames: [LegFrame; 3],
    /// The joint limits as the kinematics reads them.
    pub checks: Checks,
    /// The largest a_i + b_i, m.
    pub reach: f64,
}

impl Model {
    /// The sphere centre of the direct kinematics for leg `leg` at actuated angle (cos, sin):
    /// S_i = B_i - c_i = A_i - c_i + a_i (cos theta1 x_i + sin theta1 z_i).
    #[inline(always)]
    pub fn sphere_centre(&self, leg: usize, cos1: f64, sin1: f64) -> Vec3 {
        let f = &self.frames[leg];
        add(
            f.sphere_base,
            add(scale(f.a * cos1, f.x), scale(f.a * sin1, f.z)),
        )
    }

    /// Leg `leg`'s derived frame and lengths.
    #[inline(always)]
    pub fn frame(&self, leg: usize) -> &LegFrame {
        &self.frames[leg]
    }

    /// The limits as the kinematics reads them.
    #[inline(always)]
    pub fn checks(&self) -> &Checks {
        &self.checks
    }

    /// b_i of every leg, m.
    #[inline(always)]
    pub fn forearms(&self) -> [f64; 3] {
        [self.frames[0].b, self.frames[1].b, self.frames[2].b]
    }

    /// The leg frame's horizontal axes of the paper's robot in the base frame: `(x_i, y_i)`,
    /// with x_i along O A_i and y_i = z x x_i the shoulder axis (for general legs: x_i and y_i
    /// of the leg frame).
    #[inline]
    pub fn leg_axes(&self, leg: usize) -> (Vec3, Vec3) {
        (self.frames[leg].x, self.frames[leg].y)
    }

    /// A length scale of the robot, the largest `a_i + b_i`, used to make tolerances
    /// dimensionless.
    #[inline]
    pub fn reach(&self) -> f64 {
        self.reach
    }
}

impl core::ops::Deref for Geometry {
    type Target = Model;
    #[inline(always)]
    fn deref(&self) -> &Model {
        &self.model
    }
}

fn check_length(field: GeometryField, value: f64) -> Result<(), GeometryError> {
    if !value.is_finite() {
        return Err(GeometryError::NotFinite { field });
    }
    if value <= 0.0 {
        return Err(GeometryError::NotPositive { field, value });
    }
    if !(LENGTH_RANGE[0]..=LENGTH_RANGE[1]).contains(&value) {
        return Err(GeometryError::OutOfRange { field, value });
    }
    Ok(())
}

fn check_point(field: GeometryField, v: Vec3) -> Result<(), GeometryError> {
    for x in v {
        if !x.is_finite() {
            return Err(GeometryError::NotFinite { field });
        }
        if x.abs() > LENGTH_RANGE[1] {
            return Err(GeometryError::OutOfRange { field, value: x });
        }
    }
    Ok(())
}

impl Geometry {
    /// Checks and builds the paper's robot.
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
            check_length(field, value)?;
        }
        for (i, phi) in leg_angles.iter().enumerate() {
            if !phi.is_finite() {
                return Err(GeometryError::NotFinite {
                    field: GeometryField::LegAngle(i as u8),
                });
            }
        }
        let dirs = leg_angles.map(|phi| [cos(phi), sin(phi)]);
        for (first, second) in [(0usize, 1usize), (0, 2), (1, 2)] {
            let [c1, s1] = dirs[first];
            let [c2, s2] = dirs[second];
            // Angle between the two directions, from its sine and cosine.
            let angle = crate::math::atan2((c1 * s2 - s1 * c2).abs(), c1 * c2 + s1 * s2);
            if angle < COINCIDENT_LEGS {
                return Err(GeometryError::CoincidentLegs {
                    first: first as u8,
                    second: second as u8,
                });
            }
        }
        let legs =
            leg_angles.map(|phi| Leg::ideal(base_radius, platform_radius, upper_arm, forearm, phi));
        let mut g = Geometry::build(legs)?;
        g.ideal = Some(Ideal {
            base_radius,
            platform_radius,
            upper_arm,
            forearm,
            leg_angles,
        });
        // The same assembly check as `from_legs`, so that the two accept the same robots (the
        // C ABI rebuilds a robot from its legs). With equal actuated angles theta the sphere
        // centres lie on a horizontal circle of radius |R - r + a cos theta|, so every robot with
        // `a + b >= |R - r|` passes its second step (up to rounding at equality).
        let offset = (base_radius - platform_radius).abs();
        if !g.can_be_assembled() {
            return Err(GeometryError::CannotAssemble {
                reach: upper_arm + forearm,
                offset,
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

    /// Checks and builds a robot from three general legs (see the module docs).
    ///
    /// Errors: a non-finite value, a non-positive length, a zero axis or zero direction, a zero
    /// direction not perpendicular to its axis (|cos| > [`PERPENDICULAR_TOLERANCE`]), or legs
    /// with which no actuated angles close the three loops.
    pub fn from_legs(legs: [Leg; 3]) -> Result<Geometry, GeometryError> {
        let g = Geometry::build(legs)?;
        if !g.can_be_assembled() {
            let reach = g.model.frames.iter().fold(0.0f64, |m, f| m.max(f.reach));
            let offset = g
                .model
                .frames
                .iter()
                .fold(0.0f64, |m, f| m.max(norm(f.sphere_base)));
            return Err(GeometryError::LegsCannotAssemble { reach, offset });
        }
        Ok(g)
    }

    fn build(legs: [Leg; 3]) -> Result<Geometry, GeometryError> {
        let mut frames = [LegFrame {
            x: [0.0; 3],
            y: [0.0; 3],
            z: [0.0; 3],
            shoulder: [0.0; 3],
            offset: [0.0; 3],
            sphere_base: [0.0; 3],
            a: 0.0,
            b: 0.0,
            inv_2a: 0.0,
            inv_b: 0.0,
            reach: 0.0,
        }; 3];
        for (i, (leg, frame)) in legs.iter().zip(frames.iter_mut()).enumerate() {
            let l = i as u8;
            check_point(GeometryField::Shoulder(l), leg.shoulder)?;
            check_point(GeometryField::PlatformJoint(l), leg.platform_joint)?;
            check_length(GeometryField::LegUpperArm(l), leg.upper_arm)?;
            check_length(GeometryField::LegForearm(l), leg.forearm)?;
            let k = unit(GeometryField::Axis(l), leg.axis)?;
            let u0 = unit(GeometryField::ZeroDirection(l), leg.zero_direction)?;
            let c = dot(u0, k);
            if c.abs() > PERPENDICULAR_TOLERANCE {
                return Err(GeometryError::NotPerpendicular { leg: l, cos: c });
            }
            // Remove the rounding-sized component along the axis, so the frame is orthonormal.
            let x = unit(GeometryField::ZeroDirection(l), sub(u0, scale(c, k)))?;
            let y = scale(-1.0, k);
            let z = unit(GeometryField::Axis(l), cross(x, y))?;
            let rel = sub(leg.platform_joint, leg.shoulder);
            *frame = LegFrame {
                x,
                y,
                z,
                shoulder: leg.shoulder,
                offset: [dot(rel, x), dot(rel, y), dot(rel, z)],
                sphere_base: sub(leg.shoulder, leg.platform_joint),
                a: leg.upper_arm,
                b: leg.forearm,
                inv_2a: 0.5 / leg.upper_arm,
                inv_b: 1.0 / leg.forearm,
                reach: leg.upper_arm + leg.forearm,
            };
        }
        let reach = frames.iter().fold(0.0f64, |m, f| m.max(f.reach));
        Ok(Geometry {
            legs,
            model: Model {
                frames,
                checks: Checks::NONE,
                reach,
            },
            ideal: None,
            limits: Limits::NONE,
        })
    }

    /// This robot with joint limits (replacing any it had). Errors name the leg and the field.
    pub fn with_limits(mut self, limits: Limits) -> Result<Geometry, GeometryError> {
        self.model.checks = limits.derive(&self.model.frames)?;
        self.limits = limits;
        Ok(self)
    }

    /// Whether some actuated angles close all three loops, by the sphere intersection the direct
    /// kinematics uses (so a robot accepted here has a pose the direct kinematics finds):
    /// 1. equal angles on a grid of 36 (enough for every usual robot);
    /// 2. per leg, the angle that puts its sphere centre at half its forearm from where the
    ///    paper's robot has all three (its axis): cos theta_i = (+-b_i / 2 - c_i) / a_i, c_i the
    ///    sphere centre's offset along x_i, clamped to [-1, 1] (theta_i = 0 or pi where the arm
    ///    cannot reach). For the paper's robot the centres then lie on a circle of radius b / 2
    ///    (or |R - r| - a <= b), inside every forearm sphere: this finds every robot that
    ///    `a + b >= |R - r|` admits, however short the forearm;
    /// 3. equal angles again, each local best of the grid refined by golden-section search of
    ///    the intersection's margin b_1^2 - |foot - S_1|^2;
    /// 4. a coarse grid of unequal angles.
    fn can_be_assembled(&self) -> bool {
        const STEPS: usize = 36;
        let step = 2.0 * core::f64::consts::PI / STEPS as f64;
        let angle = |k: usize| -core::f64::consts::PI + (k as f64 + 0.5) * step;
        let forearms = self.forearms();
        // The intersection's margin at angles given by their (cos, sin): positive where the
        // spheres meet, -inf where the centres are collinear; and whether they meet.
        let at = |cs: [[f64; 2]; 3]| {
            let centres = [0, 1, 2].map(|leg| self.sphere_centre(leg, cs[leg][0], cs[leg][1]));
            let x = spheres::intersect(centres, forearms);
            let margin = if x.code == Reason::CollinearSphereCentres as u8 {
                f64::NEG_INFINITY
            } else {
                forearms[0] * forearms[0] - x.foot_distance2
            };
            (x.code == 0, margin)
        };
        let equal = |t: f64| at([[cos(t), sin(t)]; 3]);
        let meets = |t: [f64; 3]| at(t.map(|x| [cos(x), sin(x)])).0;
        // 1. Lazily, from theta = 0 up, then from -pi: most robots meet at the first angle
        // tried, and a design search builds a robot per candidate. The grid's margins are for
        // step 3 only.
        if (STEPS / 2..STEPS)
            .chain(0..STEPS / 2)
            .any(|i| equal(angle(i)).0)
        {
            return true;
        }
        let grid: [(bool, f64); STEPS] = core::array::from_fn(|i| equal(angle(i)));
        // 2.
        for sign in [1.0, -1.0] {
            for up in [1.0, -1.0] {
                let cs = [0, 1, 2].map(|leg| {
                    let f = self.frame(leg);
                    let c = dot(f.sphere_base, f.x);
                    let cos1 = ((sign * 0.5 * f.b - c) / f.a).clamp(-1.0, 1.0);
                    [cos1, up * crate::math::sqrt((1.0 - cos1 * cos1).max(0.0))]
                });
                if at(cs).0 {
                    return true;
                }
            }
        }
        // 3.
        for i in 0..STEPS {
            let m = grid[i].1;
            if m < grid[(i + 1) % STEPS].1 || m < grid[(i + STEPS - 1) % STEPS].1 {
                continue;
            }
            let (mut lo, mut hi) = (angle(i) - step, angle(i) + step);
            let g = 0.618_033_988_749_894_9; // the golden section, (sqrt 5 - 1) / 2
            let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
            let (mut f1, mut f2) = (equal(x1), equal(x2));
            for _ in 0..80 {
                if f1.0 || f2.0 {
                    return true;
                }
                if f1.1 >= f2.1 {
                    hi = x2;
                    (x2, f2) = (x1, f1);
                    x1 = hi - g * (hi - lo);
                    f1 = equal(x1);
                } else {
                    lo = x1;
                    (x1, f1) = (x2, f2);
                    x2 = lo + g * (hi - lo);
                    f2 = equal(x2);
                }
            }
        }
        // 4.
        for i in 0..STEPS {
            for j in 0..STEPS {
                for k in 0..STEPS {
                    if meets([angle(i), angle(j), angle(k)]) {
                        return true;
                    }
                }
            }
        }
        false
    }

    /// The legs as given.
    pub fn legs(&self) -> [Leg; 3] {
        self.legs
    }

    /// The joint limits ([`Limits::NONE`] when none are set).
    #[inline(always)]
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// The paper's parameters, when the robot was built by [`Geometry::new`]; `None` for
    /// general legs.
    pub fn ideal(&self) -> Option<&Ideal> {
        self.ideal.as_ref()
    }

    /// The architectural check of eq. (28): `|R - r| <= tol * max(R, r)`; always false for
    /// general legs (the paper's eq. (28) is a statement about its robot).
    ///
    /// At r = R the paper's intermediate Jacobian J^p (the virtual tripod's) is singular at
    /// every pose and the closed form (29) divides by zero; the Delta's own J_p and J_theta
    /// need not be (see `docs/CONVENTIONS.md`).
    pub fn is_architecturally_singular(&self, tol: f64) -> bool {
        match self.ideal {
            Some(d) => {
                (d.base_radius - d.platform_radius).abs()
                    <= tol * d.base_radius.max(d.platform_radius)
            }
            None => false,
        }
    }
}
