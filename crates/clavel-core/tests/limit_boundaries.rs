//! Joint limits at their exact boundaries: a limit is "at most" (a cone) or a closed range (the
//! actuator), so a pose exactly on it is accepted and one just beyond it refused, by the inverse
//! and the direct kinematics, scalar and batch alike.
//!
//! The poses are built so that the quantity each limit compares is known exactly, without
//! reading it from the code under test:
//! * the legs' frames are axis-aligned (zero directions +-x and +y, axes along the base axes), the
//!   shoulders coincide with the platform joints, a = 1/4 and b = 1/2; at p = (0, 1/4, -1/2) the
//!   leg along +y has theta1 = 0 and its forearm vertical, (0, 0, -1/2) in its leg frame, and
//!   every step of the inverse kinematics of that leg is exact (dyadic numbers);
//! * the platform axis 3 x + 4 z and the elbow axis (3, 0, -4) (arm frame) make the cosine of
//!   the cone angle 4/5, and the only rounding on the way is that of 1 / |(3/4, 0, 1)| = 1 / 1.25:
//!   the cosine the limit sees is the double nearest 0.8;
//! * the cone half-angle is then chosen as the smallest double whose cosine (the core's own
//!   cosine, which the limits use) is that double: exactly on the boundary;
//! * the actuator's range ends are theta1 as the unlimited kinematics give it, read back bit
//!   for bit.

use clavel_core::batch::{self, Analysis};
use clavel_core::{fk, ik, Assembly, Branch, Geometry, Leg, Limits, PoseError, Reason};

const A: f64 = 0.25;
const B: f64 = 0.5;
const R: f64 = 0.25;
/// The pose: leg `tested` (zero direction +y) at theta1 = 0, its forearm vertical.
const P: [f64; 3] = [0.0, A, -B];
/// The cosine of the cone angle at P, 4/5 (rounded once).
const COS: f64 = 0.8;

