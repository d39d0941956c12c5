//! Pins the joint dry-friction model of the ideal engine against rapier's: the same open-loop
//! torque profile, with URDF `<dynamics friction damping>`, gives the same motion on both,
//! sticking and sliding alike.
//!
//! Runs: a pendulum hanging under gravity (friction 1 N·m, damping 0.2 N·m·s/rad) and a
//! two-link arm in the vertical plane (friction 0.8 and 0.4 N·m, damping 0.1, so the sticking
//! of one joint is coupled to the other through M), each driven by slow sinusoidal torques of
//! amplitude above the friction bound, for 4 s at dt = 1 ms (rapier: 4 substeps). The torque
//! alternates between phases where it cannot overcome friction plus gravity (the joint sticks)
//! and phases where it does (it slides), several times per run.
//!
//! Tolerance. Pendulum: rapier's substepped scheme is first order in h = 0.25 ms; the gap is
//! 4.35e-4 rad in max |Δq| (2.2e-4 at 8 substeps, 1.1e-4 at 16) and both engines stick on the
//! same steps; bound 2e-3 rad. Two links: 1.75e-3 rad, not shrinking with the substep (1.8e-3
//! at 8, 2.4e-3 at 16) nor with 4 PGS sweeps: rapier holds a joint stuck while the other one
//! sticks too only approximately (the shoulder creeps at about 1e-3 rad/s per N·m of held
//! torque in the first 0.1 s, where the ideal engine holds it still), so the shoulder sticks on
//! 138 steps in rapier and 244 in the ideal engine; bound 5e-3 rad and 8 % of the steps
//! disagreeing. The ideal engine without friction is 0.89 rad and more away from rapier on the
//! same runs (checked below), so the bounds separate a modelled friction from a missing one.

use nalgebra::DVector;
use singular_model::{ModelOptions, RobotModel, UrdfSource};
use singular_sim::{ArmOptions, Environment, IdealEnv, IdealOptions, RapierEnv, RapierOptions};

/// A URDF link with its centre of mass `com_z` below the joint, inertia `(i, i, i_z)`.
fn link(name: &str, mass: f64, com_z: f64, i: f64, i_z: f64) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="0 0 {com_z}"/><mass value="{mass}"/>
  <inertia ixx="{i}" iyy="{i}" izz="{i_z}" ixy="0" ixz="0" iyz="0"/></inertial></link>"#
    )
}

/// A revolute URDF joint about y, `drop` below its parent's origin, with `<dynamics>`.
fn joint(name: &str, parent: &str, child: &str, drop: f64, damping: f64, friction: f64) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/>
  <origin xyz="0 0 {drop}"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" effort="100" velocity="20"/>
  <dynamics damping="{damping}" friction="{friction}"/></joint>"#
    )
}

/// The pendulum: 1 kg, 0.3 m below its joint; friction 1 N·m, damping 0.2 N·m·s/rad.
fn pendulum() -> String {
    format!(
        r#"<robot name="pendulum"><link name="base"/>{}{}</robot>"#,
        link("bob", 1.0, -0.3, 0.01, 0.01),
        joint("j1", "base", "bob", 0.0, 0.2, 1.0)
    )
}

/// The two-link arm: friction 0.8 and 0.4 N·m, damping 0.1 N·m·s/rad.
fn two_link() -> String {
    format!(
        r#"<robot name="two_link"><link name="base"/>{}{}{}{}</robot>"#,
        link("upper", 1.5, -0.2, 0.02, 0.005),
        link("lower", 0.8, -0.15, 0.006, 0.002),
        joint("j1", "base", "upper", 0.0, 0.1, 0.8),
        joint("j2", "upper", "lower", -0.4, 0.1, 0.4)
    )
}

const DT: f64 = 1e-3;
const SECONDS: f64 = 4.0;
/// A joint is "stuck" on a step when its speed is below this (rad/s).
const STUCK: f64 = 1e-6;

fn load(text: &str) -> (UrdfSource, RobotModel) {
    let src = UrdfSource::from_str(text, "inline").unwrap();
    let model = src.compile(&ModelOptions::default()).unwrap();
    (src, model)
}

/// The torque profile: joint i gets `a_i sin(2π f_i t)`, slow enough to stick and slide.
fn torque(t: f64, amp: &[f64], out: &mut [f64]) {
    for (i, (o, a)) in out.iter_mut().zip(amp).enumerate() {
        let f = 0.35 + 0.2 * i as f64;
        *o = a * (std::f64::consts::TAU * f * t).sin();
    }
}

