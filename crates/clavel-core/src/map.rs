//! Streamed maps: the full analysis ([`crate::batch::analyse`]) at every node of a regular grid,
//! reduced as it goes into a [`Summary`] of fixed size (counts per status and class, the
//! reachable volume and bounding box, extrema, a histogram of the condition number), so a map of
//! any number of nodes runs in constant memory. Summaries of disjoint node ranges merge exactly
//! (integer counts, min and max), so a parallel map gives the same summary as a serial one.

use crate::batch::{self, Analysis, CHUNK};
use crate::geometry::Geometry;
use crate::ik::Branch;
use crate::math::Vec3;
use crate::singularity::MEASURE_MIN;

/// A regular grid: node (i, j, k) is `origin + (i step_x, j step_y, k step_z)`, x fastest.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// The first node, m.
    pub origin: Vec3,
    /// The spacing along x, y, z, m (may be 0 along an axis of one node).
    pub step: Vec3,
    /// Nodes along x, y, z.
    pub shape: [usize; 3],
}

impl Grid {
    /// The number of nodes.
    pub fn len(&self) -> usize {
        self.shape[0] * self.shape[1] * self.shape[2]
    }
    /// Whether the grid has no node.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The position of node number `k` (x fastest).
    #[inline(always)]
    pub fn node(&self, k: usize) -> Vec3 {
        let i = k % self.shape[0];
        let j = (k / self.shape[0]) % self.shape[1];
        let l = k / (self.shape[0] * self.shape[1]);
        [
            self.origin[0] + self.step[0] * i as f64,
            self.origin[1] + self.step[1] * j as f64,
            self.origin[2] + self.step[2] * l as f64,
        ]
    }
}

/// Histogram bins of the condition number per decade, from 1 to 10^CONDITION_DECADES.
pub const CONDITION_BINS_PER_DECADE: usize = 10;
/// Decades the histogram spans; larger (and infinite) condition numbers go to the last bin.
pub const CONDITION_DECADES: usize = 6;
/// Bins of the histogram: one per tenth of a decade, and one for everything beyond.
pub const CONDITION_BINS: usize = CONDITION_BINS_PER_DECADE * CONDITION_DECADES + 1;

/// 10^(k/10) for k = 0..9, correctly rounded: a bin edge is a power of ten times one of these,
/// so binning needs no logarithm.
const TENTHS: [f64; CONDITION_BINS_PER_DECADE] = [
    1.0,
    1.2589254117941673,
    1.5848931924611134,
    1.9952623149688795,
    2.51188643150958,
    3.1622776601683795,
    3.9810717055349727,
    5.011872336272723,
    6.3095734448019325,
    7.943282347242815,
];

/// The histogram bin of a condition number (>= 1): floor(10 log10(c)), capped.
#[inline]
pub fn condition_bin(c: f64) -> usize {
    let mut decade = 0;
    let mut base = 1.0;
    while decade < CONDITION_DECADES && c >= base * 10.0 {
        decade += 1;
        base *= 10.0;
    }
    if decade == CONDITION_DECADES {
        return CONDITION_BINS - 1;
    }
    let mut tenth = 0;
    while tenth + 1 < CONDITION_BINS_PER_DECADE && c >= base * TENTHS[tenth + 1] {
        tenth += 1;
    }
    decade * CONDITION_BINS_PER_DECADE + tenth
}

/// What a map reduces to. Counts are exact integers; extrema are over reachable nodes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// Nodes evaluated.
    pub count: u64,
    /// Nodes reachable on the branch (status 0).
    pub reachable: u64,
    /// Nodes per status byte (index = status).
    pub by_status: [u64; 256],
    /// Reachable nodes per class, indexed by [`crate::Kind`] as u8.
    pub by_kind: [u64; 4],
    /// Reachable nodes whose condition number is at most the map's bound ("usable").
    pub usable: u64,
    /// Bounding box of the reachable nodes, m (min is +inf and max -inf while empty).
    pub reachable_min: Vec3,
    /// See `reachable_min`.
    pub reachable_max: Vec3,
    /// Bounding box of the usable nodes, m.
    pub usable_min: Vec3,
    /// See `usable_min`.
    pub usable_max: Vec3,
    /// Extrema of det J_p over reachable nodes.
    pub det_direct_range: [f64; 2],
    /// Extrema of det J_theta (m^3).
    pub det_inverse_range: [f64; 2],
    /// Extrema of the condition number of J = J_theta^-1 J_p.
    pub condition_range: [f64; 2],
    /// Extrema of the smallest leg measure |sin theta2 sin theta3|.
    pub leg_measure_range: [f64; 2],
    /// Extrema of the singularity measure ([`crate::singularity::measure`]).
    pub measure_range: [f64; 2],
    /// Reachable nodes near a singularity: singularity measure below
    /// [`crate::singularity::MEASURE_MIN`] (the singular nodes included).
    pub near_singular: u64,
    /// Histogram of the condition number (see [`condition_bin`]).
    pub condition_histogram: [u64; CONDITION_BINS],
}

impl Default for Summary {
    fn default() -> Self {
        Summary::new()
    }
}

const EMPTY_RANGE: [f64; 2] = [f64::INFINITY, f64::NEG_INFINITY];

