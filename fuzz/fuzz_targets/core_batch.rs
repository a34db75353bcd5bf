//! The batch kernels of clavel-core (`clavel_core::batch`) against the scalar functions they
//! name, pose by pose: the same status byte and the same bits (NaN where a pose failed), over
//! chunk boundaries (up to 130 poses, chunks of 64), with and without joint limits.
#![no_main]
use clavel_core::batch::{self, Analysis};
use clavel_core::{fk, ik, singularity, Assembly, Jacobians, Limits};
use clavel_fuzz::{angles, branch, pick_robot, position, Input};
use libfuzzer_sys::fuzz_target;

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

fuzz_target!(|data: &[u8]| {
    let mut inp = Input::new(data);
    let mut g = *pick_robot(&mut inp);
    if inp.byte() & 3 == 0 {
        // Cones too (with the ranges the robot may have).
        let mut l = *g.limits();
        for i in 0..3 {
            l.elbow_cone[i] = inp.range(0.2, 3.2);
            l.platform_cone[i] = inp.range(0.2, 3.2);
            l.elbow_axis[i] = [inp.range(-1.0, 1.0), inp.range(-1.0, 1.0), -1.0];
            l.platform_axis[i] = [inp.range(-1.0, 1.0), inp.range(-1.0, 1.0), 1.0];
        }
        match g.with_limits(l) {
            Ok(h) => g = h,
            Err(_) => return,
        }
    }
    let _ = Limits::NONE;
    let b = branch(&mut inp);
    let n = 1 + inp.below(130);
    let mut p = vec![0.0; 3 * n];
    let mut t = vec![0.0; 3 * n];
    for i in 0..n {
        let (q, th) = match inp.byte() & 7 {
            0 => (
                [inp.raw_f64(), inp.raw_f64(), inp.raw_f64()],
                [inp.raw_f64(), inp.raw_f64(), inp.raw_f64()],
            ),
            1 => {
                // Angles beyond the polynomial's reduction range too.
                let s = libm::exp2(inp.range(0.0, 60.0));
                let a = angles(&mut inp);
                (position(&mut inp, &g), [a[0] * s, a[1] * s, a[2] * s])
            }
            _ => (position(&mut inp, &g), angles(&mut inp)),
        };
        p[3 * i..3 * i + 3].copy_from_slice(&q);
        t[3 * i..3 * i + 3].copy_from_slice(&th);
    }
    // Inverse kinematics, theta1 only.
    let mut th1 = vec![0.0; 3 * n];
    let mut st = vec![0u8; n];
    batch::ik_theta1(&g, b, &p, &mut th1, &mut st);
    for i in 0..n {
        let q = [p[3 * i], p[3 * i + 1], p[3 * i + 2]];
        match ik::theta1(&g, q, b) {
            Ok(want) => {
                assert_eq!(st[i], 0, "ik_theta1 pose {i} {q:?}: status {}", st[i]);
                for k in 0..3 {
                    assert!(same(th1[3 * i + k], want[k]), "ik_theta1 pose {i} leg {k}");
                }
            }
            Err(e) => {
                assert_eq!(st[i], e.code(), "ik_theta1 pose {i} {q:?}: {e:?}");
                assert!(th1[3 * i..3 * i + 3].iter().all(|x| x.is_nan()));
            }
        }
    }
    // Inverse kinematics with the passive angles.
    let (mut a1, mut a2, mut a3) = (vec![0.0; 3 * n], vec![0.0; 3 * n], vec![0.0; 3 * n]);
    batch::ik_chain(&g, b, &p, [&mut a1, &mut a2, &mut a3], &mut st);
    for i in 0..n {
        let q = [p[3 * i], p[3 * i + 1], p[3 * i + 2]];
        match ik::chain(&g, q, b) {
            Ok(c) => {
                assert_eq!(st[i], 0, "ik_chain pose {i} {q:?}: status {}", st[i]);
                for k in 0..3 {
                    assert!(
                        same(a1[3 * i + k], c.legs[k].theta1),
                        "ik_chain theta1 {i} {k}"
                    );
                    assert!(
                        same(a2[3 * i + k], c.legs[k].theta2),
                        "ik_chain theta2 {i} {k}"
                    );
                    assert!(
                        same(a3[3 * i + k], c.legs[k].theta3),
                        "ik_chain theta3 {i} {k}"
                    );
                }
            }
            Err(e) => assert_eq!(st[i], e.code(), "ik_chain pose {i} {q:?}: {e:?}"),
        }
    }
    // Direct kinematics, both modes.
    for assembly in [Assembly::Below, Assembly::Above] {
        let mut out = vec![0.0; 3 * n];
        batch::fk_position(&g, assembly, &t, &mut out, &mut st);
        for i in 0..n {
            let th = [t[3 * i], t[3 * i + 1], t[3 * i + 2]];
            match fk::position(&g, th, assembly) {
                Ok(want) => {
                    assert_eq!(st[i], 0, "fk_position pose {i} {th:?}: status {}", st[i]);
                    for k in 0..3 {
                        assert!(
                            same(out[3 * i + k], want[k]),
                            "fk_position pose {i} {th:?} coordinate {k}: {} vs {}",
                            out[3 * i + k],
                            want[k]
                        );
                    }
                }
                Err(e) => {
                    assert_eq!(st[i], e.code(), "fk_position pose {i} {th:?}: {e:?}");
                    assert!(out[3 * i..3 * i + 3].iter().all(|x| x.is_nan()));
                }
            }
        }
    }
    // The analysis.
    let tol = singularity::DEFAULT_TOLERANCE;
    let (mut det_p, mut det_t, mut cond, mut legmin, mut mu) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
        vec![0.0; n],
    );
    let mut kind = vec![0u8; n];
    batch::analyse(
        &g,
        b,
        tol,
        &p,
        Analysis {
            theta: [&mut a1, &mut a2, &mut a3],
            det_direct: &mut det_p,
            det_inverse: &mut det_t,
            condition: &mut cond,
            leg_measure_min: &mut legmin,
            measure: &mut mu,
            kind: &mut kind,
            status: &mut st,
        },
    );
    for i in 0..n {
        let q = [p[3 * i], p[3 * i + 1], p[3 * i + 2]];
        match ik::chain(&g, q, b) {
            Ok(c) => {
                assert_eq!(st[i], 0, "analyse pose {i}");
                let j = Jacobians::of(&g, &c);
                let cl = singularity::classify(&g, &c, tol);
                let lm = j.leg_measures();
                assert!(same(det_p[i], j.det_direct()), "analyse det_direct {i}");
                assert!(same(det_t[i], j.det_inverse()), "analyse det_inverse {i}");
                assert!(
                    same(cond[i], j.platform_to_joint_condition()),
                    "analyse condition {i}: {} vs {}",
                    cond[i],
                    j.platform_to_joint_condition()
                );
                assert!(
                    same(legmin[i], lm[0].min(lm[1]).min(lm[2])),
                    "leg measure {i}"
                );
                assert!(same(mu[i], j.singularity_measure()), "analyse measure {i}");
                assert!(same(mu[i], cl.measure), "analyse vs classify measure {i}");
                assert_eq!(kind[i], cl.kind as u8, "analyse kind {i}");
                for k in 0..3 {
                    assert!(
                        same(a1[3 * i + k], c.legs[k].theta1),
                        "analyse theta1 {i} {k}"
                    );
                }
            }
            Err(e) => {
                assert_eq!(st[i], e.code(), "analyse pose {i}: {e:?}");
                assert_eq!(kind[i], 255);
                assert!(mu[i].is_nan() && cond[i].is_nan());
            }
        }
    }
});
