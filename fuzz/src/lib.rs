//! Shared pieces of the fuzz targets: a reader that turns the fuzzer's bytes into robots, poses
//! and tables, and the properties the targets assert (each returns the error it measured relative
//! to its bound, so that `examples/calibrate.rs` can print how close the properties come to their
//! bounds over many random inputs).
//!
//! Every property is checked only where it is well conditioned: the singularity measure mu
//! ([`clavel_core::Jacobians::singularity_measure`], in [0, 1]) is at least [`MU_MIN`], and the
//! tolerances grow with 1/mu as rounding errors do near a singularity (see each function).

// Loops over the three legs index several arrays at once.
#![allow(clippy::needless_range_loop)]

use clavel_core::envelope::{Layout, Table, PIECES, QUERY_MARGIN};
use clavel_core::{fk, ik, Assembly, Branch, Geometry, Jacobians, Leg, Limits};

/// Reads the fuzzer's bytes; past their end every read gives zeros, so any input decodes.
pub struct Input<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Input<'a> {
    /// A reader over `data`.
    pub fn new(data: &'a [u8]) -> Input<'a> {
        Input { data, pos: 0 }
    }

    /// The next byte (0 past the end).
    pub fn byte(&mut self) -> u8 {
        let b = self.data.get(self.pos).copied().unwrap_or(0);
        self.pos += 1;
        b
    }

    /// The next `N` bytes.
    pub fn bytes<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        for b in out.iter_mut() {
            *b = self.byte();
        }
        out
    }

    /// A little-endian u32.
    pub fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.bytes())
    }

    /// A little-endian u64.
    pub fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.bytes())
    }

    /// Any f64 bit pattern (NaN, infinities, subnormals included).
    pub fn raw_f64(&mut self) -> f64 {
        f64::from_bits(self.u64())
    }

    /// Any f32 bit pattern.
    pub fn raw_f32(&mut self) -> f32 {
        f32::from_bits(self.u32())
    }

    /// A number in [0, 1] with 32 bits of resolution.
    pub fn unit(&mut self) -> f64 {
        self.u32() as f64 / u32::MAX as f64
    }

    /// A number in [lo, hi].
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// An index below `n` (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        self.byte() as usize % n
    }

    /// The bytes not read yet.
    pub fn rest(&self) -> &'a [u8] {
        self.data.get(self.pos..).unwrap_or(&[])
    }
}

/// A pointer argument for a C function: `real`, null (input byte 0), or misaligned (byte 1: an
/// address inside `spare` at an offset that is not a multiple of T's alignment, which no
/// function may read or write). The flag says whether it is `real`.
pub fn pointer<T>(inp: &mut Input, real: *mut T, spare: &mut [u64; 64]) -> (*mut T, bool) {
    match inp.byte() {
        0 => (std::ptr::null_mut(), false),
        1 => {
            let mut off = 1 + inp.below(7);
            if off.is_multiple_of(std::mem::align_of::<T>()) {
                off = 1;
            }
            // In bounds of `spare` (512 bytes), never dereferenced by a correct callee.
            let p = spare.as_mut_ptr().cast::<u8>().wrapping_add(off);
            (p.cast::<T>(), false)
        }
        _ => (real, true),
    }
}

/// The smallest singularity measure at which the numeric properties are asserted.
pub const MU_MIN: f64 = 1e-3;

/// Rounding-error constant of the round-trip bounds (see [`ik_then_fk`]).
pub const K_ROUND_TRIP: f64 = 64.0;

/// Constant of the finite-difference bounds (see [`jacobian_vs_differences`]).
pub const K_DIFF: f64 = 64.0;

/// A well-formed robot from the input: the paper's robot or general legs (the paper's legs moved
/// and tilted by up to a tenth of the upper arm), at a scale from 2^-10 to 2^10, optionally with
/// actuator ranges. `None` when the core rejects the dimensions (a valid outcome, not a finding).
pub fn robot(inp: &mut Input) -> Option<Geometry> {
    let mode = inp.byte();
    let scale = libm::exp2(inp.below(21) as f64 - 10.0);
    let base = inp.range(0.02, 0.4) * scale;
    let platform = inp.range(0.005, 0.2) * scale;
    let upper = inp.range(0.05, 0.6) * scale;
    let forearm = inp.range(0.1, 1.6) * scale;
    let mut angles = clavel_core::geometry::DEFAULT_LEG_ANGLES;
    if mode & 1 == 1 {
        for a in angles.iter_mut() {
            *a += inp.range(-0.3, 0.3);
        }
    }
    let g = if mode & 2 == 0 {
        Geometry::new(base, platform, upper, forearm, angles).ok()?
    } else {
        let mut legs = angles.map(|phi| Leg::ideal(base, platform, upper, forearm, phi));
        let d = 0.1 * upper;
        for leg in legs.iter_mut() {
            for k in 0..3 {
                leg.shoulder[k] += inp.range(-d, d);
                leg.platform_joint[k] += inp.range(-d, d);
                leg.axis[k] += inp.range(-0.1, 0.1);
            }
            leg.upper_arm *= inp.range(0.9, 1.1);
            leg.forearm *= inp.range(0.9, 1.1);
            // The zero direction made perpendicular to the tilted axis.
            let k = leg.axis;
            let kk = dot(k, k);
            let c = dot(leg.zero_direction, k) / kk;
            for i in 0..3 {
                leg.zero_direction[i] -= c * k[i];
            }
        }
        Geometry::from_legs(legs).ok()?
    };
    if mode & 4 == 0 {
        return Some(g);
    }
    let mut limits = Limits::NONE;
    for r in limits.actuator.iter_mut() {
        let lo = inp.range(-4.0, 2.0);
        *r = [lo, lo + inp.range(0.5, 6.3)];
    }
    g.with_limits(limits).ok()
}

