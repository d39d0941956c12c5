//! Pins that every controller kind runs on general published arms, the UR5 (6-DoF, no 3-1-2
//! structure) and the Panda (7-DoF, redundant): built with its default parameters, it tracks a
//! 6 cm line in the ideal engine to the end without NaN, or refuses the arm at build time
//! with a one-line error that says why.

use nalgebra::DVector;
use singular_kinematics::{update_kinematics, KinematicsData};
use singular_model::{ModelOptions, RobotModel};
use singular_runner::{compare, Scenario};
use singular_tests::{example_robot_data_share, python_with};

fn every_kind_on(rel: &str, tip: &str, q0: &[f64]) {
    let what = "general_arms";
    let Some(python) = python_with(&["pinocchio"], what) else {
        return;
    };
    let Some(share) = example_robot_data_share(&python, what) else {
        return;
    };
    let urdf = share.join("example-robot-data/robots").join(rel);
    let options = ModelOptions {
        tip: Some(tip.to_string()),
        ..Default::default()
    };
    let model = RobotModel::from_file(&urdf, &options).unwrap_or_else(|e| panic!("{e}"));
    let n = model.dof();
    let mut kin = KinematicsData::new(&model);
    update_kinematics(
        &model,
        &mut kin,
        &DVector::from_column_slice(q0),
        &DVector::zeros(n),
    );
    let p = kin.world_from_tip.translation.vector;
    let mut toml = format!(
        "version = 1\nname = \"general_{tip}\"\n[robot]\nurdf = {:?}\ntip = \"{tip}\"\n\
         [sim]\nengine = \"ideal\"\ndt = 0.001\nduration = 0.6\ninitial_q = {q0:?}\n\
         [goal]\nkind = \"line\"\nto = [{}, {}, {}]\nduration = 0.5\n",
        urdf.display().to_string(),
        p.x + 0.04,
        p.y - 0.02,
        p.z - 0.04
    );
    for kind in singular_control::spec::ControllerSpec::KINDS {
        toml += &format!("[controllers.{kind}]\nkind = \"{kind}\"\n");
    }
    let s = Scenario::from_str(&toml, std::path::Path::new("general_arms.toml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let out = compare(&s, &s.labels(), None, None, None);
    let mut ran = 0;
    for (label, r) in &out.runs {
        match r {
            Ok(r) => {
                assert_eq!(r.summary.nan_count, 0, "{rel}: {label} produced NaN");
                assert_eq!(
                    r.summary.steps as usize,
                    s.steps(),
                    "{rel}: {label} stopped early"
                );
                eprintln!(
                    "{rel}: {label}: rms {:.3} mm",
                    r.summary.rms_position_error * 1e3
                );
                ran += 1;
            }
            Err(e) => {
                let msg = e.to_string();
                assert!(!msg.contains('\n'), "{rel}: {label}: not one line: {msg}");
                eprintln!("{rel}: {label} refuses the arm: {msg}");
            }
        }
    }
    assert!(
        ran >= singular_control::spec::ControllerSpec::KINDS.len() - 1,
        "{rel}: only {ran} controller kinds ran"
    );
}

#[test]
fn every_controller_kind_runs_on_the_ur5() {
    every_kind_on(
        "ur_description/urdf/ur5_robot.urdf",
        "tool0",
        &[0.3, -1.3, 1.6, -1.9, 0.8, 0.4],
    );
}

#[test]
fn every_controller_kind_runs_on_the_panda() {
    every_kind_on(
        "panda_description/urdf/panda.urdf",
        "panda_link8",
        &[0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.785],
    );
}
