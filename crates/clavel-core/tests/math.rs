//! The core's own atan2 (both forms) and sin/cos polynomials against libm (itself within 1 ulp of the
//! correctly rounded value), over many random and special arguments.

mod common;
use clavel_core::math;
use common::Rng;

/// Distance in units in the last place between two finite doubles of the same sign.
fn ulps(a: f64, b: f64) -> u64 {
    if a == b {
        return 0;
    }
    let key = |x: f64| {
        let bits = x.to_bits() as i64;
        if bits < 0 {
            i64::MIN - bits
        } else {
            bits
        }
    };
    (key(a) - key(b)).unsigned_abs()
}

#[test]
fn atan2_is_within_three_ulps_of_libm() {
    let mut rng = Rng::new(99);
    let mut worst = 0;
    for k in 0..2_000_000 {
        let scale = 10f64.powf(rng.uniform(-6.0, 6.0));
        let (y, x) = if k % 2 == 0 {
            (
                rng.uniform(-1.0, 1.0) * scale,
                rng.uniform(-1.0, 1.0) * scale,
            )
        } else {
            (rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0) * scale)
        };
        let ours = math::atan2(y, x);
        let reference = libm::atan2(y, x);
        let d = if reference.abs() < 1e-300 {
            0
        } else {
            ulps(ours, reference)
        };
        worst = worst.max(d);
    }
    assert!(worst <= 3, "worst {worst} ulps");
    // Special values.
    for (y, x) in [
        (0.0, 1.0),
        (0.0, -1.0),
        (-0.0, -1.0),
        (1.0, 0.0),
        (-1.0, 0.0),
        (0.0, 0.0),
        (0.0, -0.0),
        (-0.0, -0.0),
        (1.0, 1.0),
        (-1.0, -1.0),
        (1e-300, 1.0),
        (1.0, 1e-300),
    ] {
        let (ours, reference) = (math::atan2(y, x), libm::atan2(y, x));
        assert!(
            ulps(ours, reference) <= 1 && ours.is_sign_negative() == reference.is_sign_negative(),
            "atan2({y}, {x}) = {ours} vs {reference}"
        );
    }
}

#[test]
fn atan2_scalar_gives_atan2s_bits() {
    let mut rng = Rng::new(7);
    let mut special = vec![0.0, -0.0, 1.0, -1.0, 1e-310, -1e-310, 5e-324, 1e300, -1e300];
    // Both sides of the reduction's boundary tan(pi/8) and of |y| = |x|.
    let t8 = (std::f64::consts::PI / 8.0).tan();
    for t in [t8, 1.0] {
        for k in -3..=3 {
            special.push(t + k as f64 * f64::EPSILON);
        }
    }
    let mut pairs: Vec<(f64, f64)> = Vec::new();
    for &y in &special {
        for &x in &special {
            pairs.push((y, x));
            pairs.push((-y, x));
            pairs.push((y, -x));
        }
    }
    for _ in 0..1_000_000 {
        let scale = 10f64.powf(rng.uniform(-8.0, 8.0));
        pairs.push((rng.uniform(-1.0, 1.0) * scale, rng.uniform(-1.0, 1.0)));
    }
    for (y, x) in pairs {
        let (v, s) = (math::atan2(y, x), math::atan2_scalar(y, x));
        assert_eq!(
            v.to_bits(),
            s.to_bits(),
            "atan2({y:e}, {x:e}): {v:e} vs {s:e}"
        );
    }
}

#[test]
fn sin_cos_are_within_two_ulps_of_libm() {
    let mut rng = Rng::new(98);
    let mut worst = (0, 0);
    for _ in 0..2_000_000 {
        let x = rng.uniform(-1.0, 1.0) * 10f64.powf(rng.uniform(-8.0, 6.0));
        let (s, c) = math::sin_cos(x);
        // Near a zero of sin or cos the absolute error is what matters: compare to 2 ulp of 1.
        let err = |ours: f64, reference: f64| {
            if reference.abs() < 1e-3 {
                ((ours - reference).abs() / f64::EPSILON).ceil() as u64
            } else {
                ulps(ours, reference)
            }
        };
        worst.0 = worst.0.max(err(s, libm::sin(x)));
        worst.1 = worst.1.max(err(c, libm::cos(x)));
    }
    assert!(
        worst.0 <= 2 && worst.1 <= 2,
        "worst (sin, cos) = {worst:?} ulps"
    );
    assert_eq!(math::sin_cos(0.0), (0.0, 1.0));
    assert_eq!(math::sin_cos(1e7), (libm::sin(1e7), libm::cos(1e7)));
}
