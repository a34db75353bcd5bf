//! The batch kernels give, pose by pose, the same bits as the scalar functions, failures
//! included.

mod common;
use clavel_core::batch::{self, Analysis};
use clavel_core::{fk, ik, singularity, Assembly, Branch, Jacobians};
use common::*;

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Random positions around a random robot's workspace (about half reachable), a few
/// non-finite ones, and a length that is not a multiple of the chunk.
fn positions(rng: &mut Rng, g: &clavel_core::Geometry, n: usize) -> Vec<f64> {
    let s = g.reach();
    let mut p = Vec::with_capacity(3 * n);
    for i in 0..n {
        let q = [
            rng.uniform(-s, s),
            rng.uniform(-s, s),
            rng.uniform(-1.2 * s, 0.3 * s),
        ];
        p.extend_from_slice(&q);
        if i % 97 == 5 {
            p[3 * i + 1] = f64::NAN;
        }
    }
    p
}

#[test]
fn inverse_kinematics_kernels_equal_the_scalar_path() {
    let mut rng = Rng::new(40);
    for _ in 0..20 {
        let g = random_geometry(&mut rng);
        let n = 1000 + (rng.next_u64() % 200) as usize;
        let p = positions(&mut rng, &g, n);
        for index in 0..8 {
            let branch = Branch::from_index(index).unwrap();
            let (mut t1, mut st) = (vec![0.0; 3 * n], vec![0u8; n]);
            batch::ik_theta1(&g, branch, &p, &mut t1, &mut st);
            let (mut c1, mut c2, mut c3, mut cst) = (
                vec![0.0; 3 * n],
                vec![0.0; 3 * n],
                vec![0.0; 3 * n],
                vec![0u8; n],
            );
            batch::ik_chain(&g, branch, &p, [&mut c1, &mut c2, &mut c3], &mut cst);
            for i in 0..n {
                let q = [p[3 * i], p[3 * i + 1], p[3 * i + 2]];
                match ik::chain(&g, q, branch) {
                    Ok(c) => {
                        assert_eq!((st[i], cst[i]), (0, 0));
                        for k in 0..3 {
                            assert!(same(t1[3 * i + k], c.legs[k].theta1));
                            assert!(same(c1[3 * i + k], c.legs[k].theta1));
                            assert!(same(c2[3 * i + k], c.legs[k].theta2));
                            assert!(same(c3[3 * i + k], c.legs[k].theta3));
                        }
                    }
                    Err(e) => {
                        assert_eq!((st[i], cst[i]), (e.code(), e.code()), "pose {i}: {e}");
                        assert!(t1[3 * i..3 * i + 3]
                            .iter()
                            .chain(&c2[3 * i..3 * i + 3])
                            .all(|x| x.is_nan()));
                    }
                }
            }
        }
    }
}

#[test]
fn direct_kinematics_kernel_equals_the_scalar_path() {
    let mut rng = Rng::new(41);
    for _ in 0..20 {
        let g = random_geometry(&mut rng);
        let n = 1000 + (rng.next_u64() % 200) as usize;
        let mut t: Vec<f64> = (0..3 * n).map(|_| rng.uniform(-3.2, 3.2)).collect();
        t[7] = f64::INFINITY;
        t[10] = 2.0e6; // beyond the polynomial's reduction: the kernel hands over to libm
        for assembly in [Assembly::Below, Assembly::Above] {
            let (mut p, mut st) = (vec![0.0; 3 * n], vec![0u8; n]);
            batch::fk_position(&g, assembly, &t, &mut p, &mut st);
            for i in 0..n {
                match fk::position(&g, [t[3 * i], t[3 * i + 1], t[3 * i + 2]], assembly) {
                    Ok(q) => {
                        assert_eq!(st[i], 0);
                        assert!((0..3).all(|k| same(p[3 * i + k], q[k])), "pose {i}");
                    }
                    Err(e) => {
                        assert_eq!(st[i], e.code(), "pose {i}: {e}");
                        assert!(p[3 * i..3 * i + 3].iter().all(|x| x.is_nan()));
                    }
                }
            }
        }
    }
}

