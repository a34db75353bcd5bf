//! Inverse and direct kinematics of clavel-core against each other: FK of IK on a branch returns
//! p, IK of FK on the chain's branch returns theta, each within a bound derived from the pose's
//! singularity measure ([`clavel_fuzz::ik_then_fk`], [`clavel_fuzz::fk_then_ik`]).
#![no_main]
use clavel_core::Assembly;
use clavel_fuzz::{angles, branch, fk_then_ik, ik_then_fk, pick_robot, some_position, Input};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut inp = Input::new(data);
    let g = pick_robot(&mut inp);
    let p = some_position(&mut inp, g);
    let b = branch(&mut inp);
    ik_then_fk(g, p, b);
    let theta = angles(&mut inp);
    let assembly = if inp.byte() & 1 == 0 {
        Assembly::Below
    } else {
        Assembly::Above
    };
    fk_then_ik(g, theta, assembly);
});
