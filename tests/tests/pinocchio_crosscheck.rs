//! Pins our FK, tip Jacobian, J̇q̇, mass matrix, gravity and Coriolis torques against Pinocchio
//! (an independent implementation, installed with pip) at random states, to 1e-9: on every
//! robot in robots/, and on every serial arm with a named tip in the pip package
//! `example-robot-data`, where the joints off the chain are locked and the reference is
//! Pinocchio's `buildReducedModel` on the same lock configuration.

use std::path::Path;

use nalgebra::DVector;
use serde_json::{json, Value};
use singular_kinematics::*;
use singular_model::{ModelOptions, RobotModel};
use singular_tests::{
    example_robot_data_share, pinocchio_reference, python_with, random_vectors, workspace_root,
};

/// Compares one robot at 25 random states; returns the largest difference seen.
fn check(python: &Path, path: &Path, options: &ModelOptions, label: &str, seed: &mut u64) -> f64 {
    let model = RobotModel::from_file(path, options).unwrap_or_else(|e| panic!("{label}: {e}"));
    let n = model.dof();
    let lower: Vec<f64> = model.lower_limits().collect();
    let upper: Vec<f64> = model.upper_limits().collect();
    let qs = random_vectors(&lower, &upper, 25, seed);
    let qds = random_vectors(&vec![-2.0; n], &vec![2.0; n], 25, seed);
    let lock: serde_json::Map<String, Value> = options
        .lock
        .iter()
        .map(|(k, v)| (k.clone(), json!(v)))
        .collect();
    let tip = model.link(model.tip()).name.clone();
    let req = json!({"urdf": path, "tip": tip, "qs": qs, "qds": qds, "lock": lock});
    let reply = pinocchio_reference(python, &req, label);
    let names: Vec<&str> = reply["joint_names"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        model.joint_names().collect::<Vec<_>>(),
        "{label}: joint order"
    );
    let locked: Vec<&str> = reply["locked"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    let mut ours: Vec<&str> = model
        .locked_joints()
        .iter()
        .map(|l| l.name.as_str())
        .collect();
    let mut theirs = locked.clone();
    ours.sort_unstable();
    theirs.sort_unstable();
    assert_eq!(ours, theirs, "{label}: locked joints");

    let mut kin = KinematicsData::new(&model);
    let mut dy = DynamicsData::new(&model);
    let mut worst: f64 = 0.0;
    for ((q, qd), st) in qs.iter().zip(&qds).zip(reply["states"].as_array().unwrap()) {
        let qv = DVector::from_column_slice(q);
        let qdv = DVector::from_column_slice(qd);
        update_kinematics(&model, &mut kin, &qv, &qdv);
        mass_matrix(&model, &kin, &mut dy);
        coriolis_and_gravity(&model, &kin, &mut dy, &qdv);
        let get = |v: &Value, i: usize| v[i].as_f64().unwrap();
        let get2 = |v: &Value, i: usize, j: usize| v[i][j].as_f64().unwrap();
        let mut diff = |what: &str, ours: f64, theirs: f64| {
            let d = (ours - theirs).abs();
            assert!(d < 1e-9, "{label} q={q:?} qd={qd:?}: {what} differs by {d}");
            worst = worst.max(d);
        };
        let r = kin.world_from_tip.rotation.to_rotation_matrix();
        for i in 0..3 {
            diff(
                "FK position",
                kin.world_from_tip.translation.vector[i],
                get(&st["position"], i),
            );
            for j in 0..3 {
                diff("FK rotation", r[(i, j)], get2(&st["rotation"], i, j));
            }
        }
        for i in 0..6 {
            for j in 0..n {
                diff(
                    &format!("J[{i}][{j}]"),
                    kin.jacobian[(i, j)],
                    get2(&st["jacobian"], i, j),
                );
            }
            diff(
                &format!("J̇q̇[{i}]"),
                kin.bias_acceleration[i],
                get(&st["bias_acceleration"], i),
            );
        }
        for i in 0..n {
            for j in 0..n {
                diff(
                    &format!("M[{i}][{j}]"),
                    dy.mass_matrix[(i, j)],
                    get2(&st["mass_matrix"], i, j),
                );
            }
            diff(&format!("g[{i}]"), dy.gravity[i], get(&st["gravity"], i));
            diff(
                &format!("b[{i}] - g[{i}]"),
                dy.coriolis[i],
                get(&st["coriolis"], i),
            );
        }
    }
    eprintln!(
        "pinocchio agrees on {label} ({n} DoF, {} locked) at {} random states: max |diff| {worst:.1e}",
        locked.len(),
        qs.len()
    );
    worst
}

#[test]
fn shipped_robots_agree_with_pinocchio() {
    let Some(python) = python_with(&["pinocchio", "numpy"], "pinocchio_crosscheck") else {
        return;
    };
    let mut seed = 1234u64;
    for rel in [
        "ntu_arm/ntu_arm.urdf",
        "ntu_arm/ntu_arm_ideal.urdf",
        "planar_3r/planar_3r.urdf",
        "puma560/puma560.urdf",
    ] {
        let path = workspace_root().join("robots").join(rel);
        check(&python, &path, &ModelOptions::default(), rel, &mut seed);
    }
}

/// Every serial arm with a named tip in `example-robot-data`: (file under `robots/`, tip,
/// DoF, lock values of joints off the chain).
const PUBLISHED: &[(&str, &str, usize, &[(&str, f64)])] = &[
    ("ur_description/urdf/ur3_robot.urdf", "tool0", 6, &[]),
    (
        "ur_description/urdf/ur3_joint_limited_robot.urdf",
        "tool0",
        6,
        &[],
    ),
    ("ur_description/urdf/ur3_gripper.urdf", "tool0", 6, &[]),
    ("ur_description/urdf/ur5_robot.urdf", "tool0", 6, &[]),
    (
        "ur_description/urdf/ur5_joint_limited_robot.urdf",
        "tool0",
        6,
        &[],
    ),
    ("ur_description/urdf/ur5_gripper.urdf", "tool0", 6, &[]),
    ("ur_description/urdf/ur10_robot.urdf", "tool0", 6, &[]),
    (
        "ur_description/urdf/ur10_joint_limited_robot.urdf",
        "tool0",
        6,
        &[],
    ),
    ("panda_description/urdf/panda.urdf", "panda_link8", 7, &[]),
    (
        "panda_description/urdf/panda_collision.urdf",
        "panda_link8",
        7,
        &[("panda_finger_joint1", 0.03), ("panda_finger_joint2", 0.01)],
    ),
    ("z1_description/urdf/z1.urdf", "link06", 6, &[]),
    (
        "z1_description/urdf/z1.urdf",
        "link06",
        6,
        &[("jointGripper", -1.0)],
    ),
    (
        "talos_data/robots/talos_left_arm.urdf",
        "arm_left_7_link",
        6,
        &[],
    ),
    (
        "kinova_description/robots/kinova.urdf",
        "j2s6s200_end_effector",
        6,
        &[],
    ),
    ("xarm_description/urdf/xarm7.urdf", "link_eef", 7, &[]),
    // so100 (tip "gripper") is left out: its locked joint is also named "gripper", and
    // Pinocchio's buildReducedModel stops on the two frames of that name.
    (
        "so_arm_description/urdf/so101.urdf",
        "gripper_frame_link",
        5,
        &[("gripper", 0.5)],
    ),
    (
        "baxter_description/urdf/baxter.urdf",
        "left_gripper",
        7,
        &[("right_e1", 1.0)],
    ),
    // double_pendulum.urdf is left out: its revolute joints have no <limit>, which the URDF
    // specification requires; we refuse it with a one-line error naming the joint.
    (
        "double_pendulum_description/urdf/double_pendulum_continuous.urdf",
        "link2",
        2,
        &[],
    ),
    ("asr_twodof_description/urdf/TwoDofs.urdf", "Tip", 2, &[]),
    // Arms on mobile, legged and humanoid bases. These carry what CAD exporters write and
    // Pinocchio loads: degenerate inertias on links that never move (b1's and anymal's bases,
    // tiago's antennas), welded links whose own moments miss the triangle inequality inside a
    // physical body (pr2's sensor mounts), and empty `<texture />` elements (iCub).
    (
        "pr2_description/urdf/pr2.urdf",
        "r_gripper_tool_frame",
        8,
        &[],
    ),
    (
        "tiago_description/robots/tiago.urdf",
        "arm_tool_link",
        8,
        &[],
    ),
    (
        "tiago_description/robots/tiago_dual.urdf",
        "arm_left_tool_link",
        8,
        &[],
    ),
    ("icub_description/robots/icub.urdf", "r_hand", 10, &[]),
    ("b1_description/urdf/b1-z1.urdf", "link06", 6, &[]),
    (
        "anymal_b_simple_description/robots/anymal-kinova.urdf",
        "j2s6s200_end_effector",
        6,
        &[],
    ),
    (
        "talos_data/robots/talos_reduced.urdf",
        "arm_right_7_link",
        9,
        &[],
    ),
    ("centauro_description/urdf/centauro.urdf", "arm1_8", 7, &[]),
    ("romeo_description/urdf/romeo.urdf", "l_wrist", 8, &[]),
    (
        "g1_description/urdf/g1_29dof_rev_1_0.urdf",
        "left_wrist_yaw_link",
        10,
        &[],
    ),
    (
        "finger_edu_description/robots/finger_edu.urdf",
        "finger_tip_link",
        3,
        &[],
    ),
];

#[test]
fn published_arms_agree_with_pinocchio_reduced_models() {
    let what = "pinocchio_crosscheck (published arms)";
    let Some(python) = python_with(&["pinocchio", "numpy"], what) else {
        return;
    };
    let Some(share) = example_robot_data_share(&python, what) else {
        return;
    };
    let robots = share.join("example-robot-data/robots");
    let mut seed = 99u64;
    for &(rel, tip, dof, lock) in PUBLISHED {
        let options = ModelOptions {
            tip: Some(tip.to_string()),
            lock: lock.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        };
        let path = robots.join(rel);
        let label = format!("{rel} (tip {tip}, lock {lock:?})");
        let model = RobotModel::from_file(&path, &options).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(model.dof(), dof, "{label}");
        check(&python, &path, &options, &label, &mut seed);
    }
}
