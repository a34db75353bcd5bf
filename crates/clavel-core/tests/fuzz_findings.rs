//! Regression tests of the fuzzer's findings 6, 7, 9 to 15, 18 and 19 (docs/FUZZING.md), each an
//! input the fuzz targets found (or its distilled form) that failed before its fix.

use clavel_core::envelope::{Layout, Table, PIECES};
use clavel_core::{Geometry, Jacobians, Reason};

/// Finding 7: the velocity and force maps met inf - inf in their sums (a finite answer, 0 here,
/// came out NaN). The input is scaled by a power of two first: the answer is the scaled
/// problem's, exactly.
#[test]
fn velocity_map_of_huge_finite_input_is_finite() {
    // J = J_theta^-1 J_p has row 0 = (0.6, 0.8, 0) / 0.05 = (12, 16, 0).
    let j = Jacobians::from_parts(
        [[0.6, 0.8, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [0.05, 1.0, 1.0],
        [1.0; 3],
    );
    let v = [1e308, -0.75e308, 0.0];
    let w = j.joint_rates(v).expect("a finite answer");
    assert!(w.iter().all(|x| x.is_finite()), "{w:?}");
    // Row 0: 12e308 - 12e308, within the rounding of the scaled products.
    assert!(w[0].abs() <= 32.0 * f64::EPSILON * 1e308, "{w:?}");
    assert_eq!(w[1], -0.75e308);
    assert_eq!(w[2], 0.0);
    // Bit for bit the unscaled answer where nothing overflows (scaling by 2^k is exact).
    let small = v.map(|x| x * 2f64.powi(-1000));
    let ws = j.joint_rates(small).unwrap();
    for k in 0..3 {
        assert_eq!(ws[k], w[k] * 2f64.powi(-1000));
    }
    // The other maps on inputs of the same size: their answers are within the range, so finite.
    let f = j
        .joint_torques([1e308, 1e308, 1e308])
        .expect("finite torques");
    assert!(f.iter().all(|x| x.is_finite()), "{f:?}");
    let t = j
        .platform_velocity([1e308, -1e308, 1e308])
        .expect("finite velocity");
    assert!(t.iter().all(|x| x.is_finite()), "{t:?}");
}

/// Finding 7: an answer beyond the f64 range is an error, never NaN or inf as a success (before:
/// inf * 0 in J_p^T f gave NaN).
#[test]
fn velocity_and_force_maps_refuse_answers_that_overflow() {
    let j = Jacobians::from_parts(
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [1e-15, 1.0, 1.0],
        [1.0; 3],
    );
    let singular = |r: Result<[f64; 3], clavel_core::PoseError>| {
        assert_eq!(r.unwrap_err().reason, Reason::SingularJacobian);
    };
    singular(j.platform_force([1e300, 1.0, 1.0]));
    singular(j.joint_rates([1e300, 1.0, 1.0]));
    let k = Jacobians::from_parts(
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        [1e300, 1.0, 1.0],
        [1.0; 3],
    );
    singular(k.platform_velocity([1e300, 1.0, 1.0]));
    singular(k.joint_torques([1e300, 1.0, 1.0]));
    // A non-finite input is named as such.
    for r in [
        j.joint_rates([f64::NAN, 0.0, 0.0]),
        j.platform_velocity([0.0, f64::INFINITY, 0.0]),
        j.joint_torques([0.0, 0.0, f64::NAN]),
        j.platform_force([f64::NEG_INFINITY, 0.0, 0.0]),
    ] {
        assert_eq!(r.unwrap_err().reason, Reason::NonFiniteInput);
    }
}

/// Finding 6: `Geometry::from_legs` refused a robot that `Geometry::new` builds (a forearm so
/// short that only a narrow band of actuated angles assembles it, which a coarse search missed).
/// Both now run the same check; the robot is real: the platform point that the check's pose
/// gives (sphere centres on a circle of radius b / 2) is reachable by the inverse kinematics.
#[test]
fn from_legs_accepts_every_robot_new_builds_short_forearms_included() {
    for (big_r, r, a, b) in [
        (0.2, 0.05, 0.3, 1e-4),
        (0.2, 0.05, 0.3, 1e-7),
        (0.16, 0.035, 0.13, 2e-3),
        // |R - r| > a: the arms stretched (theta1 = pi), the forearms just long enough.
        (0.2, 0.05, 0.1, 0.0500001),
    ] {
        let g = Geometry::with_default_legs(big_r, r, a, b).expect("new builds it");
        let h = Geometry::from_legs(g.legs()).expect("from_legs builds it too");
        assert_eq!(h.legs(), g.legs());
        // An assembled pose, independently: equal angles with R - r + a cos theta = -b / 2 (or
        // theta = pi), the platform above the centres' circle by sqrt(b^2 - rho^2).
        let c = big_r - r;
        let cos1 = ((-0.5 * b - c) / a).max(-1.0);
        let rho = (c + a * cos1).abs();
        let sin1 = -(1.0 - cos1 * cos1).max(0.0).sqrt();
        let z = a * sin1 - (b * b - rho * rho).max(0.0).sqrt();
        let p = [0.0, 0.0, z];
        let reachable = (0..8).any(|k| {
            clavel_core::ik::theta1(&g, p, clavel_core::Branch::from_index(k).unwrap()).is_ok()
        });
        assert!(reachable, "{:?}: no branch reaches {p:?}", (big_r, r, a, b));
    }
    // And a robot whose arms cannot reach is refused by both.
    assert!(Geometry::with_default_legs(1.0, 0.01, 0.1, 0.1).is_err());
    let legs = Geometry::with_default_legs(0.2, 0.05, 0.3, 0.8)
        .unwrap()
        .legs();
    let mut far = legs;
    for l in far.iter_mut() {
        l.shoulder = [l.shoulder[0] * 10.0, l.shoulder[1] * 10.0, 0.0];
        l.forearm = 0.1;
    }
    assert!(Geometry::from_legs(far).is_err());
}

/// A table of one slab [0, 1] whose cell j holds the piece [0, radii[j]].
fn discs(radii: &[f64]) -> (Layout, Vec<f64>, Vec<f64>) {
    let layout = Layout {
        z0: 0.0,
        dz: 1.0,
        slabs: 1,
        sectors: radii.len(),
    };
    let (mut rin, mut rout) = (
        vec![f64::INFINITY; radii.len() * PIECES],
        vec![f64::NEG_INFINITY; radii.len() * PIECES],
    );
    for (j, r) in radii.iter().enumerate() {
        rin[j * PIECES] = 0.0;
        rout[j * PIECES] = *r;
    }
    (layout, rin, rout)
}

/// Finding 9: `contains` squared the radii, which beyond 1e154 overflow to inf and compare equal
/// (a point at 1e306 was inside a disc of radius 1e160), and below 1e-154 underflow.
#[test]
fn contains_compares_radii_at_any_scale() {
    let (layout, rin, mut rout) = discs(&[1e160; 4]);
    let t = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    assert!(!t.contains([1e306, 0.0, 0.5]));
    assert!(!t.contains([-3e200, 2e180, 0.5]));
    assert!(t.contains([9e159, 1e159, 0.5]));
    assert!(!t.contains([1.1e160, 0.0, 0.5]));
    // A ring [1e-165, 1e-160] about the axis: underflowing squares put the axis in it.
    let mut rin2 = rin.clone();
    for j in 0..4 {
        rin2[j * PIECES] = 1e-165;
        rout[j * PIECES] = 1e-160;
    }
    let t = Table {
        layout,
        rin: &rin2,
        rout: &rout,
    };
    assert!(!t.contains([0.0, 0.0, 0.5]));
    assert!(!t.contains([1e-170, -1e-171, 0.5]));
    assert!(t.contains([5e-161, 5e-161, 0.5]));
    assert!(!t.contains([1e-159, 0.0, 0.5]));
}

/// Finding 10: a move passing within 1e-150 of the axis (its horizontal squares underflow)
/// stopped at its start although it lies inside a cylinder (the first two moves, found by a
/// pseudo-random search on the code before the fix; the others pass through or along it).
#[test]
fn clip_near_the_axis_is_exact() {
    let layout = Layout {
        z0: 0.0,
        dz: 0.25,
        slabs: 4,
        sectors: 12,
    };
    let n = 4 * 12 * PIECES;
    let (mut rin, mut rout) = (vec![f64::INFINITY; n], vec![f64::NEG_INFINITY; n]);
    for c in 0..n / PIECES {
        rin[c * PIECES] = 0.0;
        rout[c * PIECES] = 0.5;
    }
    let t = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    for (p0, p1) in [
        (
            [
                -1.1237701292251332e-278,
                -1.4658910559074542e-278,
                0.788814899634917,
            ],
            [
                4.7105212806953014e-163,
                -2.7901421697517927e-162,
                0.8639416928809984,
            ],
        ),
        (
            [
                6.410574384644477e-151,
                -3.054777278256027e-150,
                0.18092379558917715,
            ],
            [
                6.410574384664644e-151,
                -3.054777278256835e-150,
                0.6266181954545511,
            ],
        ),
        ([1e-160, 0.0, 0.1], [-1e-160, 1e-165, 0.9]),
        ([3e-170, -2e-170, 0.2], [-3e-170, 2.5e-170, 0.7]),
        ([1e-200, 1e-200, 0.9], [0.3, -0.2, 0.1]),
        ([0.3, 1e-180, 0.5], [-0.3, -1e-180, 0.5]),
    ] {
        assert_eq!(t.clip(p0, p1), Some(p1), "{p0:?} -> {p1:?}");
    }
}

/// Finding 11: a move to a point 1e93 away merged the events closer than 1e-12 of its length
/// (far more than the table) and returned a contained point past a part of the way that is
/// outside (cell 1 is a disc of radius 0.01 between two of radius 1).
#[test]
fn clip_of_a_move_far_longer_than_the_table_stops_where_it_leaves() {
    let mut radii = [1.0; 8];
    radii[1] = 0.01;
    let (layout, rin, rout) = discs(&radii);
    let t = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    let p0 = [0.005, 0.001, 0.5];
    for far in [1.0, 1e30, 1e93, 1e300] {
        let p1 = [p0[0] - 0.2 * far, p0[1] + far, 0.5];
        let q = t.clip(p0, p1).expect("p0 is inside");
        assert!(t.contains(q), "{q:?}");
        // It leaves in cell 1, at radius 0.01 (within the margins).
        let r = q[0].hypot(q[1]);
        assert!(
            (0.01 * (1.0 - 1e-9)..=0.01).contains(&r),
            "far {far}: {q:?}, r {r}"
        );
        // On the move, and every point before it inside.
        let s = (q[1] - p0[1]) / (p1[1] - p0[1]);
        assert!((q[0] - (p0[0] + s * (p1[0] - p0[0]))).abs() <= 1e-15);
        for i in 0..=100 {
            let f = i as f64 / 100.0 * (1.0 - 1e-9);
            assert!(t.contains([p0[0] + f * (q[0] - p0[0]), p0[1] + f * (q[1] - p0[1]), 0.5]));
        }
    }
}

/// Found by the smoke run of the rewritten walk: events merged within 1e-12 of the largest
/// coordinate, here the height (3.5e93), so a move of 0.13 m near the axis passed two sector rays
/// unseen and returned its end across a part outside. Horizontal events now merge on the
/// horizontal coordinates' size.
#[test]
fn clip_high_above_the_origin_sees_each_ray() {
    let layout = Layout {
        z0: 2.5193042437316757e93,
        dz: 2.5194700025415145e93,
        slabs: 1,
        sectors: 4,
    };
    let inf = f64::INFINITY;
    let rin = [
        0.0,
        0.22851764705882355,
        0.0,
        0.36016202575158374,
        0.0,
        0.22851764705882355,
        inf,
        0.06578152431845236,
    ];
    let rout = [
        0.1627450980392157,
        0.39126274509803927,
        0.1627450980392157,
        0.36016202575158374,
        0.1627450980392157,
        0.39126274509803927,
        -inf,
        0.22852662235766805,
    ];
    let t = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    let p0 = [
        -1.8258977638799864e-7,
        2.69452658843655e-7,
        3.536973003401504e93,
    ];
    let p1 = [
        0.07377739783068421,
        -0.10887529631341733,
        3.536973003401504e93,
    ];
    assert!(t.contains(p1));
    let q = t.clip(p0, p1).unwrap();
    assert!(t.contains(q));
    // Sector 3 (x > 0, y < 0) holds radii in [0.0658, 0.2285] only: the move ends before it.
    assert!(q[0].hypot(q[1]) < 1e-6, "{q:?}");
}

/// Found by the smoke run of the rewritten walk: a move passing 1e-11 from the axis crossed two
/// rays within the disc the walk takes as the axis's passage, and the walk, told the far side's
/// sector at the closest approach, then took the last crossing backwards (into a sector of
/// radius 0.163 instead of one of 0.00045). The passage now ends where the move leaves that disc,
/// in the sector of that point.
#[test]
fn clip_past_the_axis_takes_the_sector_it_leaves_into() {
    let layout = Layout {
        z0: 2.5193042437316757e93,
        dz: 2.5194700025415145e93,
        slabs: 1,
        sectors: 4,
    };
    let rin = [
        0.0,
        0.22851764705882355,
        0.0,
        0.16710749079452536,
        0.0,
        0.22851764705882355,
        0.0,
        0.06622169496147468,
    ];
    let rout = [
        0.1627450980392157,
        0.39126274509803927,
        0.1627450980392157,
        0.22960749080907727,
        0.1627450980392157,
        0.39126274509803927,
        0.00045013427744855505,
        0.22896430997829054,
    ];
    let t = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    let p0 = [
        -1.4145641097193476e-7,
        2.9314475194735036e-7,
        2.8669682274317994e93,
    ];
    let p1 = [
        0.05180160467819893,
        -0.10734773301637535,
        3.339367908217072e93,
    ];
    let q = t.clip(p0, p1).unwrap();
    assert!(t.contains(q));
    let r = q[0].hypot(q[1]);
    assert!(r <= 0.00045013427744855505 && r > 0.00045, "{q:?}");
}

/// Found by the smoke run of the rewritten walk: a move 1e64 long passing 4e53 from the axis,
/// within the disc (1e-9 of the move) the walk takes as the axis's passage, in a table whose
/// sector 0 holds radii below 7e25 only: the passage is allowed only where every sector holds
/// that whole disc, and otherwise the move ends where it enters it.
#[test]
fn clip_passes_the_axis_only_where_the_disc_about_it_is_inside() {
    let layout = Layout {
        z0: -0.30505371054286456,
        dz: 0.01115884661701481,
        slabs: 1,
        sectors: 4,
    };
    let rin = [
        3.790388293344286e-270,
        7.6e-322,
        2.000000641070073,
        3.31362e-316,
        3.649915650916e-312,
        -1.5665903984247984e-180,
        1.344974814455867e-284,
        5.005976e-317,
    ];
    let rout = [
        -6.553475833186249e-179,
        7.08477961776502e25,
        -1.6028326085008252e-180,
        1.630815644734513e56,
        0.0,
        5.2332668459318e-310,
        -5.486125356352684e303,
        1.077034761253931e65,
    ];
    let t = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    let p0 = [
        -1.0425052394908101e56,
        4.509722150675017e55,
        -0.2966737352849413,
    ];
    let p1 = [
        5.956551254188574e64,
        -2.553600651773155e64,
        -0.3050536989449363,
    ];
    let q = t.clip(p0, p1).unwrap();
    assert!(t.contains(q));
    // Still in sector 1 (x < 0 < y), before the move crosses the +y ray into sector 0.
    assert!(q[0] < 0.0 && q[1] > 0.0, "{q:?}");
}

/// Found by the smoke run of the rewritten walk: a start 3e-182 below the +x ray (in sector 3
/// by rounding) moving up into sector 0: the crossing, within rounding of the start, was taken
/// as behind it and the walk stayed in sector 3. An edge ray the move crosses outward now ends
/// the cell even at the start.
#[test]
fn clip_from_an_edge_ray_follows_the_move_across_it() {
    let layout = Layout {
        z0: -1.1160504075569122e-5,
        dz: 0.5,
        slabs: 1,
        sectors: 4,
    };
    let inf = f64::INFINITY;
    let rin = [
        0.3,
        0.7763095065353693,
        inf,
        inf,
        0.3,
        0.79608030452488,
        0.0,
        inf,
    ];
    let rout = [
        0.596078431372549,
        1.227289898692232,
        -inf,
        -inf,
        0.5960815429212716,
        1.2960803045248799,
        0.45098039215686275,
        -inf,
    ];
    let t = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    let p0 = [
        3.0468951102674883e-5,
        -2.786724536620114e-182,
        -3.73836609805115e-209,
    ];
    let p1 = [
        9.582883731590134e-5,
        0.4788065085324521,
        0.29018762171840917,
    ];
    let q = t.clip(p0, p1).unwrap();
    assert!(t.contains(q));
    // Sector 0 holds radii from 0.3 only: the move ends at once.
    assert!(q[1] <= 1e-12, "{q:?}");
}

/// Found by the smoke run of the rewritten walk: a start 1e-279 from the origin on the bottom
/// plane of a table 1e30 high; scaled by the layout's size the start became subnormal, and the
/// point returned, the start rounded, was below the table. The scale is now the move's, and the
/// way back to the start returns the start itself.
#[test]
fn clip_from_a_tiny_start_in_a_tall_table_returns_a_contained_point() {
    let layout = Layout {
        z0: 1.2132797677859895e-279,
        dz: 2.1811047092162182e29,
        slabs: 5,
        sectors: 4,
    };
    let n = 5 * 4 * PIECES;
    let (mut rin, mut rout) = (vec![f64::INFINITY; n], vec![f64::NEG_INFINITY; n]);
    for c in 0..n / PIECES {
        rin[c * PIECES] = 0.0;
        rout[c * PIECES] = 0.033294132399208407;
    }
    let t = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    let p0 = [
        1.2132799188069885e-279,
        1.2132797677859895e-279,
        1.2132797677859895e-279,
    ];
    let p1 = [
        1.2132797677859895e-279,
        3.3021510448727314e231,
        1.2132797684658035e-279,
    ];
    let q = t.clip(p0, p1).unwrap();
    assert!(t.contains(q), "{q:?}");
    assert!(q[1] <= 0.033294132399208407, "{q:?}");
}

/// Finding 18 (the campaign on 2b3e9f3): a move about 1e-320 from the origin (subnormal ends)
/// in a table 1e303 high. The walk's scale was raised to keep the layout's heights from
/// overflowing, which pushed the move deeper into the subnormals (2^-7 of it): its points
/// rounded to a grid of 2^7 subnormal steps, and the point returned lay outside the box of the
/// move's ends. The walk now scales the move alone (the slab planes are taken relative to the
/// start before scaling), so the move's points keep every bit.
#[test]
fn clip_of_a_subnormal_move_in_a_huge_table_stays_on_the_move() {
    let layout = Layout {
        z0: 2.61022060381e-312,
        dz: 1.0288078406899751e303,
        slabs: 1,
        sectors: 4,
    };
    let rin = [
        -6.99590547949551e307,
        -1.5873688947595983e-151,
        1.390671161567e-309,
        5.3049894774e-313,
        1.295163e-318,
        -6.805904827753029e-145,
        -8577.54687034525,
        0.0,
    ];
    let rout = [
        -1.587276758030839e-151,
        8.442544528114931e-227,
        0.0,
        3.23791e-318,
        0.00047683692698896607,
        -2.3088867467649684e305,
        0.0,
        5.3049894774e-313,
    ];
    assert_eq!(rin.len(), 4 * PIECES);
    let t = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    assert!(t.is_valid());
    let p0 = [1.265e-320, 5.06e-321, 0.0];
    // The two inputs the campaign stopped on.
    for p1 in [[0.0, 0.0, 5.73e-322], [0.0, 7.4e-323, 0.0]] {
        let q = t.clip(p0, p1).expect("p0 is contained");
        assert!(t.contains(q), "{q:?}");
        // In the box of the ends, exactly: at this scale no tolerance is representable.
        for k in 0..3 {
            let (lo, hi) = (p0[k].min(p1[k]), p0[k].max(p1[k]));
            assert!(q[k] >= lo && q[k] <= hi, "clip({p0:?}, {p1:?}) = {q:?}");
        }
    }
}

/// The pieces of `cells` cells that each hold one piece, the disc of radius `r` (the rest
/// unused): a cylinder.
fn cylinder_pieces(cells: usize, r: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut rin, mut rout) = (
        vec![f64::INFINITY; cells * PIECES],
        vec![f64::NEG_INFINITY; cells * PIECES],
    );
    for c in 0..cells {
        rin[c * PIECES] = 0.0;
        rout[c * PIECES] = r;
    }
    (rin, rout)
}

/// Finding 19 (a check run of core_envelope after the fix of 18): a move from a subnormal start
/// (9.4e-315, 0, 1.24e-321) to (-4.9e-63, 0, 0), both ends inside a cylinder whose four slabs are
/// 9.3e-320 high. The move is far longer than the table, so it is first cut at the table's
/// bounding box, and that cut took the direction as 2 (p1 / 2 - p0 / 2): halving the start's
/// z (an odd number of subnormal steps) rounds, the cut fell at s = 0.996 instead of 1, and the
/// move inside the cylinder was clipped. The cut now takes p1 - p0 (exact here), and the halves
/// only where that difference overflows.
#[test]
fn clip_of_a_long_move_from_a_subnormal_start_is_not_cut_short() {
    let layout = Layout {
        z0: 0.0,
        dz: 9.3146e-320,
        slabs: 4,
        sectors: 4,
    };
    let (rin, rout) = cylinder_pieces(4 * 4, 0.0409375000072032);
    let t = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    assert!(t.is_valid());
    let p0 = [9.36662268e-315, 0.0, 1.24e-321];
    let p1 = [-4.861730688871159e-63, 0.0, 0.0];
    assert!(t.contains(p0) && t.contains(p1));
    // The cylinder is convex and holds both ends: nothing to cut.
    assert_eq!(t.clip(p0, p1), Some(p1));
}

/// Finding 20 (core_envelope, campaign on 0dbdfd8): a table of one slab 1.3e-65 high at
/// z = -1.2e-59 (a million times its height from z = 0), and a move inside its cylinder
/// ending 1e-6 of the slab above its floor. The move crosses a sector ray at s = 1 - 1e-6 and
/// the floor's plane at s = 1 + 1.4e-6; the walk merged the two (its z events merge within
/// 1e-12 of the coordinates' size, here 2.7e-6 in s) and cut the move at the ray.
#[test]
fn clip_does_not_cross_a_plane_merged_with_a_ray_while_the_point_is_still_in_its_slab() {
    let layout = Layout {
        z0: -1.2258853924317866e-59,
        dz: 1.270497655002534e-65,
        slabs: 1,
        sectors: 4,
    };
    let (rin, rout) = cylinder_pieces(4, 0.20494102376628226);
    let t = Table {
        layout,
        rin: &rin,
        rout: &rout,
    };
    assert!(t.is_valid());
    let p0 = [
        4.0988225253088086e-13,
        -4.098818425913358e-7,
        -1.225884500590172e-59,
    ];
    let p1 = [
        4.098818425913358e-7,
        4.098822524735883e-13,
        -1.225885392430516e-59,
    ];
    assert!(t.contains(p0) && t.contains(p1));
    // The cylinder is convex and holds both ends: nothing to cut.
    assert_eq!(t.clip(p0, p1), Some(p1));
}