/// How many robots [`robots`] holds.
pub const ROBOTS: usize = 256;

/// [`ROBOTS`] robots decoded by [`robot`] from fixed pseudo-random bytes, built once: building a
/// robot (its assembly check) costs far more than a query, so the property targets pick one of
/// these by an input byte instead of building one per input.
pub fn robots() -> &'static [Geometry] {
    static CELL: std::sync::OnceLock<Vec<Geometry>> = std::sync::OnceLock::new();
    CELL.get_or_init(|| {
        let mut out = Vec::with_capacity(ROBOTS);
        let mut seed = 0x005e_edc1_a7e1_u64;
        let mut buf = [0u8; 160];
        while out.len() < ROBOTS {
            for b in buf.iter_mut() {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                *b = (seed >> 33) as u8;
            }
            // Every mode in turn (paper or general legs, moved leg angles, actuator ranges).
            buf[0] = out.len() as u8;
            if let Some(g) = robot(&mut Input::new(&buf)) {
                out.push(g);
            }
        }
        out
    })
}

/// One of [`robots`], by the next input byte.
pub fn pick_robot(inp: &mut Input) -> &'static Geometry {
    &robots()[inp.byte() as usize % ROBOTS]
}

/// A platform position in the box of half-size (reach + base size) about the base centre.
pub fn position(inp: &mut Input, g: &Geometry) -> [f64; 3] {
    let h = size(g);
    [inp.range(-h, h), inp.range(-h, h), inp.range(-h, h)]
}

/// A platform position: half the time in the box of [`position`], half the time the direct
/// kinematics' point (below) of actuated angles from the input, which the inverse kinematics can
/// reach on some branch (the box's points mostly cannot).
pub fn some_position(inp: &mut Input, g: &Geometry) -> [f64; 3] {
    if inp.byte() & 1 == 0 {
        return position(inp, g);
    }
    let t = angles(inp);
    match fk::position(g, t, Assembly::Below) {
        Ok(p) => p,
        Err(_) => position(inp, g),
    }
}

/// Actuated angles in [-pi, pi].
pub fn angles(inp: &mut Input) -> [f64; 3] {
    let pi = core::f64::consts::PI;
    [inp.range(-pi, pi), inp.range(-pi, pi), inp.range(-pi, pi)]
}

/// A branch index 0..7.
pub fn branch(inp: &mut Input) -> Branch {
    Branch::from_index(inp.byte() & 7).expect("0..7 is a branch")
}

/// The robot's size L: reach plus the largest shoulder and platform-joint distances (m).
pub fn size(g: &Geometry) -> f64 {
    let far = g.legs().iter().fold(0.0f64, |m, l| {
        m.max(norm(l.shoulder)).max(norm(l.platform_joint))
    });
    g.reach() + far
}

/// The smallest upper arm a_i (m).
pub fn smallest_upper_arm(g: &Geometry) -> f64 {
    (0..3).fold(f64::INFINITY, |m, i| m.min(g.frame(i).a))
}

/// The measure of the pose at `p` on `branch` (`None` where the inverse kinematics fails).
pub fn measure_at(g: &Geometry, p: [f64; 3], branch: Branch) -> Option<f64> {
    let chain = ik::chain(g, p, branch).ok()?;
    Some(Jacobians::of(g, &chain).singularity_measure())
}

/// Dot product.
pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Euclidean norm.
pub fn norm(a: [f64; 3]) -> f64 {
    libm::sqrt(dot(a, a))
}

/// Largest component in magnitude.
pub fn max_abs(a: [f64; 3]) -> f64 {
    a[0].abs().max(a[1].abs()).max(a[2].abs())
}

/// The difference of two angles wrapped into (-pi, pi].
pub fn angle_diff(a: f64, b: f64) -> f64 {
    clavel_core::chain::wrap_angle(a - b)
}

fn eps() -> f64 {
    f64::EPSILON
}