/// Runs `env` open loop; the joint trajectory (per step, q) and the stuck flags.
fn run(env: &mut dyn Environment, amp: &[f64]) -> (Vec<DVector<f64>>, Vec<Vec<bool>>) {
    let n = env.dof();
    let (mut q, mut qd) = (DVector::zeros(n), DVector::zeros(n));
    env.set_state(&q, &qd).unwrap();
    let mut tau = vec![0.0; n];
    let (mut traj, mut stuck) = (Vec::new(), Vec::new());
    let steps = (SECONDS / DT).round() as usize;
    for k in 0..steps {
        torque(k as f64 * DT, amp, &mut tau);
        env.apply_torques(&tau).unwrap();
        env.step().unwrap();
        env.read_state(&mut q, &mut qd);
        traj.push(q.clone());
        stuck.push(qd.iter().map(|v| v.abs() < STUCK).collect());
    }
    (traj, stuck)
}

fn rapier(src: &UrdfSource, model: &RobotModel) -> RapierEnv {
    let options = RapierOptions {
        dt: DT,
        arm: ArmOptions {
            joint_limits: false,
            ..Default::default()
        },
        ..Default::default()
    };
    RapierEnv::new(&src.robot, model, &options).unwrap()
}

fn max_gap(a: &[DVector<f64>], b: &[DVector<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).amax())
        .fold(0.0, f64::max)
}

/// Per joint, (steps stuck in a, in b, steps where they disagree).
fn stuck_counts(a: &[Vec<bool>], b: &[Vec<bool>]) -> Vec<(usize, usize, usize)> {
    (0..a[0].len())
        .map(|i| {
            let ca = a.iter().filter(|s| s[i]).count();
            let cb = b.iter().filter(|s| s[i]).count();
            let d = a.iter().zip(b).filter(|(x, y)| x[i] != y[i]).count();
            (ca, cb, d)
        })
        .collect()
}

/// Runs `text` on both engines under torque amplitudes `amp`; asserts the engines stay within
/// `tol` rad of each other and disagree on sticking on at most `stuck_tol` of the steps.
fn agree(name: &str, text: &str, amp: &[f64], tol: f64, stuck_tol: f64) {
    let (src, model) = load(text);
    let (q_r, s_r) = run(&mut rapier(&src, &model), amp);
    let (q_i, s_i) = run(
        &mut IdealEnv::new(&model, &IdealOptions::default()).unwrap(),
        amp,
    );
    // the same model with friction removed, on the ideal engine
    let frictionless = text.replace("friction=", "ignored=");
    let (_, model0) = load(&frictionless);
    let (q_0, _) = run(
        &mut IdealEnv::new(&model0, &IdealOptions::default()).unwrap(),
        amp,
    );
    let gap = max_gap(&q_r, &q_i);
    let gap0 = max_gap(&q_r, &q_0);
    let counts = stuck_counts(&s_r, &s_i);
    let steps = q_r.len();
    eprintln!("{name}: max |Δq| rapier vs ideal {gap:.2e} rad; vs ideal without friction {gap0:.2e} rad; stuck steps (rapier, ideal, disagreeing) {counts:?} of {steps}");
    assert!(gap <= tol, "{name}: engines {gap} rad apart");
    assert!(
        gap0 >= 0.1,
        "{name}: friction barely matters here ({gap0} rad), the run pins nothing"
    );
    for (i, (cr, ci, d)) in counts.into_iter().enumerate() {
        assert!(
            cr >= steps / 40 && cr <= steps * 9 / 10,
            "{name}: joint {i} stuck on {cr} of {steps} steps: not both sticking and sliding"
        );
        assert!(
            ci >= steps / 40,
            "{name}: joint {i} never sticks on the ideal engine"
        );
        assert!(
            d as f64 <= stuck_tol * steps as f64,
            "{name}: joint {i}: the engines disagree on sticking on {d} of {steps} steps"
        );
    }
}

#[test]
fn pendulum_sticks_and_slides_alike_on_both_engines() {
    // measured: 4.35e-4 rad (2.2e-4 at 8 substeps, 1.1e-4 at 16: first order in h), sticking
    // on the same 981 of 4000 steps
    agree("pendulum", &pendulum(), &[3.0], 2e-3, 0.01);
}

#[test]
fn two_link_arm_sticks_and_slides_alike_on_both_engines() {
    // measured: 1.75e-3 rad; the shoulder sticks on 138 steps in rapier, 244 on the ideal
    // engine (106 disagreeing, 2.7 %), the elbow on the same 1230
    agree("two links", &two_link(), &[3.5, 1.0], 5e-3, 0.08);
}
