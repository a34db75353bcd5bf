//! As-built robots (three general legs) against the independent 50-digit reference
//! tests/golden/general.json (tests/golden/make_general.py; schema and tolerances in
//! tests/golden/GENERAL.md), the batch kernels against the scalar path on those robots, and
//! property tests over random as-built robots.
//!
//! Tolerances. Every reference value is the correctly rounded answer for exactly the tabulated
//! binary64 inputs, and carries `sens`: a first-order bound of how far the answer moves when every
//! input length moves by a relative epsilon (derived at 50 digits). A binary64 implementation
//! that is backward stable (its rounding errors amount to perturbing the inputs by a few ulps)
//! is then within `K * EPS * sens` of the reference, K = 16 ulps (the worst error observed is
//! about 1.6 EPS sens; run with --nocapture for the figures). The test takes the larger of
//! that and a fixed tolerance: 1e-12 (relative to max(1, |value|)) for angles, Jacobian entries,
//! determinants and positions, 1e-10 relative for the condition number. On the well-conditioned
//! poses (category "random") `K * EPS * sens` is below the fixed tolerance, so these are tested
//! at 1e-12 / 1e-10; near singularities the eps-based bound takes over and grows with the
//! conditioning, as it must.

use std::sync::OnceLock;

use clavel_core::batch::{self, Analysis};
use clavel_core::singularity::classify;
use clavel_core::{
    fk, ik, Assembly, Branch, Geometry, Jacobians, Kind, Leg, Limits, PoseError, Reason,
};
use proptest::prelude::*;
use serde_json::Value;

const EPS: f64 = f64::EPSILON;
/// Ulps of the backward error allowed on top of the reference's sensitivity.
const K: f64 = 16.0;
/// Fixed tolerance of angles, Jacobian entries, determinants and positions.
const FIXED: f64 = 1e-12;
/// Fixed relative tolerance of the condition number.
const FIXED_COND: f64 = 1e-10;
const TAU: f64 = 2.0 * std::f64::consts::PI;

fn table() -> &'static Value {
    static TABLE: OnceLock<Value> = OnceLock::new();
    TABLE.get_or_init(|| {
        serde_json::from_str(include_str!("../../../tests/golden/general.json"))
            .expect("general.json parses")
    })
}

/// A real of the table: a string holding the shortest decimal of a double, read exactly.
fn num(v: &Value) -> f64 {
    v.as_str()
        .unwrap_or_else(|| panic!("a number as a string, got {v}"))
        .parse()
        .expect("a decimal number")
}

fn vec3(v: &Value) -> [f64; 3] {
    let a = v.as_array().expect("an array of 3");
    assert_eq!(a.len(), 3);
    [0, 1, 2].map(|i| num(&a[i]))
}

fn mat3(v: &Value) -> [[f64; 3]; 3] {
    let a = v.as_array().expect("3 rows");
    [0, 1, 2].map(|i| vec3(&a[i]))
}

fn leg_of(v: &Value) -> Leg {
    Leg {
        shoulder: vec3(&v["shoulder"]),
        axis: vec3(&v["axis"]),
        zero_direction: vec3(&v["zero_direction"]),
        upper_arm: num(&v["upper_arm"]),
        forearm: num(&v["forearm"]),
        platform_joint: vec3(&v["platform_joint"]),
    }
}

fn limits_of(v: &Value) -> Limits {
    let or = |x: &Value, none: f64| if x.is_null() { none } else { num(x) };
    let pi = std::f64::consts::PI;
    Limits {
        actuator: [0, 1, 2].map(|i| {
            let r = &v["actuator"][i];
            if r.is_null() {
                [f64::NEG_INFINITY, f64::INFINITY]
            } else {
                [num(&r[0]), num(&r[1])]
            }
        }),
        elbow_cone: [0, 1, 2].map(|i| or(&v["elbow_cone"][i], pi)),
        elbow_axis: [0, 1, 2].map(|i| vec3(&v["elbow_axis"][i])),
        platform_cone: [0, 1, 2].map(|i| or(&v["platform_cone"][i], pi)),
        platform_axis: [0, 1, 2].map(|i| vec3(&v["platform_axis"][i])),
    }
}

