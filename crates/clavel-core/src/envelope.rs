//! The certified envelope: a table of polar radii per height and direction, every point of which
//! is proven reachable, within the joint limits, away from singularities and within a condition
//! bound ([`crate::certify`]), and the O(1) queries a controller makes of it.
//!
//! # The table
//! Heights are cut into `slabs` slabs [z0 + k dz, z0 + (k + 1) dz]; directions about the z axis
//! into `sectors` (a multiple of 4) sectors of the *diamond angle*, a monotone stand-in for the
//! polar angle that needs no trigonometry: d(x, y) in [0, 4), d = y / (x + y) in the first
//! quadrant and the same in the others turned by quarter turns ([`diamond`]). Sector j holds the
//! directions with d in [4 j / sectors, 4 (j + 1) / sectors]; its edges are rays from the axis.
//! Cell (k, j) is the part of slab k and sector j with polar radius in [rin, rout]: the table
//! holds (rin, rout) per cell, empty when rin > rout. The envelope is the union of its cells.
//!
//! # How a cell is proven
//! Along each column (k, j) the radial interval is grown outward in segments [rho0, rho1]
//! ([`fn@column`]); a segment is certified when the octree of its sub-cells (halving radius, diamond
//! angle and height together, to `max_level` levels) has every leaf proven by
//! [`crate::certify::certify_box`] on the leaf's bounding box. The bounding box of a sub-cell is the box
//! of its four corners (radius x edge ray) in the plane, which encloses it because x and y are
//! monotone in d within a quadrant, padded by 1e-12 of its size, and its height range; the
//! sub-cell's diamond-angle and height ranges are themselves padded by 1e-12, so that a point a
//! rounding error outside its nominal cell is still inside a proven box. A leaf is reported to
//! the caller's [`Sink`] (the certificate); leaves of a segment that then fails are taken back.
//!
//! # Queries
//! [`Table::contains`] and [`Table::clip`] read the table only: a slab index, a sector index from
//! the diamond angle and a comparison of squared radii; `clip` walks the cells a segment crosses
//! and intersects it exactly with each cell's circles ([`Table::clip`]).

#![allow(clippy::neg_cmp_op_on_partial_ord)] // NaN must fail every test: `!(x > 0.0)` says so.

use crate::certify::{certify_box, Bounds, BoxBounds, Verdict};
use crate::chain::Branch;
use crate::geometry::Geometry;
use crate::math::{sqrt, Vec3};

/// The relative padding of sub-cells (see the module docs).
pub const PAD: f64 = 1e-12;

/// The diamond angle of the direction (x, y), in [0, 4): the position along the unit diamond
/// |x| + |y| = 1 of the direction's ray, 0 along +x, 1 along +y, 2 along -x, 3 along -y. 0 for
/// the origin.
#[inline(always)]
pub fn diamond(x: f64, y: f64) -> f64 {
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

/// The unit direction of diamond angle `d` (any real: taken modulo 4).
pub fn ray(d: f64) -> [f64; 2] {
    let d = d - 4.0 * libm::floor(d / 4.0);
    let q = libm::floor(d);
    let f = d - q;
    let v = match q as i64 {
        0 => [1.0 - f, f],
        1 => [-f, 1.0 - f],
        2 => [-(1.0 - f), -f],
        _ => [f, -(1.0 - f)],
    };
    let n = sqrt(v[0] * v[0] + v[1] * v[1]);
    [v[0] / n, v[1] / n]
}

/// The cells' layout: slabs in height and diamond-angle sectors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// The bottom of slab 0, m.
    pub z0: f64,
    /// The slabs' height, m (> 0).
    pub dz: f64,
    /// The number of slabs.
    pub slabs: usize,
    /// The number of sectors, a positive multiple of 4.
    pub sectors: usize,
}

impl Layout {
    /// Whether the layout is usable: finite, positive sizes, sectors a multiple of 4.
    pub fn is_valid(&self) -> bool {
        self.z0.is_finite()
            && self.dz.is_finite()
            && self.dz > 0.0
            && self.slabs > 0
            && self.sectors > 0
            && self.sectors.is_multiple_of(4)
            && (self.z0 + self.dz * self.slabs as f64).is_finite()
    }

    /// The slab holding height `z`, if any.
    #[inline(always)]
    pub fn slab(&self, z: f64) -> Option<usize> {
        let k = libm::floor((z - self.z0) / self.dz);
        if k >= 0.0 && k < self.slabs as f64 {
            Some(k as usize)
        } else if z == self.z0 + self.dz * self.slabs as f64 {
            Some(self.slabs - 1)
        } else {
            None
        }
    }

