//! The certified envelope's queries in single precision: an `f32` table (the `f64` one written
//! in `f32`, made conservative by its rounding) and `contains` / `clip` computed in `f32`
//! arithmetic only, such that whatever the `f32` query accepts, the `f64` query
//! (`clavel_core::envelope::Table`) accepts on the `f64` table.
//!
//! **The table.** [`conservative_f32`] writes the `f64` table in `f32`: the layout's `z0`
//! and `dz` rounded to nearest, each piece's inner radius |rin| rounded up and its outer
//! radius rounded down (a piece the `f64` query never uses, rin > rout or rout <= 0, becomes
//! the unused piece [+inf, -inf]). Every `f32` piece is then inside its `f64` piece.
//!
//! **The query.** In `f32` a point's slab and sector are known only to a few units in the
//! last place, so `contains` takes every cell the `f64` query could pick: the slabs of
//! t = (z - z0) / dz +- e_t and the sectors of u = diamond(x, y) sectors / 4 +- e_u, where
//! e_t = 2^-21 (|t| + |z0| / dz + 1) and e_u = 2^-19 sectors / 4 bound the `f32` rounding
//! (at least twice the worst case: 4 units of 2^-24 in t, 2^-21 in the diamond angle) plus
//! that of the `f64` query; and the point must lie in a piece of each of those cells with the
//! squared radius kept 2^-20 inside the piece's (the rounding of x^2 + y^2 and of the squares
//! is at most 3 units of 2^-24; the `f64` query's own margin is 1e-12). Radii below 2^-50 and
//! above 2^60 are taken as those (squares stay normal floats). `contains` is thus
//! conservative: a point within about 1e-6 (relative) of a cell's boundary may be refused by
//! `f32` and accepted by `f64`, never the reverse.
//!
//! **clip** walks the move cell by cell as the `f64` clip does, in `f32`, and backs the point
//! off toward the start until the `f32` `contains` holds for it: the point returned is
//! contained in both precisions.

// `!(x > y)` is deliberate: true for NaN, which must fail every test.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use clavel_core::envelope::{Table, PIECES};

/// A point or direction in `f32`.
pub type Vec3f = [f32; 3];

/// The relative margin (of squared radii) the `f32` queries keep inside each piece: 2^-20.
pub const CLAVEL_F32_ENVELOPE_MARGIN: f32 = 1.0 / 1_048_576.0;
/// The largest number of sectors of an `f32` table (single precision indexes no more).
pub const CLAVEL_F32_ENVELOPE_MAX_SECTORS: usize = 1 << 16;
/// The largest number of slabs of an `f32` table.
pub const CLAVEL_F32_ENVELOPE_MAX_SLABS: usize = 1 << 20;
const R_MIN: f32 = 8.881_784e-16; // 2^-50
const R_MAX: f32 = 1.152_921_5e18; // 2^60
const TINY: f32 = 8.673_617e-19; // 2^-60
const SCALE_UP: f32 = 1.844_674_4e19; // 2^64

/// An `f32` envelope table, borrowed: the layout of the core's [`Table`] and its pieces, in
/// `f32`.
#[derive(Clone, Copy, Debug)]
pub struct Table32<'a> {
    /// The bottom of slab 0.
    pub z0: f32,
    /// The slabs' height (> 0).
    pub dz: f32,
    /// The number of slabs (1 to 2^20).
    pub slabs: usize,
    /// The number of sectors, a positive multiple of 4, at most 2^16.
    pub sectors: usize,
    /// Inner radii, slabs * sectors * 2 values.
    pub rin: &'a [f32],
    /// Outer radii, as many.
    pub rout: &'a [f32],
}

/// `x` rounded to an `f32` no smaller than it (`x` finite or infinite, not NaN).
pub fn round_up(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x {
        next_up(f)
    } else {
        f
    }
}

/// `x` rounded to an `f32` no larger than it.
pub fn round_down(x: f64) -> f32 {
    -round_up(-x)
}

