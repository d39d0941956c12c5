//! Pins the joint position limits inside the control law: a joint driven toward its stop stops
//! short of it under every controller kind (velocity and torque), the type-II law reports a
//! joint held at its stop as `saturated` (never a fold-back or a collapse), and the runner's
//! `joint_limit_steps` counts the steps near a stop the same way on both engines.

mod common;

use common::plant::{Plant, RunLog};
use common::*;
use nalgebra::DVector;
use singular_control::{
    goal::{Goal, Hold, Line, MinJerk, OrientationProfile, Reference},
    limits::STOP_MARGIN,
    solution::Status,
    spec::ControllerSpec,
    stack::world_from_tip_at,
};
use singular_runner::{run_one, RunOptions, Scenario};
use singular_tests::{target_dir, workspace_root};

/// Joint 6 (index 5, the tool roll, ±90°) of the NTU arm, in a regular pose.
const JOINT: usize = 5;

/// A line from the pose at `q0` to the pose at `q_goal` (positions and orientations).
fn line_between(
    model: &singular_model::RobotModel,
    q0: &DVector<f64>,
    q_goal: &DVector<f64>,
) -> Goal {
    let start = world_from_tip_at(model, q0);
    let end = world_from_tip_at(model, q_goal);
    Goal::Line(Line {
        from: start.translation.vector,
        to: end.translation.vector,
        timing: MinJerk {
            start: 0.0,
            duration: 0.8,
        },
        orientation: OrientationProfile::slerp(
            start.rotation.to_rotation_matrix(),
            end.rotation.to_rotation_matrix(),
        ),
    })
}

/// `kind` tracking a line whose end pose needs joint 6 at `end_deg` (its stop is at 90°),
/// from joint 6 at `start_deg`, on the ideal engine with its stops on.
fn drive_toward_stop(kind: &str, start_deg: f64, end_deg: f64) -> RunLog {
    let model = ntu_ideal();
    let mut q0 = qdeg(&[10.0, 60.0, -20.0, -70.0, 60.0, 0.0]);
    q0[JOINT] = start_deg.to_radians();
    let mut q_goal = q0.clone();
    q_goal[JOINT] = end_deg.to_radians();
    let ctrl = ControllerSpec::default_for(kind)
        .unwrap()
        .build(&model)
        .unwrap();
    let goal = line_between(&model, &q0, &q_goal);
    Plant::new(&model, ctrl, goal).run(&q0, &DVector::zeros(6), 1.5)
}

#[test]
fn a_joint_driven_toward_its_stop_stops_short_under_every_kind() {
    let upper = 90f64.to_radians();
    for kind in ControllerSpec::KINDS {
        let log = drive_toward_stop(kind, 60.0, 130.0);
        assert!(!log.nonfinite, "{kind}: non-finite");
        let max_q = log
            .ticks
            .iter()
            .map(|k| k.q[JOINT])
            .fold(f64::MIN, f64::max);
        let sigma = log
            .ticks
            .iter()
            .map(|k| k.sigma_min_scaled)
            .fold(f64::MAX, f64::min);
        println!("{kind:16} max q6 {max_q:.4} rad (stop {upper:.4}), min σ̃ {sigma:.3}");
        // it was driven there: within 3 margins of the stop
        assert!(
            max_q > upper - 3.0 * STOP_MARGIN,
            "{kind}: q6 only reached {max_q}"
        );
        // and stopped short: never within 1 mrad of the stop
        assert!(
            max_q < upper - 1e-3,
            "{kind}: q6 reached {max_q}, stop at {upper}"
        );
    }
}

#[test]
fn a_reachable_goal_near_the_stop_is_still_tracked() {
    // the hold acts only where a joint would pass its kept interval: a goal 5° short of the
    // stop (outside the margin) is tracked as before
    for kind in ["dls", "osc_type2", "osc_svf", "osc_dls"] {
        let log = drive_toward_stop(kind, 60.0, 85.0);
        let end = log.rms_position_error(1.2, 1.5);
        assert!(end < 1e-3, "{kind}: final error {end}");
    }
}