    /// The sector holding the direction (x, y).
    #[inline(always)]
    pub fn sector(&self, x: f64, y: f64) -> usize {
        let j = (diamond(x, y) * (self.sectors as f64 / 4.0)) as usize;
        j.min(self.sectors - 1)
    }

    /// The diamond-angle range of sector `j`.
    pub fn sector_range(&self, j: usize) -> [f64; 2] {
        let w = 4.0 / self.sectors as f64;
        [j as f64 * w, (j + 1) as f64 * w]
    }

    /// The height range of slab `k`, m.
    pub fn slab_range(&self, k: usize) -> [f64; 2] {
        [
            self.z0 + self.dz * k as f64,
            self.z0 + self.dz * (k + 1) as f64,
        ]
    }
}

/// A sub-cell: radius, diamond angle and height ranges.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SubCell {
    /// Polar radius, m.
    pub rho: [f64; 2],
    /// Diamond angle.
    pub d: [f64; 2],
    /// Height, m.
    pub z: [f64; 2],
}

impl SubCell {
    /// The padded bounding box (base frame, m) that certifying the sub-cell proves.
    pub fn bounding_box(&self) -> (Vec3, Vec3) {
        let pd = PAD * 4.0;
        let (r0, r1) = (self.rho[0].max(0.0), self.rho[1]);
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for d in [self.d[0] - pd, self.d[1] + pd] {
            let u = ray(d);
            for r in [r0, r1] {
                for k in 0..2 {
                    lo[k] = lo[k].min(r * u[k]);
                    hi[k] = hi[k].max(r * u[k]);
                }
            }
        }
        let pad_xy = PAD * r1 + f64::MIN_POSITIVE;
        let pad_z = PAD * (self.z[0].abs().max(self.z[1].abs()) + (self.z[1] - self.z[0]));
        (
            [lo[0] - pad_xy, lo[1] - pad_xy, self.z[0] - pad_z],
            [hi[0] + pad_xy, hi[1] + pad_xy, self.z[1] + pad_z],
        )
    }

    /// Block `index` of the cell cut into `blocks` equal parts per direction.
    pub fn block(&self, blocks: [u16; 3], index: [u16; 3]) -> SubCell {
        let part = |r: [f64; 2], n: u16, i: u16| {
            let w = (r[1] - r[0]) / n as f64;
            let lo = if i == 0 { r[0] } else { r[0] + w * i as f64 };
            let hi = if i + 1 == n {
                r[1]
            } else {
                r[0] + w * (i + 1) as f64
            };
            [lo, hi]
        };
        SubCell {
            rho: part(self.rho, blocks[0], index[0]),
            d: part(self.d, blocks[1], index[1]),
            z: part(self.z, blocks[2], index[2]),
        }
    }

    /// Child `i` (0..8; bit 0 radius, bit 1 angle, bit 2 height: the upper half when set).
    pub fn child(&self, i: usize) -> SubCell {
        let half = |r: [f64; 2], upper: bool| {
            let m = 0.5 * r[0] + 0.5 * r[1];
            if upper {
                [m, r[1]]
            } else {
                [r[0], m]
            }
        };
        SubCell {
            rho: half(self.rho, i & 1 != 0),
            d: half(self.d, i & 2 != 0),
            z: half(self.z, i & 4 != 0),
        }
    }
}

/// A proven leaf of the certificate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leaf {
    /// The slab and sector of its column.
    pub slab: u32,
    /// See `slab`.
    pub sector: u32,
    /// The column's blocks: it is cut into `blocks[0] x blocks[1] x blocks[2]` equal parts in
    /// radius (over [0, rho_max]), diamond angle and height, each the root of an octree.
    pub blocks: [u16; 3],
    /// The leaf's block.
    pub block: [u16; 3],
    /// Its octree level in the block (0: the whole block).
    pub level: u8,
    /// Its octree path: the child index (0..8, [`SubCell::child`]) at each level, level 1 in
    /// the lowest 3 bits.
    pub path: u64,
    /// What was proven.
    pub bounds: BoxBounds,
}

/// Where the proven leaves go (the certificate).
pub trait Sink {
    /// Records a leaf.
    fn leaf(&mut self, leaf: Leaf);
}

/// A sink that counts the leaves and keeps nothing (for timing, or when only the table is
/// wanted).
pub struct Discard(pub usize);

impl Sink for Discard {
    fn leaf(&mut self, _leaf: Leaf) {
        self.0 += 1;
    }
}

/// How a column is searched.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Search {
    /// The branch.
    pub branch: Branch,
    /// The bounds every point must meet.
    pub bounds: Bounds,
    /// The largest polar radius searched, m.
    pub rho_max: f64,
    /// The octree's depth in a block: leaves are down to 2^-max_level of a block.
    pub max_level: u8,
}

