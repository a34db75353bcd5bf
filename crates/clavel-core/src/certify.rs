//! Certified boxes: a proof, by interval arithmetic ([`crate::interval`]), that every platform
//! position of an axis-aligned box is reachable on a branch, within the joint limits, away from
//! singularities of both types and within a condition bound.
//!
//! For a box P of positions and one branch, per leg i (the closed form of [`crate::ik`], each
//! quantity enclosed over the whole box):
//! * the wrist w = C_i - A_i in the leg frame, linear in p: (x, y, z);
//! * rho^2 = (b - y)(b + y), the margins outer = (a + rho)^2 - d^2 and inner = d^2 - (a - rho)^2
//!   (d^2 = x^2 + z^2): the position is reachable iff all three are > 0 (eq. 4);
//! * the leg measure |sin theta2 sin theta3| = sqrt(outer inner) / (2 a b), zero exactly at a
//!   type-1 singularity (eq. 17-18), and J_theta_ii^2 = outer inner / (4 b^2) (eq. 15);
//! * S = +-sqrt(outer inner) / (2a) (+ knee out), K = (|w|^2 + a^2 - b^2) / (2a),
//!   cos theta1 = (x K - z S) / d^2, sin theta1 = (z K + x S) / d^2, the forearm
//!   f = w - a (cos theta1, 0, sin theta1) and its unit vector u_i = f / b (row i of J_p, eq. 14);
//! * the joint limits as linear tests on (cos theta1, sin theta1) and f: the actuator range
//!   [lo, hi] as cos(theta1 - m) >= cos h (m, h its middle and half-width), the cones as
//!   cosines of the angle to their axes ([`crate::limits`]).
//!
//! Over the three legs, with N = U U^T (the Gram matrix of the unit forearms, unit diagonal) and
//! D^2 = diag(J_theta_ii^2):
//! * sigma_min(J_p) >= mu_min iff N - mu_min^2 I is positive definite;
//! * the eigenvalues of J J^T (J = J_theta^-1 J_p) are the generalised eigenvalues of (N, D^2),
//!   so with floats 0 < t < T, N - t D^2 > 0 and T D^2 - N > 0 prove
//!   t < sigma_min(J)^2 and sigma_max(J)^2 < T: cond(J) < sqrt(T / t). t and T are chosen from
//!   the box's centre (its exact singular values), so that sqrt(T / t) is the geometric mean of
//!   the centre's condition and the bound.
//!
//! Positive definiteness of an interval matrix is decided by lower eigenvalue
//! bounds ([`crate::interval::min_eigenvalue_bound`]: Weyl's inequality about the box's midpoint
//! matrix, whose own eigenvalue is proven by Sylvester's criterion). Every test is passed with a relative slack
//! ([`SLACK`]), so that a second checker with other rounding (tests/analysis/certificate_check.py)
//! confirms what this one proved. The singularity measure is the one of
//! `docs/ANALYSIS.md` ("The singularity measure"): min(min_i leg measure_i, sigma_min(J_p)).
//!
//! Assumption: the robot is the model the geometry holds (its leg frames as computed in
//! floats); a box is decided for that model exactly, not for the user's decimal numbers.

#![allow(clippy::neg_cmp_op_on_partial_ord)] // NaN must fail every test: `!(x > 0.0)` says so.

use core::ops::{Add, Div, Mul, Sub};

use crate::chain::{Branch, Knee};
use crate::geometry::Geometry;
use crate::interval::{dot_f, min_eigenvalue_bound, IVec3, Interval};
use crate::math::Vec3;

/// The relative slack every certified test keeps (see the module docs).
pub const SLACK: f64 = 1e-9;

/// The default least singularity measure of a certified box: the threshold below which a pose
/// counts as near a singularity ([`crate::singularity::MEASURE_MIN`]).
pub const DEFAULT_MEASURE_MIN: f64 = crate::singularity::MEASURE_MIN;