/// Inverse then direct kinematics: when the inverse kinematics solves `p` on `branch` at a pose
/// of measure mu >= [`MU_MIN`],
/// * the chain is on the branch asked for (the knees' signs), its actuated angles those of
///   `ik::theta1` bit for bit, and within the actuator ranges;
/// * the direct kinematics of those angles, in the assembly mode `fk::assembly_of` names,
///   succeeds (also with the robot's actuator ranges) and returns p within
///   K eps L / mu^2 (L the robot's size, or |p| if larger): the inverse kinematics' rounding is
///   amplified by up to 1/mu near a type-1 singularity, the direct kinematics' by up to 1/mu
///   near a type-2 one, and the round trip by both;
/// * the other assembly mode gives a different point.
///
/// Returns the error over its bound (0 where not asserted).
pub fn ik_then_fk(g: &Geometry, p: [f64; 3], branch: Branch) -> f64 {
    let Ok(chain) = ik::chain(g, p, branch) else {
        assert!(
            ik::theta1(g, p, branch).is_err(),
            "theta1 solves what chain does not"
        );
        return 0.0;
    };
    let theta = ik::theta1(g, p, branch).expect("chain solves what theta1 does not");
    for i in 0..3 {
        assert_eq!(
            theta[i].to_bits(),
            chain.legs[i].theta1.to_bits(),
            "theta1 vs chain"
        );
        let [lo, hi] = g.limits().actuator[i];
        assert!(
            theta[i] >= lo && theta[i] <= hi,
            "theta1 {theta:?} outside the range"
        );
        assert!(theta[i].is_finite());
    }
    let jac = Jacobians::of(g, &chain);
    let mu = jac.singularity_measure();
    assert!((0.0..=1.0).contains(&mu), "measure {mu} outside [0, 1]");
    if mu < MU_MIN {
        return 0.0;
    }
    assert_eq!(
        chain.branch(),
        branch,
        "chain on another branch at measure {mu}"
    );
    let assembly = fk::assembly_of(g, theta, p).expect("assembly of a solved pose");
    let q = fk::position(g, theta, assembly).expect("direct kinematics of a solved pose");
    let l = size(g).max(norm(p));
    let bound = K_ROUND_TRIP * eps() * l / (mu * mu);
    let err = norm([q[0] - p[0], q[1] - p[1], q[2] - p[2]]);
    assert!(
        err <= bound,
        "fk(ik(p)) = {q:?} misses p = {p:?} by {err:e} > {bound:e} (mu {mu:e}, branch {})",
        branch.index()
    );
    let other = match assembly {
        Assembly::Below => Assembly::Above,
        Assembly::Above => Assembly::Below,
    };
    if let Ok(q2) = fk::position(g, theta, other) {
        let gap = norm([q2[0] - p[0], q2[1] - p[1], q2[2] - p[2]]);
        assert!(gap > bound, "both assembly modes give p (mu {mu:e})");
    }
    err / bound
}

/// Direct then inverse kinematics: when the direct kinematics places the platform at p for
/// `theta` in `assembly`, at a pose of measure mu >= [`MU_MIN`], `fk::assembly_of` names that
/// mode, the chain's branch solved by the inverse kinematics returns `theta` (modulo 2 pi)
/// within K eps (L / a_min) / mu^2 rad (the direct kinematics' rounding amplified by up to 1/mu
/// and mapped by J, of norm up to 1 / (a mu)), and the chain's passive angles agree.
///
/// Returns the error over its bound (0 where not asserted).
pub fn fk_then_ik(g: &Geometry, theta: [f64; 3], assembly: Assembly) -> f64 {
    let Ok(p) = fk::position(g, theta, assembly) else {
        return 0.0;
    };
    assert!(p.iter().all(|x| x.is_finite()), "fk returned {p:?}");
    let chain = fk::chain(g, theta, assembly).expect("chain of a solved fk pose");
    let jac = Jacobians::of(g, &chain);
    let mu = jac.singularity_measure();
    if mu < MU_MIN {
        return 0.0;
    }
    assert_eq!(
        fk::assembly_of(g, theta, p).expect("assembly of a solved pose"),
        assembly,
        "assembly_of disagrees with the mode asked for (mu {mu:e})"
    );
    let branch = chain.branch();
    let back = ik::chain(g, p, branch).expect("ik of an fk pose on its own branch");
    let bound = K_ROUND_TRIP * eps() * (size(g).max(norm(p)) / smallest_upper_arm(g)) / (mu * mu);
    let mut worst = 0.0f64;
    for i in 0..3 {
        let e1 = angle_diff(back.legs[i].theta1, theta[i]).abs();
        let e2 = angle_diff(back.legs[i].theta2, chain.legs[i].theta2).abs();
        let e3 = (back.legs[i].theta3 - chain.legs[i].theta3).abs();
        let e = e1.max(e2).max(e3);
        assert!(
            e <= bound,
            "ik(fk(theta)) leg {i}: theta1 {} vs {}, theta2 {} vs {}, theta3 {} vs {} \
             (error {e:e} > {bound:e}, mu {mu:e})",
            back.legs[i].theta1,
            theta[i],
            back.legs[i].theta2,
            chain.legs[i].theta2,
            back.legs[i].theta3,
            chain.legs[i].theta3
        );
        worst = worst.max(e);
    }
    worst / bound
}