/// The radial pieces a cell may hold (see [`Table`]).
pub const PIECES: usize = 2;

/// The bad radial ranges found in a column: a union of at most `CAP` intervals, merged as they
/// come (when full, the two closest are joined with the gap between them: conservative).
struct BadSet {
    n: usize,
    r: [[f64; 2]; BadSet::CAP],
}

impl BadSet {
    const CAP: usize = 64;

    fn add(&mut self, mut lo: f64, mut hi: f64) {
        // Merge with every overlapping interval.
        let mut i = 0;
        while i < self.n {
            let [a, b] = self.r[i];
            if a <= hi && lo <= b {
                lo = lo.min(a);
                hi = hi.max(b);
                self.n -= 1;
                self.r[i] = self.r[self.n];
            } else {
                i += 1;
            }
        }
        if self.n == Self::CAP {
            // Join the closest pair (after sorting).
            self.sort();
            let mut best = (f64::INFINITY, 0);
            for k in 0..self.n - 1 {
                let gap = self.r[k + 1][0] - self.r[k][1];
                if gap < best.0 {
                    best = (gap, k);
                }
            }
            let k = best.1;
            self.r[k][1] = self.r[k + 1][1];
            for m in k + 1..self.n - 1 {
                self.r[m] = self.r[m + 1];
            }
            self.n -= 1;
            return self.add(lo, hi);
        }
        self.r[self.n] = [lo, hi];
        self.n += 1;
    }

    fn sort(&mut self) {
        // Insertion sort by the lower end (n <= CAP).
        for i in 1..self.n {
            let mut j = i;
            while j > 0 && self.r[j - 1][0] > self.r[j][0] {
                self.r.swap(j - 1, j);
                j -= 1;
            }
        }
    }
}

struct Column<'a, S: Sink> {
    g: &'a Geometry,
    s: &'a Search,
    slab: u32,
    sector: u32,
    blocks: [u16; 3],
    block: [u16; 3],
    bad: BadSet,
    sink: &'a mut S,
}

impl<S: Sink> Column<'_, S> {
    /// Whether the sub-cell's centre and its eight corners all fail (then the whole sub-cell is
    /// taken as bad without subdividing it: conservative).
    fn all_probes_fail(&self, cell: &SubCell) -> bool {
        for i in 0..9 {
            let pick = |r: [f64; 2], bit: usize| {
                if i == 8 {
                    0.5 * r[0] + 0.5 * r[1]
                } else if i & bit != 0 {
                    r[1]
                } else {
                    r[0]
                }
            };
            let (rho, d, z) = (pick(cell.rho, 1), pick(cell.d, 2), pick(cell.z, 4));
            let u = ray(d);
            let p = [rho * u[0], rho * u[1], z];
            if crate::certify::point_passes(self.g, self.s.branch, &self.s.bounds, p) {
                return false;
            }
        }
        true
    }

    /// Decides `cell` (at `level`, `path`), recording its leaves and its bad radial ranges.
    fn visit(&mut self, cell: SubCell, level: u8, path: u64) {
        let (lo, hi) = cell.bounding_box();
        let verdict = certify_box(self.g, self.s.branch, &self.s.bounds, lo, hi);
        match verdict {
            Verdict::Certified(bounds) => self.sink.leaf(Leaf {
                slab: self.slab,
                sector: self.sector,
                blocks: self.blocks,
                block: self.block,
                level,
                path,
                bounds,
            }),
            Verdict::Excluded => self.bad.add(cell.rho[0], cell.rho[1]),
            Verdict::Fails | Verdict::Undecided => {
                if level >= self.s.max_level
                    || (verdict == Verdict::Fails && self.all_probes_fail(&cell))
                {
                    self.bad.add(cell.rho[0], cell.rho[1]);
                    return;
                }
                for i in 0..8 {
                    self.visit(cell.child(i), level + 1, path | ((i as u64) << (3 * level)));
                }
            }
        }
    }
}

/// The blocks of a column of radial extent `rho_max`: per direction (radius, the arc at half
/// `rho_max`, height) its extent over the smallest, rounded, at least 1 (at most 4096 radially).
pub fn blocks_of(layout: &Layout, sector: usize, slab: usize, rho_max: f64) -> [u16; 3] {
    let d = layout.sector_range(sector);
    let z = layout.slab_range(slab);
    let (u, v) = (ray(d[0]), ray(d[1]));
    let (dx, dy) = (u[0] - v[0], u[1] - v[1]);
    let chord = 0.5 * rho_max * sqrt(dx * dx + dy * dy);
    let ext = [rho_max, chord, z[1] - z[0]];
    let small = ext.iter().fold(f64::INFINITY, |a, b| a.min(*b)).max(1e-300);
    ext.map(|e| {
        let n = e / small + 0.5;
        if n >= 4096.0 {
            4096
        } else if n >= 1.0 {
            n as u16
        } else {
            1
        }
    })
}