fn robot(name: &str) -> Geometry {
    let r = &table()["robots"][name];
    assert!(r.is_object(), "robot {name}");
    let legs = [0, 1, 2].map(|i| leg_of(&r["legs"][i]));
    let g = Geometry::from_legs(legs).unwrap_or_else(|e| panic!("{name}: {e}"));
    if r["limits"].is_null() {
        g
    } else {
        g.with_limits(limits_of(&r["limits"])).unwrap()
    }
}

fn robot_names() -> Vec<String> {
    table()["robots"]
        .as_object()
        .unwrap()
        .keys()
        .cloned()
        .collect()
}

fn arr(v: &Value) -> &Vec<Value> {
    v.as_array().expect("an array")
}

fn branch(index: u64) -> Branch {
    Branch::from_index(index as u8).unwrap()
}

fn kind_name(k: Kind) -> &'static str {
    k.name()
}

/// The difference of two angles modulo 2 pi, in [0, pi].
fn angle_diff(x: f64, y: f64) -> f64 {
    let d = (x - y).rem_euclid(TAU);
    d.min(TAU - d)
}

/// The tolerance of a value of magnitude about `y` with sensitivity `sens`.
fn tol(y: f64, sens: f64) -> f64 {
    (FIXED * y.abs().max(1.0)).max(K * EPS * sens)
}

/// Records the largest error in units of EPS * sens, per quantity (for the report printed with
/// --nocapture) and checks the error against the tolerance.
#[derive(Default)]
struct Stats {
    worst: Vec<(&'static str, f64, String)>,
    fixed_governed: usize,
    eps_governed: usize,
}

impl Stats {
    fn see(&mut self, what: &'static str, err: f64, limit: f64, sens: f64, id: &str) {
        assert!(
            err <= limit,
            "{id}: {what} off by {err:e} (tolerance {limit:e}, sens {sens:e})"
        );
        if limit > K * EPS * sens {
            self.fixed_governed += 1;
        } else {
            self.eps_governed += 1;
        }
        let ulps = err / (EPS * sens.max(1.0));
        match self.worst.iter_mut().find(|w| w.0 == what) {
            Some(w) if w.1 < ulps => {
                w.1 = ulps;
                w.2 = id.to_string();
            }
            Some(_) => {}
            None => self.worst.push((what, ulps, id.to_string())),
        }
    }

