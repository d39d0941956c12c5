//! Pins: building joint-limit rows only for joints within reach of a limit
//! (`RapierOptions::skip_idle_limit_rows`, the default) gives the same trajectory as rapier's
//! own row per limited joint and substep, bit for bit, both away from the limits and when a
//! joint is driven into its limit by a torque or by a velocity motor (the row is switched on in
//! time, and the joint stops at the limit in both).

mod common;

use common::{load, NTU};
use nalgebra::DVector;
use singular_kinematics::{coriolis_and_gravity, forward_kinematics, DynamicsData, KinematicsData};
use singular_sim::{Environment, RapierEnv, RapierOptions};

const Q0: [f64; 6] = common::RAISED;
/// Joint 4 of the NTU arm: limits [−2.618, 0] rad.
const J4: usize = 3;

#[derive(Clone, Copy)]
enum Drive {
    /// Gravity compensation plus a PD toward Q0 + 0.3 sin(2π·0.5 t): stays inside the limits.
    Track,
    /// Gravity compensation plus +3 N·m on joint 4, pushing it into its upper limit (0 rad).
    TorqueIntoLimit,
    /// Velocity motor: +2 rad/s on joint 4, 0 elsewhere.
    VelocityIntoLimit,
}

/// (q(t) for every step, max q₄ reached).
fn run(skip_idle: bool, drive: Drive, seconds: f64) -> (Vec<DVector<f64>>, f64) {
    let (src, model) = load(NTU);
    let options = RapierOptions {
        skip_idle_limit_rows: skip_idle,
        ..Default::default()
    };
    let mut env = RapierEnv::new(&src.robot, &model, &options).unwrap();
    env.set_state(&DVector::from_row_slice(&Q0), &DVector::zeros(6))
        .unwrap();
    let mut kin = KinematicsData::new(&model);
    let mut dy = DynamicsData::new(&model);
    let (mut q, mut qd) = (DVector::zeros(6), DVector::zeros(6));
    let zero = DVector::zeros(6);
    let mut out = Vec::new();
    let mut q4_max = f64::NEG_INFINITY;
    for k in 0..(seconds / env.dt()).round() as usize {
        let t = k as f64 * env.dt();
        env.read_state(&mut q, &mut qd);
        forward_kinematics(&model, &mut kin, &q);
        coriolis_and_gravity(&model, &kin, &mut dy, &zero);
        let mut tau: Vec<f64> = dy.gravity.iter().copied().collect();
        match drive {
            Drive::Track => {
                let w = std::f64::consts::TAU * 0.5;
                for i in 0..6 {
                    let q_des = Q0[i] + 0.3 * (w * t + i as f64).sin();
                    tau[i] += 20.0 * (q_des - q[i]) - 2.0 * qd[i];
                }
                env.apply_torques(&tau).unwrap();
            }
            Drive::TorqueIntoLimit => {
                tau[J4] += 3.0;
                env.apply_torques(&tau).unwrap();
            }
            Drive::VelocityIntoLimit => {
                let mut v = [0.0; 6];
                v[J4] = 2.0;
                env.apply_velocities(&v).unwrap();
            }
        }
        env.step().unwrap();
        env.read_state(&mut q, &mut qd);
        q4_max = q4_max.max(q[J4]);
        out.push(q.clone());
    }
    (out, q4_max)
}

fn max_gap(a: &[DVector<f64>], b: &[DVector<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).amax())
        .fold(0.0, f64::max)
}

#[test]
fn skipping_idle_limit_rows_changes_nothing_inside_the_limits() {
    let (a, q4a) = run(true, Drive::Track, 1.0);
    let (b, _) = run(false, Drive::Track, 1.0);
    let gap = max_gap(&a, &b);
    eprintln!("tracking inside the limits: max |Δq| {gap:e} rad, max q4 {q4a:.3}");
    assert!(q4a < -0.1, "the run stays away from joint 4's upper limit");
    assert_eq!(gap, 0.0, "trajectories differ by {gap} rad");
}

#[test]
fn a_joint_driven_into_its_limit_stops_there_with_and_without_skipping() {
    for drive in [Drive::TorqueIntoLimit, Drive::VelocityIntoLimit] {
        let (a, q4a) = run(true, drive, 1.0);
        let (b, q4b) = run(false, drive, 1.0);
        let gap = max_gap(&a, &b);
        let end = a.last().unwrap()[J4];
        eprintln!(
            "driven into the limit: max |Δq| {gap:e} rad, max q4 {q4a:.4} / {q4b:.4}, final {end:.4}"
        );
        assert!(end > -0.02, "joint 4 reached its upper limit (final {end})");
        assert!(q4a < 0.02, "and stopped there (max {q4a})");
        assert_eq!(gap, 0.0, "trajectories differ by {gap} rad");
    }
}
