//! Pins the closed-form Jacobian derivatives (∂J/∂q_k and dJ[w]) against central finite
//! differences of the kinematics, and the analytic gradient of the alignment potential V
//! against finite differences of V evaluated through fresh analyses.

mod common;

use common::*;
use nalgebra::{DVector, Matrix6xX, Vector6};
use singular_analysis::{analyze, AnalysisParams, SingularityData, TaskSpace};
use singular_control::{
    potential::{alignment_potential, PotentialWorkspace},
    task::TaskMap,
};
use singular_kinematics::{forward_kinematics, tip_jacobian, KinematicsData};
use singular_kinematics::{jacobian_directional, jacobian_partial};

fn jac(model: &singular_model::RobotModel, q: &DVector<f64>) -> (Matrix6xX<f64>, KinematicsData) {
    let mut kin = KinematicsData::new(model);
    forward_kinematics(model, &mut kin, q);
    tip_jacobian(model, &mut kin);
    (kin.jacobian.clone(), kin)
}

#[test]
fn partials_and_directional_derivative_match_finite_differences() {
    let models = [
        ntu(),
        load("puma560/puma560.urdf"),
        singular_model::sample::planar(&[1.0, 0.7, 0.4]),
    ];
    let chain = singular_model::RobotModel::from_urdf_str(
        &singular_model::sample::serial_chain_urdf(5, true),
        "chain",
        &Default::default(),
    )
    .unwrap();
    for model in models.iter().chain(std::iter::once(&chain)) {
        let n = model.dof();
        let rot: Vec<bool> = model
            .joints()
            .iter()
            .map(|j| j.kind.is_rotational())
            .collect();
        let q = DVector::from_iterator(
            n,
            (0..n).map(|i| 0.3 + 0.17 * i as f64 - 0.05 * (i * i) as f64),
        );
        let (j0, kin) = jac(model, &q);
        let h = 1e-6;
        let mut out = Matrix6xX::zeros(n);
        for k in 0..n {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[k] += h;
            qm[k] -= h;
            let fd = (jac(model, &qp).0 - jac(model, &qm).0) / (2.0 * h);
            jacobian_partial(&j0, &kin.axis_world, &rot, k, &mut out);
            assert!(
                (&out - &fd).amax() < 1e-7,
                "{}: ∂J/∂q{k} off by {}",
                model.name(),
                (&out - &fd).amax()
            );
        }
        let w = DVector::from_iterator(n, (0..n).map(|i| 0.5 - 0.2 * i as f64));
        let fd = (jac(model, &(&q + &w * h)).0 - jac(model, &(&q - &w * h)).0) / (2.0 * h);
        jacobian_directional(&j0, &kin.axis_world, &rot, &w, &mut out);
        assert!((&out - &fd).amax() < 1e-7, "{}: dJ[w]", model.name());
    }
}

fn potential_at(
    model: &singular_model::RobotModel,
    q: &DVector<f64>,
    d: &Vector6<f64>,
    eps: f64,
    ws: &mut PotentialWorkspace,
) -> f64 {
    let params = AnalysisParams::for_model(model);
    let mut kin = KinematicsData::new(model);
    forward_kinematics(model, &mut kin, q);
    tip_jacobian(model, &mut kin);
    let mut data = SingularityData::new(model, TaskSpace::full());
    analyze(model, &kin, &params, &mut data);
    let mut s = [false; 6];
    for i in 0..6 {
        s[i] = data.report.scaled.sigma[i] < eps;
    }
    let rot: Vec<bool> = model
        .joints()
        .iter()
        .map(|j| j.kind.is_rotational())
        .collect();
    alignment_potential(
        &kin.jacobian,
        &kin.axis_world,
        &rot,
        &TaskMap::new(TaskSpace::full()),
        params.length(),
        &data.report.scaled,
        &s,
        d,
        ws,
    )
}

#[test]
fn alignment_potential_gradient_matches_finite_differences() {
    let model = ntu_ideal();
    let d = Vector6::new(0.2, 0.9, -0.1, 0.1, 0.0, 0.35).normalize();
    // near the shoulder singularity, one removed direction (σ̃_6 < 0.035)
    let q = qdeg(&[20.0, 2.0, -15.0, -80.0, 10.0, 5.0]);
    let mut ws = PotentialWorkspace::new(6);
    let v = potential_at(&model, &q, &d, 0.035, &mut ws);
    let grad = ws.gradient.clone();
    let h = 1e-6;
    for k in 0..6 {
        let mut qp = q.clone();
        let mut qm = q.clone();
        qp[k] += h;
        qm[k] -= h;
        let fd = (potential_at(&model, &qp, &d, 0.035, &mut ws)
            - potential_at(&model, &qm, &d, 0.035, &mut ws))
            / (2.0 * h);
        assert!(
            (grad[k] - fd).abs() < 1e-6 * (1.0 + fd.abs()),
            "∂V/∂q{k}: analytic {} fd {fd}",
            grad[k]
        );
    }
    assert!(v > 0.0 && v <= 0.5);
    // V is 0.4455 at exact alignment on the q1 = q3 = 0 branch in the raw metric (theory
    // §4.3); in the scaled metric used here it is ½(ũ_s·ŷ)² with ũ_s ∝ W⁻¹u_s
    let q = qdeg(&[0.0, 0.0, 0.0, -90.0, 0.0, 0.0]);
    let y = Vector6::new(0.0, 0.0, -1.0, 0.0, 0.0, 0.0); // world −z = frame-0 y
    let v = potential_at(&model, &q, &y, 0.035, &mut ws);
    let rho = 0.35 / 0.55; // ρ/L
    let expect = 0.5 / (1.0 + rho * rho);
    assert!((v - expect).abs() < 1e-9, "V = {v}, expected {expect}");
}