#[test]
fn analysis_kernel_equals_chain_jacobians_and_classification() {
    let mut rng = Rng::new(42);
    for _ in 0..20 {
        let g = random_geometry(&mut rng);
        let p = positions(&mut rng, &g, 700);
        let branch = Branch::from_index((rng.next_u64() % 8) as u8).unwrap();
        check_analysis(&g, branch, &p);
    }
}

#[test]
fn analysis_kernel_hands_the_same_lanes_to_jacobi_as_the_scalar_path() {
    // On the axis of a symmetric robot J (and J_p) has a repeated pair of singular values: the
    // closed-form condition number and sigma_min(J_p) are not accurate there and both paths take
    // Jacobi's.
    let g = clavel_core::Geometry::with_default_legs(0.2, 0.05, 0.3, 0.8).unwrap();
    let mut rng = Rng::new(43);
    let mut p = positions(&mut rng, &g, 300);
    for i in (0..300).step_by(3) {
        p[3 * i] = 0.0;
        p[3 * i + 1] = 0.0;
        p[3 * i + 2] = -0.4 - 0.005 * (i % 100) as f64;
    }
    check_analysis(&g, Branch::OUT, &p);
}

/// The analysis kernel against the scalar chain, Jacobians and classification, pose by pose.
fn check_analysis(g: &clavel_core::Geometry, branch: Branch, p: &[f64]) {
    let g = *g;
    let n = p.len() / 3;
    let tol = 1e-6;
    let (mut t1, mut t2, mut t3) = (vec![0.0; 3 * n], vec![0.0; 3 * n], vec![0.0; 3 * n]);
    let (mut dp, mut dt, mut cond, mut lm, mut mu) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let (mut kind, mut st) = (vec![0u8; n], vec![0u8; n]);
    batch::analyse(
        &g,
        branch,
        tol,
        p,
        Analysis {
            theta: [&mut t1, &mut t2, &mut t3],
            det_direct: &mut dp,
            det_inverse: &mut dt,
            condition: &mut cond,
            leg_measure_min: &mut lm,
            measure: &mut mu,
            kind: &mut kind,
            status: &mut st,
        },
    );
    for i in 0..n {
        let q = [p[3 * i], p[3 * i + 1], p[3 * i + 2]];
        match ik::chain(&g, q, branch) {
            Ok(c) => {
                let j = Jacobians::of(&g, &c);
                let s = singularity::classify(&g, &c, tol);
                assert_eq!(st[i], 0);
                for k in 0..3 {
                    assert!(
                        same(t1[3 * i + k], c.legs[k].theta1)
                            && same(t2[3 * i + k], c.legs[k].theta2)
                    );
                    assert!(same(t3[3 * i + k], c.legs[k].theta3));
                }
                assert!(same(dp[i], j.det_direct()) && same(dp[i], s.det_direct));
                assert!(same(dt[i], j.det_inverse()));
                assert!(same(cond[i], s.platform_to_joint_condition));
                assert!(same(
                    lm[i],
                    s.leg_measure.iter().fold(f64::INFINITY, |a, b| a.min(*b))
                ));
                assert!(same(mu[i], j.singularity_measure()) && same(mu[i], s.measure));
                assert_eq!(kind[i], s.kind as u8);
            }
            Err(e) => {
                assert_eq!(st[i], e.code());
                assert_eq!(kind[i], 255);
                assert!(dp[i].is_nan() && cond[i].is_nan() && mu[i].is_nan());
            }
        }
    }
}

/// Angles at and beyond the sine and cosine polynomial's range (|x| <= SIN_COS_POLY_LIMIT),
/// non-finite ones and ordinary boundary values: what the direct kinematics kernel must hand to
/// the scalar path (or refuse) exactly as the scalar function does. Huge angles congruent to an
/// assembling one (base + 2 pi k) keep the pose assembled, so a lane left to the polynomial shows
/// in the bits of p, not only in the status.
fn special_angles(base: f64) -> Vec<f64> {
    let lim = clavel_core::math::SIN_COS_POLY_LIMIT;
    let tau = 2.0 * std::f64::consts::PI;
    vec![
        lim,
        -lim,
        lim.next_up(),
        (-lim).next_down(),
        lim.next_down(),
        2.0e6,
        -3.3e15,
        1e20,
        1e300,
        f64::MAX,
        -f64::MAX,
        base + tau * 2e5,
        base - tau * 1e9,
        base + tau * 1e15,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        -0.0,
        5e-324,
        std::f64::consts::PI,
    ]
}

