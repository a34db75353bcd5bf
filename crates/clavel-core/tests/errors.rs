//! Failure is a value: malformed geometry names its field, bad poses name the leg and reason,
//! and no finite input gives NaN or a panic.

use clavel_core::error::GeometryField;
use clavel_core::{
    fk, ik, singularity, Assembly, Branch, Geometry, GeometryError, Jacobians, PoseError, Reason,
};
use proptest::prelude::*;

const LEGS: [f64; 3] = clavel_core::geometry::DEFAULT_LEG_ANGLES;

#[test]
fn malformed_geometry_names_the_field() {
    let field = |r: Result<Geometry, GeometryError>| r.unwrap_err().field();
    assert_eq!(
        field(Geometry::new(0.0, 0.05, 0.3, 0.8, LEGS)),
        GeometryField::BaseRadius
    );
    assert_eq!(
        field(Geometry::new(0.2, -0.05, 0.3, 0.8, LEGS)),
        GeometryField::PlatformRadius
    );
    assert_eq!(
        field(Geometry::new(0.2, 0.05, f64::NAN, 0.8, LEGS)),
        GeometryField::UpperArm
    );
    assert_eq!(
        field(Geometry::new(0.2, 0.05, 0.3, f64::INFINITY, LEGS)),
        GeometryField::Forearm
    );
    assert_eq!(
        field(Geometry::new(0.2, 0.05, 0.3, 0.8, [0.0, f64::NAN, 1.0])),
        GeometryField::LegAngle(1)
    );
    // Legs 1 and 3 coincide (0 and 2 pi).
    let e = Geometry::new(0.2, 0.05, 0.3, 0.8, [0.0, 2.0, 2.0 * std::f64::consts::PI]).unwrap_err();
    assert_eq!(
        e,
        GeometryError::CoincidentLegs {
            first: 0,
            second: 2
        }
    );
    assert!(e.to_string().contains("leg_angles[0] and leg_angles[2]"));
    // Arms too short for the offset between shoulders and platform joints.
    let e = Geometry::new(1.0, 0.01, 0.1, 0.1, LEGS).unwrap_err();
    assert!(matches!(e, GeometryError::CannotAssemble { .. }));
    assert_eq!(e.field(), GeometryField::Forearm);
    assert!(e.to_string().contains("cannot be assembled"));
    // r = R is a robot, flagged as architecturally singular.
    let g = Geometry::with_default_legs(0.1, 0.1, 0.3, 0.8).unwrap();
    assert!(g.is_architecturally_singular(1e-12));
    assert!(!Geometry::with_default_legs(0.2, 0.1, 0.3, 0.8)
        .unwrap()
        .is_architecturally_singular(1e-6));
}

#[test]
fn bunched_legs_that_can_assemble_are_accepted() {
    // a + b < |R - r|, but with the legs within 60 degrees the platform can sit off-centre
    // toward them: the search over unequal actuated angles finds an assembly.
    let legs = [0.0f64, 0.5, 1.0];
    let g = Geometry::new(1.0, 0.05, 0.3, 0.5, legs);
    assert!(g.is_ok(), "{g:?}");
}

#[test]
fn status_codes_round_trip() {
    for reason in Reason::ALL {
        for leg in [None, Some(0u8), Some(1), Some(2)] {
            let e = PoseError {
                reason,
                leg,
                by: 0.0,
            };
            assert_ne!(e.code(), 0);
            assert_eq!(PoseError::decode(e.code()), Some((reason, leg)));
        }
    }
    assert_eq!(PoseError::decode(0), None);
}

