//! Pins the geometric Jacobian (tip and arbitrary link points) against central finite
//! differences of forward kinematics, position and orientation, at 100 random q per robot.

mod common;
use common::*;
use nalgebra::{Matrix6xX, Vector3};
use singular_kinematics::*;

fn fd_jacobian_check(name: &str, model: &singular_model::RobotModel, rng: &mut Rng) {
    let n = model.dof();
    let mut kin = KinematicsData::new(model);
    let mut kp = KinematicsData::new(model);
    let mut km = KinematicsData::new(model);
    let h = 1e-6;
    for _ in 0..100 {
        let q = rng.q(model);
        forward_kinematics(model, &mut kin, &q);
        tip_jacobian(model, &mut kin);
        for i in 0..n {
            let mut qp = q.clone();
            qp[i] += h;
            let mut qm = q.clone();
            qm[i] -= h;
            forward_kinematics(model, &mut kp, &qp);
            forward_kinematics(model, &mut km, &qm);
            let dp = (kp.world_from_tip.translation.vector - km.world_from_tip.translation.vector)
                / (2.0 * h);
            // angular: log of R+ R-ᵀ / 2h
            let dr = (kp.world_from_tip.rotation * km.world_from_tip.rotation.inverse())
                .scaled_axis()
                / (2.0 * h);
            let col = kin.jacobian.column(i);
            let err_lin = (dp - Vector3::new(col[0], col[1], col[2])).norm();
            let err_ang = (dr - Vector3::new(col[3], col[4], col[5])).norm();
            assert!(
                err_lin < 1e-7 && err_ang < 1e-7,
                "{name}: column {i} at q={q:?}: lin err {err_lin}, ang err {err_ang}"
            );
        }
    }
}

#[test]
fn tip_jacobian_matches_finite_differences_on_every_robot() {
    let mut rng = Rng(0x9e3779b97f4a7c15);
    for (name, model) in all_robots() {
        fd_jacobian_check(&name, &model, &mut rng);
    }
}

#[test]
fn point_jacobian_matches_finite_differences() {
    let mut rng = Rng(7);
    for (name, model) in all_robots() {
        let n = model.dof();
        let mut kin = KinematicsData::new(&model);
        let mut k2 = KinematicsData::new(&model);
        let mut jac = Matrix6xX::zeros(n);
        for link_index in 0..model.links().len() {
            let link = model.link_id(&model.links()[link_index].name).unwrap();
            let point = Vector3::new(
                rng.range(-0.2, 0.2),
                rng.range(-0.2, 0.2),
                rng.range(-0.2, 0.2),
            );
            let q = rng.q(&model);
            forward_kinematics(&model, &mut kin, &q);
            point_jacobian(&model, &kin, link, &point, &mut jac);
            let h = 1e-6;
            for i in 0..n {
                let mut qp = q.clone();
                qp[i] += h;
                let mut qm = q.clone();
                qm[i] -= h;
                forward_kinematics(&model, &mut k2, &qp);
                let pp = point_in_world(&model, &k2, link, &point);
                forward_kinematics(&model, &mut k2, &qm);
                let pm = point_in_world(&model, &k2, link, &point);
                let fd = (pp - pm) / (2.0 * h);
                let col = jac.column(i);
                let err = (fd - Vector3::new(col[0], col[1], col[2])).norm();
                assert!(
                    err < 1e-7,
                    "{name}: link {link_index} column {i}: err {err}"
                );
            }
        }
    }
}

#[test]
fn tip_jacobian_equals_point_jacobian_of_the_tip_origin() {
    let mut rng = Rng(11);
    for (name, model) in all_robots() {
        let mut kin = KinematicsData::new(&model);
        let mut jac = Matrix6xX::zeros(model.dof());
        let q = rng.q(&model);
        forward_kinematics(&model, &mut kin, &q);
        tip_jacobian(&model, &mut kin);
        point_jacobian(&model, &kin, model.tip(), &Vector3::zeros(), &mut jac);
        assert!((&jac - &kin.jacobian).norm() < 1e-14, "{name}");
    }
}
