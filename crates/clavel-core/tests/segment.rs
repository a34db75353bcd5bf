//! The joint derivatives along a move against central finite differences of the inverse
//! kinematics, and the segment speed against a dense independent sampling.

use clavel_core::segment::{joint_derivatives, segment_speed};
use clavel_core::{ik, Branch, Geometry, Leg, Reason};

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
    vec![
        Geometry::with_default_legs(0.2, 0.05, 0.3, 0.8).unwrap(),
        Geometry::from_legs(legs).unwrap(),
    ]
}

#[test]
fn derivatives_match_finite_differences() {
    let mut checked = 0;
    for g in robots() {
        for (p, d) in [
            ([0.05, -0.02, -0.7], [1.0, 0.5, -0.2]),
            ([-0.1, 0.12, -0.6], [0.0, -1.0, 0.3]),
            ([0.2, 0.1, -0.85], [-0.3, 0.2, 1.0]),
        ] {
            for branch in [Branch::OUT, Branch::from_index(5).unwrap()] {
                let n: f64 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
                let u = d.map(|x| x / n.sqrt());
                let at = |s: f64| [p[0] + s * u[0], p[1] + s * u[1], p[2] + s * u[2]];
                let Ok(chain) = ik::chain(&g, p, branch) else {
                    continue;
                };
                let (d1, d2) = joint_derivatives(&g, &chain, u).unwrap();
                let h = 1e-4;
                let t = |s: f64| ik::theta1(&g, at(s), branch).unwrap();
                let (tm, t0, tp) = (t(-h), t(0.0), t(h));
                for i in 0..3 {
                    let fd1 = (tp[i] - tm[i]) / (2.0 * h);
                    let fd2 = (tp[i] - 2.0 * t0[i] + tm[i]) / (h * h);
                    // Truncation O(h^2 theta''') and rounding eps / h^2 ~ 2e-8.
                    assert!(
                        (fd1 - d1[i]).abs() < 1e-6 * (1.0 + d1[i].abs()),
                        "{fd1} {}",
                        d1[i]
                    );
                    assert!(
                        (fd2 - d2[i]).abs() < 1e-4 * (1.0 + d2[i].abs()),
                        "{fd2} {}",
                        d2[i]
                    );
                }
                checked += 1;
            }
        }
    }
    assert!(checked >= 8, "{checked}");
}

#[test]
fn speed_bounds_a_dense_sampling_and_a_limit_binds() {
    for g in robots() {
        let (p0, p1) = ([-0.15, -0.1, -0.62], [0.18, 0.12, -0.78]);
        let rate = [2.0, 3.0, 2.5];
        let accel = [40.0, 30.0, 50.0];
        let v = segment_speed(&g, p0, p1, rate, accel, Branch::OUT).unwrap();
        // Dense independent check: at 4001 points, with derivatives of the IK by differences.
        let d = [p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let u = d.map(|x| x / len);
        let mut worst: f64 = 0.0;
        let h = 1e-4;
        for k in 0..=4000 {
            let s = len * k as f64 / 4000.0;
            let t = |s: f64| {
                ik::theta1(
                    &g,
                    [p0[0] + s * u[0], p0[1] + s * u[1], p0[2] + s * u[2]],
                    Branch::OUT,
                )
                .unwrap()
            };
            let (tm, t0, tp) = (t(s - h), t(s), t(s + h));
            for i in 0..3 {
                let r = ((tp[i] - tm[i]) / (2.0 * h)).abs() * v / rate[i];
                let a = ((tp[i] - 2.0 * t0[i] + tm[i]) / (h * h)).abs() * v * v / accel[i];
                worst = worst.max(r).max(a);
            }
        }
        // Within the limits everywhere (to the differences' accuracy), and one limit nearly
        // reached: the speed is the largest, not merely a safe one (the padding costs < 2 %).
        assert!(worst <= 1.0 + 1e-4, "{worst}");
        assert!(worst > 0.98, "{worst}");
        // Unlimited: f64::MAX; bad limits and a zero-length move: errors.
        let inf = [f64::INFINITY; 3];
        assert_eq!(
            segment_speed(&g, p0, p1, inf, inf, Branch::OUT).unwrap(),
            f64::MAX
        );
        for bad in [[0.0, 1.0, 1.0], [f64::NAN, 1.0, 1.0], [-1.0, 1.0, 1.0]] {
            let e = segment_speed(&g, p0, p1, bad, accel, Branch::OUT).unwrap_err();
            assert_eq!(e.reason, Reason::NonFiniteInput);
        }
        assert!(segment_speed(&g, p0, p0, rate, accel, Branch::OUT).is_err());
        // A move out of reach fails with the inverse kinematics' reason.
        let e = segment_speed(&g, p0, [0.0, 0.0, -5.0], rate, accel, Branch::OUT).unwrap_err();
        assert_eq!(e.reason, Reason::TooFarInLegPlane);
    }
}
