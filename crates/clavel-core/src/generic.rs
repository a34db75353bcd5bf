//! The firmware subset of the kinematics written once over [`Real`], for `f32` (what a
//! microcontroller with a single-precision FPU computes: the C ABI's `_f32` functions) and `f64`
//! (its cross-check: the tests hold the `f64` instantiation equal to the main core to 1e-12).
//!
//! The same formulas as the main core, in the same order: per-leg inverse kinematics with
//! branch and joint limits ([`crate::ik`]), the direct kinematics in both assembly modes
//! ([`crate::fk`], [`crate::spheres`]), the Jacobians and the singularity measure
//! ([`crate::jacobian`]), and the joint derivatives along a move and the segment speed
//! ([`crate::segment`]). Only the elementary functions differ (`libm`'s here, the core's own
//! polynomials there) and the tolerances that depend on the precision ([`Real::REACH_TOLERANCE`],
//! [`Real::COLLINEAR`]). The singular values are computed by one-sided Jacobi rotations.
//!
//! The model is the main core's, rounded: [`Model::from_core`] takes a validated
//! [`crate::Model`] (a [`crate::Geometry`] dereferences to one).

// `!(x > y)` is deliberate throughout: it is true for NaN, which must fail the test.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::chain::Knee;
use crate::error::Reason;
use crate::ik::{FAST_INNER, FAST_OUTER};
use crate::real::Real;

/// A 3-vector of `R`.
pub type V3<R> = [R; 3];

#[inline(always)]
fn dot<R: Real>(a: V3<R>, b: V3<R>) -> R {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline(always)]
fn cross<R: Real>(a: V3<R>, b: V3<R>) -> V3<R> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
#[inline(always)]
fn sub<R: Real>(a: V3<R>, b: V3<R>) -> V3<R> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline(always)]
fn add<R: Real>(a: V3<R>, b: V3<R>) -> V3<R> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline(always)]
fn scale<R: Real>(s: R, a: V3<R>) -> V3<R> {
    [s * a[0], s * a[1], s * a[2]]
}
#[inline(always)]
fn finite<R: Real>(a: &[R]) -> bool {
    a.iter().all(|x| x.is_finite())
}

/// One leg's derived frame (as [`crate::geometry::LegFrame`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame<R> {
    /// x_i, base frame.
    pub x: V3<R>,
    /// y_i, base frame.
    pub y: V3<R>,
    /// z_i, base frame.
    pub z: V3<R>,
    /// A_i, base frame.
    pub shoulder: V3<R>,
    /// c_i - A_i in the leg frame.
    pub offset: V3<R>,
    /// A_i - c_i, base frame.
    pub sphere_base: V3<R>,
    /// a_i.
    pub a: R,
    /// b_i.
    pub b: R,
    /// 1 / (2 a_i).
    pub inv_2a: R,
    /// 1 / b_i.
    pub inv_b: R,
    /// a_i + b_i.
    pub reach: R,
}

/// The joint limits as the kinematics reads them (as [`crate::limits::Checks`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Checks<R> {
    /// Whether any limit is set.
    pub active: bool,
    /// Per leg: `[lo, hi]` of theta1, radians.
    pub actuator: [[R; 2]; 3],
    /// Per leg: the elbow joint's unit axis in the upper arm's frame.
    pub elbow_axis: [V3<R>; 3],
    /// Per leg: the platform joint's unit axis in the leg's frame.
    pub platform_axis: [V3<R>; 3],
    /// Per leg: cos of the elbow cone (-inf for none).
    pub elbow_cos: [R; 3],
    /// Per leg: cos of the platform cone (-inf for none).
    pub platform_cos: [R; 3],
}

/// What the kinematics reads of a robot (as [`crate::Model`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Model<R> {
    /// The leg frames.
    pub frames: [Frame<R>; 3],
    /// The joint limits.
    pub checks: Checks<R>,
    /// The largest a_i + b_i.
    pub reach: R,
}

fn r3<R: Real>(v: [f64; 3]) -> V3<R> {
    v.map(R::from_f64)
}

