//! Benchmarks of the analysis stage on the NTU-like arm (theory §12 case 2 q for the fixed
//! point): `analyze` cold (a pure function of J), `analyze` in continuation mode along a
//! 1 kHz trajectory (the control loop), both with FK and J included, and the SVD kernels
//! against nalgebra's.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DMatrix, DVector};
use singular_analysis::{
    analyze, svd_into, svd_pair_into, AnalysisParams, SingularityData, Svd, TaskSpace,
};
use singular_kinematics::{forward_kinematics, tip_jacobian, KinematicsData};
use singular_model::{ModelOptions, RobotModel};

fn ntu() -> RobotModel {
    let p =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/ntu_arm/ntu_arm.urdf");
    RobotModel::from_file(&p, &ModelOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

/// 1000 configurations of a smooth 1 kHz trajectory through the generic q (|q̇| ≈ 1–6 rad/s).
fn trajectory(q: &DVector<f64>) -> Vec<DVector<f64>> {
    let qd = DVector::from_vec(vec![0.8, -0.5, 0.9, 0.6, -1.0, 0.7]);
    (0..1000)
        .map(|k| q + &qd * (k as f64 * 1e-3 * 2.0 * std::f64::consts::PI).sin())
        .collect()
}

fn bench(c: &mut Criterion) {
    let model = ntu();
    let params = AnalysisParams::for_model(&model);
    let q = DVector::from_vec(vec![0.3, 0.7, -0.4, -1.2, 0.5, 0.2]);
    let mut kin = KinematicsData::new(&model);
    forward_kinematics(&model, &mut kin, &q);
    tip_jacobian(&model, &mut kin);
    let mut data = SingularityData::new(&model, TaskSpace::full());

    // cold: every call starts its sweeps from V = I
    data.warm_start = false;
    c.bench_function("analyze cold (ntu_arm, generic q)", |b| {
        b.iter(|| {
            analyze(&model, black_box(&kin), &params, &mut data);
            black_box(data.report.sigma_min)
        })
    });
    c.bench_function("fk + jacobian + analyze cold (ntu_arm, generic q)", |b| {
        b.iter(|| {
            forward_kinematics(&model, &mut kin, black_box(&q));
            tip_jacobian(&model, &mut kin);
            analyze(&model, &kin, &params, &mut data);
            black_box(data.report.sigma_min)
        })
    });

    // continuation mode along a trajectory (Jacobians precomputed; one step per iteration)
    let path = trajectory(&q);
    let kins: Vec<KinematicsData> = path
        .iter()
        .map(|qk| {
            let mut k = KinematicsData::new(&model);
            forward_kinematics(&model, &mut k, qk);
            tip_jacobian(&model, &mut k);
            k
        })
        .collect();
    data.warm_start = true;
    let mut step = 0usize;
    c.bench_function("analyze warm (ntu_arm, 1 kHz trajectory)", |b| {
        b.iter(|| {
            step = (step + 1) % kins.len();
            analyze(&model, black_box(&kins[step]), &params, &mut data);
            black_box(data.report.sigma_min)
        })
    });
    c.bench_function(
        "fk + jacobian + analyze warm (ntu_arm, 1 kHz trajectory)",
        |b| {
            b.iter(|| {
                step = (step + 1) % path.len();
                forward_kinematics(&model, &mut kin, black_box(&path[step]));
                tip_jacobian(&model, &mut kin);
                analyze(&model, &kin, &params, &mut data);
                black_box(data.report.sigma_min)
            })
        },
    );

    forward_kinematics(&model, &mut kin, &q);
    tip_jacobian(&model, &mut kin);
    let j = DMatrix::from_iterator(6, 6, kin.jacobian.iter().copied());
    let mut js = j.clone();
    for r in 0..3 {
        for col in 0..6 {
            js[(r, col)] /= model.reach();
        }
    }
    let (mut s1, mut s2) = (Svd::new(6, 6), Svd::new(6, 6));
    c.bench_function("svd_into 6x6 (ntu_arm J)", |b| {
        b.iter(|| {
            svd_into(black_box(&j), &mut s1);
            black_box(s1.sigma[5])
        })
    });
    c.bench_function("svd_pair_into 6x6 (J and scaled J)", |b| {
        b.iter(|| {
            svd_pair_into(black_box(&j), black_box(&js), &mut s1, &mut s2);
            black_box(s2.sigma[5])
        })
    });
    c.bench_function("nalgebra SVD 6x6 with U, V (reference)", |b| {
        b.iter(|| black_box(black_box(&j).clone().svd(true, true).singular_values[5]))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
