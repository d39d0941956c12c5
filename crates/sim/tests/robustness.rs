//! Pins: the environments never panic on bad input — wrong lengths and non-finite states are
//! typed errors, non-finite commands are zeroed and counted, over-limit commands are clamped
//! and reported, a diverging step (rapier, or the ideal engine's split damped step) is reported
//! as non-finite and rolled back — and the ideal engine's velocity mode tracks the command
//! exactly.

mod common;

use common::{load, NTU};
use nalgebra::DVector;
use singular_sim::{Environment, IdealEnv, IdealOptions, RapierEnv, RapierOptions, SimError};

fn envs() -> Vec<Box<dyn Environment>> {
    let (src, model) = load(NTU);
    vec![
        Box::new(RapierEnv::new(&src.robot, &model, &RapierOptions::default()).unwrap()),
        Box::new(IdealEnv::new(&model, &IdealOptions::default()).unwrap()),
    ]
}

#[test]
fn bad_inputs_are_errors_not_panics() {
    for mut env in envs() {
        assert!(matches!(
            env.apply_torques(&[0.0; 5]),
            Err(SimError::DimensionMismatch {
                expected: 6,
                got: 5,
                ..
            })
        ));
        assert!(matches!(
            env.set_state(&DVector::zeros(6), &DVector::zeros(7)),
            Err(SimError::DimensionMismatch { .. })
        ));
        let mut q = DVector::zeros(6);
        q[2] = f64::NAN;
        assert!(matches!(
            env.set_state(&q, &DVector::zeros(6)),
            Err(SimError::NonFiniteInput {
                what: "q",
                joint: 2
            })
        ));
        // NaN and huge torques: zeroed / clamped and reported, the step stays finite
        let a = env
            .apply_torques(&[f64::NAN, 1e9, -1e9, f64::INFINITY, 0.0, 0.1])
            .unwrap();
        assert_eq!(a.non_finite, 2);
        assert_eq!(a.clamped, 2);
        assert!((a.max_excess - (1e9 - 20.0)).abs() < 1e-6);
        let applied = env.applied_torques().unwrap();
        assert_eq!(applied, &[0.0, 40.0, -20.0, 0.0, 0.0, 0.1]);
        let report = env.step().unwrap();
        assert_eq!(report.actuation.clamped, 2);
        let (mut q, mut qd) = (DVector::zeros(0), DVector::zeros(0));
        env.read_state(&mut q, &mut qd);
        assert!(q.iter().chain(qd.iter()).all(|x| x.is_finite()));
        // velocity limits
        let a = env
            .apply_velocities(&[10.0, 0.0, 0.0, 0.0, 0.0, -10.0])
            .unwrap();
        assert_eq!(a.clamped, 2);
        assert!(env.applied_torques().is_none());
    }
}

#[test]
fn velocity_commands_track() {
    let cmd = [0.5, -0.3, 0.2, -0.4, 0.6, -0.1];
    let q0 = DVector::from_row_slice(&common::RAISED);
    let run = |env: &mut dyn Environment| {
        env.set_state(&q0, &DVector::zeros(6)).unwrap();
        let a = env.apply_velocities(&cmd).unwrap();
        assert_eq!(a.clamped, 0);
        for _ in 0..200 {
            env.step().unwrap();
        }
        let (mut q, mut qd) = (DVector::zeros(0), DVector::zeros(0));
        env.read_state(&mut q, &mut qd);
        let v_err = (&qd - DVector::from_row_slice(&cmd)).amax();
        let q_err = (&q - (&q0 + DVector::from_row_slice(&cmd) * 0.2)).amax();
        (v_err, q_err)
    };
    // the ideal engine tracks exactly
    let (_src, model) = load(NTU);
    let mut ideal = IdealEnv::new(&model, &IdealOptions::default()).unwrap();
    let (v, q) = run(&mut ideal);
    assert!(v <= 1e-12 && q <= 1e-12, "ideal: {v:e} rad/s, {q:e} rad");
    // rapier's motors: the base joint, carrying the arm's weight, keeps a steady error that
    // shrinks with PGS sweeps (no warm start for multibody motors); the first step is
    // effort-limited (accelerating the arm to 0.5 rad/s in 1 ms would need > 40 N·m)
    for (pgs, tol_v) in [(1, 1e-2), (8, 1e-3)] {
        let (src, model) = load(NTU);
        let options = RapierOptions {
            pgs_iterations: pgs,
            ..Default::default()
        };
        let mut env = RapierEnv::new(&src.robot, &model, &options).unwrap();
        let (v, q) = run(&mut env);
        eprintln!("rapier, {pgs} PGS sweeps: |q̇ − q̇_cmd| = {v:.1e} rad/s, |q − q0 − t q̇_cmd| = {q:.1e} rad after 0.2 s");
        assert!(v <= tol_v, "{pgs} sweeps: velocity error {v} rad/s");
        assert!(q <= 5e-3, "{pgs} sweeps: position error {q} rad");
    }
}

