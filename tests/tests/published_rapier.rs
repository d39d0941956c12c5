//! Pins the rapier arm of published robots (pip `example-robot-data`): their collision meshes
//! load as convex hulls (and as triangle meshes on request), the bodies welded off the chain
//! are in rapier too, so rapier's mass matrix equals the reduced model's to 1e-9 relative at
//! random q, and a welded gripper's mesh touches an obstacle.

use std::path::{Path, PathBuf};

use nalgebra::{DMatrix, DVector, Isometry3};
use singular_kinematics::{forward_kinematics, mass_matrix, DynamicsData, KinematicsData};
use singular_model::{ModelOptions, PackagePath, RobotModel, UrdfSource};
use singular_sim::{Environment, MeshCollision, Obstacle, RapierEnv, RapierOptions, Shape};
use singular_tests::{example_robot_data_share, python_with, random_vectors};

fn share() -> Option<PathBuf> {
    let what = "published_rapier";
    let python = python_with(&["pinocchio"], what)?;
    example_robot_data_share(&python, what)
}

fn load(share: &Path, rel: &str, tip: &str, lock: &[(&str, f64)]) -> (UrdfSource, RobotModel) {
    let path = share.join("example-robot-data/robots").join(rel);
    let mut src = UrdfSource::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let model = src
        .compile(&ModelOptions {
            tip: Some(tip.into()),
            lock: lock.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
        })
        .unwrap_or_else(|e| panic!("{e}"));
    // the URDF's own parents hold the package: no explicit path needed
    let meshes = src
        .resolve_collision_meshes(&PackagePath::default())
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(meshes > 0, "{rel}: no collision meshes");
    (src, model)
}

const ARMS: &[(&str, &str, &[(&str, f64)])] = &[
    ("ur_description/urdf/ur5_robot.urdf", "tool0", &[]),
    (
        "panda_description/urdf/panda.urdf",
        "panda_link8",
        &[("panda_finger_joint1", 0.03), ("panda_finger_joint2", 0.01)],
    ),
    (
        "z1_description/urdf/z1.urdf",
        "link06",
        &[("jointGripper", -0.5)],
    ),
    ("xarm_description/urdf/xarm7.urdf", "link_eef", &[]),
    (
        "kinova_description/robots/kinova.urdf",
        "j2s6s200_end_effector",
        &[],
    ),
];

#[test]
fn rapier_mass_matrix_of_published_arms_equals_the_reduced_model() {
    let Some(share) = share() else {
        return;
    };
    let mut seed = 5u64;
    for &(rel, tip, lock) in ARMS {
        let (src, model) = load(&share, rel, tip, lock);
        let n = model.dof();
        let t0 = std::time::Instant::now();
        let mut env = RapierEnv::new(&src.robot, &model, &RapierOptions::default())
            .unwrap_or_else(|e| panic!("{rel}: {e}"));
        let built = t0.elapsed();
        let colliders = env.arm().colliders().len();
        let mut kin = KinematicsData::new(&model);
        let mut dy = DynamicsData::new(&model);
        let mut m = DMatrix::zeros(0, 0);
        let lower: Vec<f64> = model.lower_limits().collect();
        let upper: Vec<f64> = model.upper_limits().collect();
        let mut worst = 0.0_f64;
        for q in random_vectors(&lower, &upper, 10, &mut seed) {
            let q = DVector::from_vec(q);
            env.set_state(&q, &DVector::zeros(n)).unwrap();
            env.mass_matrix(&mut m).unwrap();
            forward_kinematics(&model, &mut kin, &q);
            mass_matrix(&model, &kin, &mut dy);
            let err = (&m - &dy.mass_matrix).norm() / dy.mass_matrix.norm();
            worst = worst.max(err);
            assert!(err <= 1e-9, "{rel}: ‖ΔM‖/‖M‖ = {err:e} at q = {q}");
        }
        eprintln!(
            "{rel}: {colliders} colliders (convex hulls) built in {built:.2?}, {} welded links, worst ‖ΔM‖/‖M‖ = {worst:.1e}",
            model.welded_links().len()
        );
    }
}

#[test]
fn triangle_meshes_load_on_request() {
    let Some(share) = share() else {
        return;
    };
    let (src, model) = load(&share, "ur_description/urdf/ur5_robot.urdf", "tool0", &[]);
    let hulls = RapierEnv::new(&src.robot, &model, &RapierOptions::default()).unwrap();
    let mut options = RapierOptions::default();
    options.arm.mesh_collision = MeshCollision::TriMesh;
    let env = RapierEnv::new(&src.robot, &model, &options).unwrap_or_else(|e| panic!("{e}"));
    // one collider per <collision> mesh of the URDF (8 for the UR5), either way
    assert_eq!(env.arm().colliders().len(), 8);
    assert_eq!(hulls.arm().colliders().len(), 8);
}

#[test]
fn the_welded_panda_hand_touches_a_box_below_it() {
    let Some(share) = share() else {
        return;
    };
    let (src, model) = load(
        &share,
        "panda_description/urdf/panda.urdf",
        "panda_link8",
        &[],
    );
    let n = model.dof();
    let mut env = RapierEnv::new(&src.robot, &model, &RapierOptions::default()).unwrap();
    // hand pointing down above the floor of a box; gravity pulls the unpowered arm onto it
    let q = DVector::from_vec(vec![0.0, 0.3, 0.0, -2.0, 0.0, 2.3, 0.785]);
    env.set_state(&q, &DVector::zeros(n)).unwrap();
    let mut kin = KinematicsData::new(&model);
    forward_kinematics(&model, &mut kin, &q);
    let flange = kin.world_from_tip.translation.vector;
    // the hand reaches ~0.1 m below the flange (link8); the box top sits 0.05 m below that
    let top = flange.z - 0.15;
    env.add_obstacle(&Obstacle {
        shape: Shape::Box {
            half_extents: nalgebra::Vector3::new(0.3, 0.3, 0.05),
        },
        pose: Isometry3::translation(flange.x, flange.y, top - 0.05),
        friction: 0.5,
    })
    .unwrap();
    let hand_body = model.link_id("panda_link7").unwrap();
    let mut poses = vec![Isometry3::identity(); model.links().len()];
    let mut touched = None;
    for step in 0..1500 {
        env.apply_torques(&vec![0.0; n]).unwrap();
        env.step().unwrap();
        env.world_from_links(&mut poses);
        let flange_z = poses[model.tip().index()].translation.z;
        // below the flange there is nothing of the chain's own meshes: only the welded hand
        if let Some(c) = env
            .contacts()
            .iter()
            .find(|c| c.link() == Some(hand_body) && c.point_world.z < flange_z - 0.02)
        {
            touched = Some((step, c.point_world.z, flange_z));
            break;
        }
    }
    let (step, z, flange_z) = touched.expect("the welded hand never touched the box");
    eprintln!("hand touches the box at step {step}: contact z {z:.4}, flange z {flange_z:.4}, box top {top:.4}");
}