impl<R: Real> Frame<R> {
    /// The core's frame, rounded to `R`.
    pub fn from_core(f: &crate::geometry::LegFrame) -> Frame<R> {
        Frame {
            x: r3(f.x),
            y: r3(f.y),
            z: r3(f.z),
            shoulder: r3(f.shoulder),
            offset: r3(f.offset),
            sphere_base: r3(f.sphere_base),
            a: R::from_f64(f.a),
            b: R::from_f64(f.b),
            inv_2a: R::from_f64(f.inv_2a),
            inv_b: R::from_f64(f.inv_b),
            reach: R::from_f64(f.reach),
        }
    }
}

impl<R: Real> Checks<R> {
    /// No limits.
    pub fn none() -> Checks<R> {
        Checks {
            active: false,
            actuator: [[R::NEG_INFINITY, R::INFINITY]; 3],
            elbow_axis: [[R::ZERO, R::ZERO, -R::ONE]; 3],
            platform_axis: [[R::ZERO, R::ZERO, R::ONE]; 3],
            elbow_cos: [R::NEG_INFINITY; 3],
            platform_cos: [R::NEG_INFINITY; 3],
        }
    }

    /// The core's checks, rounded to `R`.
    pub fn from_core(c: &crate::limits::Checks) -> Checks<R> {
        Checks {
            active: c.active,
            actuator: c.actuator.map(|r| r.map(R::from_f64)),
            elbow_axis: c.elbow_axis.map(r3),
            platform_axis: c.platform_axis.map(r3),
            elbow_cos: c.elbow_cos.map(R::from_f64),
            platform_cos: c.platform_cos.map(R::from_f64),
        }
    }

    /// Of theta1 and theta1 +- 2 pi, the one in leg `leg`'s range.
    #[inline(always)]
    fn actuator_angle(&self, leg: usize, theta1: R) -> Option<R> {
        let [lo, hi] = self.actuator[leg];
        let tau = R::TWO * R::PI;
        [theta1, theta1 + tau, theta1 - tau]
            .into_iter()
            .find(|t| *t >= lo && *t <= hi)
    }

    /// The cone check of leg `leg` for the forearm `f` = C_i - B_i in the leg frame.
    #[inline(always)]
    fn cones(&self, leg: usize, inv_b: R, f: V3<R>, cos1: R, sin1: R) -> Option<Reason> {
        let [ae, ay, an] = self.elbow_axis[leg];
        let axis = [ae * cos1 - an * sin1, ay, ae * sin1 + an * cos1];
        let elbow = dot(f, axis) * inv_b;
        let platform = -dot(f, self.platform_axis[leg]) * inv_b;
        if elbow < self.elbow_cos[leg] {
            Some(Reason::ElbowConeLimit)
        } else if platform < self.platform_cos[leg] {
            Some(Reason::PlatformConeLimit)
        } else {
            None
        }
    }
}

impl<R: Real> Model<R> {
    /// The core's model, rounded to `R`.
    pub fn from_core(m: &crate::Model) -> Model<R> {
        Model {
            frames: [0, 1, 2].map(|i| Frame::from_core(m.frame(i))),
            checks: Checks::from_core(m.checks()),
            reach: R::from_f64(m.reach()),
        }
    }
}

/// One solved leg.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegSolution<R> {
    /// theta1, radians (as the actuator's range names it).
    pub theta1: R,
    /// cos theta1.
    pub cos1: R,
    /// sin theta1.
    pub sin1: R,
    /// The wrist C_i - A_i in the leg frame.
    pub w: V3<R>,
    /// rho sin theta2 (rho = b sin theta3).
    pub sin2_rho: R,
}

impl<R: Real> LegSolution<R> {
    /// J_theta_ii = a_i sin theta2_i sin theta3_i (eq. 15).
    #[inline(always)]
    pub fn inverse_jacobian(&self, f: &Frame<R>) -> R {
        f.a * self.sin2_rho * f.inv_b
    }

    /// The leg measure |sin theta2_i sin theta3_i|.
    #[inline(always)]
    pub fn measure(&self, f: &Frame<R>) -> R {
        (self.inverse_jacobian(f) * (R::ONE / f.a)).abs()
    }

