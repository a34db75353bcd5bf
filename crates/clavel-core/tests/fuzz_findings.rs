//! Regression tests of the fuzzer's findings 6, 7, 9, 10 and 11 (docs/FUZZING.md), each an
//! input the fuzz targets found (or its distilled form) that failed before its fix.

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
