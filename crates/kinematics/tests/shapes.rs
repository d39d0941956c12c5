//! Pins that a state or buffer of the wrong size is refused loudly: every kinematics and
//! dynamics entry point panics with a message naming the argument, instead of reading missing
//! joints as zero (a wrong-size state must never become a wrong pose or torque).

mod common;
use common::*;
use nalgebra::{DVector, Matrix6xX, Vector3};
use singular_kinematics::*;

fn panics_naming(name: &str, f: impl FnOnce() + std::panic::UnwindSafe) {
    let err = std::panic::catch_unwind(f).expect_err("a wrong size must panic");
    let msg = err
        .downcast_ref::<String>()
        .cloned()
        .or_else(|| err.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_default();
    assert!(
        msg.starts_with(&format!("assertion `left == right` failed: {name}:")),
        "{msg}"
    );
}

#[test]
fn wrong_sizes_panic_with_the_argument_named() {
    let model = ntu_ideal();
    let n = model.dof();
    let good = DVector::from_element(n, 0.1);
    for bad in [DVector::zeros(n - 1), DVector::zeros(n + 1)] {
        let (m, b) = (model.clone(), bad.clone());
        panics_naming("q", move || {
            forward_kinematics(&m, &mut KinematicsData::new(&m), &b);
        });
        let (m, b, g) = (model.clone(), bad.clone(), good.clone());
        panics_naming("qd", move || {
            update_kinematics(&m, &mut KinematicsData::new(&m), &g, &b);
        });
        let (m, b, g) = (model.clone(), bad.clone(), good.clone());
        panics_naming("qdd", move || {
            let mut kin = KinematicsData::new(&m);
            forward_kinematics(&m, &mut kin, &g);
            rnea(&m, &kin, &mut DynamicsData::new(&m), &g, &b, true);
        });
        let (m, b, g) = (model.clone(), bad.clone(), good.clone());
        panics_naming("tau", move || {
            let mut kin = KinematicsData::new(&m);
            forward_kinematics(&m, &mut kin, &g);
            let _ = forward_dynamics(&m, &kin, &mut DynamicsData::new(&m), &g, &b);
        });
    }
    let m = model.clone();
    panics_naming("out", move || {
        let mut kin = KinematicsData::new(&m);
        forward_kinematics(&m, &mut kin, &DVector::zeros(m.dof()));
        let link = m.tip();
        let mut out = Matrix6xX::zeros(m.dof() - 1);
        point_jacobian(&m, &kin, link, &Vector3::zeros(), &mut out);
    });
}