    /// The forearm's unit vector (C_i - B_i) / b, base frame: row i of J_p.
    #[inline(always)]
    pub fn forearm_dir(&self, f: &Frame<R>) -> V3<R> {
        let fx = self.w[0] - f.a * self.cos1;
        let fy = self.w[1];
        let fz = self.w[2] - f.a * self.sin1;
        let inv_b = f.inv_b;
        [
            inv_b * (fx * f.x[0] + fy * f.y[0] + fz * f.z[0]),
            inv_b * (fx * f.x[1] + fy * f.y[1] + fz * f.z[1]),
            inv_b * (fx * f.x[2] + fy * f.y[2] + fz * f.z[2]),
        ]
    }

    /// The arm B_i - A_i, base frame.
    #[inline(always)]
    pub fn arm(&self, f: &Frame<R>) -> V3<R> {
        add(scale(f.a * self.cos1, f.x), scale(f.a * self.sin1, f.z))
    }
}

/// The wrist C_i - A_i in the leg frame (eq. 4).
#[inline(always)]
fn wrist<R: Real>(f: &Frame<R>, p: V3<R>) -> V3<R> {
    [
        dot(p, f.x) + f.offset[0],
        dot(p, f.y) + f.offset[1],
        dot(p, f.z) + f.offset[2],
    ]
}

/// One leg's inverse kinematics at platform position `p` with the given knee (the formulas of
/// [`crate::ik`]), with the joint limits of `c` (`leg` indexes them: 0, 1 or 2).
#[inline]
pub fn leg<R: Real>(
    f: &Frame<R>,
    c: &Checks<R>,
    leg: usize,
    p: V3<R>,
    knee: Knee,
) -> Result<LegSolution<R>, Reason> {
    if !finite(&p) {
        return Err(Reason::NonFiniteInput);
    }
    let leg = if leg > 2 { 2 } else { leg };
    let (a, b) = (f.a, f.b);
    let w = wrist(f, p);
    let [x, y, z] = w;
    let tol_across = R::REACH_TOLERANCE * (b * b);
    let tol_plane = R::REACH_TOLERANCE * (f.reach * f.reach);
    let rho2_raw = (b - y) * (b + y);
    let rho2 = rho2_raw.max(R::ZERO);
    let d2 = x * x + z * z;
    let a2 = a * a;
    let inv_2a = f.inv_2a;
    let k = (d2 + a2 - rho2) * inv_2a;
    // S^2 (2a)^2 = q - m^2 away from the reach limits, else the factored product of the two
    // margins: the choice of the core's inverse kinematics (`FAST_OUTER` in crate::ik).
    let m = d2 - a2 - rho2;
    let q = (R::from_f64(4.0) * a2) * rho2;
    let m2 = m * m;
    let fast = m2 < R::from_f64(FAST_OUTER) * q
        && (m >= R::ZERO || m2 < R::from_f64(FAST_INNER) * q || rho2 >= R::from_f64(4.0) * a2);
    let s_abs = if fast {
        (q - m2).sqrt() * inv_2a
    } else {
        let rho = rho2.sqrt();
        let outer_raw = (a + rho) * (a + rho) - d2;
        let inner_raw = d2 - (a - rho) * (a - rho);
        if rho2_raw < -tol_across {
            return Err(Reason::ForearmTooShortAcrossY);
        }
        if outer_raw < -tol_plane {
            return Err(Reason::TooFarInLegPlane);
        }
        if inner_raw < -tol_plane {
            return Err(Reason::TooCloseInLegPlane);
        }
        (outer_raw.max(R::ZERO) * inner_raw.max(R::ZERO)).sqrt() * inv_2a
    };
    if !(d2 >= R::MIN_POSITIVE) {
        return Err(Reason::WristOnShoulderAxis);
    }
    let sign = match knee {
        Knee::Out => R::ONE,
        Knee::In => -R::ONE,
    };
    let s = sign * s_abs;
    let cx = x * k - z * s;
    let cz = z * k + x * s;
    let inv_h = R::ONE / (cx * cx + cz * cz).sqrt();
    let q = d2 * inv_h;
    let (cos1, sin1) = (cx * inv_h, cz * inv_h);
    let mut theta1 = cz.atan2(cx);
    if c.active {
        match c.actuator_angle(leg, theta1) {
            None => return Err(Reason::ActuatorLimit),
            Some(t) => theta1 = t,
        }
        let forearm = [w[0] - a * cos1, w[1], w[2] - a * sin1];
        if let Some(r) = c.cones(leg, f.inv_b, forearm, cos1, sin1) {
            return Err(r);
        }
    }
    let out = LegSolution {
        theta1,
        cos1,
        sin1,
        w,
        sin2_rho: -s * q,
    };
    if finite(&[out.theta1, out.cos1, out.sin1, out.sin2_rho]) {
        Ok(out)
    } else {
        Err(Reason::NonFiniteInput)
    }
}

