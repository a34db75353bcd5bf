//! The Jacobians of the paper's section 3 and 5 and the maps they give.
//!
//! Differentiating the loop of leg i, |C_i - B_i|^2 = b^2, with C_i moving at the platform
//! velocity v and B_i at (dB_i/dtheta1_i) theta1_dot_i:
//!   b_hat_i . v = (b_hat_i . dB_i/dtheta1_i) theta1_dot_i = a sin theta2_i sin theta3_i theta1_dot_i
//! which is eq. (13), J_p v = J_theta theta1_dot, with
//! * J_p ("direct", eq. 14): row i = b_hat_i, dimensionless, base frame;
//! * J_theta ("inverse", eq. 15): diag(a sin theta2_i sin theta3_i), metres (the + sign of
//!   erratum 2).
//!
//! The maps: theta1_dot = J_theta^-1 J_p v (platform to joint); v = J_p^-1 J_theta theta1_dot
//! (joint to platform, call it J_v). Statics by virtual work, tau . theta1_dot = F . v:
//! tau = J_v^T F = J_theta J_p^-T F and F = J_p^T J_theta^-1 tau, with F the force the platform
//! applies (N) and tau the actuator torques that produce it (N m).

use crate::chain::Chain;
use crate::error::{PoseError, Reason};
use crate::geometry::{Geometry, Model};
use crate::linalg;
use crate::math::{Mat3, Vec3};

/// The default threshold of the singularity measure ([`measure`]), 0.05: a pose whose measure is
/// below it is "near a singularity".
///
/// What 0.05 means: a leg within 2.9 degrees (asin 0.05) of stretched or folded (theta2 = 0 or
/// pi), or whose forearm is within 2.9 degrees of its shoulder axis y_i, has a leg measure
/// |sin theta2 sin theta3| below 0.05. Near a stretched or folded leg the measure grows as the
/// square root of the distance: on the axis of the default robot (a = 0.3 m, b = 0.8 m) 0.05 is
/// reached about 0.3 mm from the boundary of the workspace. sigma_min(J_p) < 0.05 says that a
/// change of J_p of 2-norm 0.05 makes it singular; moving one forearm's direction into the plane
/// of the other two is such a change, so a forearm within 2.9 degrees of that plane puts
/// sigma_min(J_p) below 0.05. The condition numbers are not a substitute: when all three legs
/// stretch together J_theta = eps I and cond(J_theta^-1 J_p) = cond(J_p) stays bounded (9.97 for
/// the default robot 0.02 mm from its all-legs-stretched pose, whose measure is 0.015).
pub const MEASURE_MIN: f64 = 0.05;

/// The singularity measure of a pose, dimensionless in [0, 1]:
///   mu = min( min_i |sin theta2_i sin theta3_i| , sigma_min(J_p) )
/// from the leg measures' minimum (|J_theta_ii| = a_i |sin theta2_i sin theta3_i|, zero exactly
/// at a type-1 singularity) and the smallest singular value of J_p (the 2-norm distance of J_p,
/// whose rows are unit vectors, to the nearest singular matrix by Eckart-Young; zero exactly at a
/// type-2 singularity, at most 1). Zero exactly at a singularity of either type; 1 at best (every
/// leg at sin theta2 = sin theta3 = 1 and the forearms orthonormal). Rounding can put
/// sigma_min(J_p) a few eps above 1: the result is clamped to 1.
#[inline(always)]
pub fn measure(leg_measure_min: f64, direct_sigma_min: f64) -> f64 {
    leg_measure_min.min(direct_sigma_min).min(1.0)
}

/// The direct and inverse Jacobians at one pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jacobians {
    /// J_p (eq. 14), 3x3 dimensionless: row i is the unit vector of forearm i, base frame.
    pub direct: Mat3,
    /// The diagonal of J_theta (eq. 15), metres: a_i sin theta2_i sin theta3_i.
    pub inverse: [f64; 3],
    /// The upper arms a_i, metres (the scales of `inverse`).
    upper_arm: [f64; 3],
}

fn singular() -> PoseError {
    PoseError::pose(Reason::SingularJacobian)
}

/// A linear map `f` applied to `x` without overflow in its intermediate products: `x` is scaled
/// by a power of two (exact) so that its largest component is in [0.5, 1), `f` is applied, and the
/// answer is scaled back. So the sums of `f` meet no inf - inf that the true answer does not
/// have; an answer still not finite (it is beyond the f64 range, or `f` met values whose
/// products are) is refused as [`Reason::SingularJacobian`]. Non-finite `x`:
/// [`Reason::NonFiniteInput`].
fn scaled(x: Vec3, f: impl Fn(Vec3) -> Option<Vec3>) -> Result<Vec3, PoseError> {
    if !x.iter().all(|v| v.is_finite()) {
        return Err(PoseError::pose(Reason::NonFiniteInput));
    }
    let big = x[0].abs().max(x[1].abs()).max(x[2].abs());
    let e = if big > 0.0 { libm::frexp(big).1 } else { 0 };
    let y = f(x.map(|v| libm::scalbn(v, -e))).ok_or_else(singular)?;
    let out = y.map(|v| libm::scalbn(v, e));
    if out.iter().all(|v| v.is_finite()) {
        Ok(out)
    } else {
        Err(singular())
    }
}

