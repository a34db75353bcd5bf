//! Singularity classification at a pose (Gosselin and Angeles, as the paper uses it):
//! type 1 / inverse where det J_theta = 0 (eq. 16-18), type 2 / direct where det J_p = 0
//! (eq. 19-20 are special cases), type 3 / combined where both hold; and the intermediate
//! Jacobians' conditions (26)-(28) reported beside, as the paper states them (the errata (docs/CONVENTIONS.md)
//! erratum 6: they are not the Delta's singularities in general).
//!
//! Every verdict compares a dimensionless measure with one tolerance `tol`:
//! * leg i inverse-singular: |sin theta2_i sin theta3_i| = |J_theta_ii| / a <= tol;
//!   condition (18) on leg i: sin theta3_i <= tol; (17): |sin theta2_i| <= tol where (18) does
//!   not hold (theta2 is meaningless with the forearm along y_i);
//! * direct-singular: |det J_p| <= tol (the rows are unit vectors, so |det J_p| <= 1 is the
//!   volume they span); (19): sin theta3_i <= tol for every leg; (20): |sin(theta1_i +
//!   theta2_i)| <= tol for every leg (none of them along y_i);
//! * (26) on leg i: c_i / (a + b) <= tol; (27): |p_z| / (a + b) <= tol;
//!   (28): |R - r| / max(R, r) <= tol.

use crate::chain::Chain;
use crate::geometry::Geometry;
use crate::jacobian::{Intermediate, Jacobians};

/// The default tolerance on the dimensionless measures, 1e-6.
///
/// Why not smaller: near a type-1 singularity the measures sin theta2 and sin theta3 grow as the
/// square root of the distance in position (b - |y| = b (1 - cos theta3)), so a pose that is
/// singular but known only to rounding (1e-16 relative) shows measures up to a few 1e-8. 1e-6
/// sits well above that floor, and still means "within 1e-6 rad of the singular angle" for
/// type 1 and "within about 1e-6 b of the singular surface" for type 2 (|det J_p| is linear in
/// the distance). For design margins use the measures or the condition numbers, not a larger
/// tolerance.
pub const DEFAULT_TOLERANCE: f64 = 1e-6;

// The singularity measure and its threshold live with the Jacobians they read (jacobian.rs);
// they are named here too, where the classification is.
pub use crate::jacobian::{measure, MEASURE_MIN};

/// The class of a pose.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    /// Regular: neither Jacobian singular.
    None = 0,
    /// Type 1: det J_theta = 0 (workspace boundary, a leg stretched, folded or across y_i).
    Inverse = 1,
    /// Type 2: det J_p = 0 (the three forearms coplanar; the platform gains a freedom).
    Direct = 2,
    /// Type 3: both.
    Combined = 3,
}

impl Kind {
    /// `"none"`, `"inverse"`, `"direct"` or `"combined"`.
    pub fn name(self) -> &'static str {
        match self {
            Kind::None => "none",
            Kind::Inverse => "inverse",
            Kind::Direct => "direct",
            Kind::Combined => "combined",
        }
    }
}