/// The knee of leg `leg` on branch index `branch` (bit `leg` set: knee in).
#[inline(always)]
pub fn knee_of(branch: u32, leg: usize) -> Knee {
    if branch >> leg & 1 == 1 {
        Knee::In
    } else {
        Knee::Out
    }
}

/// All three legs at `p` on branch index `branch` (0 to 7), the first failure reported.
#[inline]
pub fn ik<R: Real>(m: &Model<R>, p: V3<R>, branch: u32) -> Result<[LegSolution<R>; 3], Reason> {
    let l0 = leg(&m.frames[0], &m.checks, 0, p, knee_of(branch, 0))?;
    let l1 = leg(&m.frames[1], &m.checks, 1, p, knee_of(branch, 1))?;
    let l2 = leg(&m.frames[2], &m.checks, 2, p, knee_of(branch, 2))?;
    Ok([l0, l1, l2])
}

/// The direct kinematics (the formulas of [`crate::fk`] and [`crate::spheres`]): the platform
/// position for actuated angles `theta1` in assembly mode `above` (false: below), with the
/// joint limits checked (legs in order: actuator, elbow cone, platform cone).
pub fn fk<R: Real>(m: &Model<R>, theta1: V3<R>, above: bool) -> Result<V3<R>, Reason> {
    if !finite(&theta1) {
        return Err(Reason::NonFiniteInput);
    }
    let cs = theta1.map(|t| (t.cos(), t.sin()));
    let centre = |i: usize| {
        let f = &m.frames[i];
        let (c, s) = cs[i];
        add(f.sphere_base, add(scale(f.a * c, f.x), scale(f.a * s, f.z)))
    };
    let [s1, s2, s3] = [centre(0), centre(1), centre(2)];
    let [r1, r2, r3] = [m.frames[0].b, m.frames[1].b, m.frames[2].b];
    let e1 = sub(s2, s1);
    let e2 = sub(s3, s1);
    let n = cross(e1, e2);
    let n2 = dot(n, n);
    let size2 = dot(e1, e1).max(dot(e2, e2));
    let alpha = dot(e1, e1) + (r1 - r2) * (r1 + r2);
    let beta = dot(e2, e2) + (r1 - r3) * (r1 + r3);
    if !(n2 > R::COLLINEAR * size2 * size2) {
        return Err(Reason::CollinearSphereCentres);
    }
    let rel = scale(
        R::ONE / (R::TWO * n2),
        add(scale(alpha, cross(e2, n)), scale(beta, cross(n, e1))),
    );
    let h2_raw = r1 * r1 - dot(rel, rel);
    if h2_raw < -R::REACH_TOLERANCE * (r1 * r1) {
        return Err(Reason::ForearmsCannotMeet);
    }
    let up = if n[2] < R::ZERO { -R::ONE } else { R::ONE };
    let normal = scale(up / n2.sqrt(), n);
    let height = h2_raw.max(R::ZERO).sqrt();
    let h = if above { height } else { -height };
    let p = add(add(s1, rel), scale(h, normal));
    if !finite(&p) {
        return Err(Reason::NonFiniteInput);
    }
    let c = &m.checks;
    if c.active {
        for (i, f) in m.frames.iter().enumerate() {
            let [lo, hi] = c.actuator[i];
            if !(theta1[i] >= lo && theta1[i] <= hi) {
                return Err(Reason::ActuatorLimit);
            }
            let (cos1, sin1) = cs[i];
            let w = wrist(f, p);
            let forearm = [w[0] - f.a * cos1, w[1], w[2] - f.a * sin1];
            if let Some(r) = c.cones(i, f.inv_b, forearm, cos1, sin1) {
                return Err(r);
            }
        }
    }
    Ok(p)
}

