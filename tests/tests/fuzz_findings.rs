//! Pins the scenario fuzzer's findings that must be accepted (kept in `tests/bad_inputs/`): the
//! near-rotation goal orientation that hung the conversion validates, runs, and starts on the
//! goal with that orientation.

use singular_control::goal::Trajectory;
use singular_runner::{check_buildable, run_one, RunOptions, Scenario};
use singular_tests::workspace_root;

#[test]
fn the_near_rotation_that_hung_validates_and_runs_on_its_orientation() {
    let path = workspace_root().join("tests/bad_inputs/fuzz_rotation_hang.toml");
    let s = Scenario::from_file(&path).expect("scenario");
    check_buildable(&s).expect("buildable");
    let p = singular_runner::prepare(&s).expect("prepared");
    // start_on_goal: the IK put the tool on the goal's start pose; that orientation is the
    // matrix (given in the base frame, which the URDF turns −90° about x from the world)
    let tool = singular_control::stack::world_from_tip_at(&p.model, &p.q0);
    let goal = s.goal.build(&p.model, &tool).expect("goal");
    let start = *goal.sample(0.0).rotation.matrix();
    let got = tool.rotation.to_rotation_matrix().into_inner();
    assert!(
        (got - start).norm() < 1e-6,
        "start orientation {got} vs goal {start}"
    );
    let in_base = nalgebra::Matrix3::new(-1.0, 0.0, 0.0, 0.0, 1e-8, 1.0, 0.0, 1.0, 0.0);
    let world_from_base =
        nalgebra::Rotation3::from_euler_angles(-std::f64::consts::FRAC_PI_2, 0.0, 0.0);
    let want = world_from_base.matrix() * in_base;
    assert!(
        (start - want).norm() < 1e-6,
        "goal orientation {start} vs {want}"
    );
    let out = run_one(&s, "osc_type2", &RunOptions::default()).expect("run");
    assert_eq!(out.summary.nan_count, 0);
    assert!(out.summary.steps >= 100, "{} steps", out.summary.steps);
}
