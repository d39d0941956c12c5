//! The engine and closed-loop stages of `singular bench`: `svd_damped_step`, `rapier_step_free`,
//! `rapier_step_contact` and `closed_loop_tick`. `bench/peers.py` reads these names and sets
//! them next to the same protocols run by Pinocchio (C++) and MuJoCo (`mj_step`).

use std::hint::black_box;

use nalgebra::{DMatrix, DVector, Isometry3, Vector3, Vector6};
use singular_analysis::{svd_into, Svd};
use singular_control::{spec::ControllerSpec, stack::ControlStack};
use singular_kinematics::{forward_kinematics, tip_jacobian, KinematicsData};
use singular_model::{RobotModel, UrdfSource};
use singular_sim::{Environment, Obstacle, RapierEnv, RapierOptions};

use crate::quickbench::{time, QuickBench};
use crate::RunnerError;

/// Where the arm is released (free) or falls onto the table from (contact).
const Q_RELEASE: [f64; 6] = [0.3, -0.5, 0.4, -1.0, -0.7, 0.6];

fn invalid(field: &str, message: impl ToString) -> RunnerError {
    RunnerError::Invalid {
        field: field.into(),
        message: message.to_string(),
    }
}

/// Appends the engine stages to `out`. Arms of any joint count run them (the release and hold
/// poses repeat every six joints); a stage this arm cannot set up goes to `out.skipped`.
pub(crate) fn engine_stages(
    urdf: &UrdfSource,
    model: &RobotModel,
    budget_s: f64,
    out: &mut QuickBench,
) -> Result<(), RunnerError> {
    let n = model.dof();
    let q_release = DVector::from_iterator(n, (0..n).map(|i| Q_RELEASE[i % 6]));
    let zero = DVector::zeros(n);

    // FK + tip J + one SVD + q̇ = V diag(σ / (σ² + λ²)) Uᵀ e: the damped least-squares step
    // written out, as the C++ peer writes it with Eigen's JacobiSVD
    let mut kin = KinematicsData::new(model);
    let mut j = DMatrix::zeros(6, n);
    let mut svd = Svd::new(6, n);
    let e = Vector6::new(0.01, -0.02, 0.015, 0.1, -0.05, 0.02);
    let mut w = DVector::zeros(6.min(n));
    let mut qd = DVector::zeros(n);
    let lambda2 = 0.05 * 0.05;
    let mut qq = q_release.clone();
    let mut eps = 0.0;
    out.stages.push(time("svd_damped_step", budget_s, || {
        eps = if eps > 1e-6 { 0.0 } else { eps + 1e-9 };
        qq[0] = q_release[0] + eps;
        forward_kinematics(model, &mut kin, black_box(&qq));
        tip_jacobian(model, &mut kin);
        j.copy_from(&kin.jacobian);
        svd_into(&j, &mut svd);
        for (i, wi) in w.iter_mut().enumerate() {
            let s = svd.sigma[i];
            *wi = svd.u.column(i).dot(&e) * s / (s * s + lambda2);
        }
        qd.gemv(1.0, &svd.v.columns(0, w.len()), &w, 0.0);
        black_box(&qd);
    }));

    // the arm released at q_release with zero torque, restarted every 200 steps (as MuJoCo's
    // mj_step_free in bench/peers_cpp.cpp)
    let options = RapierOptions::default();
    let mut env = RapierEnv::new(&urdf.robot, model, &options)?;
    env.set_state(&q_release, &zero)?;
    env.apply_torques(zero.as_slice())?;
    let mut k = 0u64;
    out.push_fallible("rapier_step_free", budget_s, || {
        k += 1;
        if k.is_multiple_of(200) {
            env.set_state(&q_release, &zero)?;
        }
        black_box(env.step()).map(drop)
    });

    match resting_on_a_table(urdf, model, &options, &q_release)? {
        Ok(mut env) => out.push_fallible("rapier_step_contact", budget_s, || {
            black_box(env.step()).map(drop)
        }),
        Err(reason) => out.skip("rapier_step_contact", reason),
    }

    // one closed-loop tick as `run_one` runs it, recording off: read_state → ControlStack::tick
    // (kinematics → analysis → osc_type2) → apply → rapier step, holding
    // q = (0, 60°, 0, −90°, 0, 0) in the air
    let spec: ControllerSpec =
        toml::from_str("kind = \"osc_type2\"").map_err(|e| invalid("bench controller", e))?;
    let deg = std::f64::consts::PI / 180.0;
    let q_hold = DVector::from_iterator(
        n,
        (0..n).map(|i| [0.0, 60.0, 0.0, -90.0, 0.0, 0.0][i % 6] * deg),
    );
    let mut env = RapierEnv::new(&urdf.robot, model, &options)?;
    env.set_state(&q_hold, &zero)?;
    let (mut q, mut qd) = (DVector::zeros(n), DVector::zeros(n));
    let goal_spec: singular_control::goal::GoalSpec =
        toml::from_str("kind = \"hold\"").map_err(|e| invalid("bench goal", e))?;
    let mut stack = match ControlStack::from_specs(model, &spec, &goal_spec, &q_hold, 1e-3) {
        Ok(stack) => stack,
        Err(e) => {
            out.skip("closed_loop_tick", format!("osc_type2 does not build: {e}"));
            return Ok(());
        }
    };
    let mut t = 0.0;
    out.push_fallible("closed_loop_tick", budget_s, || {
        env.read_state(&mut q, &mut qd);
        env.apply(singular_sim::solution_command(stack.tick(t, &q, &qd)))?;
        t += 1e-3;
        black_box(env.step()).map(drop)
    });
    Ok(())
}

