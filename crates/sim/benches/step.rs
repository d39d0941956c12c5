//! Criterion benchmarks of one environment step on the NTU arm at dt = 1 ms: rapier with and
//! without a resting contact (gravity-compensated hover), at several substep counts, and the
//! ideal RK4 engine.

mod common;

use std::hint::black_box;

use common::{ntu, rest_on_table, Q0};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::DVector;
use singular_kinematics::{coriolis_and_gravity, forward_kinematics, DynamicsData, KinematicsData};
use singular_model::RobotModel;
use singular_sim::{Environment, IdealEnv, IdealOptions, RapierEnv, RapierOptions};

/// A gravity-compensated arm holding `Q0` (every tick: g(q) from the model, applied as torques).
fn hover_step(
    env: &mut dyn Environment,
    model: &RobotModel,
    kin: &mut KinematicsData,
    dy: &mut DynamicsData,
    q: &mut DVector<f64>,
    qd: &mut DVector<f64>,
) {
    env.read_state(q, qd);
    forward_kinematics(model, kin, q);
    coriolis_and_gravity(model, kin, dy, qd);
    env.apply_torques(dy.gravity.as_slice()).expect("torques");
    black_box(env.step().expect("step"));
}

fn rapier(c: &mut Criterion) {
    let (src, model) = ntu();
    let mut g = c.benchmark_group("rapier_step");
    for substeps in [1usize, 2, 4, 8] {
        for contact in [false, true] {
            let options = RapierOptions {
                substeps,
                ..Default::default()
            };
            let mut env = RapierEnv::new(&src.robot, &model, &options).expect("env");
            let q0 = DVector::from_row_slice(&Q0);
            env.set_state(&q0, &DVector::zeros(6)).expect("state");
            if contact {
                // a table just under the arm: it falls onto it and rests (no compensation)
                rest_on_table(&mut env);
            }
            let mut kin = KinematicsData::new(&model);
            let mut dy = DynamicsData::new(&model);
            let (mut q, mut qd) = (DVector::zeros(6), DVector::zeros(6));
            if contact {
                g.bench_with_input(
                    BenchmarkId::new("resting_contact", substeps),
                    &substeps,
                    |b, _| b.iter(|| black_box(env.step().expect("step"))),
                );
            } else {
                g.bench_with_input(
                    BenchmarkId::new("hover_grav_comp", substeps),
                    &substeps,
                    |b, _| {
                        b.iter(|| hover_step(&mut env, &model, &mut kin, &mut dy, &mut q, &mut qd))
                    },
                );
                // the step alone, g(q0) held: restart from q0 every 200 steps (untimed) so the
                // arm stays at the hover instead of drifting off the unstable equilibrium
                g.bench_with_input(
                    BenchmarkId::new("step_only_no_contact", substeps),
                    &substeps,
                    |b, _| {
                        b.iter_custom(|iters| {
                            let mut total = std::time::Duration::ZERO;
                            let mut done = 0;
                            while done < iters {
                                env.set_state(&q0, &DVector::zeros(6)).expect("state");
                                hover_step(&mut env, &model, &mut kin, &mut dy, &mut q, &mut qd);
                                let chunk = (iters - done).min(200);
                                let start = std::time::Instant::now();
                                for _ in 0..chunk {
                                    black_box(env.step().expect("step"));
                                }
                                total += start.elapsed();
                                done += chunk;
                            }
                            total
                        })
                    },
                );
            }
        }
    }
    // the FTZ/DAZ effect on the balanced hover (4 substeps)
    let options = RapierOptions {
        flush_denormals: false,
        ..Default::default()
    };
    let mut env = RapierEnv::new(&src.robot, &model, &options).expect("env");
    env.set_state(&DVector::from_row_slice(&Q0), &DVector::zeros(6))
        .expect("state");
    let mut kin = KinematicsData::new(&model);
    let mut dy = DynamicsData::new(&model);
    let (mut q, mut qd) = (DVector::zeros(6), DVector::zeros(6));
    g.bench_function("hover_grav_comp_without_ftz/4", |b| {
        b.iter(|| hover_step(&mut env, &model, &mut kin, &mut dy, &mut q, &mut qd))
    });
    g.finish();
}

fn ideal(c: &mut Criterion) {
    let (_src, model) = ntu();
    let mut env = IdealEnv::new(&model, &IdealOptions::default()).expect("env");
    env.set_state(&DVector::from_row_slice(&Q0), &DVector::zeros(6))
        .expect("state");
    let mut kin = KinematicsData::new(&model);
    let mut dy = DynamicsData::new(&model);
    let (mut q, mut qd) = (DVector::zeros(6), DVector::zeros(6));
    c.bench_function("ideal_step/hover_grav_comp", |b| {
        b.iter(|| hover_step(&mut env, &model, &mut kin, &mut dy, &mut q, &mut qd))
    });
    // the RK4 step alone (4 forward-dynamics evaluations), torque held
    c.bench_function("ideal_step/rk4_step_only", |b| {
        b.iter_custom(|iters| {
            let mut total = std::time::Duration::ZERO;
            let mut done = 0;
            while done < iters {
                env.set_state(&DVector::from_row_slice(&Q0), &DVector::zeros(6))
                    .expect("state");
                hover_step(&mut env, &model, &mut kin, &mut dy, &mut q, &mut qd);
                let chunk = (iters - done).min(200);
                let start = std::time::Instant::now();
                for _ in 0..chunk {
                    black_box(env.step().expect("step"));
                }
                total += start.elapsed();
                done += chunk;
            }
            total
        })
    });
}

criterion_group!(benches, rapier, ideal);
criterion_main!(benches);