/// The verdict at one pose and the measures behind it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Classification {
    /// The class.
    pub kind: Kind,
    /// Per leg: |sin theta2_i sin theta3_i|, the inverse-singularity measure (0 singular, 1 best).
    pub leg_measure: [f64; 3],
    /// Per leg: the leg is inverse-singular.
    pub leg_inverse: [bool; 3],
    /// Per leg: condition (17), theta2_i = 0 or pi (upper arm in the forearm's plane).
    pub cond17: [bool; 3],
    /// Per leg: condition (18), theta3_i = 0 or pi (forearm along y_i).
    pub cond18: [bool; 3],
    /// Condition (19): theta3_i = 0 or pi for every leg.
    pub cond19: bool,
    /// Condition (20): theta1_i + theta2_i = 0 or pi for every leg.
    pub cond20: bool,
    /// det J_p, dimensionless (its absolute value is the direct-singularity measure).
    pub det_direct: f64,
    /// det J_theta, m^3.
    pub det_inverse: f64,
    /// Smallest singular value of J_p (by Jacobi, to a high relative accuracy).
    pub direct_sigma_min: f64,
    /// The singularity measure [`measure`], dimensionless in [0, 1] (0 singular; below
    /// [`MEASURE_MIN`] near a singularity): [`Jacobians::singularity_measure`], the same bits as
    /// the batch kernel's. Its direct term is sigma_min(J_p) by the closed form of
    /// [`crate::linalg::smallest_singular_value`], within a few eps of `direct_sigma_min`.
    pub measure: f64,
    /// 2-norm condition number of J_p.
    pub direct_condition: f64,
    /// 2-norm condition number of J = J_theta^-1 J_p (infinite at inverse singularities).
    pub platform_to_joint_condition: f64,
    /// Whether the paper's intermediate Jacobians, and so conditions (26)-(28) and
    /// `det_intermediate_direct`, are defined: for the paper's robot only. For general legs
    /// those conditions are false and the determinant NaN.
    pub intermediate_defined: bool,
    /// Per leg: condition (26), c_i = 0.
    pub cond26: [bool; 3],
    /// Condition (27), p_z = 0.
    pub cond27: bool,
    /// Condition (28), r = R (architectural, the same at every pose).
    pub cond28: bool,
    /// det J^p of the intermediate Jacobians, m^3.
    pub det_intermediate_direct: f64,
    /// The tripod lengths c_i = |C_i - A_i|, m (defined for general legs too).
    pub tripod_lengths: [f64; 3],
}

impl Classification {
    /// Whether the paper's intermediate Jacobians flag this pose: (26), (27) or (28).
    pub fn intermediate_singular(&self) -> bool {
        self.cond26.iter().any(|c| *c) || self.cond27 || self.cond28
    }
}

/// Classifies the pose `chain` of robot `g` with tolerance `tol` (see the module docs;
/// [`DEFAULT_TOLERANCE`] is the usual choice).
pub fn classify(g: &Geometry, chain: &Chain, tol: f64) -> Classification {
    let jac = Jacobians::of(g, chain);
    let mut leg_measure = [0.0; 3];
    let mut leg_inverse = [false; 3];
    let mut cond17 = [false; 3];
    let mut cond18 = [false; 3];
    let mut horizontal = [false; 3];
    for (i, leg) in chain.legs.iter().enumerate() {
        leg_measure[i] = crate::chain::leg_measure(g, i, leg.inverse_jacobian);
        leg_inverse[i] = leg_measure[i] <= tol;
        cond18[i] = leg.sin_theta3 <= tol;
        // theta2 means nothing once the forearm is along y_i: (17) and (20) are then not read.
        let theta2_meaningful = leg.theta2_defined && !cond18[i];
        cond17[i] = theta2_meaningful && leg.sin_theta2.abs() <= tol;
        horizontal[i] = theta2_meaningful && leg.sin_theta12.abs() <= tol;
    }
    let det_direct = jac.det_direct();
    let inverse = leg_inverse.iter().any(|x| *x);
    let direct = det_direct.abs() <= tol;
    let kind = match (inverse, direct) {
        (false, false) => Kind::None,
        (true, false) => Kind::Inverse,
        (false, true) => Kind::Direct,
        (true, true) => Kind::Combined,
    };
    let inter = Intermediate::at(g, chain.p).ok();
    let reach = g.reach();
    Classification {
        kind,
        leg_measure,
        leg_inverse,
        cond17,
        cond18,
        cond19: cond18.iter().all(|x| *x),
        cond20: horizontal.iter().all(|x| *x),
        det_direct,
        det_inverse: jac.det_inverse(),
        direct_sigma_min: jac.direct_singular_values()[2],
        measure: jac.singularity_measure(),
        direct_condition: jac.direct_condition(),
        platform_to_joint_condition: jac.platform_to_joint_condition(),
        intermediate_defined: inter.is_some(),
        cond26: match inter {
            Some(j) => j.lengths.map(|c| c / reach <= tol),
            None => [false; 3],
        },
        cond27: inter.is_some() && chain.p[2].abs() / reach <= tol,
        cond28: g.is_architecturally_singular(tol),
        det_intermediate_direct: inter.map_or(f64::NAN, |j| j.det_direct()),
        // |C_i - A_i|, from the intermediate Jacobians where the paper defines them.
        tripod_lengths: inter.map_or_else(|| crate::tripod::lengths(g, chain.p), |j| j.lengths),
    }
}
