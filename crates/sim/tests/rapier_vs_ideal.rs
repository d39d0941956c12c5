//! Pins: a contact-free run gives the same joint trajectory on rapier and on the ideal engine
//! (the model's dynamics, RK4), and the gap is the integration error of rapier's first-order
//! substepped scheme: it shrinks in proportion to the substep length h = dt / substeps.
//!
//! The run: both engines under the same joint PD + gravity-compensation law (evaluated on
//! each engine's own state, held over the 1 ms tick) tracking smooth sinusoids of 0.3 rad at
//! 0.5 Hz inside the velocity limits — the regime the controllers operate in. A free fall of
//! this arm is chaotic (the light wrist whips at 20–50 rad/s), so there open-loop trajectories
//! of any two integrators diverge exponentially and no tolerance would mean anything.
//!
//! Tolerance: RK4 at 1 ms is exact to ~1e-10 rad here, so the gap is rapier's error. Its
//! symplectic-Euler-like scheme (linearly implicit in the velocity terms) has global error
//! ≈ C·h; with h = 0.25 ms and this motion the measured gap is 9.5e-5 rad (4.7e-5 rad with 8
//! substeps: exactly first order). The bound 3e-4 rad keeps a 3× margin; the convergence
//! check (h halved ⇒ gap at least 1.7×
//! smaller) pins that the gap is discretisation error, and the default substep count is held to
//! the accuracy criterion that chose it (gap ≤ 1e-4 rad) — a model mismatch (a wrong inertia, a
//! lost torque, rapier's default 0.1 damping) would not shrink with h.

mod common;

use common::{load, NTU};
use nalgebra::DVector;
use singular_kinematics::{coriolis_and_gravity, forward_kinematics, DynamicsData, KinematicsData};
use singular_model::RobotModel;
use singular_sim::{ArmOptions, Environment, IdealEnv, IdealOptions, RapierEnv, RapierOptions};

const KP: [f64; 6] = [60.0, 60.0, 30.0, 30.0, 4.0, 4.0];
const KD: [f64; 6] = [4.0, 4.0, 2.0, 2.0, 0.1, 0.1];
const Q0: [f64; 6] = common::RAISED;

struct Pd {
    kin: KinematicsData,
    dy: DynamicsData,
    tau: Vec<f64>,
    zero: DVector<f64>,
}

impl Pd {
    fn new(model: &RobotModel) -> Self {
        Pd {
            kin: KinematicsData::new(model),
            dy: DynamicsData::new(model),
            tau: vec![0.0; 6],
            zero: DVector::zeros(6),
        }
    }

    fn torque(
        &mut self,
        model: &RobotModel,
        t: f64,
        q: &DVector<f64>,
        qd: &DVector<f64>,
    ) -> &[f64] {
        forward_kinematics(model, &mut self.kin, q);
        coriolis_and_gravity(model, &self.kin, &mut self.dy, &self.zero);
        let w = std::f64::consts::TAU * 0.5;
        for i in 0..6 {
            let phase = i as f64;
            let q_des = Q0[i] + 0.3 * (w * t + phase).sin() - 0.3 * phase.sin();
            let qd_des = 0.3 * w * (w * t + phase).cos();
            self.tau[i] = self.dy.gravity[i] + KP[i] * (q_des - q[i]) + KD[i] * (qd_des - qd[i]);
        }
        &self.tau
    }
}

/// (max gap between the engines, max |q − q0| of the reference, max |q̇|).
fn run(substeps: usize, seconds: f64) -> (f64, f64, f64) {
    let (src, model) = load(NTU);
    let dt = 1e-3;
    let options = RapierOptions {
        dt,
        substeps,
        arm: ArmOptions {
            joint_limits: false,
            ..Default::default()
        },
        ..Default::default()
    };
    let mut rapier = RapierEnv::new(&src.robot, &model, &options).unwrap();
    let mut ideal = IdealEnv::new(
        &model,
        &IdealOptions {
            dt,
            ..Default::default()
        },
    )
    .unwrap();
    let q0 = DVector::from_row_slice(&Q0);
    let (mut pa, mut pb) = (Pd::new(&model), Pd::new(&model));
    let (mut qa, mut va, mut qb, mut vb) = (
        DVector::zeros(6),
        DVector::zeros(6),
        DVector::zeros(6),
        DVector::zeros(6),
    );
    rapier.set_state(&q0, &DVector::zeros(6)).unwrap();
    ideal.set_state(&q0, &DVector::zeros(6)).unwrap();
    let (mut gap, mut sweep, mut vmax) = (0.0_f64, 0.0_f64, 0.0_f64);
    for k in 0..(seconds / dt).round() as usize {
        let t = k as f64 * dt;
        rapier.read_state(&mut qa, &mut va);
        ideal.read_state(&mut qb, &mut vb);
        let ta = pa.torque(&model, t, &qa, &va);
        let a = rapier.apply_torques(ta).unwrap();
        let tb = pb.torque(&model, t, &qb, &vb);
        ideal.apply_torques(tb).unwrap();
        assert_eq!(a.clamped, 0, "the law stays inside the effort limits");
        rapier.step().unwrap();
        ideal.step().unwrap();
        rapier.read_state(&mut qa, &mut va);
        ideal.read_state(&mut qb, &mut vb);
        gap = gap.max((&qa - &qb).amax());
        sweep = sweep.max((&qb - &q0).amax());
        vmax = vmax.max(vb.amax());
    }
    (gap, sweep, vmax)
}

#[test]
fn contact_free_trajectories_agree_and_converge() {
    let (g4, sweep, vmax) = run(4, 2.0);
    let (g8, _, _) = run(8, 2.0);
    let (g3, _, _) = run(3, 2.0);
    eprintln!(
        "max |q_rapier − q_ideal| over 2 s: {g3:.2e} rad (3 substeps), {g4:.2e} rad (4), {g8:.2e} rad (8); motion sweeps {sweep:.2} rad, max |q̇| {vmax:.2} rad/s"
    );
    // the accuracy criterion that fixes the default substep count: the smallest count with a
    // gap ≤ 1e-4 rad on this run (3 substeps: 1.3e-4)
    let default_substeps = RapierOptions::default().substeps;
    let (g_default, _, _) = run(default_substeps, 2.0);
    assert!(
        g_default <= 1e-4,
        "default ({default_substeps} substeps) gap {g_default} rad > 1e-4"
    );
    assert!(
        sweep > 0.4,
        "the arm moves enough for the comparison to mean something"
    );
    assert!(g4 <= 3e-4, "gap {g4} rad");
    assert!(g4 / g8 >= 1.7, "not first-order convergence: {g4} → {g8}");
}
