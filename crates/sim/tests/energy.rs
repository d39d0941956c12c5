//! Pins: with gravity only (no damping, no limits, no contact) the rapier arm conserves the
//! model's total energy KE + PE within 1 % over 10 s of a free swing inside the arm's velocity
//! envelope (1 % of the largest kinetic energy reached, i.e. of the energy actually exchanged;
//! the PE reference is arbitrary); and outside it rapier only ever *loses* energy, less with a
//! shorter substep — its multibody integrator is linearly implicit in the Coriolis and
//! gyroscopic terms, a first-order numerical damping that grows with joint speed (README).

mod common;

use common::{load, Energy, NTU};
use nalgebra::DVector;
use singular_sim::{ArmOptions, Environment, IdealEnv, IdealOptions, RapierEnv, RapierOptions};

/// A generic raised pose: released, the light wrist whips at 20–50 rad/s.
fn raised() -> DVector<f64> {
    DVector::from_row_slice(&common::RAISED)
}

/// The stable hanging pose, found by letting the damped ideal engine settle.
fn hanging(model: &singular_model::RobotModel) -> DVector<f64> {
    let mut env = IdealEnv::new(model, &IdealOptions::default()).unwrap();
    env.set_state(&raised(), &DVector::zeros(6)).unwrap();
    let (mut q, mut qd) = (DVector::zeros(6), DVector::zeros(6));
    for _ in 0..20_000 {
        env.read_state(&mut q, &mut qd);
        let tau: Vec<f64> = qd.iter().map(|v| -0.5 * v).collect();
        env.apply_torques(&tau).unwrap();
        env.step().unwrap();
    }
    env.read_state(&mut q, &mut qd);
    assert!(qd.amax() < 1e-2, "settled");
    q
}

/// Releases the arm at `q0` with zero torque; returns (max |E(t) − E(0)|, max (E(t) − E(0)),
/// max KE, max |q̇|).
fn swing(
    env: &mut dyn Environment,
    model: &singular_model::RobotModel,
    q0: &DVector<f64>,
    seconds: f64,
) -> (f64, f64, f64, f64) {
    env.set_state(q0, &DVector::zeros(6)).unwrap();
    env.apply_torques(&[0.0; 6]).unwrap();
    let mut e = Energy::new(model);
    let (mut q, mut qd) = (DVector::zeros(6), DVector::zeros(6));
    let (ke0, pe0) = e.of(model, q0, &qd);
    let e0 = ke0 + pe0;
    let (mut worst, mut gain, mut ke_max, mut v_max) =
        (0.0_f64, f64::NEG_INFINITY, 0.0_f64, 0.0_f64);
    let steps = (seconds / env.dt()).round() as usize;
    for _ in 0..steps {
        env.step().unwrap();
        env.read_state(&mut q, &mut qd);
        let (ke, pe) = e.of(model, &q, &qd);
        worst = worst.max((ke + pe - e0).abs());
        gain = gain.max(ke + pe - e0);
        ke_max = ke_max.max(ke);
        v_max = v_max.max(qd.amax());
    }
    (worst, gain, ke_max, v_max)
}

fn rapier(substeps: usize) -> (RapierEnv, singular_model::RobotModel) {
    let (src, model) = load(NTU);
    let options = RapierOptions {
        substeps,
        arm: ArmOptions {
            joint_limits: false,
            ..Default::default()
        },
        ..Default::default()
    };
    (RapierEnv::new(&src.robot, &model, &options).unwrap(), model)
}

#[test]
fn free_swing_conserves_energy_on_rapier() {
    let (mut env, model) = rapier(4);
    // 0.1 rad off the hanging pose on every joint: joint speeds stay near the 3 rad/s limit
    let q0 = hanging(&model) + DVector::from_vec(vec![0.1, 0.07, -0.05, 0.06, 0.08, -0.04]);
    let (drift, _, ke_max, v_max) = swing(&mut env, &model, &q0, 10.0);
    eprintln!(
        "rapier, swing about hanging: max |ΔE| = {drift:.2e} J over 10 s = {:.3} % of max KE {ke_max:.3} J (max |q̇| {v_max:.1} rad/s)",
        100.0 * drift / ke_max
    );
    assert!(ke_max > 0.05, "the arm actually swings");
    assert!(v_max < 5.0, "the swing stays in the velocity envelope");
    assert!(
        drift <= 0.01 * ke_max,
        "energy drift {drift} J vs max KE {ke_max} J"
    );
}

#[test]
fn violent_swing_only_loses_energy_and_less_with_shorter_substeps() {
    let mut loss = Vec::new();
    for substeps in [4, 16] {
        let (mut env, model) = rapier(substeps);
        let (drift, gain, ke_max, v_max) = swing(&mut env, &model, &raised(), 2.0);
        eprintln!(
            "rapier, {substeps} substeps, released from a raised pose: max |ΔE| {drift:.3} J ({:.1} % of max KE {ke_max:.2} J), max gain {gain:.1e} J, max |q̇| {v_max:.0} rad/s",
            100.0 * drift / ke_max
        );
        assert!(gain <= 0.01 * ke_max, "rapier gained energy: {gain} J");
        loss.push(drift);
    }
    assert!(
        loss[0] >= 2.0 * loss[1],
        "dissipation not shrinking with h: {loss:?}"
    );
}

#[test]
fn free_swing_conserves_energy_on_ideal() {
    let (_src, model) = load(NTU);
    let mut env = IdealEnv::new(&model, &IdealOptions::default()).unwrap();
    let (drift, _, ke_max, _) = swing(&mut env, &model, &raised(), 10.0);
    eprintln!("ideal: max |ΔE| = {drift:.3e} J over 10 s, max KE = {ke_max:.3} J");
    assert!(drift <= 1e-4 * ke_max, "RK4 at 1 ms drifts {drift} J");
}