#[test]
fn a_non_finite_state_is_reported_and_rolled_back() {
    let (src, model) = load(NTU);
    let mut env = RapierEnv::new(&src.robot, &model, &RapierOptions::default()).unwrap();
    let q0 = DVector::from_row_slice(&common::RAISED);
    env.set_state(&q0, &DVector::zeros(6)).unwrap();
    env.step().unwrap();
    let (mut q1, mut qd1) = (DVector::zeros(0), DVector::zeros(0));
    env.read_state(&mut q1, &mut qd1);
    // poison the multibody behind the environment's back
    let h = env.arm().joint_handles().next().unwrap();
    let (mb, _) = env.world_mut().multibody_joints.get_mut(h).unwrap();
    mb.generalized_velocity_mut()[2] = f64::NAN;
    let t = env.time();
    match env.step() {
        Err(SimError::NonFiniteState { time, .. }) => assert_eq!(time, t),
        other => panic!("expected NonFiniteState, got {other:?}"),
    }
    // the last finite state is back, time did not advance, and stepping works again
    let (mut q, mut qd) = (DVector::zeros(0), DVector::zeros(0));
    env.read_state(&mut q, &mut qd);
    assert_eq!(q, q1);
    assert_eq!(qd, qd1);
    assert_eq!(env.time(), t);
    env.step().unwrap();
    env.read_state(&mut q, &mut qd);
    assert!(q.iter().chain(qd.iter()).all(|x| x.is_finite()));
}

#[test]
fn a_too_stiff_damped_step_in_the_ideal_engine_is_non_finite_and_rolled_back() {
    // two 2 cm links of 1 kg with 100 N·m·s/rad of damping: the damping's stiffness asks for
    // far more RK4 sub-steps per 1 ms than MAX_SUBSTEPS (64), so the split step diverges
    let urdf = singular_model::sample::planar_urdf(&[0.02, 0.02])
        .replace("ixx=\"1e-4\"", "ixx=\"1e-6\"")
        .replace(
            "<limit velocity=\"3\" effort=\"50\"/>",
            "<limit velocity=\"3\" effort=\"50\"/><dynamics damping=\"100\"/>",
        );
    let options = singular_model::ModelOptions {
        tip: Some("tool".into()),
        ..Default::default()
    };
    let model = singular_model::RobotModel::from_urdf_str(&urdf, "stiff.urdf", &options).unwrap();
    assert!(model.joints().iter().all(|j| j.damping == 100.0));
    let mut env = IdealEnv::new(&model, &IdealOptions::default()).unwrap();
    env.set_state(
        &DVector::from_row_slice(&[0.3, -0.2]),
        &DVector::from_row_slice(&[1.0, -1.0]),
    )
    .unwrap();
    let (mut q, mut qd) = (DVector::zeros(0), DVector::zeros(0));
    for k in 0..1000 {
        env.read_state(&mut q, &mut qd);
        let t = env.time();
        match env.step() {
            Ok(_) => continue,
            // a non-finite state, named as such (not as the NaN mass matrix it leads to)
            Err(SimError::NonFiniteState { time, .. }) => assert_eq!(time, t, "step {k}"),
            Err(other) => panic!("step {k}: expected NonFiniteState, got {other}"),
        }
        // the state before the failed step is back, finite, and time did not advance
        let (mut q_after, mut qd_after) = (DVector::zeros(0), DVector::zeros(0));
        env.read_state(&mut q_after, &mut qd_after);
        assert_eq!((&q_after, &qd_after), (&q, &qd), "step {k}");
        assert!(q.iter().chain(qd.iter()).all(|x| x.is_finite()));
        assert_eq!(env.time(), t);
        return;
    }
    panic!("the over-stiff damped arm stayed finite for 1000 steps");
}

#[test]
fn environments_are_send() {
    fn send<T: Send>() {}
    send::<RapierEnv>();
    send::<IdealEnv>();
    send::<singular_sim::ArmHandles>();
}