/// What a certified box must satisfy.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    /// The bound on the 2-norm condition number of J = J_theta^-1 J_p (> 1).
    pub condition_max: f64,
    /// The least singularity measure (in (0, 1)).
    pub measure_min: f64,
}

/// What was proven for a box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxBounds {
    /// A lower bound of the smallest leg measure |sin theta2 sin theta3| over the box (the
    /// singularity measure's other term, sigma_min(J_p), is proven >= the bound's measure_min).
    pub leg_measure: f64,
    /// An upper bound of the condition number over the box: sqrt(t_upper / t).
    pub condition: f64,
    /// The witnesses of the condition bound: N - t D^2 and t_upper D^2 - N are positive
    /// definite over the box (1/m^2).
    pub t: f64,
    /// See `t`.
    pub t_upper: f64,
}

/// The verdict on a box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Verdict {
    /// Every position of the box satisfies the bounds.
    Certified(BoxBounds),
    /// No position of the box does (proven for the whole box: some leg unreachable, below the
    /// measure bound or beyond a joint limit everywhere in it).
    Excluded,
    /// Its centre does not: the box cannot be certified, though parts of it may be.
    Fails,
    /// Not decided at this size: smaller boxes may be.
    Undecided,
}

/// One leg's enclosures over a box.
struct LegBox {
    /// The unit forearm direction, base frame.
    u: IVec3,
    /// The upper arm's direction e_i and direction of motion t_i = de_i / dtheta1, base frame.
    e: IVec3,
    t: IVec3,
    /// u_i . t_i = J_theta_ii / a_i.
    ut: Interval,
    /// J_theta_ii^2, m^2.
    jt2: Interval,
    /// The leg measure |sin theta2 sin theta3|.
    measure: Interval,
}

/// Fails: proven false for the whole box; Undecided: not proven either way.
enum Miss {
    Fails,
    Undecided,
}

/// `value >= limit` with the slack: Ok if proven, Fails if proven false everywhere.
#[inline(always)]
fn at_least(value: Interval, limit: f64) -> Result<(), Miss> {
    let margin = SLACK * limit.abs().max(1e-300);
    if value.lo >= limit + margin {
        Ok(())
    } else if value.hi < limit {
        Err(Miss::Fails)
    } else {
        Err(Miss::Undecided)
    }
}