/// Runs the direct kinematics kernel over `t` and compares it with the scalar function pose by
/// pose, bit for bit, statuses included.
fn check_fk_against_scalar(g: &clavel_core::Geometry, t: &[f64], what: &str) -> usize {
    let n = t.len() / 3;
    let mut handed_over_ok = 0;
    for assembly in [Assembly::Below, Assembly::Above] {
        let (mut p, mut st) = (vec![0.0; 3 * n], vec![0u8; n]);
        batch::fk_position(g, assembly, t, &mut p, &mut st);
        for i in 0..n {
            let q = [t[3 * i], t[3 * i + 1], t[3 * i + 2]];
            let id = format!(
                "{what}: pose {i} (lane {}) {q:?} {assembly:?}",
                i % batch::CHUNK
            );
            match fk::position(g, q, assembly) {
                Ok(r) => {
                    assert_eq!(st[i], 0, "{id}");
                    for k in 0..3 {
                        assert!(
                            same(p[3 * i + k], r[k]),
                            "{id}: {} != {}",
                            p[3 * i + k],
                            r[k]
                        );
                    }
                    let lim = clavel_core::math::SIN_COS_POLY_LIMIT;
                    handed_over_ok += q.iter().any(|x| x.abs() > lim) as usize;
                }
                Err(e) => {
                    assert_eq!(st[i], e.code(), "{id}: {e}");
                    assert!(p[3 * i..3 * i + 3].iter().all(|x| x.is_nan()), "{id}");
                }
            }
        }
    }
    handed_over_ok
}

#[test]
fn direct_kinematics_kernel_hands_huge_angles_of_every_leg_in_every_lane_to_the_scalar_path() {
    // One special angle per chunk, in every leg's column and at every lane position of a
    // chunk, the other lanes assembling poses: a kernel that ignores a leg or a lane when it
    // decides which poses the scalar path recomputes differs from the scalar function there.
    let chunk = batch::CHUNK;
    let mut rng = Rng::new(44);
    let limited = clavel_core::Geometry::with_default_legs(0.2, 0.05, 0.3, 0.8)
        .unwrap()
        .with_limits(clavel_core::Limits {
            actuator: [[-1e30, 1e30], [-1e30, 1e30], [-1e30, 1e30]],
            elbow_cone: [1.4; 3],
            platform_cone: [1.1; 3],
            ..clavel_core::Limits::NONE
        })
        .unwrap();
    let robots = [
        random_geometry(&mut rng),
        random_geometry(&mut rng),
        limited,
    ];
    for (r, g) in robots.iter().enumerate() {
        let bases: Vec<[f64; 3]> = (0..chunk)
            .map(|_| random_assembled(&mut rng, g, Assembly::Below).0)
            .collect();
        let mut t = Vec::new();
        let mut specials_placed = 0;
        for leg in 0..3 {
            for value in 0..special_angles(0.0).len() {
                for lane in 0..chunk {
                    for (i, base) in bases.iter().enumerate() {
                        let mut row = *base;
                        if i == lane {
                            row[leg] = special_angles(base[leg])[value];
                            specials_placed += 1;
                        }
                        t.extend_from_slice(&row);
                    }
                }
            }
        }
        // Several legs special at once, then a partial chunk.
        let lim = clavel_core::math::SIN_COS_POLY_LIMIT;
        for row in [
            [2e6, 3e7, -4e8],
            [1e20, f64::NAN, 0.1],
            [0.1, f64::INFINITY, -1e20],
            [lim.next_up(), lim.next_up(), lim],
        ] {
            t.extend_from_slice(&row);
        }
        for base in &bases[..chunk / 2 + 3] {
            t.extend_from_slice(base);
        }
        assert_eq!(specials_placed, 3 * special_angles(0.0).len() * chunk);
        let ok = check_fk_against_scalar(g, &t, &format!("robot {r}"));
        // The congruent huge angles assemble: the test sees handed-over poses succeed.
        assert!(
            ok > 3 * chunk,
            "robot {r}: only {ok} handed-over poses assembled"
        );
    }
}
