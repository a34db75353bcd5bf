//! The golden table (tests/golden/golden.json), derived independently at 50 digits with mpmath,
//! against the core. The same table is read by the Python tests.

use clavel_core::{
    fk, ik, singularity::classify, tripod, Assembly, Branch, Geometry, Jacobians, Kind, Knee,
    Reason, DEFAULT_TOLERANCE,
};
use serde_json::Value;

fn table() -> Value {
    let text = include_str!("../../../tests/golden/golden.json");
    serde_json::from_str(text).expect("golden.json parses")
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().expect("array of 3");
    [0, 1, 2].map(|i| a[i].as_f64().expect("number"))
}

fn mat3(v: &Value) -> [[f64; 3]; 3] {
    let a = v.as_array().expect("3 rows");
    [0, 1, 2].map(|i| vec3(&a[i]))
}

fn geometry(t: &Value, name: &str) -> Geometry {
    let g = &t["geometries"][name];
    let f = |k: &str| g[k].as_f64().unwrap();
    Geometry::new(f("R"), f("r"), f("a"), f("b"), vec3(&g["leg_angles"])).unwrap()
}

fn branch(v: &Value) -> Branch {
    let a = v.as_array().unwrap();
    Branch([0, 1, 2].map(|i| if a[i] == "in" { Knee::In } else { Knee::Out }))
}

/// |x - y| <= tol * max(1, |y|).
fn close(x: f64, y: f64, tol: f64) -> bool {
    (x - y).abs() <= tol * y.abs().max(1.0)
}

fn assert_close3(x: [f64; 3], y: [f64; 3], tol: f64, what: &str) {
    for i in 0..3 {
        assert!(close(x[i], y[i], tol), "{what}[{i}]: {} vs {}", x[i], y[i]);
    }
}

#[test]
fn every_branch_of_every_case_matches_the_table() {
    let t = table();
    let cases = t["cases"].as_array().unwrap();
    let force = vec3(&t["F"]);
    let velocity = vec3(&t["v"]);
    let mut rows = 0;
    for case in cases {
        let g = geometry(&t, case["geometry"].as_str().unwrap());
        let p = vec3(&case["p"]);
        for b in case["branches"].as_array().unwrap() {
            let id = format!("{} {}", case["id"], b["branch"]);
            let chain = ik::chain(&g, p, branch(&b["branch"])).unwrap();
            assert_close3(chain.theta1(), vec3(&b["theta1"]), 1e-12, &id);
            assert_close3(chain.theta2(), vec3(&b["theta2"]), 1e-12, &id);
            assert_close3(chain.theta3(), vec3(&b["theta3"]), 1e-12, &id);
            let j = Jacobians::of(&g, &chain);
            let jp = mat3(&b["Jp"]);
            for (row, expected) in j.direct.iter().zip(jp) {
                assert_close3(*row, expected, 1e-12, &id);
            }
            assert_close3(j.inverse, vec3(&b["Jtheta_diag"]), 1e-12, &id);
            assert!(
                close(j.det_direct(), b["det_Jp"].as_f64().unwrap(), 1e-12),
                "{id}"
            );
            assert!(
                close(j.det_inverse(), b["det_Jtheta"].as_f64().unwrap(), 1e-12),
                "{id}"
            );
            assert!(
                close(j.direct_condition(), b["Jp_cond2"].as_f64().unwrap(), 1e-11),
                "{id}"
            );
            assert!(close(
                j.direct_singular_values()[2],
                b["Jp_sigma_min"].as_f64().unwrap(),
                1e-12
            ));
            // The singularity measure from the table's own numbers: the leg measures
            // |J_theta_ii| / a and the 50-digit sigma_min(J_p).
            let sigma = b["Jp_sigma_min"].as_f64().unwrap();
            assert!(close(j.direct_sigma_min(), sigma, 1e-12), "{id}");
            let a = t["geometries"][case["geometry"].as_str().unwrap()]["a"]
                .as_f64()
                .unwrap();
            let legs = vec3(&b["Jtheta_diag"]).map(|d| (d / a).abs());
            let mu = legs[0].min(legs[1]).min(legs[2]).min(sigma);
            assert!(close(j.singularity_measure(), mu, 1e-12), "{id}");
            assert!(close(
                j.platform_to_joint_condition(),
                b["J_cond2"].as_f64().unwrap(),
                1e-11
            ));
            let sv = j.platform_to_joint_singular_values().unwrap();
            assert!(
                close(sv[2], b["J_sigma_min"].as_f64().unwrap(), 1e-11),
                "{id}"
            );
            assert_close3(j.joint_torques(force).unwrap(), vec3(&b["tau"]), 1e-11, &id);
            assert_close3(
                j.joint_rates(velocity).unwrap(),
                vec3(&b["theta1_dot"]),
                1e-11,
                &id,
            );
            rows += 1;
        }
        // Direct kinematics: both modes from the all-out theta1.
        let out = &case["branches"][0];
        let theta1 = vec3(&out["theta1"]);
        let mode = |s: &Value| {
            if s == "above" {
                Assembly::Above
            } else {
                Assembly::Below
            }
        };
        let a = &case["assembly"];
        assert_close3(
            fk::position(&g, theta1, mode(&a["mode_of_p"])).unwrap(),
            p,
            1e-12,
            "fk",
        );
        assert_close3(
            fk::position(&g, theta1, mode(&a["other_mode"])).unwrap(),
            vec3(&a["other_p"]),
            1e-12,
            "fk other mode",
        );
        assert_eq!(
            fk::assembly_of(&g, theta1, p).unwrap(),
            mode(&a["mode_of_p"])
        );
        // The intermediate Jacobians.
        let m = clavel_core::jacobian::Intermediate::at(&g, p).unwrap();
        let tri = &case["tripod"];
        assert_close3(m.lengths, vec3(&tri["c_len"]), 1e-12, "c_len");
        for r in 0..3 {
            assert_close3(m.direct[r], mat3(&tri["Jp_int"])[r], 1e-12, "Jp_int");
        }
        assert!(close(
            m.det_direct(),
            tri["det_Jp_int"].as_f64().unwrap(),
            1e-12
        ));
        assert_close3(m.inverse, vec3(&tri["Jc_int_diag"]), 1e-12, "Jc_int");
    }
    assert_eq!(rows, 8 * cases.len());
    assert!(cases.len() >= 40);
}