/// The enclosures of leg `leg` over the box `p` (base frame, m) on knee `knee`, or the miss.
fn leg_box(
    g: &Geometry,
    leg: usize,
    knee: Knee,
    p: &IVec3,
    measure_min: f64,
) -> Result<LegBox, Miss> {
    let f = g.frame(leg);
    let (a, b) = (f.a, f.b);
    let pt = Interval::point;
    let x = dot_f(f.x, p).add(pt(f.offset[0]));
    let y = dot_f(f.y, p).add(pt(f.offset[1]));
    let z = dot_f(f.z, p).add(pt(f.offset[2]));
    // Reachability: rho^2, outer and inner > 0 (relative to the leg's size).
    let rho2 = pt(b).sub(y).mul(pt(b).add(y));
    if rho2.hi < 0.0 {
        return Err(Miss::Fails);
    }
    if !(rho2.lo > 0.0) {
        return Err(Miss::Undecided);
    }
    let rho = rho2.sqrt();
    let d2 = x.sqr().add(z.sqr());
    let outer = pt(a).add(rho).sqr().sub(d2);
    let inner = d2.sub(pt(a).sub(rho).sqr());
    for m in [outer, inner] {
        if m.hi < 0.0 {
            return Err(Miss::Fails);
        }
        if !(m.lo > 0.0) {
            return Err(Miss::Undecided);
        }
    }
    let oi = outer.mul(inner);
    let root = oi.sqrt();
    // |sin theta2 sin theta3| = sqrt(outer inner) / (2ab).
    // 2a is exact; 2ab is rounded to nearest, so one ulp either side encloses it.
    let two_a = pt(2.0 * a);
    let two_ab = Interval::new((2.0 * a * b).next_down(), (2.0 * a * b).next_up());
    let measure = root.div(two_ab);
    at_least(measure, measure_min)?;
    let sign = match knee {
        Knee::Out => 1.0,
        Knee::In => -1.0,
    };
    let s = root.div(two_a).scale(sign);
    // K = (|w|^2 + a^2 - b^2) / (2a).
    let ab = pt(a).sqr().sub(pt(b).sqr());
    let k = x.sqr().add(y.sqr()).add(z.sqr()).add(ab).div(two_a);
    let cos1 = x.mul(k).sub(z.mul(s)).div(d2).clamp_to(-1.0, 1.0);
    let sin1 = z.mul(k).add(x.mul(s)).div(d2).clamp_to(-1.0, 1.0);
    let fl = [x.sub(cos1.scale(a)), y, z.sub(sin1.scale(a))];
    let inv_b = Interval::new(f.inv_b.next_down(), f.inv_b.next_up());
    let u = [0, 1, 2].map(|k| {
        fl[0]
            .scale(f.x[k])
            .add(fl[1].scale(f.y[k]))
            .add(fl[2].scale(f.z[k]))
            .mul(inv_b)
    });
    // J_theta_ii^2 = outer inner / (4 b^2), and u . t = sin theta2 sin theta3 = -S / b.
    let jt2 = oi.div(pt(2.0 * b).sqr());
    let ut = s.mul(inv_b).negated();
    let e = [0, 1, 2].map(|k| cos1.scale(f.x[k]).add(sin1.scale(f.z[k])));
    let t = [0, 1, 2].map(|k| cos1.scale(f.z[k]).sub(sin1.scale(f.x[k])));
    limits_box(g, leg, cos1, sin1, &fl, inv_b)?;
    Ok(LegBox {
        u,
        e,
        t,
        ut,
        jt2,
        measure,
    })
}

/// The joint limits of leg `leg` over the box, from (cos theta1, sin theta1) and the forearm in
/// the leg frame.
fn limits_box(
    g: &Geometry,
    leg: usize,
    cos1: Interval,
    sin1: Interval,
    fl: &IVec3,
    inv_b: Interval,
) -> Result<(), Miss> {
    let c = g.checks();
    if !c.active {
        return Ok(());
    }
    let [lo, hi] = c.actuator[leg];
    let width = hi - lo;
    if width < 2.0 * core::f64::consts::PI {
        // cos(theta1 - m) >= cos(h): m, h the range's middle and half-width. cos and sin are
        // the crate's polynomials (a few ulps): the test is made stricter by 1e-12.
        let (m, h) = (0.5 * (lo + hi), 0.5 * width);
        let (sm, cm) = crate::math::sin_cos(m);
        let value = cos1.scale(cm).add(sin1.scale(sm));
        at_least(value, crate::math::cos(h) + 1e-12)?;
    }
    if c.elbow_cos[leg] > f64::NEG_INFINITY {
        let [ae, ay, an] = c.elbow_axis[leg];
        let axis = [
            cos1.scale(ae).sub(sin1.scale(an)),
            Interval::point(ay),
            sin1.scale(ae).add(cos1.scale(an)),
        ];
        let value = crate::interval::dot(fl, &axis).mul(inv_b);
        at_least(value, c.elbow_cos[leg] + 1e-12)?;
    }
    if c.platform_cos[leg] > f64::NEG_INFINITY {
        let value = dot_f(c.platform_axis[leg], fl).mul(inv_b).negated();
        at_least(value, c.platform_cos[leg] + 1e-12)?;
    }
    Ok(())
}