    fn print(&self, title: &str) {
        eprintln!(
            "{title}: {} comparisons at the fixed tolerance, {} at K eps sens",
            self.fixed_governed, self.eps_governed
        );
        for (what, ulps, id) in &self.worst {
            eprintln!("  {what:>10}: worst {ulps:.2} eps*sens ({id})");
        }
    }
}

fn sens(b: &Value, key: &str) -> f64 {
    num(&b["sens"][key])
}

#[test]
fn reference_covers_what_it_claims() {
    let t = table();
    assert_eq!(t["format"], "clavel-general");
    let cases = arr(&t["cases"]);
    let mut robots = std::collections::BTreeSet::new();
    let mut kinds = std::collections::BTreeMap::new();
    for case in cases {
        robots.insert(case["robot"].as_str().unwrap());
        let branches = arr(&case["branches"]);
        assert_eq!(branches.len(), 8, "{}", case["id"]);
        for (k, b) in branches.iter().enumerate() {
            assert_eq!(b["branch"].as_u64().unwrap(), k as u64);
            *kinds.entry(b["kind"].as_str().unwrap()).or_insert(0) += 1;
        }
    }
    assert!(robots.len() >= 5, "{robots:?}");
    for k in ["none", "inverse", "direct", "combined"] {
        assert!(kinds.get(k).copied().unwrap_or(0) > 0, "{kinds:?}");
    }
    assert!(!arr(&t["unreachable"]).is_empty());
    assert!(!arr(&t["limits"]).is_empty());
    for name in robot_names() {
        robot(&name);
    }
}

/// The comparisons of one branch record with a geometry (the table's robot, or the ideal robot
/// built by `Geometry::new`).
fn check_branch(g: &Geometry, p: [f64; 3], b: &Value, id: &str, stats: &mut Stats) {
    let index = b["branch"].as_u64().unwrap();
    let chain = ik::chain(g, p, branch(index)).unwrap_or_else(|e| panic!("{id}: {e}"));
    assert_eq!(chain.branch().index() as u64, index, "{id}: knees");
    assert_eq!(
        ik::theta1(g, p, branch(index)).unwrap(),
        chain.theta1(),
        "{id}"
    );
    let s_theta = sens(b, "theta");
    for (what, got, want) in [
        ("theta1", chain.theta1(), vec3(&b["theta1"])),
        ("theta2", chain.theta2(), vec3(&b["theta2"])),
        ("theta3", chain.theta3(), vec3(&b["theta3"])),
    ] {
        for i in 0..3 {
            let err = angle_diff(got[i], want[i]);
            stats.see(what, err, tol(want[i], s_theta), s_theta, id);
        }
    }
    for l in &chain.legs {
        assert!(l.theta1 > -std::f64::consts::PI && l.theta1 <= std::f64::consts::PI);
        assert!((0.0..=std::f64::consts::PI).contains(&l.theta3));
    }
    // Jacobians
    let j = Jacobians::of(g, &chain);
    let jp = mat3(&b["Jp"]);
    let s_jp = sens(b, "Jp");
    for (row, want) in j.direct.iter().zip(jp) {
        for (x, y) in row.iter().zip(want) {
            stats.see("Jp", (x - y).abs(), tol(y, s_jp), s_jp, id);
        }
    }
    let jt = vec3(&b["Jtheta"]);
    let s_jt = sens(b, "Jtheta");
    let measure = vec3(&b["leg_measure"]);
    let c = classify(g, &chain, 1e-6);
    for i in 0..3 {
        let a = g.frame(i).a;
        let err = (j.inverse[i] - jt[i]).abs() / a;
        stats.see("Jtheta", err, tol(jt[i] / a, s_jt), s_jt, id);
        let err = (c.leg_measure[i] - measure[i]).abs();
        stats.see("measure", err, tol(measure[i], s_jt), s_jt, id);
    }
    let det = num(&b["det_Jp"]);
    let s_det = sens(b, "det");
    stats.see(
        "det_Jp",
        (j.det_direct() - det).abs(),
        tol(det, s_det),
        s_det,
        id,
    );
    let cond = num(&b["cond_J"]);
    let s_cond = sens(b, "cond");
    let rel = (j.platform_to_joint_condition() - cond).abs() / cond;
    stats.see("cond_J", rel, FIXED_COND.max(K * EPS * s_cond), s_cond, id);
    assert_eq!(kind_name(c.kind), b["kind"].as_str().unwrap(), "{id}: kind");
    assert_eq!(c.det_direct, j.det_direct(), "{id}");
}

fn check_fk(g: &Geometry, b: &Value, scale: f64, id: &str, stats: &mut Stats) {
    let f = &b["fk"];
    if f.is_null() {
        return;
    }
    let theta1 = vec3(&b["theta1"]);
    for (mode, key, skey) in [
        (Assembly::Below, "below", "sens_below"),
        (Assembly::Above, "above", "sens_above"),
    ] {
        let want = vec3(&f[key]);
        let s = num(&f[skey]);
        let got = fk::position(g, theta1, mode).unwrap_or_else(|e| panic!("{id} {key}: {e}"));
        // Beyond the linear regime (the two modes about to merge) the error of a square root
        // of a perturbed height is at most sqrt(K eps) times the robot's size.
        let limit = (K * EPS * s).min((K * EPS).sqrt() * scale);
        for i in 0..3 {
            let err = (got[i] - want[i]).abs();
            let t = (FIXED * want[i].abs().max(1.0)).max(limit);
            stats.see("fk", err, t, s, id);
        }
    }
    let mode = if f["mode_of_p"] == "above" {
        Assembly::Above
    } else {
        Assembly::Below
    };
    let p = vec3(
        &f[if mode == Assembly::Above {
            "above"
        } else {
            "below"
        }],
    );
    assert_eq!(fk::assembly_of(g, theta1, p).unwrap(), mode, "{id}");
    let chain = fk::chain(g, theta1, mode).unwrap_or_else(|e| panic!("{id}: {e}"));
    assert_eq!(
        chain.branch().index() as u64,
        b["branch"].as_u64().unwrap(),
        "{id}: knees of the direct kinematics"
    );
}

#[test]
fn inverse_kinematics_jacobians_and_classification_match_on_every_branch() {
    let mut stats = Stats::default();
    let mut random = Stats::default();
    for case in arr(&table()["cases"]) {
        let g = robot(case["robot"].as_str().unwrap());
        let p = vec3(&case["p"]);
        for b in arr(&case["branches"]) {
            let id = format!("{} branch {}", case["id"].as_str().unwrap(), b["branch"]);
            if case["category"] == "random" {
                check_branch(&g, p, b, &id, &mut random);
            } else {
                check_branch(&g, p, b, &id, &mut stats);
            }
        }
    }
    random.print("random poses");
    stats.print("near-singular poses");
    // On the well-conditioned poses the fixed tolerances are the ones tested.
    assert_eq!(random.eps_governed, 0);
}

#[test]
fn direct_kinematics_matches_in_both_assembly_modes() {
    let mut stats = Stats::default();
    let mut n = 0;
    for case in arr(&table()["cases"]) {
        let g = robot(case["robot"].as_str().unwrap());
        let scale = num(&case["scale"]);
        for b in arr(&case["branches"]) {
            let id = format!("{} branch {}", case["id"].as_str().unwrap(), b["branch"]);
            check_fk(&g, b, scale, &id, &mut stats);
            n += !b["fk"].is_null() as usize;
        }
    }
    stats.print("direct kinematics");
    assert!(n > 500, "{n}");
}

#[test]
fn the_ideal_robot_as_general_legs_is_the_papers_robot() {
    // Geometry::new builds the same legs from (R, r, a, b, phi) with the crate's own cos and
    // sin, which may differ from the table's inputs by an ulp: within K eps sens.
    let g = Geometry::with_default_legs(0.20, 0.05, 0.30, 0.80).unwrap();
    let mut stats = Stats::default();
    let mut n = 0;
    for case in arr(&table()["cases"]) {
        if case["robot"] != "ideal" {
            continue;
        }
        let p = vec3(&case["p"]);
        let scale = num(&case["scale"]);
        for b in arr(&case["branches"]) {
            let id = format!("{} branch {} (Geometry::new)", case["id"], b["branch"]);
            check_branch(&g, p, b, &id, &mut stats);
            check_fk(&g, b, scale, &id, &mut stats);
            n += 1;
        }
    }
    assert!(n >= 80);
}

fn reason_by_name(name: &str) -> Reason {
    Reason::ALL
        .iter()
        .copied()
        .find(|r| r.name() == name)
        .unwrap_or_else(|| panic!("unknown reason {name}"))
}

#[test]
fn unreachable_poses_name_the_first_failing_leg_and_its_reason() {
    let mut n = 0;
    for case in arr(&table()["unreachable"]) {
        let id = case["id"].as_str().unwrap();
        let g = robot(case["robot"].as_str().unwrap());
        let p = vec3(&case["p"]);
        let first = &arr(&case["failing"])[0];
        let reason = reason_by_name(first["reason"].as_str().unwrap());
        let leg = first["leg"].as_u64().unwrap() as u8;
        let by = num(&first["by"]);
        for index in 0..8 {
            for e in [
                ik::theta1(&g, p, branch(index)).unwrap_err(),
                ik::chain(&g, p, branch(index)).unwrap_err(),
            ] {
                assert_eq!((e.reason, e.leg), (reason, Some(leg)), "{id}: {e}");
                assert!(
                    (e.by - by).abs() <= 1e-12 + K * EPS * g.reach(),
                    "{id}: by {e:?}"
                );
            }
        }
        n += 1;
    }
    assert!(n >= 15);
}

/// (reason, leg, by) of a violation record.
fn violation(v: &Value) -> (Reason, Option<u8>, f64) {
    (
        reason_by_name(v["limit"].as_str().unwrap()),
        Some(v["leg"].as_u64().unwrap() as u8),
        num(&v["by"]),
    )
}

fn assert_violation(e: &PoseError, v: &Value, id: &str) {
    let (reason, leg, by) = violation(v);
    assert_eq!((e.reason, e.leg), (reason, leg), "{id}: {e}");
    assert!((e.by - by).abs() <= 1e-9, "{id}: by {} vs {by}", e.by);
}

#[test]
fn joint_limits_report_the_leg_and_the_limit() {
    let mut multi = 0;
    for case in arr(&table()["limits"]) {
        let id = case["id"].as_str().unwrap();
        let g = robot(case["robot"].as_str().unwrap());
        let p = vec3(&case["p"]);
        let b = branch(case["branch"].as_u64().unwrap());
        let violations = arr(&case["violations"]);
        let ik_result = ik::theta1(&g, p, b);
        match (&ik_result, violations.first()) {
            (Ok(theta1), None) => {
                let want = vec3(&case["ik_theta1"]);
                for i in 0..3 {
                    // named by the range: compared without wrapping
                    assert!(
                        (theta1[i] - want[i]).abs() <= 1e-11 * want[i].abs().max(1.0),
                        "{id}: theta1 {theta1:?} vs {want:?}"
                    );
                    let r = g.limits().actuator[i];
                    assert!(theta1[i] >= r[0] && theta1[i] <= r[1], "{id}: in range");
                }
                let chain = ik::chain(&g, p, b).unwrap();
                assert_eq!(chain.theta1(), *theta1, "{id}");
            }
            // The inverse kinematics solves the legs in order: the first violation of the
            // first leg that violates one (actuator, elbow, platform) is reported.
            (Err(e), Some(first)) => {
                assert_violation(e, first, id);
                assert_eq!(ik::chain(&g, p, b).unwrap_err(), *e, "{id}");
            }
            (r, _) => panic!("{id}: {r:?}, expected violations {violations:?}"),
        }
        // The direct kinematics from the tabulated actuated angles (taken absolutely).
        let f = &case["fk"];
        let theta1 = vec3(&f["theta1"]);
        let mode = if f["assembly"] == "above" {
            Assembly::Above
        } else {
            Assembly::Below
        };
        let fv = arr(&f["violations"]);
        match fk::position(&g, theta1, mode) {
            Ok(q) => {
                assert!(fv.is_empty(), "{id}: FK ok but violations {fv:?}");
                let want = vec3(&f["p"]);
                for i in 0..3 {
                    assert!((q[i] - want[i]).abs() <= 1e-11, "{id}: {q:?} vs {want:?}");
                }
            }
            // The direct kinematics checks the legs in the same order.
            Err(e) => {
                assert!(!fv.is_empty(), "{id}: FK failed with {e}");
                assert_violation(&e, &fv[0], id);
            }
        }
        if fv.len() > 1 {
            multi += 1;
        }
    }
    assert!(multi >= 4, "{multi}");
}

// ------------------------------------------------------------------ batch kernels

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// Every position the table has for a robot, and a non-finite one.
fn positions_of(name: &str) -> Vec<f64> {
    let t = table();
    let mut p = Vec::new();
    for key in ["cases", "unreachable", "limits"] {
        for c in arr(&t[key]) {
            if c["robot"] == name {
                p.extend_from_slice(&vec3(&c["p"]));
            }
        }
    }
    p.extend_from_slice(&[0.01, f64::NAN, -0.5]);
    p
}

/// Every actuated-angle triple the table feeds the direct kinematics for a robot.
fn angles_of(name: &str) -> Vec<f64> {
    let t = table();
    let mut th = Vec::new();
    for c in arr(&t["cases"]) {
        if c["robot"] == name {
            for b in arr(&c["branches"]) {
                th.extend_from_slice(&vec3(&b["theta1"]));
            }
        }
    }
    for c in arr(&t["limits"]) {
        if c["robot"] == name {
            th.extend_from_slice(&vec3(&c["fk"]["theta1"]));
        }
    }
    th.extend_from_slice(&[0.1, f64::INFINITY, 0.2, 40.0, -0.3, 0.2]);
    th
}

#[test]
fn batch_kernels_equal_the_scalar_path_bit_for_bit() {
    for name in robot_names() {
        let g = robot(&name);
        let p = positions_of(&name);
        let n = p.len() / 3;
        for index in 0..8u64 {
            let br = branch(index);
            let (mut t1, mut st1) = (vec![0.0; 3 * n], vec![0u8; n]);
            batch::ik_theta1(&g, br, &p, &mut t1, &mut st1);
            let (mut c1, mut c2, mut c3, mut st2) = (
                vec![0.0; 3 * n],
                vec![0.0; 3 * n],
                vec![0.0; 3 * n],
                vec![0u8; n],
            );
            batch::ik_chain(&g, br, &p, [&mut c1, &mut c2, &mut c3], &mut st2);
            let (mut a1, mut a2, mut a3) = (vec![0.0; 3 * n], vec![0.0; 3 * n], vec![0.0; 3 * n]);
            let (mut dp, mut dt, mut cond, mut lm, mut mu) = (
                vec![0.0; n],
                vec![0.0; n],
                vec![0.0; n],
                vec![0.0; n],
                vec![0.0; n],
            );
            let (mut kind, mut st3) = (vec![0u8; n], vec![0u8; n]);
            batch::analyse(
                &g,
                br,
                1e-6,
                &p,
                Analysis {
                    theta: [&mut a1, &mut a2, &mut a3],
                    det_direct: &mut dp,
                    det_inverse: &mut dt,
                    condition: &mut cond,
                    leg_measure_min: &mut lm,
                    measure: &mut mu,
                    kind: &mut kind,
                    status: &mut st3,
                },
            );
            for i in 0..n {
                let q = [p[3 * i], p[3 * i + 1], p[3 * i + 2]];
                let id = format!("{name} pose {i} branch {index}");
                match ik::chain(&g, q, br) {
                    Ok(c) => {
                        assert_eq!((st1[i], st2[i], st3[i]), (0, 0, 0), "{id}");
                        let j = Jacobians::of(&g, &c);
                        let cl = classify(&g, &c, 1e-6);
                        for k in 0..3 {
                            let l = &c.legs[k];
                            assert!(same(t1[3 * i + k], l.theta1), "{id}");
                            assert!(same(c1[3 * i + k], l.theta1), "{id}");
                            assert!(same(c2[3 * i + k], l.theta2), "{id}");
                            assert!(same(c3[3 * i + k], l.theta3), "{id}");
                            assert!(same(a1[3 * i + k], l.theta1), "{id}");
                            assert!(same(a2[3 * i + k], l.theta2), "{id}");
                            assert!(same(a3[3 * i + k], l.theta3), "{id}");
                        }
                        assert!(same(dp[i], j.det_direct()), "{id}");
                        assert!(same(dt[i], j.det_inverse()), "{id}");
                        assert!(
                            same(cond[i], j.platform_to_joint_condition()),
                            "{id}: {} vs {}",
                            cond[i],
                            j.platform_to_joint_condition()
                        );
                        let m = cl.leg_measure.iter().fold(f64::INFINITY, |a, b| a.min(*b));
                        assert!(same(lm[i], m), "{id}");
                        assert!(same(mu[i], j.singularity_measure()), "{id}");
                        assert!(same(mu[i], cl.measure), "{id}");
                        assert_eq!(kind[i], cl.kind as u8, "{id}");
                    }
                    Err(e) => {
                        assert_eq!(
                            (st1[i], st2[i], st3[i]),
                            (e.code(), e.code(), e.code()),
                            "{id}"
                        );
                        assert_eq!(ik::theta1(&g, q, br).unwrap_err(), e, "{id}");
                        for k in 0..3 {
                            assert!(t1[3 * i + k].is_nan() && c2[3 * i + k].is_nan(), "{id}");
                            assert!(a3[3 * i + k].is_nan(), "{id}");
                        }
                        assert!(dp[i].is_nan() && cond[i].is_nan(), "{id}");
                        assert_eq!(kind[i], 255, "{id}");
                    }
                }
            }
        }
        let th = angles_of(&name);
        let n = th.len() / 3;
        for mode in [Assembly::Below, Assembly::Above] {
            let (mut q, mut st) = (vec![0.0; 3 * n], vec![0u8; n]);
            batch::fk_position(&g, mode, &th, &mut q, &mut st);
            for i in 0..n {
                let t = [th[3 * i], th[3 * i + 1], th[3 * i + 2]];
                let id = format!("{name} angles {i} {mode:?}");
                match fk::position(&g, t, mode) {
                    Ok(r) => {
                        assert_eq!(st[i], 0, "{id}");
                        for k in 0..3 {
                            assert!(same(q[3 * i + k], r[k]), "{id}");
                        }
                    }
                    Err(e) => {
                        assert_eq!(st[i], e.code(), "{id}: {e}");
                        assert!(q[3 * i..3 * i + 3].iter().all(|x| x.is_nan()), "{id}");
                    }
                }
            }
        }
    }
}

// ------------------------------------------------------------------ property tests

fn rotate(axis: [f64; 3], angle: f64, v: [f64; 3]) -> [f64; 3] {
    let (s, c) = angle.sin_cos();
    let d = axis[0] * v[0] + axis[1] * v[1] + axis[2] * v[2];
    let x = [
        axis[1] * v[2] - axis[2] * v[1],
        axis[2] * v[0] - axis[0] * v[2],
        axis[0] * v[1] - axis[1] * v[0],
    ];
    [0, 1, 2].map(|j| v[j] * c + x[j] * s + axis[j] * d * (1.0 - c))
}

/// The paper's leg at angle `phi`, built with as-built errors `e` (each in [-1, 1]): shoulder
/// turned by up to 0.6 deg, moved out by 5 mm and up by 5 mm; the actuator frame tilted and
/// turned by up to 3 deg; the encoder zero off by up to 5 deg; a and b off by 2 %; the
/// platform joint off by 5 mm in each direction.
fn as_built_leg(big_r: f64, r: f64, a: f64, b: f64, phi: f64, e: &[f64; 11]) -> Leg {
    let (s, c) = phi.sin_cos();
    let z = [0.0, 0.0, 1.0];
    let k = rotate([c, s, 0.0], e[3] * 3f64.to_radians(), [s, -c, 0.0]);
    let yaw = e[4] * 3f64.to_radians();
    let k = rotate(z, yaw, k);
    let u = rotate(z, yaw, [c, s, 0.0]);
    let u = rotate(k, e[5] * 5f64.to_radians(), u);
    let ps = phi + e[0] * 0.01;
    let rs = big_r + e[1] * 0.005;
    Leg {
        shoulder: [rs * ps.cos(), rs * ps.sin(), e[2] * 0.005],
        axis: k,
        zero_direction: u,
        upper_arm: a * (1.0 + 0.02 * e[6]),
        forearm: b * (1.0 + 0.02 * e[7]),
        platform_joint: [r * c + 0.005 * e[8], r * s + 0.005 * e[9], 0.005 * e[10]],
    }
}

#[derive(Clone, Debug)]
struct AsBuilt {
    dims: [f64; 4],
    phi: [f64; 3],
    errors: [[f64; 11]; 3],
}

impl AsBuilt {
    fn geometry(&self) -> Option<Geometry> {
        let [big_r, r, a, b] = self.dims;
        let legs = [0, 1, 2].map(|i| as_built_leg(big_r, r, a, b, self.phi[i], &self.errors[i]));
        Geometry::from_legs(legs).ok()
    }
    /// A position in the usual working region from fractions in [-1, 1].
    fn position(&self, f: [f64; 3]) -> [f64; 3] {
        let [_, _, a, b] = self.dims;
        [
            f[0] * 0.35 * b,
            f[1] * 0.35 * b,
            -(0.35 + 0.3 * (f[2] + 1.0)) * (a + b),
        ]
    }
}

fn as_built() -> impl Strategy<Value = AsBuilt> {
    let errors = prop::array::uniform3(prop::array::uniform11(-1.0..1.0f64));
    (
        0.08..0.35f64,
        0.02..0.15f64,
        0.15..0.5f64,
        1.6..3.2f64,
        prop::bool::ANY,
        prop::array::uniform3(-0.3..0.3f64),
        errors,
    )
        .prop_map(|(big_r, r, a, ratio, default, dphi, errors)| {
            let base = clavel_core::geometry::DEFAULT_LEG_ANGLES;
            let phi = if default {
                base
            } else {
                [0, 1, 2].map(|i| base[i] + dphi[i])
            };
            AsBuilt {
                dims: [big_r, r, a, a * ratio],
                phi,
                errors,
            }
        })
}

/// Whether a pose is far enough from every singularity for the fixed tolerances below.
fn well_conditioned(g: &Geometry, chain: &clavel_core::Chain, bound: f64) -> bool {
    let c = classify(g, chain, 1e-6);
    c.leg_measure.iter().all(|m| *m >= bound) && c.det_direct.abs() >= bound
}

fn dist(p: [f64; 3], q: [f64; 3]) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        max_global_rejects: 100_000,
        ..ProptestConfig::default()
    })]

    /// FK(IK(p)) = p on every branch: the direct kinematics in the mode of p returns p.
    #[test]
    fn direct_of_inverse_is_the_pose_on_every_branch(
        r in as_built(),
        f in prop::array::uniform3(-1.0..1.0f64),
    ) {
        let g = r.geometry();
        prop_assume!(g.is_some());
        let g = g.unwrap();
        let p = r.position(f);
        prop_assume!(ik::theta1(&g, p, Branch::OUT).is_ok());
        let mut tested = 0;
        for index in 0..8 {
            let chain = ik::chain(&g, p, branch(index)).unwrap();
            if !well_conditioned(&g, &chain, 1e-3) {
                continue;
            }
            let theta1 = chain.theta1();
            let mode = fk::assembly_of(&g, theta1, p).unwrap();
            let q = fk::position(&g, theta1, mode).unwrap();
            prop_assert!(dist(q, p) <= 1e-9 * g.reach(), "branch {}: {:?} vs {:?}", index, q, p);
            let other = match mode {
                Assembly::Below => Assembly::Above,
                Assembly::Above => Assembly::Below,
            };
            let q2 = fk::position(&g, theta1, other).unwrap();
            prop_assert!(dist(q2, p) >= dist(q, p));
            // the chain of the direct kinematics is the chain of the inverse
            let c2 = fk::chain(&g, theta1, mode).unwrap();
            prop_assert_eq!(c2.branch(), chain.branch());
            tested += 1;
        }
        prop_assume!(tested > 0);
    }

    /// IK(FK(theta1)) = theta1 on the branch the direct kinematics lands on, both modes.
    #[test]
    fn inverse_of_direct_is_the_actuated_angles(
        r in as_built(),
        f in prop::array::uniform3(-1.0..1.0f64),
        index in 0u64..8,
        d in prop::array::uniform3(-0.05..0.05f64),
    ) {
        let g = r.geometry();
        prop_assume!(g.is_some());
        let g = g.unwrap();
        let t0 = ik::theta1(&g, r.position(f), branch(index));
        prop_assume!(t0.is_ok());
        let t0 = t0.unwrap();
        let theta1 = [0, 1, 2].map(|i| t0[i] + d[i]);
        let mut tested = 0;
        for mode in [Assembly::Below, Assembly::Above] {
            let Ok(chain) = fk::chain(&g, theta1, mode) else { continue };
            if !well_conditioned(&g, &chain, 1e-3) {
                continue;
            }
            let back = ik::theta1(&g, chain.p, chain.branch()).unwrap();
            for i in 0..3 {
                prop_assert!(angle_diff(back[i], theta1[i]) <= 1e-9, "{:?} vs {:?}", back, theta1);
            }
            tested += 1;
        }
        prop_assume!(tested > 0);
    }

    /// J_p v = J_theta theta1_dot against central differences of the inverse kinematics along
    /// v, and J_p dp/dtheta1_j = J_theta_jj e_j against central differences of the direct
    /// kinematics.
    #[test]
    fn direct_jacobian_matches_finite_differences(
        r in as_built(),
        f in prop::array::uniform3(-1.0..1.0f64),
        index in 0u64..8,
        v in prop::array::uniform3(-1.0..1.0f64),
    ) {
        let g = r.geometry();
        prop_assume!(g.is_some());
        let g = g.unwrap();
        let p = r.position(f);
        let br = branch(index);
        let chain = ik::chain(&g, p, br);
        prop_assume!(chain.is_ok());
        let chain = chain.unwrap();
        prop_assume!(well_conditioned(&g, &chain, 0.05));
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        prop_assume!(n > 0.1);
        let v = v.map(|x| x / n);
        let j = Jacobians::of(&g, &chain);
        let h = 1e-6 * g.reach();
        let plus = ik::theta1(&g, [0, 1, 2].map(|k| p[k] + h * v[k]), br).unwrap();
        let minus = ik::theta1(&g, [0, 1, 2].map(|k| p[k] - h * v[k]), br).unwrap();
        for i in 0..3 {
            let mut dt = plus[i] - minus[i];
            dt -= TAU * (dt / TAU).round();
            let rate = dt / (2.0 * h);
            let lhs: f64 = (0..3).map(|k| j.direct[i][k] * v[k]).sum();
            prop_assert!((lhs - j.inverse[i] * rate).abs() <= 1e-6, "leg {}: {} vs {}", i, lhs, j.inverse[i] * rate);
        }
        let theta1 = chain.theta1();
        let mode = fk::assembly_of(&g, theta1, p).unwrap();
        let dh = 1e-6;
        for col in 0..3 {
            let mut tp = theta1;
            let mut tm = theta1;
            tp[col] += dh;
            tm[col] -= dh;
            let qp = fk::position(&g, tp, mode).unwrap();
            let qm = fk::position(&g, tm, mode).unwrap();
            let dp = [0, 1, 2].map(|k| (qp[k] - qm[k]) / (2.0 * dh));
            for i in 0..3 {
                let lhs: f64 = (0..3).map(|k| j.direct[i][k] * dp[k]).sum();
                let rhs = if i == col { j.inverse[i] } else { 0.0 };
                prop_assert!((lhs - rhs).abs() <= 1e-6 * g.reach(), "column {}, row {}: {} vs {}", col, i, lhs, rhs);
            }
        }
    }
}