impl Jacobians {
    /// The Jacobians of a pose.
    pub fn of(g: &Model, chain: &Chain) -> Jacobians {
        Jacobians {
            direct: chain.legs.map(|l| l.forearm_dir),
            inverse: chain.legs.map(|l| l.inverse_jacobian),
            upper_arm: [0, 1, 2].map(|i| g.frame(i).a),
        }
    }

    /// From the rows of J_p, the diagonal of J_theta and the upper arms a_i (m).
    #[inline]
    pub fn from_parts(direct: Mat3, inverse: [f64; 3], upper_arm: [f64; 3]) -> Jacobians {
        Jacobians {
            direct,
            inverse,
            upper_arm,
        }
    }

    /// J_theta as a full 3x3 matrix, metres.
    pub fn inverse_matrix(&self) -> Mat3 {
        let d = self.inverse;
        [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]]
    }

    /// det J_p (dimensionless, in [-1, 1]).
    pub fn det_direct(&self) -> f64 {
        linalg::det(&self.direct)
    }

    /// det J_theta, m^3.
    pub fn det_inverse(&self) -> f64 {
        self.inverse[0] * self.inverse[1] * self.inverse[2]
    }

    #[inline]
    fn inverse_is_singular(&self) -> bool {
        self.inverse
            .iter()
            .zip(self.upper_arm)
            .any(|(d, a)| d.abs() <= 4.0 * f64::EPSILON * a)
    }

    /// The platform-to-joint map J = J_theta^-1 J_p (1/m): theta1_dot = J v.
    #[inline]
    pub fn platform_to_joint(&self) -> Result<Mat3, PoseError> {
        if self.inverse_is_singular() {
            return Err(singular());
        }
        let mut m = self.direct;
        for (row, d) in m.iter_mut().zip(self.inverse) {
            *row = row.map(|x| x / d);
        }
        Ok(m)
    }

    /// The joint-to-platform map J_v = J_p^-1 J_theta (m): v = J_v theta1_dot.
    pub fn joint_to_platform(&self) -> Result<Mat3, PoseError> {
        let inv = linalg::inverse(&self.direct).ok_or_else(singular)?;
        let mut m = inv;
        for row in m.iter_mut() {
            for (x, d) in row.iter_mut().zip(self.inverse) {
                *x *= d;
            }
        }
        Ok(m)
    }

    /// Joint rates theta1_dot (rad/s) for platform velocity `v` (m/s): J_theta^-1 J_p v.
    ///
    /// Errors: [`Reason::NonFiniteInput`] for a non-finite `v`; [`Reason::SingularJacobian`]
    /// where J_theta is singular, or where an answer's component is beyond the f64 range (the
    /// Jacobian so near singular, or `v` so large, that the rates overflow). Never a non-finite
    /// success (the same holds for the other three maps).
    pub fn joint_rates(&self, v: Vec3) -> Result<Vec3, PoseError> {
        let m = self.platform_to_joint()?;
        scaled(v, |x| Some(linalg::mul_vec(&m, x)))
    }

    /// Platform velocity v (m/s) for joint rates `theta1_dot` (rad/s): solves J_p v =
    /// J_theta theta1_dot. Errors as [`Self::joint_rates`] (J_p singular, or v overflowing).
    pub fn platform_velocity(&self, theta1_dot: Vec3) -> Result<Vec3, PoseError> {
        scaled(theta1_dot, |t| {
            let rhs = [0, 1, 2].map(|i| self.inverse[i] * t[i]);
            linalg::solve(&self.direct, rhs)
        })
    }

    /// Actuator torques tau (N m) that make the platform apply force `force` (N):
    /// tau = J_theta J_p^-T F. (Through the forearm forces f = J_p^-T F, N, each forearm pair
    /// pushing the platform along b_hat_i, compression positive.) Errors as
    /// [`Self::joint_rates`] (J_p singular, or tau overflowing).
    pub fn joint_torques(&self, force: Vec3) -> Result<Vec3, PoseError> {
        let jt = linalg::transpose(&self.direct);
        scaled(force, |x| {
            let f = linalg::solve(&jt, x)?;
            Some([0, 1, 2].map(|i| self.inverse[i] * f[i]))
        })
    }

    /// The force (N) the platform applies for actuator torques `tau` (N m):
    /// F = J_p^T J_theta^-1 tau. Errors as [`Self::joint_rates`] (J_theta singular, or F
    /// overflowing).
    pub fn platform_force(&self, tau: Vec3) -> Result<Vec3, PoseError> {
        if self.inverse_is_singular() {
            return Err(singular());
        }
        let jt = linalg::transpose(&self.direct);
        scaled(tau, |t| {
            let f = [0, 1, 2].map(|i| t[i] / self.inverse[i]);
            Some(linalg::mul_vec(&jt, f))
        })
    }

    /// Singular values of J_p, largest first (dimensionless).
    pub fn direct_singular_values(&self) -> [f64; 3] {
        linalg::singular_values(&self.direct)
    }

    /// The leg measures |sin theta2_i sin theta3_i| = |J_theta_ii| / a_i (dimensionless, in
    /// [0, 1]; 0 where leg i is inverse-singular).
    #[inline(always)]
    pub fn leg_measures(&self) -> [f64; 3] {
        [0, 1, 2].map(|i| crate::chain::leg_measure_of(self.upper_arm[i], self.inverse[i]))
    }

    /// The smallest singular value of J_p by [`linalg::smallest_singular_value`] (the closed
    /// form, Jacobi where it is not accurate): the direct term of [`Self::singularity_measure`],
    /// within 16 eps of the exact value.
    #[inline(always)]
    pub fn direct_sigma_min(&self) -> f64 {
        linalg::smallest_singular_value(&self.direct)
    }

    /// The singularity measure, dimensionless in [0, 1] ([`measure`]):
    ///   mu = min( min_i |J_theta_ii| / a_i , sigma_min(J_p) )
    /// zero exactly at a singularity of either type, below
    /// [`MEASURE_MIN`] near one. The batch kernel gives the same bits.
    #[inline(always)]
    pub fn singularity_measure(&self) -> f64 {
        let [m0, m1, m2] = self.leg_measures();
        measure(m0.min(m1).min(m2), self.direct_sigma_min())
    }

    /// 2-norm condition number of J_p.
    pub fn direct_condition(&self) -> f64 {
        linalg::condition_number(&self.direct)
    }

    /// Singular values of J = J_theta^-1 J_p (1/m), largest first; `Err` where J_theta is
    /// singular.
    pub fn platform_to_joint_singular_values(&self) -> Result<[f64; 3], PoseError> {
        Ok(linalg::singular_values(&self.platform_to_joint()?))
    }

    /// 2-norm condition number of J = J_theta^-1 J_p, infinite where J_theta is singular.
    #[inline]
    pub fn platform_to_joint_condition(&self) -> f64 {
        if self.inverse_is_singular() {
            f64::INFINITY
        } else {
            linalg::row_scaled_condition(&self.direct, self.inverse)
        }
    }
}