/// The three legs over the box, or the miss.
fn legs_box(
    g: &Geometry,
    branch: Branch,
    p: &IVec3,
    measure_min: f64,
) -> Result<[LegBox; 3], Miss> {
    let l0 = leg_box(g, 0, branch.0[0], p, measure_min)?;
    let l1 = leg_box(g, 1, branch.0[1], p, measure_min)?;
    let l2 = leg_box(g, 2, branch.0[2], p, measure_min)?;
    Ok([l0, l1, l2])
}

/// Whether the single position `p` satisfies the bounds, by the scalar kinematics in floats (a
/// cheap probe for the search, not a proof).
pub fn point_passes(g: &Geometry, branch: Branch, bounds: &Bounds, p: Vec3) -> bool {
    let Ok(chain) = crate::ik::chain(g, p, branch) else {
        return false;
    };
    let j = crate::Jacobians::of(g, &chain);
    let legs_ok = (0..3).all(|i| (j.inverse[i] / g.frame(i).a).abs() >= bounds.measure_min);
    legs_ok
        && j.platform_to_joint_condition() < bounds.condition_max
        && j.direct_singular_values()[2] >= bounds.measure_min
}

/// Decides the box `[lo, hi]` (base frame, m) on `branch` (see the module docs).
pub fn certify_box(g: &Geometry, branch: Branch, bounds: &Bounds, lo: Vec3, hi: Vec3) -> Verdict {
    let (kappa, mu) = (bounds.condition_max, bounds.measure_min);
    if !(kappa > 1.0 && mu > 0.0 && mu < 1.0) || (0..3).any(|k| !(lo[k] <= hi[k])) {
        return Verdict::Fails;
    }
    // The centre first: its exact singular values choose t and T; if it fails, so does the box.
    let c: Vec3 = [0, 1, 2].map(|k| 0.5 * lo[k] + 0.5 * hi[k]);
    let centre = match legs_box(g, branch, &c.map(Interval::point), mu) {
        Ok(l) => l,
        Err(_) => {
            // The whole box may be excluded: one enclosure decides.
            let p: IVec3 = [0, 1, 2].map(|k| Interval::new(lo[k], hi[k]));
            return match legs_box(g, branch, &p, mu) {
                Err(Miss::Fails) => Verdict::Excluded,
                _ => Verdict::Fails,
            };
        }
    };
    // J J^T = D^-1 N D^-1 at the centre: its extreme eigenvalues are sigma_min^2, sigma_max^2.
    let um = centre.each_ref().map(|l| l.u.map(Interval::mid));
    let dm = centre
        .each_ref()
        .map(|l| 1.0 / crate::math::sqrt(l.jt2.mid()));
    let jj = [0, 1, 2].map(|i| [0, 1, 2].map(|j| crate::math::dot(um[i], um[j]) * dm[i] * dm[j]));
    let (l_min, l_max) = crate::interval::symmetric_eigen_extremes(&jj);
    if !(l_min > 0.0) || !(l_max < kappa * kappa * l_min * (1.0 - 1e-6)) {
        return Verdict::Fails;
    }
    let p: IVec3 = [0, 1, 2].map(|k| Interval::new(lo[k], hi[k]));
    let legs = match legs_box(g, branch, &p, mu) {
        Ok(l) => l,
        Err(Miss::Fails) => return Verdict::Excluded,
        Err(Miss::Undecided) => return Verdict::Undecided,
    };
    let mv = gram_and_inverse(g, &centre, &legs, &p, &c);
    // sigma_min(J_p) >= mu: N - mu^2 I > 0.
    let m2 = mu * mu * (1.0 + SLACK);
    if !(mv.min_eigenvalue(1.0 - m2, 0.0, 1.0) > SLACK) {
        return Verdict::Undecided;
    }
    // N - t D^2 > 0 and T D^2 - N > 0, with T / t <= kappa^2: the slack kappa / cond(centre)
    // split between the two, evenly first, then mostly to the lower one.
    let ratio = kappa * crate::math::sqrt(l_min / l_max); // > 1
    let mut proven = None;
    for share in [0.5, 0.8, 0.95] {
        let g_lo = libm::pow(ratio, 2.0 * share);
        let g_hi = ratio * ratio / g_lo;
        let (t, t_upper) = (l_min / g_lo * (1.0 + 1e-12), l_max * g_hi * (1.0 - 1e-12));
        if mv.min_eigenvalue(1.0, -t, 1.0) > SLACK && mv.min_eigenvalue(-1.0, t_upper, -1.0) > SLACK
        {
            proven = Some((t, t_upper));
            break;
        }
    }
    let Some((t, t_upper)) = proven else {
        return Verdict::Undecided;
    };
    let leg_measure = legs.iter().fold(f64::INFINITY, |m, l| m.min(l.measure.lo));
    Verdict::Certified(BoxBounds {
        leg_measure,
        condition: crate::math::sqrt(t_upper / t) * (1.0 + 4.0 * f64::EPSILON),
        t,
        t_upper,
    })
}

