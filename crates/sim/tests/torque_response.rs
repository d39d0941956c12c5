//! Pins: the body-torque-pair actuation injects exactly the commanded joint torque — with
//! gravity off, τ on one joint from rest gives q̈ = M⁻¹τ of the model (≤ 1e-6 relative) — and
//! gravity compensation with the model's g(q) holds the arm (drift ≤ 1e-6 rad over 1 s); on the
//! f32 engine 1024 and 2048 f32 epsilons.

mod common;

use common::{load, Lcg, NTU, ROBOTS};
use nalgebra::{DVector, Vector3};
use singular_kinematics::{
    coriolis_and_gravity, forward_kinematics, mass_matrix, DynamicsData, KinematicsData,
};
use singular_sim::{Environment, RapierEnv, RapierOptions};

#[test]
fn single_joint_torque_gives_model_acceleration() {
    let mut rng = Lcg(31);
    for rel in ROBOTS {
        let (src, model) = load(rel);
        let model = model.with_gravity(Vector3::zeros());
        let n = model.dof();
        // one substep: rapier computes q̈ at the initial state (q̇ = 0, so no Coriolis, gyroscopic
        // or implicit terms) before it moves anything, hence q̇(dt)/dt is exactly that q̈ —
        // with more substeps the later ones see a moved, moving arm (O(dt²) differences)
        let options = RapierOptions {
            substeps: 1,
            ..Default::default()
        };
        let mut env = RapierEnv::new(&src.robot, &model, &options).unwrap();
        let mut kin = KinematicsData::new(&model);
        let mut dy = DynamicsData::new(&model);
        let (mut q1, mut qd1) = (DVector::zeros(n), DVector::zeros(n));
        let mut worst = 0.0_f64;
        for trial in 0..4 {
            let q0 = rng.q(&model);
            forward_kinematics(&model, &mut kin, &q0);
            mass_matrix(&model, &kin, &mut dy);
            let minv = dy.mass_matrix.clone().try_inverse().unwrap();
            for j in 0..n {
                env.set_state(&q0, &DVector::zeros(n)).unwrap();
                // 1 N·m, scaled down where the effort limit is lower
                let t = model.joints()[j].limits.effort.min(1.0);
                let mut tau = vec![0.0; n];
                tau[j] = t;
                let a = env.apply_torques(&tau).unwrap();
                assert_eq!(a.clamped, 0);
                env.step().unwrap();
                env.read_state(&mut q1, &mut qd1);
                let measured = &qd1 / options.dt;
                let predicted = minv.column(j) * t;
                let err = common::rel(&measured, &predicted.into_owned(), 1e-12);
                worst = worst.max(err);
                assert!(
                    err <= common::tol(1e-6, 1024.0),
                    "{rel} trial {trial} joint {j}: q̈ {measured} vs M⁻¹τ {}, rel {err:e}",
                    minv.column(j) * t
                );
            }
        }
        eprintln!("{rel}: worst relative q̈ error {worst:.1e}");
    }
}

#[test]
fn gravity_compensation_holds_the_arm() {
    let (src, model) = load(NTU);
    let n = model.dof();
    let mut env = RapierEnv::new(&src.robot, &model, &RapierOptions::default()).unwrap();
    let mut kin = KinematicsData::new(&model);
    let mut dy = DynamicsData::new(&model);
    let q0 = DVector::from_row_slice(&common::RAISED);
    let zero = DVector::zeros(n);
    env.set_state(&q0, &zero).unwrap();
    let (mut q, mut qd) = (DVector::zeros(n), DVector::zeros(n));
    let mut drift = 0.0_f64;
    for _ in 0..1000 {
        env.read_state(&mut q, &mut qd);
        forward_kinematics(&model, &mut kin, &q);
        coriolis_and_gravity(&model, &kin, &mut dy, &zero);
        env.apply_torques(dy.gravity.as_slice()).unwrap();
        env.step().unwrap();
        env.read_state(&mut q, &mut qd);
        drift = drift.max((&q - &q0).amax());
    }
    eprintln!("gravity compensation: max |q − q0| over 1 s = {drift:.1e} rad");
    assert!(drift <= common::tol(1e-6, 2048.0), "drift {drift:e} rad");

    // and without compensation the same arm falls (the test is not vacuous)
    env.set_state(&q0, &zero).unwrap();
    env.apply_torques(&vec![0.0; n]).unwrap();
    for _ in 0..200 {
        env.step().unwrap();
    }
    env.read_state(&mut q, &mut qd);
    assert!((&q - &q0).amax() > 1e-2);
}