/// The Jacobians against central differences at a pose of measure mu >= [`MU_MIN`], with
/// a = the smallest upper arm and L the robot's size (or |p| if larger):
/// * J = J_theta^-1 J_p (platform to joint) against the differences of `ik::theta1` along each
///   axis, step h = c mu^2 a with c = 1e-4. The pose is about mu^2 a from a singularity, where
///   the derivatives grow as powers of 1 / (mu^2 a), so the truncation error is about c^2
///   relative to |J|; the inverse kinematics' rounding, eps (L / a) / mu rad, divided by h and
///   relative to |J| >= 1 / (sqrt 3 a), is eps (L / a) / (c mu^3). The bound is
///   K (c^2 + eps (L / a) / (c mu^3)) |J|_max;
/// * J_v = J_p^-1 J_theta (joint to platform) against the differences of `fk::position` along
///   each actuated angle, step c mu^2, the same bound relative to |J_v|_max;
/// * J_v J = I within K eps cond(J_p)^2: J_v J = X J_p with X the computed inverse of J_p,
///   whose left residual X J_p - I is bounded by eps cond^2 (the right one, J_p X - I, by
///   eps cond, for a solve by elimination).
///
pub fn jacobian_vs_differences(g: &Geometry, p: [f64; 3], branch: Branch) -> [f64; 3] {
    let mut worst = [0.0f64; 3];
    let Ok(chain) = ik::chain(g, p, branch) else {
        return worst;
    };
    let jac = Jacobians::of(g, &chain);
    let mu = jac.singularity_measure();
    if mu < MU_MIN {
        return worst;
    }
    let j = jac.platform_to_joint().expect("J at a regular pose");
    let jv = jac.joint_to_platform().expect("J_v at a regular pose");
    let c = 1e-4;
    let l = size(g).max(norm(p));
    let a = smallest_upper_arm(g);
    let rel = K_DIFF * (c * c + eps() * (l / a) / (c * mu * mu * mu));
    let theta = chain.theta1();
    let jmax = j.iter().fold(0.0f64, |m, r| m.max(max_abs(*r)));
    let jvmax = jv.iter().fold(0.0f64, |m, r| m.max(max_abs(*r)));
    // Platform to joint, column k.
    let h = c * mu * mu * a;
    for k in 0..3 {
        let (mut pp, mut pm) = (p, p);
        pp[k] += h;
        pm[k] -= h;
        // Near a limit or the workspace's edge the neighbours may fail: no difference there.
        let (Ok(tp), Ok(tm)) = (ik::theta1(g, pp, branch), ik::theta1(g, pm, branch)) else {
            return worst;
        };
        for i in 0..3 {
            let d = angle_diff(tp[i], tm[i]) / (pp[k] - pm[k]);
            let e = (d - j[i][k]).abs();
            let bound = rel * jmax;
            assert!(
                e <= bound,
                "dtheta1_{i}/dp_{k}: difference {d:e} vs J {:e} (error {e:e} > {bound:e}, \
                 mu {mu:e}, h {h:e})",
                j[i][k]
            );
            worst[0] = worst[0].max(e / bound);
        }
    }
    // Joint to platform, column k. The direct kinematics' solution is followed by continuity
    // (of the two assembly modes, the one nearer p): the modes' labels swap where the plane of
    // the sphere centres turns vertical (its normal is oriented by n_z > 0), which a step
    // across it would take for a jump.
    let ht = c * mu * mu;
    let near = |t: [f64; 3]| -> Option<[f64; 3]> {
        let d = |q: &[f64; 3]| norm([q[0] - p[0], q[1] - p[1], q[2] - p[2]]);
        let below = fk::position(g, t, Assembly::Below).ok();
        let above = fk::position(g, t, Assembly::Above).ok();
        match (below, above) {
            (Some(a), Some(b)) => Some(if d(&a) <= d(&b) { a } else { b }),
            (a, b) => a.or(b),
        }
    };
    for k in 0..3 {
        let (mut tp, mut tm) = (theta, theta);
        tp[k] += ht;
        tm[k] -= ht;
        let (Some(qp), Some(qm)) = (near(tp), near(tm)) else {
            return worst;
        };
        for i in 0..3 {
            let d = (qp[i] - qm[i]) / (tp[k] - tm[k]);
            let e = (d - jv[i][k]).abs();
            let bound = rel * jvmax;
            assert!(
                e <= bound,
                "dp_{i}/dtheta1_{k}: difference {d:e} vs J_v {:e} (error {e:e} > {bound:e}, \
                 mu {mu:e})",
                jv[i][k]
            );
            worst[1] = worst[1].max(e / bound);
        }
    }
    // J_v J = I.
    let cond = jac.direct_condition();
    let bound = K_DIFF * eps() * cond * cond;
    for r in 0..3 {
        for col in 0..3 {
            let v: f64 = (0..3).map(|m| jv[r][m] * j[m][col]).sum();
            let want = if r == col { 1.0 } else { 0.0 };
            let e = (v - want).abs();
            assert!(
                e <= bound,
                "(J_v J)[{r}][{col}] = {v:e} (error {e:e} > {bound:e})"
            );
            worst[2] = worst[2].max(e / bound);
        }
    }
    worst
}

/// A table from the input: any layout (sizes up to 8 slabs and 24 sectors), pieces either
/// arbitrary bit patterns or ordered radii, or one disc of the same radius in every cell (a
/// cylinder, which is convex).
pub struct TableData {
    /// The layout.
    pub layout: Layout,
    /// Inner radii.
    pub rin: Vec<f64>,
    /// Outer radii.
    pub rout: Vec<f64>,
    /// Whether every cell is the same disc [0, radius] (the envelope is a cylinder).
    pub cylinder: Option<f64>,
}

impl TableData {
    /// The table over this data.
    pub fn table(&self) -> Table<'_> {
        Table {
            layout: self.layout,
            rin: &self.rin,
            rout: &self.rout,
        }
    }
}

/// Decodes a table (see [`TableData`]).
pub fn table(inp: &mut Input) -> TableData {
    let mode = inp.byte();
    let slabs = 1 + inp.below(8);
    let sectors = 4 * (1 + inp.below(6));
    let (z0, dz) = if mode & 1 == 1 {
        (inp.raw_f64(), inp.raw_f64())
    } else {
        (inp.range(-2.0, 0.0), inp.range(0.01, 0.5))
    };
    let layout = Layout {
        z0,
        dz,
        slabs,
        sectors,
    };
    let n = slabs * sectors * PIECES;
    let (mut rin, mut rout) = (vec![f64::INFINITY; n], vec![f64::NEG_INFINITY; n]);
    let mut cylinder = None;
    match (mode >> 1) & 3 {
        0 => {
            for i in 0..n {
                rin[i] = inp.raw_f64();
                rout[i] = inp.raw_f64();
            }
        }
        1 => {
            let r = inp.range(0.01, 1.0);
            for c in 0..n / PIECES {
                rin[c * PIECES] = 0.0;
                rout[c * PIECES] = r;
            }
            cylinder = Some(r);
        }
        _ => {
            for c in 0..n / PIECES {
                // Ordered pieces: 0 <= r0 <= r1 < r2 <= r3, some left empty.
                let used = inp.byte();
                let mut r = if used & 8 == 0 {
                    0.0
                } else {
                    inp.range(0.0, 0.3)
                };
                for q in 0..PIECES {
                    let lo = r;
                    let hi = lo + inp.range(0.0, 0.5);
                    r = hi + inp.range(0.001, 0.2);
                    if used >> q & 1 == 1 {
                        rin[c * PIECES + q] = lo;
                        rout[c * PIECES + q] = hi;
                    }
                }
            }
        }
    }
    TableData {
        layout,
        rin,
        rout,
        cylinder,
    }
}

