//! Joint limits: the range of each actuator and the cones of the passive joints.
//!
//! * Actuator i: theta1_i in [lo_i, hi_i] (radians, absolute: a motor at 7 rad is not at
//!   7 - 2 pi). The inverse kinematics returns, of theta1 and theta1 +- 2 pi, the one in the
//!   range.
//! * Elbow cone (the forearm's arm-side joints, ball or universal): the angle between the
//!   forearm B_i C_i and the joint's axis is at most `elbow_cone_i`. The axis is fixed in the
//!   upper arm: its components along the arm's direction e_i = cos theta1 x_i + sin theta1 z_i,
//!   along y_i, and along the arm's direction of motion n_i = -sin theta1 x_i + cos theta1 z_i.
//!   The default (0, 0, -1) is the forearm's direction when theta2 = -pi/2, theta3 = pi/2.
//! * Platform cone (the platform-side joints): the angle between the forearm seen from the
//!   platform, C_i B_i, and the joint's axis, fixed in the platform frame, is at most
//!   `platform_cone_i`. The default axis is +z (the forearm rising from the platform).
//!
//! A cone of pi or more, and a range of (-inf, inf), is no limit. Each violated limit is a
//! status of its own naming the leg ([`crate::Reason::ActuatorLimit`],
//! [`crate::Reason::ElbowConeLimit`], [`crate::Reason::PlatformConeLimit`]). Legs are checked in
//! order, each for its reach (inverse kinematics), its actuator, its elbow cone and its platform
//! cone: the first failure is the status, the same from the inverse and the direct kinematics.

use crate::error::{GeometryError, GeometryField, Reason};
use crate::frame::{unit, LegFrame};
use crate::math::{cos, dot, Vec3};

const TAU: f64 = 2.0 * core::f64::consts::PI;

/// Joint limits of the three legs (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Per leg: `[lo, hi]` of theta1, radians; `[-inf, inf]` for none.
    pub actuator: [[f64; 2]; 3],
    /// Per leg: the largest angle between the forearm and the elbow joint's axis, radians in
    /// (0, pi]; pi for none.
    pub elbow_cone: [f64; 3],
    /// Per leg: the elbow joint's axis in the upper arm's frame (along e_i, y_i, n_i).
    pub elbow_axis: [Vec3; 3],
    /// Per leg: the largest angle between the forearm (from the platform) and the platform
    /// joint's axis, radians in (0, pi]; pi for none.
    pub platform_cone: [f64; 3],
    /// Per leg: the platform joint's axis, platform frame.
    pub platform_axis: [Vec3; 3],
}

impl Limits {
    /// No limits.
    pub const NONE: Limits = Limits {
        actuator: [[f64::NEG_INFINITY, f64::INFINITY]; 3],
        elbow_cone: [core::f64::consts::PI; 3],
        elbow_axis: [[0.0, 0.0, -1.0]; 3],
        platform_cone: [core::f64::consts::PI; 3],
        platform_axis: [[0.0, 0.0, 1.0]; 3],
    };

    /// Whether any limit is set.
    pub fn any(&self) -> bool {
        let pi = core::f64::consts::PI;
        self.actuator
            .iter()
            .any(|r| r[0] > f64::NEG_INFINITY || r[1] < f64::INFINITY)
            || self.elbow_cone.iter().any(|c| *c < pi)
            || self.platform_cone.iter().any(|c| *c < pi)
    }

    /// Checks the limits and returns the derived form the kinematics reads, with the platform
    /// axes expressed in each leg's frame.
    #[allow(clippy::needless_range_loop)]
    pub fn derive(&self, frames: &[LegFrame; 3]) -> Result<Checks, GeometryError> {
        let mut c = Checks::NONE;
        for leg in 0..3 {
            let l = leg as u8;
            let [lo, hi] = self.actuator[leg];
            if lo.is_nan() || hi.is_nan() || lo == f64::INFINITY || hi == f64::NEG_INFINITY {
                return Err(GeometryError::NotFinite {
                    field: GeometryField::ActuatorRange(l),
                });
            }
            if lo >= hi {
                return Err(GeometryError::EmptyRange { leg: l, lo, hi });
            }
            for (field, cone) in [
                (GeometryField::ElbowCone(l), self.elbow_cone[leg]),
                (GeometryField::PlatformCone(l), self.platform_cone[leg]),
            ] {
                if cone.is_nan() || cone <= 0.0 {
                    return Err(GeometryError::BadCone { field, value: cone });
                }
            }
            let elbow = unit(GeometryField::ElbowAxis(l), self.elbow_axis[leg])?;
            let platform = unit(GeometryField::PlatformAxis(l), self.platform_axis[leg])?;
            let f = &frames[leg];
            c.actuator[leg] = [lo, hi];
            c.elbow_axis[leg] = elbow;
            c.platform_axis[leg] = [dot(platform, f.x), dot(platform, f.y), dot(platform, f.z)];
            c.elbow_cos[leg] = cone_cos(self.elbow_cone[leg]);
            c.platform_cos[leg] = cone_cos(self.platform_cone[leg]);
        }
        c.active = self.any();
        Ok(c)
    }
}