impl Summary {
    /// The summary of no node.
    pub const fn new() -> Summary {
        Summary {
            count: 0,
            reachable: 0,
            by_status: [0; 256],
            by_kind: [0; 4],
            usable: 0,
            reachable_min: [f64::INFINITY; 3],
            reachable_max: [f64::NEG_INFINITY; 3],
            usable_min: [f64::INFINITY; 3],
            usable_max: [f64::NEG_INFINITY; 3],
            det_direct_range: EMPTY_RANGE,
            det_inverse_range: EMPTY_RANGE,
            condition_range: EMPTY_RANGE,
            leg_measure_range: EMPTY_RANGE,
            measure_range: EMPTY_RANGE,
            near_singular: 0,
            condition_histogram: [0; CONDITION_BINS],
        }
    }

    /// Adds the summary of a disjoint set of nodes.
    pub fn merge(&mut self, other: &Summary) {
        self.count += other.count;
        self.reachable += other.reachable;
        self.usable += other.usable;
        self.near_singular += other.near_singular;
        for (a, b) in self.by_status.iter_mut().zip(other.by_status.iter()) {
            *a += b;
        }
        for (a, b) in self.by_kind.iter_mut().zip(other.by_kind) {
            *a += b;
        }
        for (a, b) in self
            .condition_histogram
            .iter_mut()
            .zip(other.condition_histogram)
        {
            *a += b;
        }
        // Boxes merge bound by bound, so an empty part's (inf, -inf) changes nothing.
        merge_box(
            &mut self.reachable_min,
            &mut self.reachable_max,
            &other.reachable_min,
            &other.reachable_max,
        );
        merge_box(
            &mut self.usable_min,
            &mut self.usable_max,
            &other.usable_min,
            &other.usable_max,
        );
        for (a, b) in [
            (&mut self.det_direct_range, other.det_direct_range),
            (&mut self.det_inverse_range, other.det_inverse_range),
            (&mut self.condition_range, other.condition_range),
            (&mut self.leg_measure_range, other.leg_measure_range),
            (&mut self.measure_range, other.measure_range),
        ] {
            a[0] = a[0].min(b[0]);
            a[1] = a[1].max(b[1]);
        }
    }
}

fn widen(range: &mut [f64; 2], x: f64) {
    range[0] = range[0].min(x);
    range[1] = range[1].max(x);
}

fn merge_box(min: &mut Vec3, max: &mut Vec3, other_min: &Vec3, other_max: &Vec3) {
    for k in 0..3 {
        min[k] = min[k].min(other_min[k]);
        max[k] = max[k].max(other_max[k]);
    }
}

fn grow_box(min: &mut Vec3, max: &mut Vec3, q: Vec3) {
    for ((lo, hi), x) in min.iter_mut().zip(max.iter_mut()).zip(q) {
        *lo = lo.min(x);
        *hi = hi.max(x);
    }
}

/// What a map evaluates at each node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapSettings {
    /// The branch of the inverse kinematics.
    pub branch: Branch,
    /// The classification tolerance ([`crate::DEFAULT_TOLERANCE`] is the usual choice).
    pub tol: f64,
    /// The bound on the condition number of J = J_theta^-1 J_p that makes a node usable.
    pub condition_max: f64,
}

/// Evaluates nodes `first .. first + count` of `grid` and adds them to `out`.
// Always inlined, so that a caller compiled for a wider instruction set widens it.
#[inline(always)]
pub fn summarise(
    g: &Geometry,
    settings: &MapSettings,
    grid: &Grid,
    first: usize,
    count: usize,
    out: &mut Summary,
) {
    let MapSettings {
        branch,
        tol,
        condition_max,
    } = *settings;
    let end = (first + count).min(grid.len());
    let mut start = first;
    while start < end {
        let m = CHUNK.min(end - start);
        let mut p = [0.0; 3 * CHUNK];
        for i in 0..m {
            let q = grid.node(start + i);
            p[3 * i..3 * i + 3].copy_from_slice(&q);
        }
        let (mut t1, mut t2, mut t3) = ([0.0; 3 * CHUNK], [0.0; 3 * CHUNK], [0.0; 3 * CHUNK]);
        let (mut dp, mut dt, mut cond, mut lm, mut mu) = (
            [0.0; CHUNK],
            [0.0; CHUNK],
            [0.0; CHUNK],
            [0.0; CHUNK],
            [0.0; CHUNK],
        );
        let (mut kind, mut status) = ([0u8; CHUNK], [0u8; CHUNK]);
        batch::analyse(
            g,
            branch,
            tol,
            &p[..3 * m],
            Analysis {
                theta: [&mut t1[..3 * m], &mut t2[..3 * m], &mut t3[..3 * m]],
                det_direct: &mut dp[..m],
                det_inverse: &mut dt[..m],
                condition: &mut cond[..m],
                leg_measure_min: &mut lm[..m],
                measure: &mut mu[..m],
                kind: &mut kind[..m],
                status: &mut status[..m],
            },
        );
        out.count += m as u64;
        for i in 0..m {
            out.by_status[status[i] as usize] += 1;
            if status[i] != 0 {
                continue;
            }
            let q = [p[3 * i], p[3 * i + 1], p[3 * i + 2]];
            out.reachable += 1;
            out.by_kind[kind[i] as usize & 3] += 1;
            grow_box(&mut out.reachable_min, &mut out.reachable_max, q);
            widen(&mut out.det_direct_range, dp[i]);
            widen(&mut out.det_inverse_range, dt[i]);
            widen(&mut out.condition_range, cond[i]);
            widen(&mut out.leg_measure_range, lm[i]);
            widen(&mut out.measure_range, mu[i]);
            out.near_singular += u64::from(mu[i] < MEASURE_MIN);
            out.condition_histogram[condition_bin(cond[i])] += 1;
            if cond[i] <= condition_max {
                out.usable += 1;
                grow_box(&mut out.usable_min, &mut out.usable_max, q);
            }
        }
        start += m;
    }
}
