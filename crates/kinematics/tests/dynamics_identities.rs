//! Pins joint-space dynamics by identities: M symmetric positive definite and equal to the
//! link-by-link kinetic energy, g = ∇V, RNEA = M q̈ + b + g, q̇ᵀ(Ṁ − 2C)q̇ = 0, and forward
//! dynamics inverting RNEA; the shortcut passes for b, g and (M, b, g) equal to the general
//! RNEA and CRBA.

mod common;
use common::*;
use nalgebra::{DVector, Matrix6xX};
use singular_kinematics::*;

fn kinetic_energy_by_links(
    model: &singular_model::RobotModel,
    kin: &KinematicsData,
    qd: &DVector<f64>,
) -> f64 {
    let mut jac = Matrix6xX::zeros(model.dof());
    let mut e = 0.0;
    for (i, joint) in model.joints().iter().enumerate() {
        let body = &model.bodies()[i];
        point_jacobian(model, kin, joint.child_link, &body.com, &mut jac);
        let tw = &jac * qd;
        let v = tw.fixed_rows::<3>(0);
        let w = tw.fixed_rows::<3>(3);
        let r = kin.body_rot[i];
        let iw = r * body.inertia_about_com * r.transpose();
        e += 0.5 * body.mass * v.dot(&v) + 0.5 * w.dot(&(iw * w));
    }
    e
}

fn potential(model: &singular_model::RobotModel, kin: &KinematicsData) -> f64 {
    let g = model.gravity();
    let mut v = 0.0;
    for (i, joint) in model.joints().iter().enumerate() {
        let body = &model.bodies()[i];
        let c = point_in_world(model, kin, joint.child_link, &body.com);
        v -= body.mass * g.dot(&c);
    }
    v
}

#[test]
fn mass_matrix_is_spd_and_matches_kinetic_energy() {
    let mut rng = Rng(3);
    for (name, model) in all_robots() {
        let n = model.dof();
        let mut kin = KinematicsData::new(&model);
        let mut dy = DynamicsData::new(&model);
        for _ in 0..50 {
            let q = rng.q(&model);
            let qd = rng.vec(n, 2.0);
            forward_kinematics(&model, &mut kin, &q);
            mass_matrix(&model, &kin, &mut dy);
            let m = dy.mass_matrix.clone();
            assert!(
                (&m - m.transpose()).norm() < 1e-14,
                "{name}: M not symmetric"
            );
            assert!(
                cholesky_factor(&mut dy).is_ok(),
                "{name}: M not positive definite at {q:?}"
            );
            let ke = 0.5 * qd.dot(&(&m * &qd));
            let ke_links = kinetic_energy_by_links(&model, &kin, &qd);
            assert!(
                (ke - ke_links).abs() < 1e-12 * (1.0 + ke),
                "{name}: ½q̇ᵀMq̇ = {ke}, Σ links = {ke_links}"
            );
        }
    }
}

#[test]
fn gravity_is_the_gradient_of_the_potential() {
    let mut rng = Rng(5);
    for (name, model) in all_robots() {
        let n = model.dof();
        let mut kin = KinematicsData::new(&model);
        let mut k2 = KinematicsData::new(&model);
        let mut dy = DynamicsData::new(&model);
        for _ in 0..30 {
            let q = rng.q(&model);
            forward_kinematics(&model, &mut kin, &q);
            coriolis_and_gravity(&model, &kin, &mut dy, &DVector::zeros(n));
            let h = 1e-6;
            for i in 0..n {
                let mut qp = q.clone();
                qp[i] += h;
                forward_kinematics(&model, &mut k2, &qp);
                let vp = potential(&model, &k2);
                let mut qm = q.clone();
                qm[i] -= h;
                forward_kinematics(&model, &mut k2, &qm);
                let vm = potential(&model, &k2);
                let fd = (vp - vm) / (2.0 * h);
                assert!(
                    (fd - dy.gravity[i]).abs() < 1e-6,
                    "{name}: g[{i}] = {}, ∂V/∂q = {fd}",
                    dy.gravity[i]
                );
            }
        }
    }
}

#[test]
fn rnea_equals_m_qdd_plus_b_plus_g_and_forward_dynamics_inverts_it() {
    let mut rng = Rng(8);
    for (name, model) in all_robots() {
        let n = model.dof();
        let mut kin = KinematicsData::new(&model);
        let mut dy = DynamicsData::new(&model);
        for _ in 0..50 {
            let q = rng.q(&model);
            let qd = rng.vec(n, 2.0);
            let qdd = rng.vec(n, 5.0);
            forward_kinematics(&model, &mut kin, &q);
            mass_matrix(&model, &kin, &mut dy);
            coriolis_and_gravity(&model, &kin, &mut dy, &qd);
            let expected = &dy.mass_matrix * &qdd + &dy.coriolis + &dy.gravity;
            rnea(&model, &kin, &mut dy, &qd, &qdd, true);
            let tau = dy.tau.clone();
            assert!(
                (&tau - &expected).norm() < 1e-10 * (1.0 + tau.norm()),
                "{name}: RNEA ≠ Mq̈+b+g"
            );
            forward_dynamics(&model, &kin, &mut dy, &qd, &tau).expect("M positive definite");
            assert!(
                (&dy.qdd - &qdd).norm() < 1e-8 * (1.0 + qdd.norm()),
                "{name}: forward dynamics does not invert RNEA"
            );
        }
    }
}