/// The diamond angle's sector range and the slab range of cell (k, j).
fn cell_ranges(l: &Layout, k: usize, j: usize) -> ([f64; 2], [f64; 2]) {
    (l.sector_range(j), l.slab_range(k))
}

/// A point inside cell (k, j)'s piece q, at relative position (u, v, w) in [0, 1]^3 of the piece's
/// radius, the sector's diamond angle and the slab's height, kept `margin` (relative) away from
/// every boundary. `None` when the piece is empty or too thin.
pub fn point_in_piece(
    t: &Table,
    k: usize,
    j: usize,
    q: usize,
    uvw: [f64; 3],
    margin: f64,
) -> Option<[f64; 3]> {
    let i = (k * t.layout.sectors + j) * PIECES + q;
    let (a, b) = (*t.rin.get(i)?, *t.rout.get(i)?);
    // At subnormal scales the point's own coordinates lose the digits of its margin.
    if !(a.is_finite() && b.is_finite() && a >= 0.0 && b > a * (1.0 + 4.0 * margin))
        || b * margin < 1e-290
    {
        return None;
    }
    let (d, z) = cell_ranges(&t.layout, k, j);
    if !((z[1] - z[0]) * margin >= 1e-290) {
        return None;
    }
    let inset = |r: [f64; 2], f: f64| {
        let m = margin * (r[1] - r[0]);
        (r[0] + m) + f * ((r[1] - m) - (r[0] + m))
    };
    let rho = inset([a.max(b * margin), b], uvw[0]);
    let dd = inset(d, uvw[1]);
    let zz = inset(z, uvw[2]);
    let u = clavel_core::envelope::ray(dd);
    Some([rho * u[0], rho * u[1], zz])
}

/// An implementation of the envelope's membership of its own, from the table's definition (the
/// slab, the diamond-angle sector and a radial piece, a negative inner radius counting as 0),
/// with every boundary moved outward by `tol` (relative to the slab height, the sector width and
/// the radius; inward for a negative `tol`): true if `p` is in the union of the cells so moved.
/// Written without `Table::contains`, to check it and `clip` against. Relative throughout, so it
/// means the same at every scale of radius; the enlarged cells (`tol` > 0) also take the
/// rounding of points the harness computes at subnormal scales: 2^-1022 more in radius and
/// height, and a point within 1e-290 of the axis in every sector.
pub fn in_envelope(t: &Table, p: [f64; 3], tol: f64) -> bool {
    in_envelope_abs(t, p, tol, 0.0)
}

/// [`in_envelope`] for a point computed with an absolute error of up to `abs` in each coordinate
/// (for `tol` > 0): the cells further enlarged by `abs` in height and radius and by the angle
/// `abs / r` it can turn the point by (at most 2 abs / r in diamond angle).
pub fn in_envelope_abs(t: &Table, p: [f64; 3], tol: f64, abs: f64) -> bool {
    let l = &t.layout;
    if !p.iter().all(|x| x.is_finite()) {
        return false;
    }
    let d = clavel_core::envelope::diamond(p[0], p[1]);
    let r = libm::hypot(p[0], p[1]);
    let slack = if tol > 0.0 {
        abs.max(f64::MIN_POSITIVE)
    } else {
        0.0
    };
    let e = if r > 0.0 { libm::frexp(r).1 } else { 0 };
    let sc = |x: f64| libm::scalbn(x, -e);
    let turn = if tol > 0.0 && r > 0.0 {
        2.0 * slack / r
    } else {
        0.0
    };
    for k in 0..l.slabs {
        let [za, zb] = l.slab_range(k);
        let mz = tol * (zb - za) + slack;
        if !(p[2] >= za - mz && p[2] <= zb + mz) {
            continue;
        }
        for j in 0..l.sectors {
            let [da, db] = l.sector_range(j);
            let md = tol * (db - da) + turn;
            // Diamond angles wrap at 4: the first sector also holds angles just below 4. The
            // axis itself is in every sector of the enlarged cells.
            let near = |x: f64| x >= da - md && x <= db + md;
            if !(near(d) || near(d - 4.0) || near(d + 4.0) || (tol > 0.0 && r <= 1e-290)) {
                continue;
            }
            for q in 0..PIECES {
                let i = (k * l.sectors + j) * PIECES + q;
                let (a, b) = (t.rin[i], t.rout[i]);
                // Compared scaled by the point's radius (a power of two), so that the relative
                // tolerance keeps its meaning for subnormal radii.
                let (rs, as_, bs, ss) = (sc(r), sc(a), sc(b), sc(slack));
                if a <= b && rs >= as_ * (1.0 - tol) - ss && rs <= bs * (1.0 + tol) + ss {
                    return true;
                }
            }
        }
    }
    false
}

