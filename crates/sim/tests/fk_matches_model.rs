//! Pins: rapier's link poses (built from the URDF by `ArmHandles`) equal the model's forward
//! kinematics to ≤ 1e-9 m / rad at random configurations, for every shipped robot (64 f32
//! machine epsilons on the f32 engine).

mod common;

use common::{load, Lcg, ROBOTS};
use nalgebra::{DVector, Isometry3};
use singular_kinematics::{forward_kinematics, world_from_link, KinematicsData};
use singular_sim::{Environment, RapierEnv, RapierOptions};

#[test]
fn rapier_link_poses_equal_model_fk() {
    let mut rng = Lcg(7);
    for rel in ROBOTS {
        let (src, model) = load(rel);
        let mut env = RapierEnv::new(&src.robot, &model, &RapierOptions::default()).unwrap();
        let mut kin = KinematicsData::new(&model);
        let nl = model.links().len();
        let mut poses = vec![Isometry3::identity(); nl];
        let mut worst = (0.0_f64, 0.0_f64);
        for _ in 0..50 {
            let q = rng.q(&model);
            let qd = DVector::zeros(model.dof());
            env.set_state(&q, &qd).unwrap();
            // the state reads back exactly as set
            let (mut q2, mut qd2) = (DVector::zeros(0), DVector::zeros(0));
            env.read_state(&mut q2, &mut qd2);
            assert!(
                (&q2 - &q).amax() < common::tol(1e-12, 16.0),
                "{rel}: q read back {q2} vs {q}"
            );
            env.world_from_links(&mut poses);
            forward_kinematics(&model, &mut kin, &q);
            for (k, link) in model.links().iter().enumerate() {
                let id = model.link_id(&link.name).unwrap();
                let expected = world_from_link(&model, &kin, id);
                let dp = (poses[k].translation.vector - expected.translation.vector).norm();
                let dr = poses[k].rotation.angle_to(&expected.rotation);
                worst = (worst.0.max(dp), worst.1.max(dr));
                assert!(
                    dp <= common::tol(1e-9, 64.0),
                    "{rel}: link {} position off by {dp:e} m",
                    link.name
                );
                assert!(
                    dr <= common::tol(1e-9, 64.0),
                    "{rel}: link {} rotation off by {dr:e} rad",
                    link.name
                );
            }
        }
        eprintln!("{rel}: worst {:.1e} m, {:.1e} rad", worst.0, worst.1);
    }
}

#[test]
fn poses_also_match_after_stepping() {
    // after real steps (rapier's own FK inside the pipeline), poses still follow the joints
    let (src, model) = load(common::NTU);
    let mut env = RapierEnv::new(&src.robot, &model, &RapierOptions::default()).unwrap();
    let mut rng = Lcg(11);
    env.set_state(&rng.q(&model), &DVector::zeros(6)).unwrap();
    env.apply_torques(&[0.3, -0.2, 0.1, 0.05, 0.02, -0.01])
        .unwrap();
    for _ in 0..50 {
        env.step().unwrap();
    }
    let (mut q, mut qd) = (DVector::zeros(0), DVector::zeros(0));
    env.read_state(&mut q, &mut qd);
    let mut kin = KinematicsData::new(&model);
    forward_kinematics(&model, &mut kin, &q);
    let mut poses = vec![Isometry3::identity(); model.links().len()];
    env.world_from_links(&mut poses);
    for (k, link) in model.links().iter().enumerate() {
        let e = world_from_link(&model, &kin, model.link_id(&link.name).unwrap());
        assert!(
            (poses[k].translation.vector - e.translation.vector).norm() < common::tol(1e-9, 64.0)
        );
        assert!(poses[k].rotation.angle_to(&e.rotation) < common::tol(1e-9, 64.0));
    }
}