#[test]
fn unreachable_cases_report_the_first_failing_leg_and_its_reason() {
    let t = table();
    for case in t["unreachable"].as_array().unwrap() {
        let g = geometry(&t, case["geometry"].as_str().unwrap());
        let p = vec3(&case["p"]);
        let first = &case["unreachable_legs"][0];
        let leg = first["leg"].as_u64().unwrap() as u8 - 1;
        let reason = match first["reason"].as_str().unwrap() {
            "across_y" => Reason::ForearmTooShortAcrossY,
            "too_far" => Reason::TooFarInLegPlane,
            "too_close" => Reason::TooCloseInLegPlane,
            other => panic!("unknown reason {other}"),
        };
        // Reachability of a leg does not depend on its knee: every branch fails the same way.
        for index in 0..8 {
            let e = ik::theta1(&g, p, Branch::from_index(index).unwrap()).unwrap_err();
            assert_eq!((e.reason, e.leg), (reason, Some(leg)), "{}", case["id"]);
            assert!(e.by > 0.0);
        }
    }
}

#[test]
fn singular_poses_get_the_tabulated_verdict_and_conditions() {
    let t = table();
    for case in t["singular"].as_array().unwrap() {
        let id = case["id"].as_str().unwrap();
        let g = geometry(&t, case["geometry"].as_str().unwrap());
        if !case["rounded_p_reachable"].as_bool().unwrap() {
            continue;
        }
        let p = vec3(&case["p"]);
        // Where the table leaves a knee open (both coincide) take "out".
        let knees = case["branch"].as_array().unwrap();
        let b = Branch([0, 1, 2].map(|i| {
            if knees[i] == "in" {
                Knee::In
            } else {
                Knee::Out
            }
        }));
        let chain = ik::chain(&g, p, b).unwrap();
        let c = classify(&g, &chain, DEFAULT_TOLERANCE);
        let expected = match case["verdict"].as_str().unwrap() {
            "inverse" => Kind::Inverse,
            "direct" => Kind::Direct,
            "combined" => Kind::Combined,
            other => panic!("{other}"),
        };
        assert_eq!(c.kind, expected, "{id}: {c:?}");
        // The singularity measure is zero there, to the rounding of the pose (the README's
        // tolerance of the type-1 measures, 1e-7).
        assert!(c.measure <= 1e-7, "{id}: measure {}", c.measure);
        let legs = |k: &str| -> [bool; 3] {
            let l: Vec<u64> = case["conditions"][k]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_u64().unwrap())
                .collect();
            [1, 2, 3].map(|i| l.contains(&i))
        };
        assert_eq!(c.cond17, legs("17"), "{id} (17)");
        assert_eq!(c.cond18, legs("18"), "{id} (18)");
        assert_eq!(c.cond19, legs("19") == [true; 3], "{id} (19)");
        assert_eq!(c.cond20, legs("20") == [true; 3], "{id} (20)");
    }
}

