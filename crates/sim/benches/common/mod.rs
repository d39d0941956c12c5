//! Shared set-up of the sim benches: the NTU arm and its resting-contact state.

use std::path::Path;

use nalgebra::{Isometry3, Vector3};
use singular_model::{ModelOptions, RobotModel, UrdfSource};
use singular_sim::{Environment, Obstacle, RapierEnv};

/// A generic raised pose of the NTU arm (rad).
pub const Q0: [f64; 6] = [0.3, -0.5, 0.4, -1.0, -0.7, 0.6];

/// The NTU arm, parsed and compiled.
pub fn ntu() -> (UrdfSource, RobotModel) {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/ntu_arm/ntu_arm.urdf");
    let src = UrdfSource::from_file(p).expect("ntu arm");
    let model = src.compile(&ModelOptions::default()).expect("model");
    (src, model)
}

/// Puts a table just under the arm (a 2 × 2 × 0.1 m box centred 0.35 m under the root) and lets
/// the unactuated arm fall onto it and rest (1.5 s).
pub fn rest_on_table(env: &mut RapierEnv) {
    env.add_obstacle(&Obstacle::cuboid(
        Vector3::new(1.0, 1.0, 0.05),
        Isometry3::translation(0.0, 0.0, -0.35),
    ))
    .expect("table");
    env.apply_torques(&[0.0; 6]).expect("torques");
    for _ in 0..1500 {
        env.step().expect("settle");
    }
    assert!(!env.contacts().is_empty(), "the arm rests on the table");
}
