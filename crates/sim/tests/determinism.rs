//! Pins: the rapier environment is deterministic — two identical runs (arm falling onto a
//! table, a loose box) give bit-identical joint states and contact lists.

mod common;

use common::ntu_over_table;
use nalgebra::{DVector, Isometry3};
use singular_sim::{Contact, DynamicObject, Environment, RapierOptions, Shape};

fn run() -> (DVector<f64>, DVector<f64>, Vec<Contact>) {
    let (mut env, _) = ntu_over_table(&RapierOptions::default());
    env.add_dynamic_object(&DynamicObject::new(
        Shape::Cylinder {
            radius: 0.03,
            half_height: 0.05,
        },
        Isometry3::translation(-0.25, 0.3, -0.2),
        0.3,
    ))
    .unwrap();
    env.apply_torques(&[0.5, 0.0, 0.0, 0.2, 0.0, 0.0]).unwrap();
    for _ in 0..800 {
        env.step().unwrap();
    }
    let (mut q, mut qd) = (DVector::zeros(0), DVector::zeros(0));
    env.read_state(&mut q, &mut qd);
    (q, qd, env.contacts().to_vec())
}

#[test]
fn identical_runs_are_bit_identical() {
    let a = run();
    let b = run();
    assert!(!a.2.is_empty(), "the run ends in contact");
    assert_eq!(a.0, b.0);
    assert_eq!(a.1, b.1);
    assert_eq!(a.2, b.2);
}