/// The Gram matrix's off-diagonal entries N_01, N_02, N_12 and the J_theta_ii^2 over the box: of
/// the direct enclosure and the mean-value form about the centre, the intersection.
///
/// Mean value form: q(P) lies in q(c) + grad q(P) . (P - c) for q differentiable on the box (it
/// is: every leg is proven regular there). With G_i = du_i/dp = (I - t_i u_i^T / (u_i . t_i)) / b_i
/// (from |C_i - B_i| = b_i: dtheta_i = u_i . dp / (a_i u_i . t_i), eq. 13) and dt_i/dtheta_i = -e_i:
/// * grad N_ij = G_i^T u_j + G_j^T u_i, G_i^T u_j = (u_j - u_i (t_i . u_j) / (u_i . t_i)) / b_i;
/// * grad J_theta_ii^2 = 2 a_i^2 (u_i . t_i) grad(u_i . t_i), grad(u_i . t_i) =
///   (t_i - u_i / (u_i . t_i)) / b_i - (u_i . e_i) u_i / (a_i (u_i . t_i)).
///
/// The gradients are enclosed over the box by the direct enclosures of u, t, e; the forearms
/// turn together, so grad N is small and the form much tighter than the direct one.
fn gram_and_inverse(
    g: &Geometry,
    centre: &[LegBox; 3],
    legs: &[LegBox; 3],
    p: &IVec3,
    c: &Vec3,
) -> MeanValue {
    use crate::interval::dot;
    let dp: IVec3 = [0, 1, 2].map(|k| p[k].sub(Interval::point(c[k])));
    let along = |grad: &IVec3| dot(grad, &dp);
    let inv_b = [0, 1, 2].map(|i| {
        let v = g.frame(i).inv_b;
        Interval::new(v.next_down(), v.next_up())
    });
    // G_i^T v = (v - u_i (t_i . v) / (u_i . t_i)) / b_i
    let gt = |i: usize, v: &IVec3| -> IVec3 {
        let l = &legs[i];
        let k = dot(&l.t, v).div(l.ut);
        [0, 1, 2].map(|m| v[m].sub(l.u[m].mul(k)).mul(inv_b[i]))
    };
    let pairs = [(0usize, 1usize), (0, 2), (1, 2)];
    let g_off = pairs.map(|(i, j)| {
        let (a, b) = (gt(i, &legs[j].u), gt(j, &legs[i].u));
        [0, 1, 2].map(|m| a[m].add(b[m]))
    });
    let off_c = pairs.map(|(i, j)| dot(&centre[i].u, &centre[j].u));
    let off = [0, 1, 2].map(|q| {
        let (i, j) = pairs[q];
        dot(&legs[i].u, &legs[j].u).intersect(off_c[q].add(along(&g_off[q])))
    });
    let g_jt2 = [0, 1, 2].map(|i| {
        let l = &legs[i];
        let a = g.frame(i).a;
        let ue = dot(&l.u, &l.e);
        let inv_ut = Interval::point(1.0).div(l.ut);
        let ia = Interval::point(1.0).div(Interval::point(a));
        let grad_ut: IVec3 = [0, 1, 2].map(|m| {
            l.t[m]
                .sub(l.u[m].mul(inv_ut))
                .mul(inv_b[i])
                .sub(ue.mul(l.u[m]).mul(inv_ut).mul(ia))
        });
        let k = l.ut.scale(2.0).mul(Interval::point(a).sqr());
        grad_ut.map(|v| v.mul(k))
    });
    let jt2_c = centre.each_ref().map(|l| l.jt2);
    let jt2 = [0, 1, 2].map(|i| legs[i].jt2.intersect(jt2_c[i].add(along(&g_jt2[i]))));
    let h = dp.map(|v| v.lo.abs().max(v.hi.abs()));
    MeanValue {
        off,
        jt2,
        off_c,
        jt2_c,
        g_off,
        g_jt2,
        h,
    }
}