/// The radial pieces of a column: at most [`PIECES`] intervals [rin, rout], m, largest (by
/// rout^2 - rin^2) first; unused ones are `[inf, -inf]`.
pub type Pieces = [[f64; 2]; PIECES];

/// Certifies column (`slab`, `sector`) out to `search.rho_max`: every block (see [`Leaf`]) is
/// decided by an octree (a certified sub-cell is a leaf; an excluded one, one at the deepest
/// level not decided, or one whose centre and corners all fail is bad); the radii not touched by
/// a bad sub-cell are the certified radial set of the column, of which the [`PIECES`] largest
/// intervals are returned. The leaves go to `sink`, all of them: the caller keeps those that
/// meet the pieces it uses.
pub fn column<S: Sink>(
    g: &Geometry,
    layout: &Layout,
    search: &Search,
    slab: usize,
    sector: usize,
    sink: &mut S,
) -> Pieces {
    let empty = [[f64::INFINITY, f64::NEG_INFINITY]; PIECES];
    let top = search.rho_max;
    if !(top > 0.0 && top.is_finite()) {
        return empty;
    }
    let blocks = blocks_of(layout, sector, slab, top);
    let mut c = Column {
        g,
        s: search,
        slab: slab as u32,
        sector: sector as u32,
        blocks,
        block: [0; 3],
        bad: BadSet {
            n: 0,
            r: [[0.0; 2]; BadSet::CAP],
        },
        sink,
    };
    let cell = SubCell {
        rho: [0.0, top],
        d: layout.sector_range(sector),
        z: layout.slab_range(slab),
    };
    for ir in 0..blocks[0] {
        for id in 0..blocks[1] {
            for iz in 0..blocks[2] {
                c.block = [ir, id, iz];
                c.visit(cell.block(blocks, c.block), 0, 0);
            }
        }
    }
    // The complement of the bad set in [0, top], its largest intervals.
    c.bad.sort();
    let mut out = empty;
    let mut consider = |lo: f64, hi: f64| {
        if hi <= lo {
            return;
        }
        let size = |p: [f64; 2]| {
            if p[1] > p[0] {
                p[1] * p[1] - p[0] * p[0]
            } else {
                -1.0
            }
        };
        let mut cand = [lo, hi];
        for slot in out.iter_mut() {
            if size(cand) > size(*slot) {
                core::mem::swap(slot, &mut cand);
            }
        }
    };
    let mut r = 0.0;
    for k in 0..c.bad.n {
        let [a, b] = c.bad.r[k];
        consider(r, a);
        r = r.max(b);
    }
    consider(r, top);
    out
}

/// A certified table, borrowed: per cell (k, j), slab-major (index (k * sectors + j) * PIECES + q),
/// [`PIECES`] radial pieces [rin_q, rout_q], m; an unused piece has rin > rout (`[inf, -inf]`).
/// The cell holds the points of its slab and sector whose polar radius is in one of its pieces
/// (a negative rin is 0: a polar radius is not negative).
#[derive(Clone, Copy, Debug)]
pub struct Table<'a> {
    /// The layout of the cells.
    pub layout: Layout,
    /// Inner radii, m.
    pub rin: &'a [f64],
    /// Outer radii, m.
    pub rout: &'a [f64],
}

/// The relative margin the queries keep inside each piece's radii.
pub const QUERY_MARGIN: f64 = 1e-12;