#[test]
fn mdot_minus_2c_is_skew_along_qd() {
    // q̇ᵀ Ṁ q̇ = 2 q̇ᵀ b(q, q̇) is the energy form of the skew-symmetry of Ṁ − 2C.
    let mut rng = Rng(13);
    for (name, model) in all_robots() {
        let n = model.dof();
        let mut kin = KinematicsData::new(&model);
        let mut dy = DynamicsData::new(&model);
        for _ in 0..30 {
            let q = rng.q(&model);
            let qd = rng.vec(n, 2.0);
            let h = 1e-6;
            forward_kinematics(&model, &mut kin, &(&q + &qd * h));
            mass_matrix(&model, &kin, &mut dy);
            let mp = dy.mass_matrix.clone();
            forward_kinematics(&model, &mut kin, &(&q - &qd * h));
            mass_matrix(&model, &kin, &mut dy);
            let mdot = (mp - &dy.mass_matrix) / (2.0 * h);
            forward_kinematics(&model, &mut kin, &q);
            coriolis_and_gravity(&model, &kin, &mut dy, &qd);
            let lhs = qd.dot(&(mdot * &qd));
            let rhs = 2.0 * qd.dot(&dy.coriolis);
            assert!(
                (lhs - rhs).abs() < 1e-6 * (1.0 + lhs.abs()),
                "{name}: q̇ᵀṀq̇ = {lhs}, 2q̇ᵀb = {rhs}"
            );
        }
    }
}

#[test]
fn rk4_free_swing_conserves_energy() {
    // independent check of b and g together: total energy of a passive arm stays constant
    for (name, model) in all_robots() {
        let n = model.dof();
        let mut kin = KinematicsData::new(&model);
        let mut dy = DynamicsData::new(&model);
        let mut q = DVector::from_element(n, 0.3);
        let mut qd = DVector::zeros(n);
        let energy = |q: &DVector<f64>,
                      qd: &DVector<f64>,
                      kin: &mut KinematicsData,
                      dy: &mut DynamicsData| {
            forward_kinematics(&model, kin, q);
            mass_matrix(&model, kin, dy);
            0.5 * qd.dot(&(&dy.mass_matrix * qd)) + potential(&model, kin)
        };
        let e0 = energy(&q, &qd, &mut kin, &mut dy);
        let zero = DVector::zeros(n);
        let dt = 1e-3;
        let mut accel = |q: &DVector<f64>, qd: &DVector<f64>| {
            forward_kinematics(&model, &mut kin, q);
            forward_dynamics(&model, &kin, &mut dy, qd, &zero).expect("spd");
            dy.qdd.clone()
        };
        for _ in 0..1000 {
            let k1v = accel(&q, &qd);
            let k1x = qd.clone();
            let k2v = accel(&(&q + &k1x * (dt / 2.0)), &(&qd + &k1v * (dt / 2.0)));
            let k2x = &qd + &k1v * (dt / 2.0);
            let k3v = accel(&(&q + &k2x * (dt / 2.0)), &(&qd + &k2v * (dt / 2.0)));
            let k3x = &qd + &k2v * (dt / 2.0);
            let k4v = accel(&(&q + &k3x * dt), &(&qd + &k3v * dt));
            let k4x = &qd + &k3v * dt;
            q += (&k1x + &k2x * 2.0 + &k3x * 2.0 + &k4x) * (dt / 6.0);
            qd += (&k1v + &k2v * 2.0 + &k3v * 2.0 + &k4v) * (dt / 6.0);
        }
        let mut kin2 = KinematicsData::new(&model);
        let mut dy2 = DynamicsData::new(&model);
        let e1 = energy(&q, &qd, &mut kin2, &mut dy2);
        let scale = 1.0 + e0.abs();
        assert!(
            (e1 - e0).abs() < 1e-6 * scale,
            "{name}: energy drift {} over 1 s",
            e1 - e0
        );
    }
}

#[test]
fn the_shortcut_passes_equal_the_general_rnea() {
    // coriolis_and_gravity leaves out the terms that are exactly zero, and dynamics_terms shares
    // the world inertias: the numbers must be the general algorithm's (== ignores a zero's sign)
    for (name, model) in all_robots() {
        let mut rng = Rng(71);
        let n = model.dof();
        let mut kin = KinematicsData::new(&model);
        let (mut one, mut two) = (DynamicsData::new(&model), DynamicsData::new(&model));
        for _ in 0..20 {
            let q = rng.q(&model);
            let qd = rng.vec(n, 2.0);
            forward_kinematics(&model, &mut kin, &q);
            dynamics_terms(&model, &kin, &mut one, &qd);
            mass_matrix(&model, &kin, &mut two);
            assert_eq!(one.mass_matrix, two.mass_matrix, "{name}: M");
            rnea(&model, &kin, &mut two, &qd, &DVector::zeros(n), false);
            assert_eq!(one.coriolis, two.tau, "{name}: b");
            rnea(
                &model,
                &kin,
                &mut two,
                &DVector::zeros(n),
                &DVector::zeros(n),
                true,
            );
            assert_eq!(one.gravity, two.tau, "{name}: g");
            coriolis_and_gravity(&model, &kin, &mut two, &qd);
            assert_eq!(
                (&one.coriolis, &one.gravity),
                (&two.coriolis, &two.gravity),
                "{name}"
            );
        }
    }
}
