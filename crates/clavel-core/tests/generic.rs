//! The generic firmware subset: its f64 instantiation equals the main core to 1e-12 (inverse
//! and direct kinematics, limits, Jacobians, condition, measure, joint derivatives, segment
//! speed); its f32 instantiation is within single-precision error of it.

#![allow(clippy::needless_range_loop)]

use clavel_core::generic::{self, Model};
use clavel_core::segment;
use clavel_core::{fk, ik, Assembly, Branch, Geometry, Jacobians, Leg, Limits, Reason};

fn robots() -> Vec<Geometry> {
    let mut legs = [0, 1, 2].map(|i| {
        Leg::ideal(
            0.2,
            0.05,
            0.3,
            0.8,
            i as f64 * 2.0 * std::f64::consts::FRAC_PI_3,
        )
    });
    legs[1].upper_arm = 0.31;
    legs[2].forearm = 0.79;
    legs[0].axis = [0.02, -1.0, 0.03];
    legs[0].zero_direction = [1.0, 0.02, 0.0];
    let mut limits = Limits::NONE;
    limits.actuator = [[-1.2, 1.4]; 3];
    limits.elbow_cone = [1.2; 3];
    limits.platform_cone = [1.3; 3];
    vec![
        Geometry::with_default_legs(0.2, 0.05, 0.3, 0.8).unwrap(),
        Geometry::from_legs(legs).unwrap(),
        Geometry::from_legs(legs)
            .unwrap()
            .with_limits(limits)
            .unwrap(),
    ]
}

fn rng(seed: &mut u64) -> f64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + b.abs())
}

#[test]
fn f64_instantiation_equals_the_core() {
    let mut seed = 11u64;
    let (mut solved, mut failed, mut limited) = (0, 0, 0);
    for g in robots() {
        let m: Model<f64> = Model::from_core(&g);
        for _ in 0..3000 {
            let p = [
                0.8 * rng(&mut seed) - 0.4,
                0.8 * rng(&mut seed) - 0.4,
                -0.2 - 0.9 * rng(&mut seed),
            ];
            let branch = (rng(&mut seed) * 8.0) as u32 & 7;
            let core = ik::chain(&g, p, Branch::from_index(branch as u8).unwrap());
            let mine = generic::ik(&m, p, branch);
            match (core, mine) {
                (Ok(c), Ok(legs)) => {
                    solved += 1;
                    for i in 0..3 {
                        assert!(close(legs[i].theta1, c.legs[i].theta1, 1e-12), "{p:?}");
                    }
                    let j = Jacobians::of(&g, &c);
                    match generic::jacobians(&m, &legs) {
                        Ok(mj) => {
                            let core_j = j.platform_to_joint().unwrap();
                            for i in 0..3 {
                                assert!(close(mj.inverse[i], j.inverse[i], 1e-12));
                                for k in 0..3 {
                                    assert!(close(mj.direct[i][k], j.direct[i][k], 1e-12));
                                    assert!(close(mj.ik_jacobian[i][k], core_j[i][k], 1e-12));
                                }
                            }
                            let cond = j.platform_to_joint_condition();
                            assert!(
                                close(mj.condition, cond, 1e-12),
                                "{} {}",
                                mj.condition,
                                cond
                            );
                            assert!(close(mj.measure, j.singularity_measure(), 1e-12));
                            let u = [0.6, -0.48, 0.64];
                            let (d1, d2) = generic::joint_derivatives(&m, &legs, u).unwrap();
                            let (c1, c2) = segment::joint_derivatives(&g, &c, u).unwrap();
                            for i in 0..3 {
                                assert!(close(d1[i], c1[i], 1e-12));
                                assert!(close(d2[i], c2[i], 1e-10 * (1.0 + c2[i].abs())));
                            }
                        }
                        Err(e) => assert!(j.platform_to_joint().is_err(), "{e:?}"),
                    }
                    let t = c.theta1();
                    for (above, mode) in [(false, Assembly::Below), (true, Assembly::Above)] {
                        match (fk::position(&g, t, mode), generic::fk(&m, t, above)) {
                            (Ok(a), Ok(b)) => {
                                for k in 0..3 {
                                    assert!(close(b[k], a[k], 1e-12), "{a:?} {b:?}");
                                }
                            }
                            (Err(a), Err(b)) => assert_eq!(a.reason, b),
                            (a, b) => panic!("{a:?} {b:?}"),
                        }
                    }
                }
                (Err(c), Err(r)) => {
                    failed += 1;
                    if matches!(
                        r,
                        Reason::ActuatorLimit | Reason::ElbowConeLimit | Reason::PlatformConeLimit
                    ) {
                        limited += 1;
                    }
                    assert_eq!(c.reason, r, "{p:?}");
                }
                (c, r) => panic!("{p:?}: {c:?} vs {r:?}"),
            }
        }
    }
    assert!(
        solved > 2000 && failed > 500 && limited > 50,
        "{solved} {failed} {limited}"
    );
}

#[test]
fn segment_speed_f64_equals_the_core() {
    for g in robots() {
        let m: Model<f64> = Model::from_core(&g);
        let (p0, p1) = ([-0.1, 0.05, -0.6], [0.12, -0.08, -0.75]);
        let (rate, accel) = ([2.0, 2.0, 3.0], [20.0, f64::INFINITY, 30.0]);
        let core = segment::segment_speed(&g, p0, p1, rate, accel, Branch::OUT);
        let mine = generic::segment_speed(&m, p0, p1, rate, accel, 0, |_| Ok(()));
        match (core, mine) {
            (Ok(a), Ok(b)) => assert!(close(b, a, 1e-12), "{a} {b}"),
            (Err(a), Err(b)) => assert_eq!(a.reason, b),
            (a, b) => panic!("{a:?} {b:?}"),
        }
    }
}

#[test]
fn f32_is_within_single_precision_where_well_conditioned() {
    let mut seed = 5u64;
    let mut checked = 0;
    for g in robots() {
        let m64: Model<f64> = Model::from_core(&g);
        let m32: Model<f32> = Model::from_core(&g);
        for _ in 0..3000 {
            let p = [
                0.6 * rng(&mut seed) - 0.3,
                0.6 * rng(&mut seed) - 0.3,
                -0.5 - 0.4 * rng(&mut seed),
            ];
            let Ok(legs) = generic::ik(&m64, p, 0) else {
                continue;
            };
            let Ok(j) = generic::jacobians(&m64, &legs) else {
                continue;
            };
            if j.measure < 0.2 || j.condition > 50.0 {
                continue;
            }
            let p32 = p.map(|x| x as f32);
            let l32 = generic::ik(&m32, p32, 0).unwrap();
            for i in 0..3 {
                // The f32 pose itself is off by eps |p| ~ 6e-8 m; with condition <= 50 the
                // angle is within 50 * 1e-7 plus the computation's rounding.
                assert!((l32[i].theta1 as f64 - legs[i].theta1).abs() < 1e-5);
            }
            let t = legs.map(|l| l.theta1);
            let q = generic::fk(&m32, t.map(|x| x as f32), false).unwrap();
            let q64 = generic::fk(&m64, t, false).unwrap();
            for k in 0..3 {
                assert!((q[k] as f64 - q64[k]).abs() < 1e-5, "{q:?} {q64:?}");
            }
            checked += 1;
        }
    }
    assert!(checked > 1000, "{checked}");
}