impl Table<'_> {
    /// Whether the table's arrays fit its layout.
    pub fn is_valid(&self) -> bool {
        // Checked: a caller's layout may be any sizes (a product that overflows is invalid).
        let Some(n) = (self.layout.slabs)
            .checked_mul(self.layout.sectors)
            .and_then(|n| n.checked_mul(PIECES))
        else {
            return false;
        };
        self.layout.is_valid() && self.rin.len() == n && self.rout.len() == n
    }

    /// The raw pieces of cell (k, j): (rin, rout) each, `[inf, -inf]` where the arrays end.
    #[inline(always)]
    fn raw(&self, k: usize, j: usize) -> [[f64; 2]; PIECES] {
        let i = (k * self.layout.sectors + j) * PIECES;
        let mut out = [[f64::INFINITY, f64::NEG_INFINITY]; PIECES];
        for (q, o) in out.iter_mut().enumerate() {
            if let (Some(a), Some(b)) = (self.rin.get(i + q), self.rout.get(i + q)) {
                *o = [*a, *b];
            }
        }
        out
    }

    /// Whether cell (k, j) holds the horizontal point (x, y) (finite): its polar radius r in a
    /// piece, max(rin, 0) <= r <= rout with the query margin (in squares: r^2 >= rin^2 (1 + m),
    /// r^2 <= rout^2 (1 - m)). The squares are compared where they are exact; elsewhere (r^2
    /// beyond 2^+-900, where it or a piece's square would overflow or lose its digits) point
    /// and radii are first scaled by the same power of two, which changes no comparison.
    #[inline(always)]
    fn holds(&self, k: usize, j: usize, x: f64, y: f64) -> bool {
        const SAFE: [f64; 2] = [
            f64::from_bits(0x07b0_0000_0000_0000),
            f64::from_bits(0x7830_0000_0000_0000),
        ];
        let r2 = x * x + y * y;
        let test = |r2: f64, scale: i32| {
            self.raw(k, j).into_iter().any(|[a, b]| {
                if !(a <= b) {
                    return false;
                }
                let (a, b) = if scale == 0 {
                    (a, b)
                } else {
                    (libm::scalbn(a, scale), libm::scalbn(b, scale))
                };
                let lo = if a > 0.0 {
                    a * a * (1.0 + QUERY_MARGIN)
                } else {
                    0.0
                };
                let hi = if b >= 0.0 {
                    b * b * (1.0 - QUERY_MARGIN)
                } else {
                    -1.0
                };
                r2 >= lo && r2 <= hi
            })
        };
        if (SAFE[0]..=SAFE[1]).contains(&r2) {
            return test(r2, 0);
        }
        let m = x.abs().max(y.abs());
        if m == 0.0 {
            // On the axis: a piece from 0 (the squares of a tiny rin would underflow to 0).
            return self
                .raw(k, j)
                .into_iter()
                .any(|[a, b]| a <= b && a <= 0.0 && b >= 0.0);
        }
        let e = libm::frexp(m).1;
        let (xs, ys) = (libm::scalbn(x, -e), libm::scalbn(y, -e));
        test(xs * xs + ys * ys, -e)
    }

    /// The outer radius of a piece of cell (k, j) that holds the axis, with the query margin
    /// (the largest, if several do).
    fn axis_radius(&self, k: usize, j: usize) -> Option<f64> {
        let mut best: Option<f64> = None;
        for [a, b] in self.raw(k, j) {
            if a <= b && a <= 0.0 && b >= 0.0 {
                let r = b * sqrt(1.0 - QUERY_MARGIN);
                best = Some(best.map_or(r, |x: f64| x.max(r)));
            }
        }
        best
    }

    /// Whether `p` (base frame, m) is inside the envelope. False for non-finite input. Exact at
    /// any scale: the radii are compared without overflow or underflow.
    #[inline(always)]
    pub fn contains(&self, p: Vec3) -> bool {
        let Some(k) = self.layout.slab(p[2]) else {
            return false;
        };
        if !(p[0].is_finite() && p[1].is_finite()) {
            return false;
        }
        let j = self.layout.sector(p[0], p[1]);
        self.holds(k, j, p[0], p[1])
    }

    /// The largest radius r such that the disc of radius r about the axis at height `z` is in
    /// the envelope (0 where the axis is not; `None` outside the slabs).
    pub fn radius(&self, z: f64) -> Option<f64> {
        let k = self.layout.slab(z)?;
        Some(self.slab_radius(k))
    }

    /// [`Self::radius`] for slab `k`.
    pub fn slab_radius(&self, k: usize) -> f64 {
        let mut r = f64::INFINITY;
        for j in 0..self.layout.sectors {
            match self.axis_radius(k, j) {
                Some(b) => r = r.min(b),
                None => return 0.0,
            }
        }
        r
    }

    /// The largest finite outer radius of the table (0 if none), m.
    fn largest_radius(&self) -> f64 {
        self.rin
            .iter()
            .zip(self.rout)
            .filter(|(a, b)| a <= b)
            .fold(0.0f64, |m, (_, b)| m.max(*b))
    }

    /// The last point of the straight move from `p0` to `p1` (base frame, m) up to which every
    /// point is in the envelope: `p1` itself if the whole move is, `None` if `p0` is not in it
    /// (or an end is not finite).
    ///
    /// The move is walked cell by cell: in each cell the polar radius along the move,
    /// |q0 + s dq| (q the horizontal part, s in [0, 1]), is intersected exactly with the circles
    /// of the piece the move is in, from the move's distance d to the axis and its closest
    /// approach s_c: the circle of radius R is crossed at s_c +- sqrt(R^2 - d^2) / |dq|. The cell
    /// ends where the move crosses a slab plane, one of the sector's edge rays, or the axis. The
    /// point returned is backed off toward `p0` (by about 1e-10 of the distances involved at
    /// most) until `contains` holds for it.
    ///
    /// Exact at any scale: the walk runs on the move and the table scaled by one power of two
    /// (so no square overflows or underflows), distances to the axis are taken without squares,
    /// a move far longer than the table is first cut where it leaves the table's bounding box,
    /// and events are merged only within a rounding-sized distance of each other (1e-12 of the
    /// coordinates' size).
    pub fn clip(&self, p0: Vec3, p1: Vec3) -> Option<Vec3> {
        if !self.contains(p0) || !(p1.iter().all(|v| v.is_finite())) {
            return None;
        }
        let lay0 = self.layout;
        let k0 = lay0.slab(p0[2])?;
        let top = lay0.z0 + lay0.dz * lay0.slabs as f64;
        let inf_norm = |v: Vec3| v[0].abs().max(v[1].abs()).max(v[2].abs());
        // A move far longer than the table: cut at its bounding box (every point beyond is out).
        let mut p1 = p1;
        let near_size = inf_norm(p0).max(lay0.z0.abs()).max(top.abs()).max(lay0.dz);
        let half = [0, 1, 2].map(|i| 0.5 * p1[i] - 0.5 * p0[i]);
        if inf_norm(half) > 0.5 * libm::scalbn(near_size, 20) {
            let rmax = self.largest_radius();
            let lo = [-rmax, -rmax, lay0.z0];
            let hi = [rmax, rmax, top];
            // Liang-Barsky on s in [0, 1], with dp = p1 - p0 (exact where the ends are
            // subnormal, which half is not: 0.5 p rounds away a subnormal's last bit).
            let dp = [0, 1, 2].map(|i| p1[i] - p0[i]);
            let mut s_out = 1.0f64;
            for i in 0..3 {
                let d = dp[i];
                if !d.is_finite() {
                    // p1 - p0 overflows: the same with half (exact at that size) and s / 2.
                    let t = if half[i] > 0.0 {
                        (0.5 * hi[i] - 0.5 * p0[i]) / half[i]
                    } else {
                        (0.5 * lo[i] - 0.5 * p0[i]) / half[i]
                    };
                    s_out = s_out.min(t);
                } else if d > 0.0 {
                    s_out = s_out.min((hi[i] - p0[i]) / d);
                } else if d < 0.0 {
                    s_out = s_out.min((lo[i] - p0[i]) / d);
                }
            }
            let s_out = s_out.max(0.0);
            if s_out < 1.0 {
                p1 = [0, 1, 2].map(|i| {
                    if dp[i].is_finite() {
                        p0[i] + s_out * dp[i]
                    } else {
                        p0[i] + (2.0 * s_out) * half[i]
                    }
                });
                if !p1.iter().all(|v| v.is_finite()) {
                    return Some(p0);
                }
            }
        }
        // One power of two for every length: the move's size (its ends). The layout is not
        // scaled (its heights could overflow where the move is 2^1000 times smaller): the slab
        // planes are taken relative to the start before scaling (below).
        let e = if inf_norm(p0).max(inf_norm(p1)) > 0.0 {
            libm::frexp(inf_norm(p0).max(inf_norm(p1))).1
        } else {
            0
        };
        let sc = |v: f64| libm::scalbn(v, -e);
        let unsc = |v: Vec3| v.map(|x| libm::scalbn(x, e));
        let lay = lay0;
        let (a0, a1) = (p0.map(sc), p1.map(sc));
        let dp = [a1[0] - a0[0], a1[1] - a0[1], a1[2] - a0[2]];
        let at = |s: f64| [a0[0] + s * dp[0], a0[1] + s * dp[1], a0[2] + s * dp[2]];
        let hyp = |x: f64, y: f64| libm::hypot(x, y);
        let dq = hyp(dp[0], dp[1]);
        let length = inf_norm(dp);
        if length == 0.0 {
            // A move too short for its length to be represented: p1 only if it is inside.
            return Some(if self.contains(p1) { p1 } else { p0 });
        }
        let back = |s: f64| self.back_off(at, unsc, p0, s, inf_norm(a0), length);
        // The horizontal line: unit direction, distance to the axis, closest approach.
        let (ux, uy) = if dq > 0.0 {
            (dp[0] / dq, dp[1] / dq)
        } else {
            (0.0, 0.0)
        };
        let dist = (a0[0] * uy - a0[1] * ux).abs();
        let s_c = if dq > 0.0 {
            -(a0[0] * ux + a0[1] * uy) / dq
        } else {
            0.0
        };
        // Events closer than this (in s) are one event: 1e-12 of the coordinates' size, taken
        // apart for the horizontal events (rays, axis, circles) and the slab planes, whose
        // roundings are those of different coordinates.
        let hmax = |v: Vec3| v[0].abs().max(v[1].abs());
        let dh = hmax(dp);
        let eps_h = |s: f64| {
            if dh > 0.0 {
                1e-12 * (hmax(a0) + hmax(at(s))) / dh
            } else {
                0.0
            }
        };
        let eps_z = |s: f64| {
            if dp[2] != 0.0 {
                1e-12 * (a0[2].abs() + at(s)[2].abs()) / dp[2].abs()
            } else {
                0.0
            }
        };
        // Within this distance of the axis a move is taken as passing through it.
        let near = 1e-9 * (hyp(a0[0], a0[1]) + dq);
        // The walk's piece (radii scaled, with the margin: rin (1 + m), rout (1 - m), a little
        // inside `contains`'s) holding radius r in cell (k, j).
        let piece = |k: usize, j: usize, r: f64| -> Option<[f64; 2]> {
            self.raw(k, j).into_iter().find_map(|[a, b]| {
                if !(a <= b) || b < 0.0 {
                    return None;
                }
                let lo = if a > 0.0 {
                    sc(a) * (1.0 + QUERY_MARGIN)
                } else {
                    0.0
                };
                let hi = sc(b) * (1.0 - QUERY_MARGIN);
                (r >= lo && r <= hi).then_some([lo, hi])
            })
        };
        // sqrt(R^2 - d^2) without overflow or underflow.
        let half_chord = |r: f64, d: f64| {
            let m = r.max(d);
            if !(m > 0.0) || !m.is_finite() {
                return if m.is_infinite() { f64::INFINITY } else { 0.0 };
            }
            let x = libm::frexp(m).1;
            let (rs, ds) = (libm::scalbn(r, -x), libm::scalbn(d, -x));
            libm::scalbn(sqrt(((rs - ds) * (rs + ds)).max(0.0)), x)
        };
        // Whether the disc of radius 2 near about the axis is in slab k (every sector holds it):
        // then a move may pass the axis there.
        let axis_disc = |k: usize| {
            (0..lay.sectors).all(|j| {
                self.raw(k, j).into_iter().any(|[a, b]| {
                    a <= b && a <= 0.0 && b >= 0.0 && sc(b) * (1.0 - QUERY_MARGIN) >= 2.0 * near
                })
            })
        };
        let mut s = 0.0;
        let mut k = k0;
        let r_start = hyp(a0[0], a0[1]);
        let mut j = if r_start <= near && dq > 0.0 {
            if !axis_disc(k) {
                return Some(p0);
            }
            lay.sector(dp[0], dp[1])
        } else {
            lay.sector(a0[0], a0[1])
        };
        let mut guard = 4 * (lay.slabs + lay.sectors) + 16;
        loop {
            guard -= 1;
            if guard == 0 {
                return Some(back(s));
            }
            let eps = eps_h(s);
            // Where the move leaves the cell's slab, sector, or passes the axis.
            // The plane's height above the start, unscaled (within the slab's height, so
            // finite), then scaled: the same bits as the scaled difference where nothing
            // overflows or underflows, and no overflow of the plane itself.
            let [za, zb] = lay.slab_range(k);
            let s_z = if dp[2] > 0.0 {
                sc(zb - p0[2]) / dp[2]
            } else if dp[2] < 0.0 {
                sc(za - p0[2]) / dp[2]
            } else {
                f64::INFINITY
            };
            let [da, db] = lay.sector_range(j);
            let mut s_ray = f64::INFINITY;
            let mut next_j = j;
            for (d, step) in [(da, -1i64), (db, 1i64)] {
                let u = ray(d);
                // cross(u, q(s)) = 0, with q(s) on the ray's side (u . q > 0). Only a ray the
                // move crosses outward (cross(u, dq) < 0 at the lower edge, > 0 at the upper)
                // ends the cell; a crossing within rounding of s, even just behind it (a start
                // on the edge ray), ends it at once.
                let c_0 = u[0] * a0[1] - u[1] * a0[0];
                let c_1 = u[0] * dp[1] - u[1] * dp[0];
                let outward = if step < 0 { c_1 < 0.0 } else { c_1 > 0.0 };
                if outward {
                    let t = -c_0 / c_1;
                    let q = at(t);
                    // A crossing within `near` of the axis is part of the axis's passage.
                    if t >= s - eps
                        && t.max(s) < s_ray
                        && u[0] * q[0] + u[1] * q[1] > 0.0
                        && hyp(q[0], q[1]) > near
                    {
                        s_ray = t.max(s);
                        next_j = (j as i64 + step).rem_euclid(lay.sectors as i64) as usize;
                    }
                }
            }
            let mut axis = false;
            // The passage by the axis: one event, where the move leaves the disc of radius
            // `near` about it, into the sector of that point.
            if dq > 0.0 && dist <= near {
                let s_ax = s_c + half_chord(near, dist) / dq;
                if s_ax > s + eps && s_ax <= s_ray + eps {
                    s_ray = s_ax;
                    let q = at(s_ax);
                    next_j = lay.sector(q[0], q[1]);
                    axis = true;
                }
            }
            // A slab plane already behind (p0 a rounding outside its slab) is crossed now.
            let s_end = s_z.max(s).min(s_ray).min(1.0);
            // Inside the piece on [s, s_end]: rin <= |q(s)| <= rout.
            let q = at(s);
            let r = hyp(q[0], q[1]);
            let Some([rin, rout]) = piece(k, j, r).or_else(|| {
                // At the axis itself the sector is the move's: any piece with rin = 0.
                if r <= 2.0 * near {
                    piece(k, j, 0.0)
                } else {
                    None
                }
            }) else {
                return Some(back(s));
            };
            let mut exit = f64::INFINITY;
            if dq > 0.0 {
                // Outer circle: the later crossing.
                if dist <= rout {
                    let root = s_c + half_chord(rout, dist) / dq;
                    if root < s_end {
                        exit = root.max(s);
                    }
                } else {
                    exit = s;
                }
                if rin > 0.0 && dist < rin {
                    // Inner circle: the earlier crossing, if the move is still before it.
                    let root = s_c - half_chord(rin, dist) / dq;
                    if root >= s - eps && root < s_end {
                        exit = exit.min(root.max(s));
                    }
                }
            }
            if exit < f64::INFINITY {
                return Some(back(exit));
            }
            if s_end >= 1.0 {
                // An exit just before s = 1 can round to it: p1 only if it is in the envelope.
                return Some(if self.contains(p1) { p1 } else { back(1.0) });
            }
            // Into the next cell, if the boundary point is in it.
            let mut nk = k;
            let mut nj = j;
            // A plane just after s_end (within eps_z, merged with a ray or the axis there) is
            // crossed only if the point at s_end has left the slab: where the coordinates are
            // a million times the slab's height, eps_z spans a millionth of the slab, more than
            // the point's rounding, and a move ending that close to the plane was cut.
            if s_z <= s_end
                || s_z <= s_end + eps_z(s_end) && lay.slab(unsc(at(s_end))[2]) != Some(k)
            {
                let step = if dp[2] > 0.0 { 1 } else { -1 };
                let kk = k as i64 + step;
                if kk < 0 || kk >= lay.slabs as i64 {
                    return Some(back(s_end));
                }
                nk = kk as usize;
            }
            if s_ray <= s_end + eps {
                nj = next_j;
                if axis && !axis_disc(nk) {
                    // Not through the axis here: the move ends where it enters the disc.
                    let s_in = s_c - half_chord(near, dist) / dq;
                    return Some(back(s_in.max(s)));
                }
            }
            let q = at(s_end);
            let r = hyp(q[0], q[1]);
            if piece(nk, nj, r).is_none() && !(axis && r <= 2.0 * near) {
                return Some(back(s_end));
            }
            s = s_end;
            k = nk;
            j = nj;
        }
    }

    /// The point at `s` along the (scaled) move `at`, moved back toward the start until
    /// `contains` holds for it unscaled (`unsc`); steps from 1e-12 of the coordinates' size
    /// (`start`, the start's, and the point's), doubling. Returned unscaled; `p0` itself when the
    /// way back reaches the start.
    fn back_off(
        &self,
        at: impl Fn(f64) -> Vec3,
        unsc: impl Fn(Vec3) -> Vec3,
        p0: Vec3,
        s: f64,
        start: f64,
        length: f64,
    ) -> Vec3 {
        let q = at(s);
        let size = start + q[0].abs().max(q[1].abs()).max(q[2].abs());
        let step = 1e-12 * size / length;
        let mut t = s;
        for i in 0..60 {
            if !(t > 0.0) {
                break;
            }
            let q = unsc(at(t));
            if self.contains(q) {
                return q;
            }
            t = (s - step * (1u64 << i) as f64).max(0.0);
        }
        p0
    }
}