/// The arm released at `q_release` with zero torque, resting on a table: the 2 × 2 × 0.1 m
/// table centred 0.35 m under the root (as `mj_step_contact`; the NTU arm rests on it), or, for
/// an arm not touching it after 1.5 s, a second one put under its lowest moving collider. The
/// inner `Err` is why this arm has no such state (never touching, or the fall going
/// non-finite); the outer one an arm rapier cannot build.
fn resting_on_a_table(
    urdf: &UrdfSource,
    model: &RobotModel,
    options: &RapierOptions,
    q_release: &DVector<f64>,
) -> Result<Result<RapierEnv, String>, RunnerError> {
    let zero = DVector::zeros(model.dof());
    let table = |z_top: f64| {
        Obstacle::cuboid(
            Vector3::new(1.0, 1.0, 0.05),
            Isometry3::translation(0.0, 0.0, z_top - 0.05),
        )
    };
    let mut env = RapierEnv::new(&urdf.robot, model, options)?;
    env.add_obstacle(&table(-0.3))?;
    env.set_state(q_release, &zero)?;
    env.apply_torques(zero.as_slice())?;
    let settle = |env: &mut RapierEnv| -> Result<(), String> {
        for _ in 0..1500 {
            env.step()
                .map_err(|e| format!("the arm's zero-torque fall onto the table failed: {e}"))?;
        }
        Ok(())
    };
    if let Err(reason) = settle(&mut env) {
        return Ok(Err(reason));
    }
    if env.contacts().is_empty() {
        // Not touching that table now: an arm that cannot reach 0.3 m under its root, or one
        // that ends up just above it (the Panda). The second table goes under the lowest
        // moving collider, 2 mm into it, and the arm settles onto that one.
        if let Some(z_low) = lowest_moving_collider(&env) {
            env.add_obstacle(&table(z_low + 0.002))?;
            if let Err(reason) = settle(&mut env) {
                return Ok(Err(reason));
            }
        }
    }
    if env.contacts().is_empty() {
        return Ok(Err(
            "released at the bench pose with zero torque, the arm was touching \
                       neither the table 0.3 m under its root nor one put under its lowest \
                       link, 3 s later"
                .to_owned(),
        ));
    }
    Ok(Ok(env))
}

/// The lowest point (world z) of the colliders on the arm's moving bodies, `None` for an arm
/// whose colliders are all on its fixed root.
fn lowest_moving_collider(env: &RapierEnv) -> Option<f64> {
    let arm = env.arm();
    let world = env.world();
    arm.colliders()
        .iter()
        .filter_map(|(h, _)| world.colliders.get(*h))
        .filter(|c| c.parent() != Some(arm.root_body()))
        .map(|c| singular_sim::convert::wide(c.compute_aabb().mins.z))
        .filter(|z| z.is_finite())
        .reduce(f64::min)
}