/// The Jacobians of a pose (as [`crate::Jacobians`] and its maps).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jacobians<R> {
    /// J_p: row i the unit vector of forearm i.
    pub direct: [V3<R>; 3],
    /// The diagonal of J_theta.
    pub inverse: V3<R>,
    /// d theta1 / dp = J_theta^-1 J_p.
    pub ik_jacobian: [V3<R>; 3],
    /// The 2-norm condition number of `ik_jacobian`.
    pub condition: R,
    /// The singularity measure min(min_i leg measure, sigma_min(J_p)), at most 1.
    pub measure: R,
}

/// The largest and smallest singular values of `m`, by one-sided (Hestenes) Jacobi rotations
/// of its columns until they are orthogonal: the singular values are then the columns' norms,
/// each to a few epsilon relative (no squaring of the condition number as J^T J would).
pub fn singular_range<R: Real>(m: &[V3<R>; 3]) -> (R, R) {
    // u[k][j]: column j of m.
    let mut u = *m;
    for _ in 0..16 {
        let mut rotated = false;
        for (p, q) in [(0usize, 1usize), (0, 2), (1, 2)] {
            let mut alpha = R::ZERO;
            let mut beta = R::ZERO;
            let mut gamma = R::ZERO;
            for row in u.iter() {
                alpha = alpha + row[p] * row[p];
                beta = beta + row[q] * row[q];
                gamma = gamma + row[p] * row[q];
            }
            if !(gamma.abs() > R::EPSILON * (alpha * beta).sqrt()) {
                continue;
            }
            rotated = true;
            let zeta = (beta - alpha) / (R::TWO * gamma);
            let t = R::ONE / (zeta.abs() + (R::ONE + zeta * zeta).sqrt());
            let t = if zeta < R::ZERO { -t } else { t };
            let c = R::ONE / (R::ONE + t * t).sqrt();
            let s = c * t;
            for row in u.iter_mut() {
                let (up, uq) = (row[p], row[q]);
                row[p] = c * up - s * uq;
                row[q] = s * up + c * uq;
            }
        }
        if !rotated {
            break;
        }
    }
    let norms =
        [0, 1, 2].map(|j| (u[0][j] * u[0][j] + u[1][j] * u[1][j] + u[2][j] * u[2][j]).sqrt());
    let hi = norms[0].max(norms[1]).max(norms[2]);
    let lo = norms[0].min(norms[1]).min(norms[2]);
    (hi, lo)
}

/// The Jacobians at a pose solved by [`ik`]; `Err(SingularJacobian)` where J_theta is singular.
pub fn jacobians<R: Real>(
    m: &Model<R>,
    legs: &[LegSolution<R>; 3],
) -> Result<Jacobians<R>, Reason> {
    let direct = [0, 1, 2].map(|i| legs[i].forearm_dir(&m.frames[i]));
    let inverse = [0, 1, 2].map(|i| legs[i].inverse_jacobian(&m.frames[i]));
    let four_eps = R::TWO * R::TWO * R::EPSILON;
    for (d, f) in inverse.iter().zip(m.frames.iter()) {
        if !(d.abs() > four_eps * f.a) {
            return Err(Reason::SingularJacobian);
        }
    }
    let ik_jacobian = [0, 1, 2].map(|i| direct[i].map(|x| x / inverse[i]));
    let (hi, lo) = singular_range(&ik_jacobian);
    let condition = if lo > R::ZERO { hi / lo } else { R::INFINITY };
    let (_, sigma_min) = singular_range(&direct);
    let leg_min = [0, 1, 2]
        .map(|i| legs[i].measure(&m.frames[i]))
        .into_iter()
        .fold(R::INFINITY, |a, b| a.min(b));
    let measure = leg_min.min(sigma_min).min(R::ONE);
    Ok(Jacobians {
        direct,
        inverse,
        ik_jacobian,
        condition,
        measure,
    })
}