#[test]
fn tripod_closed_form_matches_the_table() {
    let t = table();
    for case in t["tripod_closed_form"].as_array().unwrap() {
        let f = |k: &str| case[k].as_f64().unwrap();
        // The closed form reads only R, r and the leg angles; any arms that assemble will do.
        let g = Geometry::new(f("R"), f("r"), 0.3, 10.0, vec3(&case["leg_angles"])).unwrap();
        let p = tripod::position_from_lengths(&g, vec3(&case["c_len"]), Assembly::Below).unwrap();
        for i in 0..3 {
            let expected = vec3(&case["p_below"])[i];
            assert!((p[i] - expected).abs() < 1e-12, "{}: {p:?}", case["id"]);
        }
    }
}

/// The branch index of the table's per-leg knees, by the documented bits (bit i set: leg i knee
/// in), computed here without the crate's helpers.
fn index_of(v: &Value) -> u8 {
    let a = v.as_array().unwrap();
    (0..3)
        .map(|i| if a[i] == "in" { 1u8 << i } else { 0 })
        .sum()
}

#[test]
fn branch_indices_select_the_knees_their_bits_name() {
    for index in 0..8u8 {
        let b = Branch::from_index(index).unwrap();
        assert_eq!(b.index(), index);
        for leg in 0..3 {
            let want = if index >> leg & 1 == 1 {
                Knee::In
            } else {
                Knee::Out
            };
            assert_eq!(b.0[leg], want, "index {index}, leg {leg}");
        }
    }
    assert!(Branch::from_index(8).is_none());
    // Every table row, solved by its index: the table's angles, and each leg on its knee.
    let t = table();
    for case in t["cases"].as_array().unwrap() {
        let g = geometry(&t, case["geometry"].as_str().unwrap());
        let p = vec3(&case["p"]);
        for b in case["branches"].as_array().unwrap() {
            let index = index_of(&b["branch"]);
            let chain = ik::chain(&g, p, Branch::from_index(index).unwrap()).unwrap();
            let id = format!("{} {}", case["id"], b["branch"]);
            assert_close3(chain.theta1(), vec3(&b["theta1"]), 1e-12, &id);
            assert_close3(chain.theta2(), vec3(&b["theta2"]), 1e-12, &id);
            assert_eq!(chain.branch().index(), index, "{id}");
            let theta1 = ik::theta1(&g, p, Branch::from_index(index).unwrap()).unwrap();
            assert_close3(theta1, vec3(&b["theta1"]), 1e-12, &id);
        }
    }
}

#[test]
fn singular_rows_have_the_tabulated_angles_and_determinants() {
    let t = table();
    let mut checked = 0;
    for case in t["singular"].as_array().unwrap() {
        if !case["rounded_p_reachable"].as_bool().unwrap() {
            continue;
        }
        let id = case["id"].as_str().unwrap();
        let g = geometry(&t, case["geometry"].as_str().unwrap());
        let chain = ik::chain(
            &g,
            vec3(&case["p"]),
            Branch::from_index(index_of(&case["branch"])).unwrap(),
        )
        .unwrap();
        // Near a singularity the angles are sensitive to the rounding of p: the measures grow as
        // the square root of the distance (see singularity.rs), so 1e-7 rad and 1e-7 in the
        // determinants, far below anything a wrong formula or branch gives.
        assert_close3(chain.theta1(), vec3(&case["theta1"]), 1e-7, id);
        assert_close3(chain.theta3(), vec3(&case["theta3"]), 1e-7, id);
        let j = Jacobians::of(&g, &chain);
        for (row, expected) in j.direct.iter().zip(mat3(&case["Jp"])) {
            assert_close3(*row, expected, 1e-7, id);
        }
        assert_close3(j.inverse, vec3(&case["Jtheta_diag"]), 1e-7, id);
        assert!(
            close(j.det_direct(), case["det_Jp"].as_f64().unwrap(), 1e-7),
            "{id}"
        );
        assert!(
            close(j.det_inverse(), case["det_Jtheta"].as_f64().unwrap(), 1e-7),
            "{id}"
        );
        checked += 1;
    }
    assert!(checked >= 5, "{checked} singular rows checked");
}
