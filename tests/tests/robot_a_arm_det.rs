//! Pins the A-arm stand-in (`robots/a_arm/a_arm.urdf`): its det J factors as in Tsumaki,
//! Kotera, Nenchev and Uchiyama (1997), `det J = a2 a3 · φ · s3 · s5` with the shoulder factor
//! `φ = a1 + a2 c2 + a3 c23 − d5 s234`, at random q (to 1e-9 relative), and each factor's zero
//! set is singular (σ_min of J below 1e-9) while the arm is regular off them.

use nalgebra::{DMatrix, DVector};
use singular_kinematics::{forward_kinematics, tip_jacobian, KinematicsData};
use singular_model::{ModelOptions, RobotModel};

const A1: f64 = 0.10;
const A2: f64 = 0.40;
const A3: f64 = 0.35;
const D5: f64 = 0.10;

fn model() -> RobotModel {
    let p = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots/a_arm/a_arm.urdf");
    RobotModel::from_file(&p, &ModelOptions::default()).expect("a_arm.urdf")
}

fn jacobian(model: &RobotModel, kin: &mut KinematicsData, q: &[f64]) -> DMatrix<f64> {
    forward_kinematics(model, kin, &DVector::from_column_slice(q));
    tip_jacobian(model, kin);
    DMatrix::from_fn(6, 6, |r, c| kin.jacobian[(r, c)])
}

fn phi(q: &[f64]) -> f64 {
    A1 + A2 * q[1].cos() + A3 * (q[1] + q[2]).cos() - D5 * (q[1] + q[2] + q[3]).sin()
}

/// xorshift in [-π, π).
fn draws(seed: u64, count: usize) -> Vec<[f64; 6]> {
    let mut s = seed | 1;
    let mut u = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 * std::f64::consts::PI - std::f64::consts::PI
    };
    (0..count).map(|_| [u(), u(), u(), u(), u(), u()]).collect()
}

#[test]
fn det_j_factors_as_phi_s3_s5() {
    let model = model();
    let mut kin = KinematicsData::new(&model);
    let mut worst: f64 = 0.0;
    for q in draws(7, 500) {
        let det = jacobian(&model, &mut kin, &q).determinant();
        let expected = A2 * A3 * phi(&q) * q[2].sin() * q[4].sin();
        let err = (det - expected).abs() / (1e-3 + expected.abs());
        worst = worst.max(err);
    }
    println!("worst relative error of det J against a2 a3 φ s3 s5: {worst:.2e}");
    assert!(
        worst < 1e-9,
        "det J does not factor as a2 a3 φ s3 s5: {worst:e}"
    );
}

#[test]
fn each_factor_zero_set_is_singular() {
    let model = model();
    let mut kin = KinematicsData::new(&model);
    for q0 in draws(11, 50) {
        // wrist s5 = 0 and elbow s3 = 0
        for (i, v) in [(4usize, 0.0), (2usize, 0.0)] {
            let mut q = q0;
            q[i] = v;
            let s = jacobian(&model, &mut kin, &q).singular_values().min();
            assert!(s < 1e-9, "q{} = {v}: σ_min {s:e}", i + 1);
        }
        // shoulder φ = 0: Newton on q2
        let mut q = q0;
        for _ in 0..50 {
            let h = 1e-7;
            let mut qp = q;
            qp[1] += h;
            let d = (phi(&qp) - phi(&q)) / h;
            q[1] -= phi(&q) / d;
        }
        if phi(&q).abs() < 1e-12 {
            let s = jacobian(&model, &mut kin, &q).singular_values().min();
            assert!(s < 1e-9, "φ = 0 at {q:?}: σ_min {s:e}");
        }
        // off every zero set the arm is regular
        let f = phi(&q0) * q0[2].sin() * q0[4].sin();
        if f.abs() > 1e-3 {
            let s = jacobian(&model, &mut kin, &q0).singular_values().min();
            assert!(s > 1e-6, "regular q {q0:?}: σ_min {s:e}");
        }
    }
}