/// The envelope's queries on table `t`:
/// * `contains` agrees with [`in_envelope`] on every table of a usable layout ([`layout_ok`]),
///   whatever its radii: what it contains is in the cells enlarged by 1e-9, and what it rejects
///   is outside the cells shrunk by 1e-9;
/// * `clip(p0, p1)` is `None` exactly when p0 is not contained or p1 is not finite; otherwise its
///   point is contained, lies on the segment (in the box of its ends, and on its line), and every
///   point of the segment up to it (65 samples) is in the cells enlarged by 1e-9 (clip's promise:
///   the move is in the envelope up to the point);
/// * when the envelope is convex (a cylinder, of a usable layout) and both ends are inside it,
///   `clip` returns p1, for every move (near the axis, tiny or huge).
pub fn envelope_properties(td: &TableData, p0: [f64; 3], p1: [f64; 3]) {
    let t = td.table();
    if !t.is_valid() {
        return;
    }
    let tol = 1e-9;
    let usable = layout_ok(&t);
    for p in [p0, p1] {
        let c = t.contains(p);
        // Contained: in the cells enlarged by 1e-9.
        if c && usable {
            assert!(
                in_envelope(&t, p, tol),
                "contains({p:?}) but not in the cells"
            );
        }
        // Rejected: not inside the cells shrunk by 1e-9. The shrunk test is in_envelope with a
        // negative tolerance (boundaries moved inward).
        if !c && p.iter().all(|x| x.is_finite()) && usable {
            assert!(
                !in_envelope(&t, p, -tol),
                "in the cells but !contains({p:?}); layout {:?}, rin {:?}, rout {:?}",
                t.layout,
                t.rin,
                t.rout
            );
        }
    }
    let got = t.clip(p0, p1);
    let expect_some = t.contains(p0) && p1.iter().all(|x| x.is_finite());
    assert_eq!(got.is_some(), expect_some, "clip({p0:?}, {p1:?}) = {got:?}");
    let Some(q) = got else { return };
    assert!(
        t.contains(q),
        "clip({p0:?}, {p1:?}) = {q:?} is not contained; layout {:?}, rin {:?}, rout {:?}",
        t.layout,
        t.rin,
        t.rout
    );
    let scale = max_abs(p0).max(max_abs(p1));
    // On the segment: within the box of its ends (exact under rounding) ...
    for k in 0..3 {
        let (lo, hi) = (p0[k].min(p1[k]), p0[k].max(p1[k]));
        let m = 1e-9 * scale;
        assert!(
            q[k] >= lo - m && q[k] <= hi + m,
            "clip({p0:?}, {p1:?}) = {q:?} is outside the segment's box; layout {:?}, rin {:?}, \
             rout {:?}",
            t.layout,
            t.rin,
            t.rout
        );
    }
    // ... and on its line: the move and the way to q scaled by the move's size first (a power
    // of two), so that no square of the check overflows or underflows.
    let half = [0, 1, 2].map(|i| 0.5 * p1[i] - 0.5 * p0[i]);
    let m = max_abs(half);
    if m > 0.0 {
        let e = libm::frexp(m).1;
        let dp = half.map(|x| libm::scalbn(x, -e));
        let dq = [0, 1, 2].map(|i| libm::scalbn(0.5 * q[i] - 0.5 * p0[i], -e));
        let s = dot(dq, dp) / dot(dp, dp);
        let off = [dq[0] - s * dp[0], dq[1] - s * dp[1], dq[2] - s * dp[2]];
        assert!(
            // (plus the rounding of a subnormal point to the grid of 2^-1074, a few of its
            // steps, where the move is that small: s then has as few digits)
            (-1e-9..=1.0 + 1e-9).contains(&s)
                && libm::scalbn(norm(off), e) <= 0.5e-9 * scale + 4.0 * SUB
                || scale < 1e-290 && libm::scalbn(norm(off), e) <= 1e6 * SUB,
            "clip's point {q:?} is not on the segment (s {s}, off {off:?} x 2^{e})"
        );
    }
    if usable {
        for i in 0..=64 {
            let f = i as f64 / 64.0;
            let x = [
                p0[0] + f * (q[0] - p0[0]),
                p0[1] + f * (q[1] - p0[1]),
                p0[2] + f * (q[2] - p0[2]),
            ];
            // The sample's own rounding: a few eps of the ends' coordinates.
            let abs = 4.0 * f64::EPSILON * (max_abs(p0) + max_abs(q));
            assert!(
                in_envelope_abs(&t, x, 1e-9, abs),
                "clip({p0:?}, {p1:?}) = {q:?}, but {x:?} on the way is outside; layout {:?}, \
                 rin {:?}, rout {:?}",
                t.layout,
                t.rin,
                t.rout
            );
        }
    }
    if let (Some(r), true) = (td.cylinder, usable) {
        let inside = |p: [f64; 3]| {
            let [za, _] = t.layout.slab_range(0);
            let [_, zb] = t.layout.slab_range(t.layout.slabs - 1);
            let m = 1e-6 * (zb - za);
            libm::hypot(p[0], p[1]) <= r * (1.0 - 1e-6) && p[2] >= za + m && p[2] <= zb - m
        };
        if inside(p0) && inside(p1) {
            assert_eq!(q, p1, "a move inside the cylinder clipped");
        }
    }
}

/// The smallest subnormal, 2^-1074.
const SUB: f64 = 4.9406564584124654e-324;

/// Whether the table's layout is usable for the comparisons with [`in_envelope`] (whose
/// tolerances are relative to the slab height): slabs not so thin against their heights that
/// `(z - z0) / dz` is rounded by more than 1e-10 of a slab. Its radii may be anything.
pub fn layout_ok(t: &Table) -> bool {
    let l = &t.layout;
    let top = l.z0 + l.dz * l.slabs as f64;
    l.dz >= 1e-6 * l.z0.abs().max(top.abs()) && top.is_finite()
}

