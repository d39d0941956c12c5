//! Pins the Type-1 / Type-2 tests (theory §4.3, §11): the planar 3R at θ2 = π (Type-1, null
//! vector (−1, 0, 1)/√2) and θ2 = 0 (Type-2, (1, −2, 1)/√6), the §4.3 table numbers of the
//! NTU arms (Lemma value, σ growth and u_s rotation after the 0.05 rad null step), and the
//! analytic ∂J/∂q_k used by the Lemma against central differences.

mod common;
use common::*;
use nalgebra::Matrix6xX;
use singular_analysis::*;
use singular_kinematics::{forward_kinematics, jacobian_derivative, tip_jacobian, KinematicsData};

#[test]
fn planar_3r_type1_and_type2() {
    let model = planar_3r();
    let params = AnalysisParams::for_model(&model);
    let pi = std::f64::consts::PI;
    let c = controllability(&model, &dv(&[0.3, pi, 0.5]), TaskSpace::planar(), &params);
    assert_eq!(c.kind, ControllabilityType::Type1);
    assert_eq!(c.corank, 1);
    assert!(same_direction(&c.null_vector, &dv(&[-1.0, 0.0, 1.0])) > 1.0 - 1e-12);
    assert!(c.lemma_value.expect("square").abs() < 1e-12);
    assert!(
        c.growth_order.is_infinite(),
        "stays singular along the null line"
    );
    assert!(c.rotation_angle > 1e-3, "the singular direction rotates");
    assert!(c.tests_agree);

    let c = controllability(&model, &dv(&[0.3, 0.0, 0.5]), TaskSpace::planar(), &params);
    assert_eq!(c.kind, ControllabilityType::Type2);
    assert!(same_direction(&c.null_vector, &dv(&[1.0, -2.0, 1.0])) > 1.0 - 1e-12);
    // det J̃ = s2, so ∇Φ = (0, c2, 0) and g = c2·(−2)/√6
    assert_close(
        c.lemma_value.expect("square").abs(),
        2.0 / 6f64.sqrt(),
        1e-9,
        "Lemma value",
    );
    assert!(
        (c.growth_order - 1.0).abs() < 0.1,
        "order {}",
        c.growth_order
    );
    // not singular: no verdict
    let c = controllability(&model, &dv(&[0.3, 1.0, 0.5]), TaskSpace::planar(), &params);
    assert_eq!(c.kind, ControllabilityType::NotSingular);
}

#[test]
fn math_spec_table_numbers() {
    // shoulder s2 = 0: v_6 = (1, 0, −1, 0, 0, 0)/√2, g ≈ 0, σ stays 0, u_s rotates 1.88°
    let model = ntu_ideal();
    let params = AnalysisParams::for_model(&model);
    let q = dv(&[0.2, 0.0, 0.1, -90.0 * DEG, 0.3, 0.1]);
    let c = controllability(&model, &q, TaskSpace::full(), &params);
    assert_eq!(c.kind, ControllabilityType::Type1);
    assert!(same_direction(&c.null_vector, &dv(&[1.0, 0.0, -1.0, 0.0, 0.0, 0.0])) > 1.0 - 1e-12);
    assert!(c.lemma_value.expect("square").abs() < 1e-15);
    assert!(c.sigma_growth.abs() < 1e-12);
    // the table's 1.88° reproduces to 3 %: 1.83° as the angle between the 6-D unit vectors
    // (1.94° between their linear parts); the measure behind the table is not stated
    assert_close(c.rotation_angle.to_degrees(), 1.88, 0.1, "u_s rotation");

    // wrist c5 = 0: v_6 = (−0.659, 0.047, −0.111, 0, 0.475, −0.570), g = 7.7e−3, σ → 3.3e−3
    let q = dv(&[0.2, 0.8, 0.1, -90.0 * DEG, 90.0 * DEG, 0.1]);
    let c = controllability(&model, &q, TaskSpace::full(), &params);
    assert_eq!(c.kind, ControllabilityType::Type2);
    let want = dv(&[-0.659, 0.047, -0.111, 0.0, 0.475, -0.570]);
    assert!(same_direction(&c.null_vector, &want) > 1.0 - 1e-5);
    assert_close(
        c.lemma_value.expect("square").abs(),
        7.7e-3,
        0.05e-3,
        "wrist Lemma value",
    );
    // the table's 3.3e−3 reproduces to 3 % (3.20e−3 along either sign of v_6)
    assert_close(c.sigma_growth, 3.3e-3, 0.165e-3, "wrist σ growth");

    // NTU-like boundary f2 = 0: g = 1.8e−4, σ → 1.4e−4
    let model = ntu();
    let params = AnalysisParams::for_model(&model);
    let q = dv(&[0.2, 0.8, 0.1, 0.0, 0.3, 0.1]);
    let c = controllability(&model, &q, TaskSpace::full(), &params);
    assert_eq!(c.kind, ControllabilityType::Type2);
    let want = dv(&[0.028, -0.076, -0.702, 0.162, 0.683, -0.092]);
    assert!(same_direction(&c.null_vector, &want) > 1.0 - 1e-5);
    assert_close(
        c.lemma_value.expect("square").abs(),
        1.8e-4,
        0.05e-4,
        "boundary Lemma value",
    );
    // at the boundary the second-order term matters: ±δ differ (2.2e−4 along our v_s, which is
    // the table's −v_6); along the table's own v_6 σ grows to the table's 1.4e−4
    assert!(
        c.sigma_growth > 1e-4,
        "boundary σ growth {}",
        c.sigma_growth
    );
    let (_, d) = analysis(&model, TaskSpace::full(), &(&q + want.normalize() * 0.05));
    assert_close(
        d.report.sigma_min,
        1.4e-4,
        0.07e-4,
        "boundary σ growth (table's v_6)",
    );
}

#[test]
fn jacobian_derivative_matches_central_differences() {
    let mut rng = Rng(5);
    let chain7p = singular_model::RobotModel::from_urdf_str(
        &singular_model::sample::serial_chain_urdf(7, true),
        "<chain7p>",
        &Default::default(),
    )
    .expect("chain");
    for model in [
        ntu(),
        puma(),
        planar_3r(),
        singular_model::sample::serial_chain(7),
        chain7p,
    ] {
        let n = model.dof();
        let mut kin = KinematicsData::new(&model);
        let mut dj = Matrix6xX::zeros(n);
        for _ in 0..10 {
            let q = rng.q(&model);
            forward_kinematics(&model, &mut kin, &q);
            tip_jacobian(&model, &mut kin);
            for k in 0..n {
                jacobian_derivative(&model, &kin, k, &mut dj);
                let h = 1e-6;
                let jp = {
                    let mut qp = q.clone();
                    qp[k] += h;
                    let mut kk = KinematicsData::new(&model);
                    forward_kinematics(&model, &mut kk, &qp);
                    tip_jacobian(&model, &mut kk);
                    kk.jacobian
                };
                let jm = {
                    let mut qm = q.clone();
                    qm[k] -= h;
                    let mut kk = KinematicsData::new(&model);
                    forward_kinematics(&model, &mut kk, &qm);
                    tip_jacobian(&model, &mut kk);
                    kk.jacobian
                };
                let fd = (jp - jm) / (2.0 * h);
                assert!((&fd - &dj).abs().max() < 1e-8, "{} ∂J/∂q{k}", model.name());
            }
        }
    }
}