/// The next `f32` above `f` (finite `f`; +inf stays).
fn next_up(f: f32) -> f32 {
    if f.is_nan() || f == f32::INFINITY {
        return f;
    }
    if f == 0.0 {
        return f32::from_bits(1);
    }
    let b = f.to_bits();
    f32::from_bits(if f > 0.0 { b + 1 } else { b - 1 })
}

/// The conservative `f32` piece of the `f64` piece [rin, rout]: `[+inf, -inf]` when the `f64`
/// query cannot use it, else [|rin| rounded up, rout rounded down].
pub fn conservative_piece(rin: f64, rout: f64) -> [f32; 2] {
    if !(rin <= rout) || !(rout > 0.0) {
        return [f32::INFINITY, f32::NEG_INFINITY];
    }
    let (a, b) = (round_up(rin.abs()), round_down(rout));
    if a <= b {
        [a, b]
    } else {
        [f32::INFINITY, f32::NEG_INFINITY]
    }
}

/// Writes the conservative `f32` table of `t` into `rin` and `rout` (each as long as `t`'s)
/// and returns its layout (`z0`, `dz` rounded to nearest), or `None` when `t` is invalid, the
/// lengths differ, or the layout is not one an `f32` table can hold.
pub fn conservative_f32(t: &Table<'_>, rin: &mut [f32], rout: &mut [f32]) -> Option<(f32, f32)> {
    if !t.is_valid() || rin.len() != t.rin.len() || rout.len() != t.rout.len() {
        return None;
    }
    let (z0, dz) = (t.layout.z0 as f32, t.layout.dz as f32);
    if !layout_valid(z0, dz, t.layout.slabs, t.layout.sectors) {
        return None;
    }
    for i in 0..t.rin.len() {
        let [a, b] = conservative_piece(t.rin[i], t.rout[i]);
        rin[i] = a;
        rout[i] = b;
    }
    Some((z0, dz))
}

/// Whether an `f32` layout is usable.
pub fn layout_valid(z0: f32, dz: f32, slabs: usize, sectors: usize) -> bool {
    z0.is_finite()
        && dz.is_finite()
        && dz > 0.0
        && slabs > 0
        && slabs <= CLAVEL_F32_ENVELOPE_MAX_SLABS
        && sectors > 0
        && sectors <= CLAVEL_F32_ENVELOPE_MAX_SECTORS
        && sectors.is_multiple_of(4)
        && (z0 + dz * slabs as f32).is_finite()
}

/// The diamond angle of (x, y) in `f32` (as `clavel_core::envelope::diamond`), within 2^-21
/// of the exact one for every finite (x, y) with x^2 + y^2 finite.
#[inline(always)]
fn diamond(x: f32, y: f32) -> f32 {
    // Tiny coordinates scaled up (by a power of two: exact) so that the sums stay normal.
    let (x, y) = if x.abs().max(y.abs()) < TINY {
        (x * SCALE_UP, y * SCALE_UP)
    } else {
        (x, y)
    };
    if y >= 0.0 {
        if x > 0.0 {
            y / (x + y)
        } else if y > 0.0 {
            1.0 + (-x) / (y - x)
        } else if x < 0.0 {
            2.0
        } else {
            0.0
        }
    } else if x < 0.0 {
        2.0 + (-y) / (-x - y)
    } else {
        3.0 + x / (x - y)
    }
}

/// The unit direction of diamond angle `d` in [0, 4], in `f32`.
fn ray(d: f32) -> [f32; 2] {
    let d = d - 4.0 * libm::floorf(d / 4.0);
    let q = libm::floorf(d);
    let f = d - q;
    let v = match q as i32 {
        0 => [1.0 - f, f],
        1 => [-f, 1.0 - f],
        2 => [-(1.0 - f), -f],
        _ => [f, -(1.0 - f)],
    };
    let n = libm::sqrtf(v[0] * v[0] + v[1] * v[1]);
    [v[0] / n, v[1] / n]
}

