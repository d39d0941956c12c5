//! Controller steps on the NTU arm (ideal variant), each including what the step needs:
//! FK, J, J̇q̇ (`update_kinematics`), the singularity analysis (two 6×6 SVDs + classification)
//! and the controller step (torque controllers also compute M, b, g and chol M). Plus the
//! pieces: kinematics alone, analysis alone, the DLS Cholesky core alone, and a DLS step
//! without the analysis (FK + J + Cholesky core).
//!
//! Targets: DLS step via Cholesky ≤ 300 ns; SVD-based velocity step ≤ 2 µs; full OSC
//! type-II step ≤ 3 µs.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DMatrix, DVector, Vector3};
use singular_analysis::{analyze, AnalysisParams, SingularityData, TaskSpace};
use singular_control::{
    goal::{Goal, Line, MinJerk, OrientationProfile},
    spec::ControllerSpec,
    stack::ControlStack,
    task::TaskMap,
    velocity::dls::{solve as dls_solve, DlsParams},
};
use singular_kinematics::{update_kinematics, KinematicsData};
use singular_model::{ModelOptions, RobotModel};

fn model() -> RobotModel {
    let p = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../robots/ntu_arm/ntu_arm_ideal.urdf");
    RobotModel::from_file(p, &ModelOptions::default()).unwrap()
}

fn bench(c: &mut Criterion) {
    let model = model();
    let params = AnalysisParams::for_model(&model);
    let q = DVector::from_vec(vec![0.3, 0.7, -0.4, -1.2, 0.5, 0.2]);
    let qd = DVector::from_vec(vec![0.1, -0.2, 0.3, 0.1, -0.1, 0.2]);
    let mut kin = KinematicsData::new(&model);
    update_kinematics(&model, &mut kin, &q, &qd);
    let p = kin.world_from_tip.translation.vector;
    let goal = Goal::Line(Line {
        from: p,
        to: p + Vector3::new(0.05, 0.0, 0.0),
        timing: MinJerk {
            start: 0.0,
            duration: 1.0,
        },
        orientation: OrientationProfile::Fixed(kin.world_from_tip.rotation.to_rotation_matrix()),
    });
    let mut data = SingularityData::new(&model, TaskSpace::full());

    let mut g = c.benchmark_group("ntu");
    g.measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(500))
        .sample_size(30);

    g.bench_function("kinematics (FK, J, Jdot qdot)", |b| {
        b.iter(|| update_kinematics(&model, &mut kin, black_box(&q), black_box(&qd)))
    });
    g.bench_function("analysis (2 SVD + classification)", |b| {
        b.iter(|| analyze(&model, black_box(&kin), &params, &mut data))
    });

    // DLS Cholesky core alone, and FK + J + core without the analysis
    let map = TaskMap::new(TaskSpace::full());
    let mut j = DMatrix::zeros(6, 6);
    map.jacobian(&kin.jacobian, Some(params.length()), &mut j);
    let xd = DVector::from_vec(vec![0.1, 0.0, -0.1, 0.0, 0.2, 0.0]);
    let mut out = DVector::zeros(6);
    let dp = DlsParams::default();
    g.bench_function("dls core (Cholesky of J̃J̃ᵀ + λ²I)", |b| {
        b.iter(|| dls_solve(black_box(&j), black_box(&xd), &dp, &mut out))
    });
    g.bench_function("dls step without analysis (FK + J + core)", |b| {
        b.iter(|| {
            singular_kinematics::forward_kinematics(&model, &mut kin, black_box(&q));
            singular_kinematics::tip_jacobian(&model, &mut kin);
            map.jacobian(&kin.jacobian, Some(params.length()), &mut j);
            dls_solve(&j, black_box(&xd), &dp, &mut out)
        })
    });

    let mut dy = singular_kinematics::DynamicsData::new(&model);
    g.bench_function("dynamics (M, b, g, chol M)", |b| {
        b.iter(|| {
            singular_kinematics::dynamics_terms(&model, &kin, &mut dy, black_box(&qd));
            singular_kinematics::cholesky_factor(&mut dy)
        })
    });
    g.bench_function("kinematics + analysis", |b| {
        b.iter(|| {
            update_kinematics(&model, &mut kin, black_box(&q), black_box(&qd));
            analyze(&model, &kin, &params, &mut data)
        })
    });
    let stack_of = |kind: &str| {
        let ctrl = ControllerSpec::default_for(kind)
            .unwrap()
            .build(&model)
            .unwrap();
        ControlStack::new(&model, ctrl, goal.clone(), 1e-3).unwrap()
    };
    if std::env::var("STEP_ONLY").is_ok() {
        for kind in ControllerSpec::KINDS {
            let mut stack = stack_of(kind);
            stack.tick(0.5, &q, &qd);
            g.bench_function(format!("{kind} step only"), |b| {
                b.iter(|| black_box(stack.step_controller(0.5).command[0]))
            });
        }
    }
    for kind in ControllerSpec::KINDS {
        let mut stack = stack_of(kind);
        let mut t = 0.0;
        g.bench_function(
            format!("{kind} full step (kinematics + analysis + step)"),
            |b| {
                b.iter(|| {
                    let sol = stack.tick(t, black_box(&q), black_box(&qd));
                    t += 1e-6;
                    black_box(sol.command[0])
                })
            },
        );
    }
    // type-II in its internal (collapsed + potential gradient) mode, at the shoulder singularity
    let qi = DVector::from_vec(vec![0.2, 0.0, 0.1, -std::f64::consts::FRAC_PI_2, 0.3, 0.1]);
    let mut stack = stack_of("osc_type2");
    let mut t = 0.0;
    g.bench_function("osc_type2 full step, internal mode", |b| {
        b.iter(|| {
            let sol = stack.tick(t, black_box(&qi), black_box(&qd));
            t += 1e-6;
            black_box(sol.command[0])
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
