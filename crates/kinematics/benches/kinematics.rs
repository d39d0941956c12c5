//! Criterion benchmarks of every kinematic and dynamic stage on the NTU arm, and their scaling
//! with the number of degrees of freedom (generated chains of 6, 7, 12, 24 joints).

use std::hint::black_box;
use std::path::Path;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use nalgebra::DVector;
use singular_kinematics::*;
use singular_model::{sample, ModelOptions, RobotModel};

fn ntu() -> RobotModel {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/ntu_arm/ntu_arm.urdf");
    RobotModel::from_file(p, &ModelOptions::default()).expect("ntu arm")
}

fn stages(c: &mut Criterion, group: &str, model: &RobotModel) {
    let n = model.dof();
    let q = DVector::from_iterator(n, (0..n).map(|i| 0.3 + 0.1 * i as f64));
    let qd = DVector::from_iterator(n, (0..n).map(|i| 0.5 - 0.07 * i as f64));
    let qdd = DVector::from_iterator(n, (0..n).map(|i| 0.2 * i as f64 - 0.4));
    let mut kin = KinematicsData::new(model);
    let mut dy = DynamicsData::new(model);
    let mut g = c.benchmark_group(group);
    g.bench_function("fk_jacobian", |b| {
        b.iter(|| {
            forward_kinematics(model, &mut kin, black_box(&q));
            tip_jacobian(model, &mut kin);
        })
    });
    forward_kinematics(model, &mut kin, &q);
    g.bench_function("bias_acceleration", |b| {
        b.iter(|| bias_acceleration(model, &mut kin, black_box(&qd)))
    });
    g.bench_function("mass_matrix", |b| {
        b.iter(|| mass_matrix(model, &kin, &mut dy))
    });
    g.bench_function("rnea", |b| {
        b.iter(|| rnea(model, &kin, &mut dy, black_box(&qd), black_box(&qdd), true))
    });
    g.bench_function("forward_dynamics", |b| {
        b.iter(|| forward_dynamics(model, &kin, &mut dy, black_box(&qd), black_box(&qdd)))
    });
    g.finish();
}

fn ntu_arm(c: &mut Criterion) {
    stages(c, "ntu_arm", &ntu());
}

fn scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("scaling");
    for n in [6usize, 7, 12, 24] {
        let model = sample::serial_chain(n);
        let q = DVector::from_iterator(n, (0..n).map(|i| 0.3 + 0.05 * i as f64));
        let qd = DVector::from_element(n, 0.4);
        let mut kin = KinematicsData::new(&model);
        let mut dy = DynamicsData::new(&model);
        g.bench_with_input(BenchmarkId::new("fk_jacobian", n), &n, |b, _| {
            b.iter(|| {
                forward_kinematics(&model, &mut kin, black_box(&q));
                tip_jacobian(&model, &mut kin);
            })
        });
        forward_kinematics(&model, &mut kin, &q);
        g.bench_with_input(BenchmarkId::new("mass_matrix", n), &n, |b, _| {
            b.iter(|| mass_matrix(&model, &kin, &mut dy))
        });
        g.bench_with_input(BenchmarkId::new("rnea", n), &n, |b, _| {
            b.iter(|| rnea(&model, &kin, &mut dy, black_box(&qd), black_box(&qd), true))
        });
    }
    g.finish();
}

criterion_group!(benches, ntu_arm, scaling);
criterion_main!(benches);