/// The query margin the core keeps, re-exported for the targets' messages.
pub const TABLE_MARGIN: f64 = QUERY_MARGIN;

/// The f32 ABI against the f64 one: robot pairs and the agreement bounds (`abi_f32`).
pub mod f32_pair {
    use super::*;
    use clavel::*;

    /// Rounding-error constant of the f32 bounds.
    pub const K32: f64 = 64.0;
    /// The f32 epsilon, as f64.
    pub const EPS32: f64 = f32::EPSILON as f64;

    /// A robot in both precisions from the same numbers: the paper's robot from f32 dimensions
    /// (`clavel_paper_robot_f32` and the core's f64 robot of the same values), or one of
    /// [`robots`] of the paper's kind (moved leg angles, actuator ranges) with its legs rounded to
    /// f32 (`clavel_robot_from_legs_f32`; the f64 robot from the rounded legs). `None` when a
    /// constructor refuses (then both must).
    pub fn robots_pair(inp: &mut Input) -> Option<(clavel_robot_f32, Geometry)> {
        let mut r32: clavel_robot_f32 = unsafe { std::mem::zeroed() };
        if inp.byte() & 1 == 0 {
            let scale = libm::exp2(inp.below(9) as f64 - 4.0);
            let d = [
                (inp.range(0.02, 0.4) * scale) as f32,
                (inp.range(0.005, 0.2) * scale) as f32,
                (inp.range(0.05, 0.6) * scale) as f32,
                (inp.range(0.1, 1.6) * scale) as f32,
            ];
            let s = unsafe { clavel_paper_robot_f32(d[0], d[1], d[2], d[3], &mut r32) };
            let g = Geometry::with_default_legs(d[0] as f64, d[1] as f64, d[2] as f64, d[3] as f64);
            assert_eq!(s == 0, g.is_ok(), "paper robot f32 {d:?}: {s} vs {g:?}");
            return g.ok().map(|g| (r32, g));
        }
        let g = pick_robot(inp);
        let round = |v: [f64; 3]| v.map(|x| x as f32);
        let legs32 = g.legs().map(|l| clavel_leg_f32 {
            shoulder: round(l.shoulder),
            axis: round(l.axis),
            zero_direction: round(l.zero_direction),
            upper_arm: l.upper_arm as f32,
            forearm: l.forearm as f32,
            platform_joint: round(l.platform_joint),
        });
        let l = g.limits();
        let lim32 = clavel_limits_f32 {
            actuator: l.actuator.map(|r| r.map(|x| x as f32)),
            elbow_cone: l.elbow_cone.map(|x| x as f32),
            elbow_axis: l.elbow_axis.map(round),
            platform_cone: l.platform_cone.map(|x| x as f32),
            platform_axis: l.platform_axis.map(round),
        };
        let s = unsafe { clavel_robot_from_legs_f32(legs32.as_ptr(), &lim32, &mut r32) };
        let up = |v: [f32; 3]| v.map(|x| x as f64);
        // The f64 legs as `clavel_robot_from_legs_f32` documents them: a zero direction within
        // 1e-6 (|cos|) of perpendicular to its axis loses its component along the axis (the
        // rounding to f32 of tilted legs leaves about 1e-8).
        let square = |v: [f64; 3]| v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        let perpendicular = |k: [f64; 3], mut u: [f64; 3]| {
            let (kk, uu) = (square(k), square(u));
            let uk = u[0] * k[0] + u[1] * k[1] + u[2] * k[2];
            if kk > 0.0 && uu > 0.0 && uk * uk <= 1e-12 * kk * uu {
                let c = uk / kk;
                u = [u[0] - c * k[0], u[1] - c * k[1], u[2] - c * k[2]];
            }
            u
        };
        let legs64 = legs32.map(|l| clavel_core::Leg {
            shoulder: up(l.shoulder),
            axis: up(l.axis),
            zero_direction: perpendicular(up(l.axis), up(l.zero_direction)),
            upper_arm: l.upper_arm as f64,
            forearm: l.forearm as f64,
            platform_joint: up(l.platform_joint),
        });
        let lim64 = Limits {
            actuator: lim32.actuator.map(|r| r.map(|x| x as f64)),
            elbow_cone: lim32.elbow_cone.map(|x| x as f64),
            elbow_axis: lim32.elbow_axis.map(up),
            platform_cone: lim32.platform_cone.map(|x| x as f64),
            platform_axis: lim32.platform_axis.map(up),
        };
        let g64 = Geometry::from_legs(legs64).and_then(|g| g.with_limits(lim64));
        assert_eq!(s == 0, g64.is_ok(), "from_legs f32: {s} vs {g64:?}");
        g64.ok().map(|g| (r32, g))
    }

    fn up3(v: [f32; 3]) -> [f64; 3] {
        v.map(|x| x as f64)
    }

