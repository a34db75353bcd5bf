//! The Jacobians of clavel-core against central finite differences of its own inverse and
//! direct kinematics, with bounds from the pose's conditioning
//! ([`clavel_fuzz::jacobian_vs_differences`]).
#![no_main]
use clavel_fuzz::{branch, jacobian_vs_differences, pick_robot, some_position, Input};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut inp = Input::new(data);
    let g = pick_robot(&mut inp);
    let p = some_position(&mut inp, g);
    let b = branch(&mut inp);
    jacobian_vs_differences(g, p, b);
});
