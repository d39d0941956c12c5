//! Pins: the joint-space mass matrix seen through rapier (its augmented-mass LU with zero
//! armature and damping, permuted from rapier's DoF order by `assembly_id`) equals the model's
//! CRBA M to ≤ 1e-9 relative (64 f32 epsilons on the f32 engine) — so rapier got every URDF
//! inertial, rotated origins included.

mod common;

use common::{load, Lcg, ROBOTS};
use nalgebra::{DMatrix, DVector};
use singular_kinematics::{forward_kinematics, mass_matrix, DynamicsData, KinematicsData};
use singular_sim::{Environment, RapierEnv, RapierOptions};

#[test]
fn rapier_mass_matrix_equals_model() {
    let mut rng = Lcg(21);
    for rel in ROBOTS {
        let (src, model) = load(rel);
        let mut env = RapierEnv::new(&src.robot, &model, &RapierOptions::default()).unwrap();
        let mut kin = KinematicsData::new(&model);
        let mut dy = DynamicsData::new(&model);
        let mut m_rapier = DMatrix::zeros(0, 0);
        let mut worst = 0.0_f64;
        for _ in 0..20 {
            let q = rng.q(&model);
            env.set_state(&q, &DVector::zeros(model.dof())).unwrap();
            env.mass_matrix(&mut m_rapier).unwrap();
            forward_kinematics(&model, &mut kin, &q);
            mass_matrix(&model, &kin, &mut dy);
            let err = (&m_rapier - &dy.mass_matrix).norm() / dy.mass_matrix.norm();
            worst = worst.max(err);
            assert!(
                err <= common::tol(1e-9, 64.0),
                "{rel}: ‖ΔM‖/‖M‖ = {err:e} at q = {q}"
            );
        }
        eprintln!("{rel}: worst ‖ΔM‖/‖M‖ = {worst:.1e}");
    }
}

#[test]
fn rotated_inertial_origin_is_honoured() {
    // a URDF whose link inertial is yawed 0.5 rad: rapier3d-urdf (translation only) was 1.4 %
    // off here; our loader must agree with the model
    let text = std::fs::read_to_string(common::robot_path(common::NTU)).unwrap();
    let text = text.replacen(
        r#"<origin xyz="0.012 0 0.1308" rpy="-1.5707963267948966 0 0"/>"#,
        r#"<origin xyz="0.012 0 0.1308" rpy="-1.0707963267948966 0.3 0.5"/>"#,
        1,
    );
    assert!(text.contains("0.3 0.5"), "fixture edit applied");
    let src = singular_model::UrdfSource::from_str(&text, "yawed").unwrap();
    let model = src.compile(&Default::default()).unwrap();
    let mut env = RapierEnv::new(&src.robot, &model, &RapierOptions::default()).unwrap();
    let q = DVector::from_row_slice(&common::RAISED);
    env.set_state(&q, &DVector::zeros(6)).unwrap();
    let mut m = DMatrix::zeros(0, 0);
    env.mass_matrix(&mut m).unwrap();
    let mut kin = KinematicsData::new(&model);
    let mut dy = DynamicsData::new(&model);
    forward_kinematics(&model, &mut kin, &q);
    mass_matrix(&model, &kin, &mut dy);
    let err = (&m - &dy.mass_matrix).norm() / dy.mass_matrix.norm();
    assert!(err <= common::tol(1e-9, 64.0), "‖ΔM‖/‖M‖ = {err:e}");
}
