//! The singularity measure mu = min(min_i |sin theta2_i sin theta3_i|, sigma_min(J_p)) and its
//! direct term, the smallest singular value in closed form (linalg::smallest_singular_value):
//! against matrices of chosen singular values, Jacobi's singular values, hand-built singular and
//! orthonormal matrices, and poses whose distance to a singularity is known by construction.

mod common;
use clavel_core::math::Mat3;
use clavel_core::singularity::{self, classify, MEASURE_MIN};
use clavel_core::{ik, linalg, Branch, Geometry, Jacobians, DEFAULT_TOLERANCE};
use common::Rng;

const EPS: f64 = f64::EPSILON;

/// The documented absolute bound of the direct term, in units of eps sigma_1.
const BOUND: f64 = 16.0;

/// A random rotation, from a random unit quaternion.
fn random_rotation(rng: &mut Rng) -> Mat3 {
    let q = loop {
        let q = [0; 4].map(|_| rng.uniform(-1.0, 1.0));
        let n2: f64 = q.iter().map(|x| x * x).sum();
        if n2 > 0.01 && n2 < 1.0 {
            break q.map(|x| x / n2.sqrt());
        }
    };
    let [w, x, y, z] = q;
    [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ]
}

/// U diag(s) V^T.
fn with_singular_values(u: &Mat3, s: [f64; 3], v: &Mat3) -> Mat3 {
    let mut m = [[0.0; 3]; 3];
    for (i, row) in m.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = (0..3).map(|k| u[i][k] * s[k] * v[j][k]).sum();
        }
    }
    m
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let n = norm(v);
    v.map(|x| x / n)
}

fn random_unit(rng: &mut Rng) -> [f64; 3] {
    loop {
        let v = [0; 3].map(|_| rng.uniform(-1.0, 1.0));
        let n = norm(v);
        if n > 0.1 && n < 1.0 {
            return v.map(|x| x / n);
        }
    }
}

#[test]
fn closed_form_matches_chosen_singular_values() {
    // m = U diag(s) V^T, sigma_3 from 1 down to 1e-14 (and 0), a nearly repeated or repeated
    // bottom pair, a repeated top pair. Rounding m's entries moves its singular values by up to
    // about 3 eps |m| (Weyl), so the chosen s are compared within BOUND eps sigma_1 plus that;
    // Jacobi's on the same rounded matrix within BOUND eps sigma_1.
    let mut rng = Rng::new(71);
    let (mut by_closed_form, mut worst) = (0, 0.0f64);
    for case in 0..50_000 {
        let s1 = rng.uniform(0.5, 1.7);
        let s3 = match case % 5 {
            0 => 0.0,
            1 => 10f64.powf(-rng.uniform(0.0, 14.0)) * s1,
            _ => rng.uniform(0.0, 1.0) * s1,
        };
        let s2 = match case % 4 {
            0 => s3 * (1.0 + 10f64.powf(-rng.uniform(0.0, 12.0))), // nearly repeated bottom
            1 => s1,                                               // repeated top
            _ => rng.uniform(s3, s1),
        }
        .min(s1);
        let (u, v) = (random_rotation(&mut rng), random_rotation(&mut rng));
        let m = with_singular_values(&u, [s1, s2, s3], &v);
        let got = linalg::smallest_singular_value(&m);
        let jacobi = linalg::singular_values(&m)[2];
        let construction = 3.0 * EPS * s1 * 3.0;
        assert!(
            (got - s3).abs() <= BOUND * EPS * s1 + construction,
            "case {case}: {got} vs chosen {s3} (s = {:?})",
            [s1, s2, s3]
        );
        let (closed, accurate) = linalg::smallest_singular_value_closed_form(&m);
        if accurate {
            by_closed_form += 1;
            let e = (closed - jacobi).abs() / (EPS * s1);
            worst = worst.max(e);
            assert!(
                e <= BOUND,
                "case {case}: closed form {closed} vs Jacobi {jacobi}: {e} eps sigma_1"
            );
            assert_eq!(got.to_bits(), closed.to_bits(), "case {case}");
        } else {
            assert_eq!(got.to_bits(), jacobi.to_bits(), "case {case}");
        }
    }
    // Most cases are the closed form's own (the others have a nearly repeated bottom pair).
    assert!(
        by_closed_form > 30_000,
        "{by_closed_form} by the closed form"
    );
    assert!(worst > 0.0);
}