    /// `clavel_ik_f32` against the core's f64 IK on the same robot: where f32 answers, f64 solves
    /// the pose too and the angles agree within K32 eps32 (L / a) / mu_leg^2 (the f64 error
    /// bound of [`ik_then_fk`] at f32's epsilon, mu_leg the smallest leg measure, the only one
    /// the IK of a leg depends on). Returns the error over its bound.
    pub fn ik(r32: &clavel_robot_f32, g: &Geometry, p: [f32; 3], branch: Branch) -> f64 {
        let mut t = [0f32; 3];
        let s = unsafe { clavel_ik_f32(r32, p.as_ptr(), branch.index() as u32, t.as_mut_ptr()) };
        if s != 0 {
            return 0.0;
        }
        let p64 = up3(p);
        let Ok(chain) = ik::chain(g, p64, branch) else {
            panic!(
                "ik_f32 solves {p:?} (branch {}), f64 does not",
                branch.index()
            );
        };
        let lm = Jacobians::of(g, &chain).leg_measures();
        let mu = lm[0].min(lm[1]).min(lm[2]);
        let l = size(g).max(norm(p64));
        let bound = K32 * EPS32 * (l / smallest_upper_arm(g)) / (mu * mu);
        let mut worst = 0.0f64;
        for i in 0..3 {
            let e = angle_diff(t[i] as f64, chain.legs[i].theta1).abs();
            assert!(
                e <= bound,
                "ik_f32 leg {i} at {p:?}: {} vs f64 {} (error {e:e} > {bound:e}, leg measure {mu:e})",
                t[i],
                chain.legs[i].theta1
            );
            worst = worst.max(e / bound);
        }
        worst
    }

    /// `clavel_leg_angle_f32` against `clavel_ik_f32` with every knee out: where the IK answers,
    /// each leg's angle is the IK's, bit for bit.
    pub fn leg_angles(r32: &clavel_robot_f32, p: [f32; 3]) {
        let mut t = [0f32; 3];
        if unsafe { clavel_ik_f32(r32, p.as_ptr(), 0, t.as_mut_ptr()) } != 0 {
            return;
        }
        for (leg, want) in t.iter().enumerate() {
            let mut v = 0f32;
            let s = unsafe { clavel_leg_angle_f32(r32, leg as i32, p[0], p[1], p[2], &mut v) };
            assert_eq!(s, 0, "leg_angle_f32 {leg} at {p:?}: {s}, ik_f32 answered");
            assert_eq!(
                v.to_bits(),
                want.to_bits(),
                "leg_angle_f32 {leg} vs ik_f32 at {p:?}"
            );
        }
    }

    /// `clavel_fk_f32` against the core's f64 FK: where f32 answers (it refuses below its
    /// measure threshold), f64 gives the same mode's point within K32 eps32 L / mu^2.
    pub fn fk(r32: &clavel_robot_f32, g: &Geometry, theta: [f32; 3], assembly: i32) -> f64 {
        let mut q = [0f32; 3];
        let s = unsafe { clavel_fk_f32(r32, theta.as_ptr(), assembly, q.as_mut_ptr()) };
        if s != 0 {
            return 0.0;
        }
        let mode = if assembly == 0 {
            clavel_core::Assembly::Below
        } else {
            clavel_core::Assembly::Above
        };
        let t64 = up3(theta);
        let Ok(p) = fk::position(g, t64, mode) else {
            panic!("fk_f32 solves {theta:?}, f64 does not");
        };
        let chain = fk::chain(g, t64, mode).expect("chain of an fk pose");
        let mu = Jacobians::of(g, &chain).singularity_measure();
        let l = size(g).max(norm(p));
        let bound = K32 * EPS32 * l / (mu * mu);
        let e = norm([q[0] as f64 - p[0], q[1] as f64 - p[1], q[2] as f64 - p[2]]);
        assert!(
            e <= bound,
            "fk_f32 {theta:?}: {q:?} vs f64 {p:?} (error {e:e} > {bound:e}, mu {mu:e})"
        );
        e / bound
    }

    /// `clavel_jacobians_f32` against the core's: d theta1/dp within
    /// K32 eps32 (L / a) / mu^3 |J|_max (the f64 rounding of [`jacobian_vs_differences`] at
    /// f32's epsilon, one more 1/mu for the derivative of the perturbed model), the measure within
    /// K32 eps32 / mu.
    pub fn jacobians(r32: &clavel_robot_f32, g: &Geometry, p: [f32; 3], branch: Branch) -> f64 {
        let mut j: clavel_pose_jacobians_f32 = unsafe { std::mem::zeroed() };
        let s = unsafe { clavel_jacobians_f32(r32, p.as_ptr(), branch.index() as u32, &mut j) };
        if s != 0 {
            return 0.0;
        }
        let p64 = up3(p);
        let chain = ik::chain(g, p64, branch).expect("f64 solves what f32 does");
        let jac = Jacobians::of(g, &chain);
        let m = jac.platform_to_joint().expect("f64 J where f32 has it");
        let mu = jac.singularity_measure();
        let l = size(g).max(norm(p64));
        let a = smallest_upper_arm(g);
        let jmax = m.iter().fold(0.0f64, |x, r| x.max(max_abs(*r)));
        let bound = K32 * EPS32 * (l / a) / (mu * mu * mu) * jmax;
        let mut worst = 0.0f64;
        for r in 0..3 {
            for c in 0..3 {
                let e = (j.ik_jacobian[r][c] as f64 - m[r][c]).abs();
                assert!(
                    e <= bound,
                    "jacobians_f32 J[{r}][{c}] at {p:?}: {} vs {} (error {e:e} > {bound:e}, mu {mu:e})",
                    j.ik_jacobian[r][c],
                    m[r][c]
                );
                worst = worst.max(e / bound);
            }
        }
        let e = (j.measure as f64 - mu).abs();
        let bound = K32 * EPS32 / mu;
        assert!(
            e <= bound,
            "jacobians_f32 measure {} vs {mu} at {p:?}",
            j.measure
        );
        worst.max(e / bound)
    }
}