/// The robot whose leg `tested` points along +y, the others along +x and -x.
fn robot(tested: usize) -> Geometry {
    let leg = |x: [f64; 3], axis: [f64; 3]| Leg {
        shoulder: x.map(|v| R * v),
        axis,
        zero_direction: x,
        upper_arm: A,
        forearm: B,
        platform_joint: x.map(|v| R * v),
    };
    let py = leg([0.0, 1.0, 0.0], [1.0, 0.0, 0.0]);
    let px = leg([1.0, 0.0, 0.0], [0.0, -1.0, 0.0]);
    let mx = leg([-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
    let legs = match tested {
        0 => [py, px, mx],
        1 => [px, py, mx],
        _ => [px, mx, py],
    };
    let g = Geometry::from_legs(legs).unwrap();
    // The premises of the exact construction: the tested leg's frame is (y, -x, z) exactly.
    let f = g.frame(tested);
    assert_eq!(
        (f.x, f.y, f.z),
        ([0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
    );
    assert_eq!(f.offset.map(f64::abs), [0.0; 3]);
    g
}

/// The smallest double whose cosine, as the core computes it, is `c` (searched within a few
/// hundred ulps of acos(c)).
fn angle_with_cosine(c: f64) -> f64 {
    let mut x = libm::acos(c);
    for _ in 0..200 {
        x = x.next_down();
    }
    for _ in 0..400 {
        if clavel_core::math::cos(x) == c {
            assert!(clavel_core::math::cos(x.next_down()) > c);
            return x;
        }
        x = x.next_up();
    }
    panic!("no double near acos({c}) has the core's cosine {c}");
}

/// The status (0 or the code) of the pose p / the angles theta1 by every route: the scalar
/// inverse kinematics (theta1, chain, leg by leg), the batch kernels (theta1, chain, analysis)
/// with the pose in every lane of a chunk and beyond, the scalar direct kinematics (position,
/// chain) and its batch kernel.
fn statuses(g: &Geometry, p: [f64; 3], theta1: [f64; 3]) -> Vec<(&'static str, u8)> {
    let code = |r: Result<(), PoseError>| r.err().map_or(0, |e| e.code());
    let mut out = vec![
        (
            "ik::theta1",
            code(ik::theta1(g, p, Branch::OUT).map(|_| ())),
        ),
        ("ik::chain", code(ik::chain(g, p, Branch::OUT).map(|_| ()))),
        (
            "fk::position",
            code(fk::position(g, theta1, Assembly::Below).map(|_| ())),
        ),
        (
            "fk::chain",
            code(fk::chain(g, theta1, Assembly::Below).map(|_| ())),
        ),
    ];
    let first_leg_error = (0..3)
        .map(|leg| ik::leg(g, leg, p, clavel_core::Knee::Out))
        .find_map(|r| r.err());
    out.push(("ik::leg", first_leg_error.map_or(0, |e| e.code())));
    let n = batch::CHUNK + 3;
    let ps: Vec<f64> = (0..n).flat_map(|_| p).collect();
    let ts: Vec<f64> = (0..n).flat_map(|_| theta1).collect();
    let mut st = vec![0u8; n];
    let uniform = |name: &'static str, st: &[u8], out: &mut Vec<(&'static str, u8)>| {
        assert!(
            st.iter().all(|s| *s == st[0]),
            "{name}: lanes differ {st:?}"
        );
        out.push((name, st[0]));
    };
    let mut t = vec![0.0; 3 * n];
    batch::ik_theta1(g, Branch::OUT, &ps, &mut t, &mut st);
    uniform("batch::ik_theta1", &st, &mut out);
    let (mut t1, mut t2, mut t3) = (vec![0.0; 3 * n], vec![0.0; 3 * n], vec![0.0; 3 * n]);
    batch::ik_chain(g, Branch::OUT, &ps, [&mut t1, &mut t2, &mut t3], &mut st);
    uniform("batch::ik_chain", &st, &mut out);
    let (mut dp, mut dt, mut cond) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut lm, mut mu, mut kind) = (vec![0.0; n], vec![0.0; n], vec![0u8; n]);
    let analysis = Analysis {
        theta: [&mut t1, &mut t2, &mut t3],
        det_direct: &mut dp,
        det_inverse: &mut dt,
        condition: &mut cond,
        leg_measure_min: &mut lm,
        measure: &mut mu,
        kind: &mut kind,
        status: &mut st,
    };
    batch::analyse(g, Branch::OUT, 1e-6, &ps, analysis);
    uniform("batch::analyse", &st, &mut out);
    let mut q = vec![0.0; 3 * n];
    batch::fk_position(g, Assembly::Below, &ts, &mut q, &mut st);
    uniform("batch::fk_position", &st, &mut out);
    out
}

/// Every route gives `expected`.
fn assert_all(g: &Geometry, theta1: [f64; 3], expected: u8, what: &str) {
    for (route, status) in statuses(g, P, theta1) {
        assert_eq!(
            status,
            expected,
            "{what}: {route} gave {:?}",
            PoseError::decode(status)
        );
    }
}

fn refused(reason: Reason, leg: usize) -> u8 {
    PoseError::leg(reason, leg, 0.0).code()
}

/// The angles at P, read back from the unlimited kinematics; the premises: the tested leg at
/// exactly theta1 = 0, and the direct kinematics returning P itself (so that it sees the same
/// forearm).
fn angles(g: &Geometry, tested: usize) -> [f64; 3] {
    let theta1 = ik::theta1(g, P, Branch::OUT).unwrap();
    assert_eq!(theta1[tested], 0.0);
    assert_eq!(fk::position(g, theta1, Assembly::Below).unwrap(), P);
    theta1
}

#[test]
fn a_platform_cone_accepts_a_forearm_exactly_at_its_half_angle_and_refuses_one_beyond() {
    let cone = angle_with_cosine(COS);
    assert!((cone - (4.0f64 / 5.0).acos()).abs() < 1e-15);
    for leg in 0..3 {
        let g = robot(leg);
        let theta1 = angles(&g, leg);
        // The platform axis 3 x_i + 4 z: (0, 3, 4) for the leg along +y.
        let with = |c: f64| {
            let mut limits = Limits::NONE;
            limits.platform_cone[leg] = c;
            limits.platform_axis[leg] = [0.0, 3.0, 4.0];
            g.with_limits(limits).unwrap()
        };
        assert_all(&with(cone), theta1, 0, &format!("leg {leg} at the cone"));
        assert_all(
            &with(cone.next_up()),
            theta1,
            0,
            &format!("leg {leg} inside"),
        );
        let beyond = refused(Reason::PlatformConeLimit, leg);
        assert_all(
            &with(cone.next_down()),
            theta1,
            beyond,
            &format!("leg {leg} one ulp beyond"),
        );
        assert_all(
            &with(cone - 1e-9),
            theta1,
            beyond,
            &format!("leg {leg} 1e-9 rad beyond"),
        );
    }
}

#[test]
fn an_elbow_cone_accepts_a_forearm_exactly_at_its_half_angle_and_refuses_one_beyond() {
    let cone = angle_with_cosine(COS);
    for leg in 0..3 {
        let g = robot(leg);
        let theta1 = angles(&g, leg);
        // The elbow axis (3, 0, -4) in the arm frame (along the arm, y_i, the arm's motion): at
        // theta1 = 0 the leg frame's (3, 0, -4), 4/5 from the forearm (0, 0, -1/2).
        let with = |c: f64| {
            let mut limits = Limits::NONE;
            limits.elbow_cone[leg] = c;
            limits.elbow_axis[leg] = [3.0, 0.0, -4.0];
            g.with_limits(limits).unwrap()
        };
        assert_all(&with(cone), theta1, 0, &format!("leg {leg} at the cone"));
        assert_all(
            &with(cone.next_up()),
            theta1,
            0,
            &format!("leg {leg} inside"),
        );
        let beyond = refused(Reason::ElbowConeLimit, leg);
        assert_all(
            &with(cone.next_down()),
            theta1,
            beyond,
            &format!("leg {leg} one ulp beyond"),
        );
        assert_all(
            &with(cone - 1e-9),
            theta1,
            beyond,
            &format!("leg {leg} 1e-9 rad beyond"),
        );
    }
}

#[test]
fn a_forearm_along_its_cone_axis_is_inside_the_smallest_cone() {
    // Angle 0 exactly (cosine 1: the forearm vertical, the default axes): inside any cone, the
    // smallest included, whose cosine rounds to 1 as well.
    for leg in 0..3 {
        let g = robot(leg);
        let theta1 = angles(&g, leg);
        for cone in [1e-9, f64::MIN_POSITIVE] {
            assert_eq!(clavel_core::math::cos(cone), 1.0);
            let mut limits = Limits::NONE;
            limits.platform_cone[leg] = cone;
            limits.elbow_cone[leg] = cone;
            assert_all(
                &g.with_limits(limits).unwrap(),
                theta1,
                0,
                &format!("leg {leg} cone {cone:e}"),
            );
        }
    }
}

#[test]
fn an_actuator_range_is_closed_at_both_ends() {
    for tested in 0..3 {
        let g = robot(tested);
        let theta1 = angles(&g, tested);
        // Every leg's range, at its own angle (0 for the tested leg, about -0.52 for the others).
        for leg in 0..3 {
            let t = theta1[leg];
            let with = |lo: f64, hi: f64| {
                let mut limits = Limits::NONE;
                limits.actuator[leg] = [lo, hi];
                g.with_limits(limits).unwrap()
            };
            let what = |end: &str| format!("robot {tested}, leg {leg}, theta1 {t:e}: {end}");
            assert_all(&with(t, t + 1.0), theta1, 0, &what("at the lower end"));
            assert_all(&with(t - 1.0, t), theta1, 0, &what("at the upper end"));
            let beyond = refused(Reason::ActuatorLimit, leg);
            let up = t.next_up();
            let down = t.next_down();
            assert_all(
                &with(up, t + 1.0),
                theta1,
                beyond,
                &what("one ulp below the range"),
            );
            assert_all(
                &with(t - 1.0, down),
                theta1,
                beyond,
                &what("one ulp above the range"),
            );
            assert_all(
                &with(t + 1e-9, t + 1.0),
                theta1,
                beyond,
                &what("1e-9 below"),
            );
            assert_all(
                &with(t - 1.0, t - 1e-9),
                theta1,
                beyond,
                &what("1e-9 above"),
            );
        }
    }
}