fn cone_cos(cone: f64) -> f64 {
    if cone >= core::f64::consts::PI {
        f64::NEG_INFINITY
    } else {
        cos(cone)
    }
}

/// The limits as the kinematics reads them (derived from [`Limits`] by
/// [`crate::Geometry::with_limits`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Checks {
    /// Whether any limit is set (when false the other fields are not read).
    pub active: bool,
    /// Per leg: `[lo, hi]` of theta1, radians.
    pub actuator: [[f64; 2]; 3],
    /// Per leg: the elbow joint's unit axis in the upper arm's frame (along e_i, y_i, n_i).
    pub elbow_axis: [Vec3; 3],
    /// Per leg: the platform joint's unit axis in the leg's frame.
    pub platform_axis: [Vec3; 3],
    /// Per leg: cos of the elbow cone (-inf for none).
    pub elbow_cos: [f64; 3],
    /// Per leg: cos of the platform cone (-inf for none).
    pub platform_cos: [f64; 3],
}

impl Checks {
    /// No limits.
    pub const NONE: Checks = Checks {
        active: false,
        actuator: [[f64::NEG_INFINITY, f64::INFINITY]; 3],
        elbow_axis: [[0.0, 0.0, -1.0]; 3],
        platform_axis: [[0.0, 0.0, 1.0]; 3],
        elbow_cos: [f64::NEG_INFINITY; 3],
        platform_cos: [f64::NEG_INFINITY; 3],
    };

    /// Of theta1 (in (-pi, pi]) and theta1 +- 2 pi, the one in leg `leg`'s range, or `None`.
    #[inline(always)]
    pub fn actuator_angle(&self, leg: usize, theta1: f64) -> Option<f64> {
        let [lo, hi] = self.actuator[leg];
        [theta1, theta1 + TAU, theta1 - TAU]
            .into_iter()
            .find(|t| *t >= lo && *t <= hi)
    }

    /// By how much (radians) theta1 misses leg `leg`'s range, modulo 2 pi.
    pub fn actuator_miss(&self, leg: usize, theta1: f64) -> f64 {
        let [lo, hi] = self.actuator[leg];
        [theta1, theta1 + TAU, theta1 - TAU]
            .into_iter()
            .map(|t| (lo - t).max(t - hi))
            .fold(f64::INFINITY, f64::min)
    }

    /// The cosines of the angles between the forearm and the elbow joint's axis, and between
    /// the forearm seen from the platform (-f) and the platform joint's axis.
    #[inline(always)]
    fn cone_cosines(&self, leg: usize, inv_b: f64, f: Vec3, cos1: f64, sin1: f64) -> (f64, f64) {
        let [ae, ay, an] = self.elbow_axis[leg];
        // The elbow axis in the leg frame: ae e + ay y + an n.
        let axis = [ae * cos1 - an * sin1, ay, ae * sin1 + an * cos1];
        (
            dot(f, axis) * inv_b,
            -dot(f, self.platform_axis[leg]) * inv_b,
        )
    }

    /// The cone check of leg `leg` for the forearm `f` = C_i - B_i in the leg frame (length
    /// b_i) and the arm's (cos theta1, sin theta1): 0, or the [`Reason`] code.
    #[inline(always)]
    pub fn cones(&self, leg: usize, inv_b: f64, f: Vec3, cos1: f64, sin1: f64) -> u64 {
        let (elbow, platform) = self.cone_cosines(leg, inv_b, f, cos1, sin1);
        if elbow < self.elbow_cos[leg] {
            Reason::ElbowConeLimit as u64
        } else if platform < self.platform_cos[leg] {
            Reason::PlatformConeLimit as u64
        } else {
            0
        }
    }

    /// The angle (radians) by which a cone of leg `leg` is exceeded, for messages.
    pub fn cone_miss(
        &self,
        leg: usize,
        reason: Reason,
        inv_b: f64,
        f: Vec3,
        cos1: f64,
        sin1: f64,
    ) -> f64 {
        let (elbow, platform) = self.cone_cosines(leg, inv_b, f, cos1, sin1);
        let (c, limit) = match reason {
            Reason::ElbowConeLimit => (elbow, self.elbow_cos[leg]),
            _ => (platform, self.platform_cos[leg]),
        };
        let acos = |x: f64| crate::math::atan2(crate::math::sqrt((1.0 - x * x).max(0.0)), x);
        acos(c.clamp(-1.0, 1.0)) - acos(limit.clamp(-1.0, 1.0))
    }
}

/// The forearm C_i - B_i in the leg frame from the wrist `w` = C_i - A_i in the leg frame and the
/// actuated angle (cos, sin).
#[inline(always)]
pub(crate) fn forearm_in_leg_frame(f: &LegFrame, w: Vec3, cos1: f64, sin1: f64) -> Vec3 {
    [w[0] - f.a * cos1, w[1], w[2] - f.a * sin1]
}