#[test]
fn an_unreachable_pose_names_leg_and_reason() {
    let g = Geometry::with_default_legs(0.2, 0.05, 0.3, 0.8).unwrap();
    // Far to the side of leg 1: |p . y_1| = 1 > b.
    let e = ik::theta1(&g, [0.0, 1.0, -0.5], Branch::OUT).unwrap_err();
    assert_eq!(e.reason, Reason::ForearmTooShortAcrossY);
    assert_eq!(e.leg, Some(0));
    assert!((e.by - 0.2).abs() < 1e-12);
    assert_eq!(
        e.to_string(),
        "leg 1: forearm too short across y_1 (|p . y_1| > b), missed by 2.000e-1 m"
    );
    let e = ik::theta1(&g, [0.0, 0.0, -2.0], Branch::OUT).unwrap_err();
    assert_eq!(e.reason, Reason::TooFarInLegPlane);
    let e = ik::theta1(&g, [f64::NAN, 0.0, -0.5], Branch::OUT).unwrap_err();
    assert_eq!(e.reason, Reason::NonFiniteInput);
    let e = fk::position(&g, [0.0, f64::INFINITY, 0.0], Assembly::Below).unwrap_err();
    assert_eq!(e.reason, Reason::NonFiniteInput);
    // Both inputs of the assembly mode are checked.
    for p in [
        [f64::NAN, 0.0, -0.7],
        [0.0, f64::INFINITY, -0.7],
        [0.0, 0.0, f64::NEG_INFINITY],
    ] {
        let e = fk::assembly_of(&g, [0.3, 0.3, 0.3], p).unwrap_err();
        assert_eq!(e.reason, Reason::NonFiniteInput);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Any finite position: a fully finite chain, Jacobians and classification, or an error.
    #[test]
    fn inverse_kinematics_never_gives_nan(
        x in -3.0f64..3.0, y in -3.0f64..3.0, z in -3.0f64..3.0, index in 0u8..8,
        big_r in 0.02f64..0.5, r in 0.01f64..0.5, a in 0.05f64..1.0, b in 0.05f64..1.5,
    ) {
        let Ok(g) = Geometry::with_default_legs(big_r, r, a, b) else { return Ok(()) };
        if let Ok(chain) = ik::chain(&g, [x, y, z], Branch::from_index(index).unwrap()) {
            prop_assert!(chain.theta1().iter().chain(&chain.theta2()).chain(&chain.theta3()).all(|v| v.is_finite()));
            let j = Jacobians::of(&g, &chain);
            prop_assert!(j.direct.iter().flatten().chain(&j.inverse).all(|v| v.is_finite()));
            let c = singularity::classify(&g, &chain, 1e-6);
            prop_assert!(c.det_direct.is_finite() && c.direct_sigma_min.is_finite());
            prop_assert!(!c.platform_to_joint_condition.is_nan() && !c.direct_condition.is_nan());
            // The maps give finite numbers or a SingularJacobian error.
            match j.joint_rates([0.1, 0.2, 0.3]) {
                Ok(v) => prop_assert!(v.iter().all(|x| x.is_finite())),
                Err(e) => prop_assert_eq!(e.reason, Reason::SingularJacobian),
            }
        }
    }

    /// Any finite actuated angles: a finite platform position, or an error.
    #[test]
    fn direct_kinematics_never_gives_nan(
        t1 in -10.0f64..10.0, t2 in -10.0f64..10.0, t3 in -10.0f64..10.0, above in any::<bool>(),
        big_r in 0.02f64..0.5, r in 0.01f64..0.5, a in 0.05f64..1.0, b in 0.05f64..1.5,
    ) {
        let Ok(g) = Geometry::with_default_legs(big_r, r, a, b) else { return Ok(()) };
        let mode = if above { Assembly::Above } else { Assembly::Below };
        if let Ok(chain) = fk::chain(&g, [t1, t2, t3], mode) {
            prop_assert!(chain.p.iter().chain(&chain.theta2()).chain(&chain.theta3()).all(|v| v.is_finite()));
        }
    }
}

/// Tripod lengths whose squares overflow are an error, never an infinite or NaN position
/// (found by fuzzing).
#[test]
fn tripod_lengths_that_overflow_are_an_error() {
    let g = clavel_core::Geometry::with_default_legs(0.2, 0.05, 0.3, 0.8).unwrap();
    for c in [[1e155, 1e155, 1e155], [1e200, 0.3, 0.3], [0.5, 0.5, 2e154]] {
        for mode in [clavel_core::Assembly::Below, clavel_core::Assembly::Above] {
            match clavel_core::tripod::position_from_lengths(&g, c, mode) {
                Ok(p) => assert!(p.iter().all(|x| x.is_finite()), "{c:?} -> {p:?}"),
                Err(e) => assert_eq!(e.reason, clavel_core::Reason::NonFiniteInput, "{c:?}"),
            }
        }
    }
}

/// A wrist so near the shoulder axis that |(cx, cz)|^2 underflows is on the axis, not a chain
/// of infinities and NaNs (found by fuzzing: a = b, the shoulder at the platform joint).
#[test]
fn a_wrist_a_hair_from_the_shoulder_axis_is_on_it() {
    let g = Geometry::with_default_legs(0.7, 0.7, 0.7, 0.7).unwrap();
    for x in [1.16e-101, 1e-160, 3e-200] {
        match ik::leg(&g, 0, [x, 0.0, 0.0], clavel_core::Knee::Out) {
            Ok(leg) => {
                assert!(
                    leg.theta2.is_finite() && leg.sin_theta2.is_finite(),
                    "{x}: {leg:?}"
                );
                assert!(
                    leg.forearm_dir.iter().all(|v| v.is_finite()),
                    "{x}: {leg:?}"
                );
            }
            Err(e) => assert_eq!(e.reason, Reason::WristOnShoulderAxis, "{x}"),
        }
    }
}