impl Table32<'_> {
    /// Whether the table's arrays fit its layout and the layout is usable.
    pub fn is_valid(&self) -> bool {
        let Some(n) = self
            .slabs
            .checked_mul(self.sectors)
            .and_then(|n| n.checked_mul(PIECES))
        else {
            return false;
        };
        layout_valid(self.z0, self.dz, self.slabs, self.sectors)
            && self.rin.len() == n
            && self.rout.len() == n
    }

    /// The squared bounds of cell (k, j)'s pieces with the margin: `[lo, hi]` each (an empty
    /// range for an unused piece).
    #[inline(always)]
    fn pieces(&self, k: usize, j: usize) -> [[f32; 2]; PIECES] {
        let i = (k * self.sectors + j) * PIECES;
        let mut out = [[f32::INFINITY, f32::NEG_INFINITY]; PIECES];
        for (q, o) in out.iter_mut().enumerate() {
            let (Some(&a), Some(&b)) = (self.rin.get(i + q), self.rout.get(i + q)) else {
                continue;
            };
            if !(a <= b) || !(b >= R_MIN) {
                continue;
            }
            let a = a.abs();
            let a = if a > 0.0 && a < R_MIN { R_MIN } else { a };
            let b = b.min(R_MAX);
            // a > 2^60: a^2 = +inf holds no finite radius (the piece is unused).
            *o = [
                a * a * (1.0 + CLAVEL_F32_ENVELOPE_MARGIN),
                b * b * (1.0 - CLAVEL_F32_ENVELOPE_MARGIN),
            ];
        }
        out
    }

    /// Whether squared radius `r2` is in a piece of cell (k, j).
    #[inline(always)]
    fn holds(&self, k: usize, j: usize, r2: f32) -> bool {
        self.piece_of(k, j, r2).is_some()
    }

    #[inline(always)]
    fn piece_of(&self, k: usize, j: usize, r2: f32) -> Option<[f32; 2]> {
        self.pieces(k, j)
            .into_iter()
            .find(|p| r2 >= p[0] && r2 <= p[1])
    }

    /// The slabs the `f64` query could pick for height `z`: `(first, last)`, or `None` when
    /// one of them is outside the table.
    #[inline(always)]
    fn slabs_of(&self, z: f32) -> Option<(usize, usize)> {
        let t = (z - self.z0) / self.dz;
        let e = (1.0 / 2_097_152.0) * (t.abs() + self.z0.abs() / self.dz + 1.0);
        if !(e < 0.25) {
            return None;
        }
        let (lo, hi) = (t - e, t + e);
        if !(lo >= 0.0 && hi < self.slabs as f32) {
            return None;
        }
        let (a, b) = (libm::floorf(lo) as usize, libm::floorf(hi) as usize);
        Some((a, b.min(self.slabs - 1)))
    }

    /// The sectors the `f64` query could pick for the direction (x, y): `(first, last)`.
    #[inline(always)]
    fn sectors_of(&self, x: f32, y: f32) -> (usize, usize) {
        let q = self.sectors as f32 / 4.0;
        let u = diamond(x, y) * q;
        let e = q * (1.0 / 524_288.0);
        let lo = libm::floorf((u - e).max(0.0)) as usize;
        let hi = libm::floorf(u + e) as usize;
        (lo.min(self.sectors - 1), hi.min(self.sectors - 1))
    }

    /// The nominal slab of `z` (the `f32` one), if any.
    fn slab(&self, z: f32) -> Option<usize> {
        let k = libm::floorf((z - self.z0) / self.dz);
        if k >= 0.0 && k < self.slabs as f32 {
            Some(k as usize)
        } else {
            None
        }
    }

    /// The nominal sector of the direction (x, y).
    fn sector(&self, x: f32, y: f32) -> usize {
        let j = (diamond(x, y) * (self.sectors as f32 / 4.0)) as usize;
        j.min(self.sectors - 1)
    }

    fn slab_range(&self, k: usize) -> [f32; 2] {
        [
            self.z0 + self.dz * k as f32,
            self.z0 + self.dz * (k + 1) as f32,
        ]
    }

    fn sector_range(&self, j: usize) -> [f32; 2] {
        let w = 4.0 / self.sectors as f32;
        [j as f32 * w, (j + 1) as f32 * w]
    }

    fn axis_in(&self, k: usize) -> bool {
        (0..self.sectors).all(|j| self.holds(k, j, 0.0))
    }

    /// Whether `p` is inside the envelope, conservatively: true only where the `f64` query
    /// on the `f64` table this table was written from is true as well. False for non-finite
    /// input.
    pub fn contains(&self, p: Vec3f) -> bool {
        let [x, y, z] = p;
        if !(x.is_finite() && y.is_finite() && z.is_finite()) {
            return false;
        }
        let Some((k0, k1)) = self.slabs_of(z) else {
            return false;
        };
        let r2 = x * x + y * y;
        if !r2.is_finite() {
            return false;
        }
        let (j0, j1) = self.sectors_of(x, y);
        for k in k0..=k1 {
            for j in j0..=j1 {
                if !self.holds(k, j, r2) {
                    return false;
                }
            }
        }
        true
    }

    /// The last point of the straight move from `p0` to `p1` up to which the move is inside the
    /// envelope, in `f32` (as `clavel_core::envelope::Table::clip`): `p1` when the whole move
    /// is, `None` when `p0` is not inside or `p1` is not finite. The point returned is one
    /// [`Self::contains`] holds for.
    pub fn clip(&self, p0: Vec3f, p1: Vec3f) -> Option<Vec3f> {
        if !self.contains(p0) || !p1.iter().all(|v| v.is_finite()) {
            return None;
        }
        let dp = [p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]];
        if !dp.iter().all(|v| v.is_finite()) {
            return Some(p0);
        }
        let at = |s: f32| [p0[0] + s * dp[0], p0[1] + s * dp[1], p0[2] + s * dp[2]];
        let (a2, b1, c0) = (
            dp[0] * dp[0] + dp[1] * dp[1],
            p0[0] * dp[0] + p0[1] * dp[1],
            p0[0] * p0[0] + p0[1] * p0[1],
        );
        let length = libm::sqrtf(a2 + dp[2] * dp[2]);
        if !length.is_finite() {
            return Some(p0);
        }
        if length == 0.0 {
            return Some(if self.contains(p1) { p1 } else { p0 });
        }
        let eps = 1e-6 * (1.0 + 1.0 / length);
        let mut s = 0.0f32;
        let mut k = self.slab(p0[2])?;
        let near = 4e-6 * (libm::sqrtf(c0) + libm::sqrtf(a2));
        let near2 = near * near;
        let mut j = if c0 <= near2 && a2 > 0.0 {
            if !self.axis_in(k) {
                return Some(p0);
            }
            self.sector(dp[0], dp[1])
        } else {
            self.sector(p0[0], p0[1])
        };
        let mut guard = 4 * (self.slabs + self.sectors) + 16;
        loop {
            guard -= 1;
            if guard == 0 {
                return Some(self.back_off(at, s, length));
            }
            let [za, zb] = self.slab_range(k);
            let s_z = if dp[2] > 0.0 {
                (zb - p0[2]) / dp[2]
            } else if dp[2] < 0.0 {
                (za - p0[2]) / dp[2]
            } else {
                f32::INFINITY
            };
            let [da, db] = self.sector_range(j);
            let mut s_ray = f32::INFINITY;
            let mut next_j = j;
            for (d, step) in [(da, -1i64), (db, 1i64)] {
                let u = ray(d);
                let c_0 = u[0] * p0[1] - u[1] * p0[0];
                let c_1 = u[0] * dp[1] - u[1] * dp[0];
                if c_1 != 0.0 {
                    let t = -c_0 / c_1;
                    let q = at(t);
                    if t > s + eps && t < s_ray && u[0] * q[0] + u[1] * q[1] > 0.0 {
                        s_ray = t;
                        next_j = (j as i64 + step).rem_euclid(self.sectors as i64) as usize;
                    }
                }
            }
            let mut axis = false;
            if a2 > 0.0 {
                let sc = -b1 / a2;
                let q = at(sc);
                if sc > s + eps && q[0] * q[0] + q[1] * q[1] <= near2 && sc <= s_ray + eps {
                    s_ray = sc;
                    next_j = self.sector(dp[0], dp[1]);
                    axis = true;
                }
            }
            let s_end = s_z.max(s).min(s_ray).min(1.0);
            let q = at(s);
            let r2 = q[0] * q[0] + q[1] * q[1];
            let Some([rin2, rout2]) = self.piece_of(k, j, r2).or_else(|| {
                if r2 <= near2 {
                    self.piece_of(k, j, 0.0)
                } else {
                    None
                }
            }) else {
                return Some(self.back_off(at, s, length));
            };
            let mut exit = f32::INFINITY;
            if a2 > 0.0 {
                let disc = b1 * b1 - a2 * (c0 - rout2);
                if disc >= 0.0 {
                    let root = (-b1 + libm::sqrtf(disc)) / a2;
                    if root < s_end {
                        exit = root.max(s);
                    }
                } else {
                    exit = s;
                }
                if rin2 > 0.0 {
                    let disc = b1 * b1 - a2 * (c0 - rin2);
                    if disc > 0.0 {
                        let root = (-b1 - libm::sqrtf(disc)) / a2;
                        if root >= s - eps && root < s_end {
                            exit = exit.min(root.max(s));
                        }
                    }
                }
            }
            if exit < f32::INFINITY {
                return Some(self.back_off(at, exit, length));
            }
            if s_end >= 1.0 {
                return Some(if self.contains(p1) {
                    p1
                } else {
                    self.back_off(at, 1.0, length)
                });
            }
            let mut nk = k;
            let mut nj = j;
            if s_z <= s_end + eps {
                let step = if dp[2] > 0.0 { 1 } else { -1 };
                let kk = k as i64 + step;
                if kk < 0 || kk >= self.slabs as i64 {
                    return Some(self.back_off(at, s_end, length));
                }
                nk = kk as usize;
            }
            if s_ray <= s_end + eps {
                nj = next_j;
                if axis && !self.axis_in(nk) {
                    return Some(self.back_off(at, s_end, length));
                }
            }
            let q = at(s_end);
            let r2 = q[0] * q[0] + q[1] * q[1];
            if self.piece_of(nk, nj, r2).is_none() && !(axis && r2 <= near2) {
                return Some(self.back_off(at, s_end, length));
            }
            s = s_end;
            k = nk;
            j = nj;
        }
    }

    /// The point at `s` along the move, moved back toward the start until `contains` holds
    /// (the start itself, which holds, at worst).
    fn back_off(&self, at: impl Fn(f32) -> Vec3f, s: f32, length: f32) -> Vec3f {
        let step = 2.4e-7 * (1.0 + 1.0 / length);
        let mut t = s;
        for i in 0..40 {
            let q = at(t);
            if self.contains(q) {
                return q;
            }
            t = (s - step * (1u64 << i) as f32).max(0.0);
        }
        at(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_brackets() {
        for x in [0.1f64, 1.0 / 3.0, 2.5e-9, 1e30, 7.0, f64::MAX] {
            assert!(round_up(x) as f64 >= x && round_down(x) as f64 <= x, "{x}");
            assert!(
                round_up(-x) as f64 >= -x && round_down(-x) as f64 <= -x,
                "{x}"
            );
        }
        assert_eq!(round_up(0.5), 0.5);
        assert_eq!(next_up(0.0), f32::from_bits(1));
        assert_eq!(next_up(-f32::from_bits(1)), -0.0);
    }

    #[test]
    fn diamond_matches_the_cores() {
        let mut worst = 0.0f64;
        for i in 0..2000 {
            let a = i as f64 * 0.0031415;
            for r in [1e-30f64, 1e-3, 1.0, 1e15] {
                let (x, y) = ((r * libm::cos(a)) as f32, (r * libm::sin(a)) as f32);
                let d64 = clavel_core::envelope::diamond(x as f64, y as f64);
                let d32 = diamond(x, y) as f64;
                worst = worst.max((d64 - d32).abs());
            }
        }
        assert!(worst <= 1.0 / 2_097_152.0, "{worst}");
    }
}
