//! clavel-core on arbitrary numbers: any bit patterns as legs, joint limits, positions and
//! angles. The core promises no panic on any input and every failure as a value; every result
//! it returns as a success is finite (a measure in [0, 1], a branch index in 0..7), the velocity
//! and force maps included.
#![no_main]
use clavel_core::jacobian::Intermediate;
use clavel_core::{chain, fk, ik, singularity, tripod, Assembly, Branch, Geometry, Jacobians};
use clavel_core::{Knee, Leg, Limits};
use clavel_fuzz::{pick_robot, Input};
use libfuzzer_sys::fuzz_target;

fn num(inp: &mut Input) -> f64 {
    // Mostly raw bits; sometimes small integers and their reciprocals, which reach the
    // constructors' checks past the first NaN.
    match inp.byte() & 3 {
        0 | 1 => inp.raw_f64(),
        2 => (inp.byte() as i8) as f64 * 0.05,
        _ => {
            let x = (inp.byte() as i8) as f64;
            x * libm::exp2(((inp.byte() as i8) as f64) * 4.0)
        }
    }
}

fn vec3(inp: &mut Input) -> [f64; 3] {
    [num(inp), num(inp), num(inp)]
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

fn check_chain(c: &clavel_core::Chain) {
    assert!(finite(&c.p));
    for l in &c.legs {
        for x in [
            l.theta1,
            l.theta2,
            l.theta3,
            l.sin_theta2,
            l.sin_theta3,
            l.sin_theta12,
        ] {
            assert!(x.is_finite(), "chain {c:?}");
        }
        assert!(finite(&l.elbow) && finite(&l.forearm_dir) && l.inverse_jacobian.is_finite());
    }
}

fn geometry(inp: &mut Input) -> Option<Geometry> {
    match inp.byte() & 3 {
        0 => Some(*pick_robot(inp)),
        1 => Geometry::new(num(inp), num(inp), num(inp), num(inp), vec3(inp)).ok(),
        _ => {
            let mut legs = [Leg::ideal(0.2, 0.05, 0.3, 0.8, 0.0); 3];
            for leg in legs.iter_mut() {
                *leg = Leg {
                    shoulder: vec3(inp),
                    axis: vec3(inp),
                    zero_direction: vec3(inp),
                    upper_arm: num(inp),
                    forearm: num(inp),
                    platform_joint: vec3(inp),
                };
            }
            Geometry::from_legs(legs).ok()
        }
    }
}

fuzz_target!(|data: &[u8]| {
    let mut inp = Input::new(data);
    let Some(mut g) = geometry(&mut inp) else {
        return;
    };
    assert!(g.reach().is_finite() && g.reach() > 0.0);
    if inp.byte() & 1 == 1 {
        let mut l = Limits::NONE;
        for i in 0..3 {
            l.actuator[i] = [num(&mut inp), num(&mut inp)];
            l.elbow_cone[i] = num(&mut inp);
            l.platform_cone[i] = num(&mut inp);
            l.elbow_axis[i] = vec3(&mut inp);
            l.platform_axis[i] = vec3(&mut inp);
        }
        match g.with_limits(l) {
            Ok(h) => g = h,
            Err(_) => return,
        }
    }
    for _ in 0..4 {
        let p = vec3(&mut inp);
        let t = vec3(&mut inp);
        let b = Branch::from_index(inp.byte() & 7).expect("0..7");
        assert!(Branch::from_index(8 + (inp.byte() & 0x7f)).is_none());
        let assembly = if inp.byte() & 1 == 0 {
            Assembly::Below
        } else {
            Assembly::Above
        };
        if let Ok(th) = ik::theta1(&g, p, b) {
            assert!(finite(&th), "ik::theta1 {th:?}");
        }
        for leg in 0..3 {
            let knee = if inp.byte() & 1 == 0 {
                Knee::Out
            } else {
                Knee::In
            };
            if let Ok(l) = ik::leg(&g, leg, p, knee) {
                assert!(
                    l.theta1.is_finite() && l.theta2.is_finite() && l.theta3.is_finite(),
                    "ik::leg {leg} at {p:?}: {l:?}; legs {:?}",
                    g.legs()
                );
            }
        }
        if let Ok(c) = ik::chain(&g, p, b) {
            check_chain(&c);
            assert!(c.branch().index() < 8);
            let j = Jacobians::of(&g, &c);
            let mu = j.singularity_measure();
            assert!((0.0..=1.0).contains(&mu), "measure {mu}");
            for m in [j.platform_to_joint(), j.joint_to_platform()]
                .into_iter()
                .flatten()
            {
                let _ = m;
            }
            // The velocity and force maps: a finite answer or an error (never NaN or inf as a
            // success, even where the products of a finite input overflow).
            for r in [
                j.joint_rates(t),
                j.platform_velocity(t),
                j.joint_torques(t),
                j.platform_force(t),
            ] {
                if let Ok(x) = r {
                    assert!(finite(&x), "map of {t:?} gave {x:?}; {j:?}");
                }
            }
            let cl = singularity::classify(&g, &c, singularity::DEFAULT_TOLERANCE);
            assert!(cl.measure.to_bits() == mu.to_bits());
            let _ = j.direct_condition();
            let _ = j.platform_to_joint_condition();
            let _ = tripod::lengths(&g, p);
        }
        if let Ok(q) = fk::position(&g, t, assembly) {
            assert!(finite(&q), "fk::position {q:?}");
            if let Ok(c) = fk::chain(&g, t, assembly) {
                check_chain(&c);
            }
            let _ = fk::assembly_of(&g, t, q);
        }
        if let Ok(c) = chain::from_actuated_and_position(&g, t, p) {
            check_chain(&c);
        }
        if let Ok(q) = tripod::position_from_lengths(&g, t, assembly) {
            assert!(finite(&q), "tripod {q:?}");
        }
        let _ = Intermediate::at(&g, p);
    }
});