/// The enclosures of the box's Gram matrix entries and J_theta^2, and their mean-value parts:
/// the centre's values and the gradients over the box.
struct MeanValue {
    off: [Interval; 3],
    jt2: [Interval; 3],
    off_c: [Interval; 3],
    jt2_c: [Interval; 3],
    g_off: [IVec3; 3],
    g_jt2: [IVec3; 3],
    /// The box's half-widths, m.
    h: Vec3,
}

impl MeanValue {
    /// A lower bound of the smallest eigenvalue of A = diag(alpha + beta J_theta_ii^2) +
    /// sigma offdiag(N) over the box: the larger of two Weyl bounds, about the midpoint of the
    /// entries' enclosures (entrywise radii) and about the centre, with
    /// ||A(p) - A(c)||_2 <= sum_k h_k ||dA/dp_k||_2 and ||.||_2 bounded by the Frobenius norm
    /// of the gradient's midpoint plus the row-sum norm of its radii.
    fn min_eigenvalue(&self, alpha: f64, beta: f64, sigma: f64) -> f64 {
        let diag = |j: [Interval; 3]| j.map(|v| Interval::point(alpha).add(v.scale(beta)));
        let dc = diag(self.jt2_c);
        let oc = self.off_c.map(|v| v.scale(sigma));
        let rad = |x: Interval| (0.5 * x.hi - 0.5 * x.lo).next_up();
        let mut e = [0, 1, 2]
            .map(|i| rad(dc[i]) + rad(oc[i]) + rad(oc[(i + 1) % 3]))
            .iter()
            .fold(0.0f64, |a, b| a.max(*b));
        for k in 0..3 {
            let gd = [0, 1, 2].map(|i| self.g_jt2[i][k].scale(beta));
            let go = [0, 1, 2].map(|q| self.g_off[q][k].scale(sigma));
            let mid = crate::interval::frobenius_up(gd.map(Interval::mid), go.map(Interval::mid));
            let rows = [
                rad(gd[0]) + rad(go[0]) + rad(go[1]),
                rad(go[0]) + rad(gd[1]) + rad(go[2]),
                rad(go[1]) + rad(go[2]) + rad(gd[2]),
            ];
            let r = rows.iter().fold(0.0f64, |a, b| a.max(*b));
            e += self.h[k] * (mid + 2.0 * r);
        }
        let e = e * (1.0 + 16.0 * f64::EPSILON);
        let centred =
            crate::interval::proven_min_eigenvalue(dc.map(Interval::mid), oc.map(Interval::mid))
                - e;
        let centred = centred.next_down();
        if centred > 0.0 {
            return centred;
        }
        let entrywise = min_eigenvalue_bound(diag(self.jt2), self.off.map(|v| v.scale(sigma)));
        entrywise.max(centred.next_down())
    }
}
