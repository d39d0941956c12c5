//! Pins the exact bias acceleration J̇q̇ against a finite difference of J along q̇, and the tip
//! twist against J q̇.

mod common;
use common::*;
use singular_kinematics::*;

#[test]
fn bias_acceleration_matches_finite_difference_of_the_jacobian() {
    let mut rng = Rng(42);
    for (name, model) in all_robots() {
        let n = model.dof();
        let mut kin = KinematicsData::new(&model);
        let mut kp = KinematicsData::new(&model);
        let mut km = KinematicsData::new(&model);
        for _ in 0..50 {
            let q = rng.q(&model);
            let qd = rng.vec(n, 2.0);
            update_kinematics(&model, &mut kin, &q, &qd);
            let h = 1e-6;
            forward_kinematics(&model, &mut kp, &(&q + &qd * h));
            tip_jacobian(&model, &mut kp);
            forward_kinematics(&model, &mut km, &(&q - &qd * h));
            tip_jacobian(&model, &mut km);
            let jdot = (&kp.jacobian - &km.jacobian) / (2.0 * h);
            let fd = jdot * &qd;
            let err = (fd - kin.bias_acceleration).norm();
            assert!(
                err < 1e-6 * (1.0 + kin.bias_acceleration.norm()),
                "{name}: J̇q̇ err {err}"
            );
            let twist = &kin.jacobian * &qd;
            assert!(
                (twist - kin.tip_twist).norm() < 1e-12,
                "{name}: J q̇ differs from the recursive twist"
            );
        }
    }
}
