//! The certified envelope against the scalar kinematics: every point a small certified table
//! contains is reachable, with singularity measure and condition number within the bounds (by
//! ik::chain and Jacobians, not the interval code); clip's points are inside and the move leaves
//! just after; the diamond angle and its rays agree.

use clavel_core::certify::{certify_box, Bounds, Verdict};
use clavel_core::envelope::{column, diamond, ray, Discard, Layout, Search, Table, PIECES};
use clavel_core::{ik, Branch, Geometry, Jacobians};

fn rng(seed: &mut u64) -> f64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

fn promise(g: &Geometry, p: [f64; 3], b: &Bounds) -> bool {
    let Ok(chain) = ik::chain(g, p, Branch::OUT) else {
        return false;
    };
    let j = Jacobians::of(g, &chain);
    j.platform_to_joint_condition() <= b.condition_max && j.singularity_measure() >= b.measure_min
}

#[test]
fn contained_points_keep_the_promise_and_clip_stops_at_the_edge() {
    let g = Geometry::with_default_legs(0.2, 0.05, 0.3, 0.8).unwrap();
    let bounds = Bounds {
        condition_max: 5.0,
        measure_min: 0.05,
    };
    // A band of the workspace, coarsely: the test runs unoptimised too.
    let layout = Layout {
        z0: -0.85,
        dz: 0.025,
        slabs: 6,
        sectors: 8,
    };
    let search = Search {
        branch: Branch::OUT,
        bounds,
        rho_max: 0.7,
        max_level: 2,
    };
    let n = layout.slabs * layout.sectors * PIECES;
    let (mut rin, mut rout) = (vec![f64::INFINITY; n], vec![f64::NEG_INFINITY; n]);
    let mut sink = Discard(0);
    for k in 0..layout.slabs {
        for j in 0..layout.sectors {
            let p = column(&g, &layout, &search, k, j, &mut sink);
            for (q, piece) in p.iter().enumerate() {
                rin[(k * layout.sectors + j) * PIECES + q] = piece[0];
                rout[(k * layout.sectors + j) * PIECES + q] = piece[1];
            }
        }
    }
    assert!(sink.0 > 100);
    let table = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    assert!(table.is_valid());
    let mut seed = 42u64;
    let mut inside = vec![];
    for _ in 0..200_000 {
        let p = [
            1.4 * rng(&mut seed) - 0.7,
            1.4 * rng(&mut seed) - 0.7,
            -0.85 + 0.15 * rng(&mut seed),
        ];
        if table.contains(p) {
            assert!(promise(&g, p, &bounds), "{p:?} contained but not certified");
            inside.push(p);
        }
    }
    assert!(inside.len() > 5_000, "{}", inside.len());
    for (i, p0) in inside.iter().enumerate().take(5_000) {
        let p1 = inside[(i * 7919 + 3) % inside.len()];
        let p1 = [p1[0] * 1.6, p1[1] * 1.6, p1[2] + 0.05];
        let q = table.clip(*p0, p1).expect("p0 is inside");
        assert!(table.contains(q));
        let d = [p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if q != p1 {
            let beyond = [0, 1, 2].map(|k| q[k] + 1e-6 * d[k] / len);
            assert!(
                !table.contains(beyond),
                "{p0:?} -> {p1:?}: {q:?} is not the edge"
            );
        }
    }
    assert!(table.clip([0.0, 0.0, 5.0], [0.0, 0.0, -0.7]).is_none());
}

#[test]
fn the_diamond_angle_and_its_rays_agree() {
    let mut seed = 7u64;
    for _ in 0..10_000 {
        let d = 4.0 * rng(&mut seed);
        let u = ray(d);
        assert!((u[0].hypot(u[1]) - 1.0).abs() < 1e-15);
        assert!((diamond(3.0 * u[0], 3.0 * u[1]) - d).abs() < 1e-12, "{d}");
    }
    assert_eq!(diamond(1.0, 0.0), 0.0);
    assert_eq!(diamond(0.0, 1.0), 1.0);
    assert_eq!(diamond(-1.0, 0.0), 2.0);
    assert_eq!(diamond(0.0, -1.0), 3.0);
}

#[test]
fn a_box_around_a_singular_pose_is_never_certified() {
    // The long-arm robot's direct singularity on the axis at z = -0.32 m.
    let g = Geometry::with_default_legs(0.15, 0.04, 0.4, 0.35).unwrap();
    let bounds = Bounds {
        condition_max: 1e12,
        measure_min: 0.05,
    };
    for h in [1e-9, 1e-6, 1e-3, 1e-2] {
        let v = certify_box(
            &g,
            Branch::OUT,
            &bounds,
            [-h, -h, -0.32 - h],
            [h, h, -0.32 + h],
        );
        assert!(!matches!(v, Verdict::Certified(_)), "{h}: {v:?}");
    }
}

/// A move whose exit from the last slab rounds to s = 1 ends at a contained point, never at an
/// end just outside (found by fuzzing: p1.z = -1e-17 below a table starting at z = 0, and a
/// table of tiny cells).
#[test]
fn clip_never_returns_an_end_outside() {
    let cells = |layout: Layout| vec![0.0; layout.slabs * layout.sectors * PIECES];
    let layout = Layout {
        z0: 0.0,
        dz: 0.25,
        slabs: 4,
        sectors: 8,
    };
    let rin = cells(layout);
    let rout = vec![0.5; rin.len()];
    let t = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    let (p0, p1) = ([0.0, 0.0, 0.5], [0.0, 0.0, -1e-17]);
    assert!(t.contains(p0) && !t.contains(p1));
    let q = t.clip(p0, p1).unwrap();
    assert!(t.contains(q), "{q:?}");
    assert!(q[2] >= 0.0 && q[2] < 1e-9);
    let layout = Layout {
        z0: 1.49e-314,
        dz: 2.52e-29,
        slabs: 4,
        sectors: 24,
    };
    let rin = cells(layout);
    let rout = vec![0.01; rin.len()];
    let t = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    let p0 = [6.2e-7, 8.3e-8, 2.52e-29];
    if t.contains(p0) {
        let q = t.clip(p0, [0.0; 3]).unwrap();
        assert!(t.contains(q), "{q:?}");
    }
}

/// A layout whose cell count overflows is invalid, not a panic or a wrapped product (found by
/// fuzzing).
#[test]
fn a_layout_that_overflows_is_invalid() {
    let layout = Layout {
        z0: 0.0,
        dz: 1.0,
        slabs: usize::MAX / 2 + 1,
        sectors: 4,
    };
    let t = Table {
        layout,
        rin: &[],
        rout: &[],
    };
    assert!(!t.is_valid());
}

/// A move whose squared length underflows ends inside (found by fuzzing).
#[test]
fn clip_of_a_move_too_short_to_measure_ends_inside() {
    let layout = Layout {
        z0: -0.109,
        dz: 0.319,
        slabs: 1,
        sectors: 4,
    };
    let inf = f64::INFINITY;
    let rin = [0.0, 0.166, 0.0, inf, inf, 0.494, 0.148, inf];
    let rout = [0.0215, 0.413, 1.7e-8, -inf, -inf, 0.741, 0.395, -inf];
    let t = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    let p0 = [0.0, 0.0, 0.0];
    let q = t.clip(p0, [-6.83e-229, 2.6e-260, 2.6e-260]).unwrap();
    assert!(t.contains(q), "{q:?}");
}

/// A start a rounding below slab 0 (contained: (z - z0) / dz rounds to -0.0) moving down: the
/// slab's bottom is already behind, so the move ends at once, on the segment (it returned a point
/// 15000 moves before p0; found by fuzzing).
#[test]
fn clip_from_a_rounding_below_the_first_slab_stays_on_the_move() {
    let layout = Layout {
        z0: 1.3275425e-317,
        dz: 9.016098337321431e194,
        slabs: 4,
        sectors: 24,
    };
    let n = layout.slabs * layout.sectors * PIECES;
    let (mut rin, mut rout) = (vec![f64::INFINITY; n], vec![f64::NEG_INFINITY; n]);
    for c in 0..n / PIECES {
        rin[c * PIECES] = 0.0;
        rout[c * PIECES] = 0.4137647058823529;
    }
    let t = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    let p0 = [2.77592684067339e-309, -1.2343934211319874e-59, 8.84e-322];
    let p1 = [0.0, 0.0, 0.0];
    assert!(t.contains(p0));
    let q = t.clip(p0, p1).unwrap();
    assert!(t.contains(q), "{q:?}");
    for k in 0..3 {
        let (lo, hi) = (p0[k].min(p1[k]), p0[k].max(p1[k]));
        assert!(q[k] >= lo && q[k] <= hi, "{q:?} is not on the move");
    }
}