#[test]
fn the_type2_law_reports_a_joint_at_its_stop_as_saturated() {
    // at rest with joint 6 inside its margin, 5 mrad from the stop, holding that pose: the hold
    // takes the joint back to its kept interval and the pose cannot be kept exactly; the
    // analysis calls the arm regular throughout (σ̃_min ≈ 0.09 > 0.035), so this is the limits
    // binding, not a singular direction
    let model = ntu_ideal();
    let mut q0 = qdeg(&[10.0, 60.0, -20.0, -70.0, 60.0, 0.0]);
    q0[JOINT] = std::f64::consts::FRAC_PI_2 - 0.005;
    let ctrl = ControllerSpec::default_for("osc_type2")
        .unwrap()
        .build(&model)
        .unwrap();
    let start = world_from_tip_at(&model, &q0);
    let goal = Goal::Hold(Hold {
        reference: Reference::at_rest(
            start.translation.vector,
            start.rotation.to_rotation_matrix(),
        ),
    });
    let log = Plant::new(&model, ctrl, goal).run(&q0, &DVector::zeros(6), 0.5);
    let sigma = log
        .ticks
        .iter()
        .map(|k| k.sigma_min_scaled)
        .fold(f64::MAX, f64::min);
    let max_q = log
        .ticks
        .iter()
        .map(|k| k.q[JOINT])
        .fold(f64::MIN, f64::max);
    println!(
        "min σ̃ {sigma:.3}, max q6 {max_q:.4}, rms {:.2e} m",
        log.rms()
    );
    assert!(sigma > 0.05, "the pose is not regular: σ̃_min {sigma}");
    for k in &log.ticks {
        assert!(
            !matches!(
                k.status,
                Status::InternalCollapsed | Status::BoundaryFoldBack
            ),
            "t = {:.3}: {:?} at σ̃_min {:.3} with q6 {:.4}",
            k.t,
            k.status,
            k.sigma_min_scaled,
            k.q[JOINT]
        );
    }
    // the joint is held back inside its kept interval, and that is reported
    let last = log.ticks.last().unwrap();
    assert!(
        last.q[JOINT] < std::f64::consts::FRAC_PI_2 - 0.9 * STOP_MARGIN,
        "q6 {}",
        last.q[JOINT]
    );
    let saturated = log.count(Status::Saturated);
    assert!(
        saturated > log.ticks.len() / 2,
        "saturated in {saturated} of {}",
        log.ticks.len()
    );
}

/// The scenario of the stop test for the runner, on `engine`, starting with joint 6 at
/// `start` (rad).
fn stop_scenario(engine: &str, start: f64) -> Scenario {
    let robots = workspace_root().join("robots").display().to_string();
    let text = format!(
        "version = 1\nname = \"stop_{engine}\"\n\n[robot]\nurdf = \"{robots}/ntu_arm/ntu_arm_ideal.urdf\"\n\n\
         [sim]\nengine = \"{engine}\"\ndt = 0.001\nduration = 0.6\n\
         initial_q = [0.17453, 1.0472, -0.34907, -1.22173, 1.0472, {start}]\n\n\
         [goal]\nkind = \"hold\"\n\n[controllers.osc_type2]\nkind = \"osc_type2\"\n"
    );
    let path = target_dir()
        .join("joint_stops")
        .join(format!("stop_{engine}.toml"));
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    Scenario::from_str(&text, &path).expect("scenario")
}

#[test]
fn joint_limit_steps_are_counted_on_both_engines() {
    let upper = std::f64::consts::FRAC_PI_2;
    let mut counts = Vec::new();
    for engine in ["ideal", "rapier"] {
        // at the stop: the hold takes the joint back inside its margin, the first steps count
        let at = run_one(
            &stop_scenario(engine, upper),
            "osc_type2",
            &RunOptions::default(),
        )
        .expect("run")
        .summary;
        // well inside: nothing counts
        let inside = run_one(
            &stop_scenario(engine, 1.0),
            "osc_type2",
            &RunOptions::default(),
        )
        .expect("run")
        .summary;
        println!(
            "{engine}: {} at the stop, {} inside",
            at.joint_limit_steps, inside.joint_limit_steps
        );
        assert_eq!(inside.joint_limit_steps, 0, "{engine}");
        assert!(
            at.joint_limit_steps > 0 && at.joint_limit_steps < at.steps / 2,
            "{engine}: {} of {}",
            at.joint_limit_steps,
            at.steps
        );
        counts.push(at.joint_limit_steps as f64);
    }
    // the same arm leaving the same stop: the counts agree within 30 %
    let (a, b) = (counts[0], counts[1]);
    assert!((a - b).abs() <= 0.3 * a.max(b), "ideal {a} vs rapier {b}");
}
