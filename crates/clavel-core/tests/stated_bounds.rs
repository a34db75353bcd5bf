//! The model's stated bounds, at their edges, with the numbers the documentation states (not
//! read from the constants, so that a changed constant shows):
//! * directions of any length (docs: "any length; normalised when the geometry is built"):
//!   axes and zero directions scaled by 2^-1000 .. 2^1000 give the same robot, bit for bit;
//! * the reach tolerance (docs/CONVENTIONS.md, "Tolerances of the kinematics"): a square-root
//!   argument pushed below zero by at most 1e-12 of its scale ((a + b)^2 in the leg plane, b^2
//!   across y_i, b^2 for the sphere intersection) is clamped, beyond that refused: tested at half
//!   and twice that;
//! * the lengths a geometry accepts, 1e-30 to 1e30 m (geometry::LENGTH_RANGE's documentation):
//!   both ends accepted, the next double beyond refused.

use clavel_core::{
    geometry::DEFAULT_LEG_ANGLES, ik, spheres, Geometry, GeometryError, Knee, Leg, Reason,
};

/// The stated reach tolerance, relative.
const STATED_TOLERANCE: f64 = 1e-12;

fn legs() -> [Leg; 3] {
    DEFAULT_LEG_ANGLES.map(|phi| Leg::ideal(0.2, 0.05, 0.3, 0.8, phi + 0.1))
}

#[test]
fn directions_of_any_length_give_the_same_robot_bit_for_bit() {
    let reference = Geometry::from_legs(legs()).unwrap();
    let p = [0.05, -0.02, -0.7];
    for exponent in [-1000, -500, -60, 60, 500, 1000] {
        let s = 2f64.powi(exponent);
        let scaled = legs().map(|l| Leg {
            axis: l.axis.map(|x| x * s),
            zero_direction: l.zero_direction.map(|x| x * s),
            ..l
        });
        let g = Geometry::from_legs(scaled)
            .unwrap_or_else(|e| panic!("directions scaled by 2^{exponent}: {e}"));
        for leg in 0..3 {
            assert_eq!(
                g.frame(leg),
                reference.frame(leg),
                "2^{exponent}, leg {leg}"
            );
        }
        assert_eq!(
            ik::theta1(&g, p, clavel_core::Branch::OUT),
            ik::theta1(&reference, p, clavel_core::Branch::OUT)
        );
    }
}

/// Leg 0 of the robot with its wrist at `w` in its leg frame (the platform at w - offset, leg 0
/// being the paper's leg at phi = 0, whose frame is the base frame's axes).
fn leg0(g: &Geometry, w: [f64; 3]) -> Result<(), Reason> {
    let f = g.frame(0);
    assert_eq!(
        (f.x, f.y, f.z),
        ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0])
    );
    let p = [w[0] - f.offset[0], w[1] - f.offset[1], w[2] - f.offset[2]];
    ik::leg(g, 0, p, Knee::Out)
        .map(|_| ())
        .map_err(|e| e.reason)
}

#[test]
fn the_reach_tolerance_is_the_stated_one_part_in_1e12() {
    let (a, b) = (0.3, 0.8);
    let g = Geometry::with_default_legs(0.2, 0.05, a, b).unwrap();
    for (k, expected) in [(0.5, Ok(())), (2.0, Err(()))] {
        let d = k * STATED_TOLERANCE;
        // In the leg plane, beyond the outer reach: |w|^2 = (a + b)^2 (1 + d) (y = 0, so rho = b).
        let r = (a + b) * (1.0 + d).sqrt();
        let (s, c) = (0.6f64, 0.8f64);
        let outer = leg0(&g, [r * c, 0.0, -r * s]);
        assert_eq!(
            outer.map_err(|_| ()),
            expected,
            "outer reach, {k} x the tolerance"
        );
        if expected.is_err() {
            assert_eq!(outer, Err(Reason::TooFarInLegPlane));
        }
        // Inside the inner reach: |w|^2 = (b - a)^2 - d (a + b)^2 (the tolerance is of (a + b)^2
        // there too).
        let miss = d * (a + b) * (a + b);
        let r = ((b - a) * (b - a) - miss).sqrt();
        let inner = leg0(&g, [r * c, 0.0, -r * s]);
        assert_eq!(
            inner.map_err(|_| ()),
            expected,
            "inner reach, {k} x the tolerance"
        );
        if expected.is_err() {
            assert_eq!(inner, Err(Reason::TooCloseInLegPlane));
        }
        // Across y_i: |y| = b sqrt(1 + d) (rho^2 = b^2 - y^2 = -d b^2), the wrist at distance a
        // in the leg plane (where rho = 0 reaches).
        let y = b * (1.0 + d).sqrt();
        let across = leg0(&g, [a * c, y, -a * s]);
        assert_eq!(
            across.map_err(|_| ()),
            expected,
            "across y, {k} x the tolerance"
        );
        if expected.is_err() {
            assert_eq!(across, Err(Reason::ForearmTooShortAcrossY));
        }
        // Three unit spheres whose centres lie on a circle of radius sqrt(1 + d): the common
        // point misses by h^2 = -d.
        let rc = (1.0 + d).sqrt();
        let centres = [0.0f64, 2.0, 4.0].map(|k| {
            let t = k * std::f64::consts::FRAC_PI_3;
            [rc * t.cos(), rc * t.sin(), -0.5]
        });
        let code = spheres::intersect(centres, [1.0; 3]).code;
        let want = if expected.is_ok() {
            0
        } else {
            Reason::ForearmsCannotMeet as u8
        };
        assert_eq!(code, want, "sphere intersection, {k} x the tolerance");
    }
}

#[test]
fn lengths_are_accepted_from_1e_minus_30_to_1e30_metres() {
    let (lo, hi) = (1e-30, 1e30);
    assert!(Geometry::with_default_legs(0.2, lo, 0.3, 0.8).is_ok());
    assert!(Geometry::with_default_legs(0.2, 0.05, hi, hi).is_ok());
    for (r, a) in [(lo.next_down(), 0.3), (0.05, hi.next_up())] {
        match Geometry::with_default_legs(0.2, r, a, 0.8) {
            Err(GeometryError::OutOfRange { .. }) => {}
            other => panic!("platform radius {r:e}, upper arm {a:e}: {other:?}"),
        }
    }
}