/// theta1' and theta1'' along the unit vector `u` at a pose solved by [`ik`] (the formulas of
/// [`crate::segment::joint_derivatives`]).
pub fn joint_derivatives<R: Real>(
    m: &Model<R>,
    legs: &[LegSolution<R>; 3],
    u: V3<R>,
) -> Result<(V3<R>, V3<R>), Reason> {
    let mut d1 = [R::ZERO; 3];
    let mut d2 = [R::ZERO; 3];
    let four_eps = R::TWO * R::TWO * R::EPSILON;
    for i in 0..3 {
        let f = &m.frames[i];
        let l = &legs[i];
        let fb = f.b * l.inverse_jacobian(f);
        if !(fb.abs() > four_eps * f.a * f.b) || !fb.is_finite() {
            return Err(Reason::SingularJacobian);
        }
        let fv = scale(f.b, l.forearm_dir(f));
        let e = l.arm(f);
        let (ex, ez) = (dot(e, f.x), dot(e, f.z));
        let db = sub(scale(ex, f.z), scale(ez, f.x));
        let t1 = dot(fv, u) / fb;
        let w = sub(u, scale(t1, db));
        d1[i] = t1;
        d2[i] = (dot(w, w) + dot(fv, e) * t1 * t1) / fb;
    }
    Ok((d1, d2))
}

/// The segment speed of [`crate::segment::segment_speed`] (the same sampling and bound), with
/// every sample's pose passed to `accept` (the f32 ABI refuses near-singular samples there).
#[allow(clippy::too_many_arguments)]
pub fn segment_speed<R: Real>(
    m: &Model<R>,
    p0: V3<R>,
    p1: V3<R>,
    max_rate: V3<R>,
    max_accel: V3<R>,
    branch: u32,
    mut accept: impl FnMut(&[LegSolution<R>; 3]) -> Result<(), Reason>,
) -> Result<R, Reason> {
    if !finite(&p0) || !finite(&p1) {
        return Err(Reason::NonFiniteInput);
    }
    if max_rate
        .iter()
        .chain(max_accel.iter())
        .any(|x| x.is_nan() || *x <= R::ZERO)
    {
        return Err(Reason::NonFiniteInput);
    }
    let d = sub(p1, p0);
    let length = dot(d, d).sqrt();
    if !(length > R::ZERO && length.is_finite()) {
        return Err(Reason::NonFiniteInput);
    }
    let u = scale(R::ONE / length, d);
    let n = crate::segment::SEGMENT_SAMPLES;
    let nr = R::from_f64(n as f64);
    let h = length / nr;
    type Sample<R> = ([LegSolution<R>; 3], (V3<R>, V3<R>));
    let sample = |k: usize| -> Result<Sample<R>, Reason> {
        let p = if k == n {
            p1
        } else {
            let s = R::from_f64(k as f64) / nr;
            [p0[0] + s * d[0], p0[1] + s * d[1], p0[2] + s * d[2]]
        };
        let legs = ik(m, p, branch)?;
        let der = joint_derivatives(m, &legs, u)?;
        Ok((legs, der))
    };
    let mut speed = R::INFINITY;
    let (legs, mut prev) = sample(0)?;
    accept(&legs)?;
    for k in 1..=n {
        let (legs, next) = sample(k)?;
        accept(&legs)?;
        for i in 0..3 {
            let acc = prev.1[i].abs().max(next.1[i].abs());
            let rate = prev.0[i].abs().max(next.0[i].abs()) + R::HALF * h * acc;
            if rate > R::ZERO {
                speed = speed.min(max_rate[i] / rate);
            }
            if acc > R::ZERO {
                speed = speed.min((max_accel[i] / acc).sqrt());
            }
        }
        prev = next;
    }
    Ok(if speed.is_finite() { speed } else { R::MAX })
}