#[test]
fn closed_form_matches_jacobi_on_unit_rows_near_coplanar() {
    // J_p's rows are unit vectors: r_2 is tilted out of the plane of r_0, r_1 by an angle t
    // from 1e-15 to 1 rad. sigma_3 is then at most sin t (moving r_2 into the plane makes the
    // matrix singular) and at least |det m| / sigma_1^2 (|det m| = sigma_1 sigma_2 sigma_3 with
    // sigma_2 <= sigma_1), where |det m| = sin t |r_0 x r_1| by construction.
    let mut rng = Rng::new(72);
    for case in 0..50_000 {
        let r0 = random_unit(&mut rng);
        let r1 = random_unit(&mut rng);
        let n = clavel_core::math::cross(r0, r1);
        if norm(n) < 0.05 {
            continue;
        }
        let n = unit(n);
        let t = 10f64.powf(-rng.uniform(0.0, 15.0));
        let (a, b) = (rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
        let inplane = unit([0, 1, 2].map(|k| a * r0[k] + b * r1[k]));
        let r2 = [0, 1, 2].map(|k| t.cos() * inplane[k] + t.sin() * n[k]);
        let m = [r0, r1, r2];
        let got = linalg::smallest_singular_value(&m);
        let jacobi = linalg::singular_values(&m)[2];
        let s1 = linalg::singular_values(&m)[0];
        assert!(
            (got - jacobi).abs() <= BOUND * EPS * s1,
            "case {case}: {got} vs Jacobi {jacobi}, tilt {t}"
        );
        // Moving r_2 by sin t (into the plane) makes m singular: sigma_3 <= sin t (+ rounding).
        assert!(got <= t.sin() + BOUND * EPS, "case {case}: {got} > sin {t}");
        // |det m| = sin t |r_0 x r_1| = sigma_1 sigma_2 sigma_3 <= sigma_1^2 sigma_3.
        let det = t.sin() * norm(clavel_core::math::cross(r0, r1));
        assert!(
            got >= det / (s1 * s1) - BOUND * EPS * s1,
            "case {case}: {got} < {det} / sigma_1^2"
        );
    }
}

#[test]
fn orthonormal_rows_give_one_and_singular_rows_zero() {
    let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    assert_eq!(linalg::smallest_singular_value(&id), 1.0);
    assert_eq!(
        linalg::smallest_singular_value_closed_form(&id),
        (1.0, true)
    );
    // Permutations and signs: exactly 1.
    let perm = [[0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [-1.0, 0.0, 0.0]];
    assert_eq!(linalg::smallest_singular_value(&perm), 1.0);
    // Rotations: 1 to rounding, and the measure (with unit leg measures) is at most 1.
    let mut rng = Rng::new(73);
    for _ in 0..10_000 {
        let q = random_rotation(&mut rng);
        let s = linalg::smallest_singular_value(&q);
        assert!((s - 1.0).abs() <= 8.0 * EPS, "{s}");
        let mu = singularity::measure(1.0, s);
        assert!((1.0 - 8.0 * EPS..=1.0).contains(&mu), "{mu}");
    }
    // Singular by construction, exactly: a zero column, two equal rows, a zero row, rank 1,
    // the zero matrix.
    let h = 0.5f64.sqrt();
    let cases: [Mat3; 5] = [
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [h, h, 0.0]],
        [[0.6, 0.0, 0.8], [0.6, 0.0, 0.8], [0.0, 1.0, 0.0]],
        [[0.6, 0.0, 0.8], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        [[0.6, 0.0, 0.8], [-0.6, 0.0, -0.8], [0.6, 0.0, 0.8]],
        [[0.0; 3]; 3],
    ];
    for m in cases {
        assert_eq!(linalg::smallest_singular_value(&m), 0.0, "{m:?}");
        assert_eq!(singularity::measure(1.0, 0.0), 0.0);
    }
    // A singular matrix known only to rounding: r_2 = (r_0 + r_1) / |r_0 + r_1| of random unit
    // rows has sigma_3 of order eps.
    for _ in 0..10_000 {
        let (r0, r1) = (random_unit(&mut rng), random_unit(&mut rng));
        let r2 = unit([0, 1, 2].map(|k| r0[k] + r1[k]));
        let s = linalg::smallest_singular_value(&[r0, r1, r2]);
        assert!(s <= BOUND * EPS, "{s}");
    }
}

#[test]
fn the_smallest_singular_value_scales_with_the_matrix() {
    // Scaling by a power of two scales sigma_3 exactly, also far from 1.
    let mut rng = Rng::new(74);
    for _ in 0..1000 {
        let m = [0; 3].map(|_| random_unit(&mut rng));
        let s = linalg::smallest_singular_value(&m);
        for k in [-900, -40, -1, 1, 40, 900] {
            let f = 2f64.powi(k);
            let scaled = m.map(|row| row.map(|x| x * f));
            assert_eq!(
                linalg::smallest_singular_value(&scaled).to_bits(),
                (s * f).to_bits()
            );
        }
    }
    let nan = [[f64::NAN, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    assert!(linalg::smallest_singular_value(&nan).is_nan());
}

fn default_robot() -> Geometry {
    Geometry::with_default_legs(0.2, 0.05, 0.3, 0.8).unwrap()
}

#[test]
fn the_stretched_pose_is_near_a_singularity_though_its_condition_number_is_small() {
    // Every leg stretched on the axis: |C_i' - A_i| = a + b in each leg plane, with
    // C_i - A_i = (r - R) x_i + z e_z, so z_s = -sqrt((a + b)^2 - (R - r)^2).
    let g = default_robot();
    let (big_r, r, a, b) = (0.2f64, 0.05f64, 0.3f64, 0.8f64);
    let z_s = -((a + b).powi(2) - (big_r - r).powi(2)).sqrt();
    // The pose, -1089.7 mm, 0.02 mm above it.
    let z = -1.0897;
    assert!((z - z_s).abs() < 3e-5);
    let chain = ik::chain(&g, [0.0, 0.0, z], Branch::OUT).unwrap();
    let j = Jacobians::of(&g, &chain);
    let c = classify(&g, &chain, DEFAULT_TOLERANCE);
    // The condition number does not see it (J_theta = eps I on the axis of a symmetric robot).
    assert!(j.platform_to_joint_condition() < 10.0);
    assert_eq!(c.kind, clavel_core::Kind::None);
    // The leg measure by the law of cosines in the leg plane (theta3 = pi/2 on the axis):
    // d^2 = a^2 + b^2 + 2 a b cos theta2.
    let d2 = (big_r - r).powi(2) + z * z;
    let cos2 = (d2 - a * a - b * b) / (2.0 * a * b);
    let expected = (1.0 - cos2 * cos2).sqrt();
    let mu = j.singularity_measure();
    assert!((mu - expected).abs() < 1e-9, "{mu} vs {expected}");
    assert!(mu < MEASURE_MIN && mu > 0.01);
    assert_eq!(mu.to_bits(), c.measure.to_bits());
    // The leg term is the smaller: J_p stays far from singular.
    assert!(j.direct_sigma_min() > 3.0 * MEASURE_MIN);
    // Approaching the stretched pose the measure falls to zero (as the square root of the
    // distance), and 0.5 mm above it is back above the threshold.
    let mut last = mu;
    for dz in [1e-5, 1e-7, 1e-9, 1e-11] {
        let chain = ik::chain(&g, [0.0, 0.0, z_s + dz], Branch::OUT).unwrap();
        let m = Jacobians::of(&g, &chain).singularity_measure();
        assert!(m < last, "{dz}: {m} >= {last}");
        last = m;
    }
    assert!(last < 1e-5);
    let chain = ik::chain(&g, [0.0, 0.0, z_s + 5e-4], Branch::OUT).unwrap();
    assert!(Jacobians::of(&g, &chain).singularity_measure() > MEASURE_MIN);
}

#[test]
fn the_measure_is_zero_at_a_type_2_singularity_and_its_direct_term_is_sigma_min() {
    // The default robot has det J_p = 0 on its lateral sphere (tests/golden, sing-type2-working):
    // scan the line p = (0, 0, -0.2) + s (-0.8, 0.6, 0) for the sign change of det J_p, bisect
    // it, and watch the direct term fall linearly with the distance.
    let g = default_robot();
    let at = |s: f64| [-0.8 * s, 0.6 * s, -0.2];
    let det = |s: f64| {
        ik::chain(&g, at(s), Branch::OUT)
            .map(|c| Jacobians::of(&g, &c).det_direct())
            .unwrap_or(f64::NAN)
    };
    let mut bracket = None;
    let mut s = 0.0;
    while s < 1.2 {
        let (d0, d1) = (det(s), det(s + 1e-3));
        if d0.is_finite() && d1.is_finite() && d0 * d1 < 0.0 {
            bracket = Some((s, s + 1e-3));
            break;
        }
        s += 1e-3;
    }
    let (mut lo, mut hi) = bracket.expect("a sign change of det J_p on the line");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if det(lo) * det(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    let chain = ik::chain(&g, at(lo), Branch::OUT).unwrap();
    let j = Jacobians::of(&g, &chain);
    assert!(
        j.singularity_measure() < 1e-13,
        "{}",
        j.singularity_measure()
    );
    assert!(
        (j.direct_sigma_min() - j.direct_singular_values()[2]).abs() < BOUND * EPS,
        "{} vs Jacobi {}",
        j.direct_sigma_min(),
        j.direct_singular_values()[2]
    );
    // 1e-6 m away the measure is of order 1e-6 (linear in the distance), far below MEASURE_MIN.
    let chain = ik::chain(&g, at(lo + 1e-6), Branch::OUT).unwrap();
    let mu = Jacobians::of(&g, &chain).singularity_measure();
    assert!(mu > 1e-9 && mu < 1e-4, "{mu}");
}

#[test]
fn the_measure_is_the_smaller_of_its_terms_on_random_poses() {
    // Against the terms computed by other routes: the leg measures from the passive angles'
    // sines, sigma_min(J_p) by Jacobi.
    let mut rng = Rng::new(75);
    let mut checked = 0;
    for _ in 0..300 {
        let g = common::random_geometry(&mut rng);
        let s = g.reach();
        for _ in 0..50 {
            let p = [
                rng.uniform(-s, s),
                rng.uniform(-s, s),
                rng.uniform(-s, 0.2 * s),
            ];
            let Ok(chain) = ik::chain(&g, p, Branch::OUT) else {
                continue;
            };
            let j = Jacobians::of(&g, &chain);
            let legs = chain
                .legs
                .map(|l| (l.sin_theta2 * l.sin_theta3).abs())
                .iter()
                .fold(f64::INFINITY, |a, b| a.min(*b));
            let direct = j.direct_singular_values()[2];
            let expected = legs.min(direct).min(1.0);
            let mu = j.singularity_measure();
            assert!((mu - expected).abs() <= 1e-12, "{mu} vs {expected}");
            assert!((0.0..=1.0).contains(&mu));
            checked += 1;
        }
    }
    assert!(checked > 2000, "{checked}");
}