/// The paper's intermediate Jacobians (section 5, with erratum 3) of the virtual
/// tripod A_i C_i: differentiating f_i = |p + (r - R) u_i|^2 - c_i^2 = 0 gives
/// J^p p_dot = J^c c_dot (eq. 22-23).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Intermediate {
    /// J^p = df/dp ("direct intermediate"), metres: row i = 2 (p + (r - R) u_i).
    pub direct: Mat3,
    /// The diagonal of J^c = -df/dc ("inverse intermediate"), metres: 2 c_i.
    pub inverse: [f64; 3],
    /// The tripod leg vectors c_i = C_i - A_i = p + (r - R) u_i, base frame, m.
    pub legs: [Vec3; 3],
    /// Their lengths c_i, m.
    pub lengths: [f64; 3],
}

impl Intermediate {
    /// The intermediate Jacobians at platform position `p`; defined, as the paper defines them,
    /// for its robot only: [`Reason::NotIdealLegs`] for general legs.
    pub fn at(g: &Geometry, p: Vec3) -> Result<Intermediate, PoseError> {
        let d = g.ideal().ok_or(PoseError::pose(Reason::NotIdealLegs))?;
        let k = d.platform_radius - d.base_radius;
        let legs = d.leg_angles.map(|phi| {
            let (s, c) = crate::math::sin_cos(phi);
            [p[0] + k * c, p[1] + k * s, p[2]]
        });
        let lengths = legs.map(crate::math::norm);
        Ok(Intermediate {
            direct: legs.map(|c| c.map(|x| 2.0 * x)),
            inverse: lengths.map(|c| 2.0 * c),
            legs,
            lengths,
        })
    }

    /// det J^p, m^3. For any leg angles it equals 8 (R - r)^2 p_z
    /// (sin(phi_2 - phi_1) + sin(phi_3 - phi_2) + sin(phi_1 - phi_3)), i.e.
    /// 8 (3 sqrt 3 / 2) (R - r)^2 p_z for legs at 0, 120, 240 degrees.
    pub fn det_direct(&self) -> f64 {
        linalg::det(&self.direct)
    }

    /// det J^c, m^3.
    pub fn det_inverse(&self) -> f64 {
        self.inverse[0] * self.inverse[1] * self.inverse[2]
    }
}
