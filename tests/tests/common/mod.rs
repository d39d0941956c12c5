//! Shared fixtures of the controllers tests: robots, the NTU frame-0 mapping, helpers.
#![allow(dead_code)]

pub mod plant;
pub mod stand_in;

use std::path::PathBuf;

use nalgebra::{DVector, Isometry3, Matrix3, Rotation3, Vector3};
use singular_model::{ModelOptions, RobotModel};

pub fn robots() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../robots")
}

pub fn load(rel: &str) -> RobotModel {
    RobotModel::from_file(robots().join(rel), &ModelOptions::default())
        .unwrap_or_else(|e| panic!("{e}"))
}

pub fn ntu_ideal() -> RobotModel {
    load("ntu_arm/ntu_arm_ideal.urdf")
}

pub fn ntu() -> RobotModel {
    load("ntu_arm/ntu_arm.urdf")
}

/// Dry friction given to the NTU arm's six joints by [`ntu_with_friction`] (N·m): 5–10 % of
/// their effort limits.
pub const NTU_FRICTION: [f64; 6] = [2.0, 2.0, 1.0, 1.0, 0.3, 0.3];

/// The NTU arm (ideal variant) with URDF `<dynamics friction>` [`NTU_FRICTION`].
pub fn ntu_with_friction() -> RobotModel {
    let text = std::fs::read_to_string(robots().join("ntu_arm/ntu_arm_ideal.urdf")).unwrap();
    let mut out = String::new();
    let mut k = 0;
    for part in text.split_inclusive("</joint>") {
        if part.contains("type=\"revolute\"") {
            let dynamics = format!("  <dynamics friction=\"{}\"/>\n  </joint>", NTU_FRICTION[k]);
            out.push_str(&part.replace("</joint>", &dynamics));
            k += 1;
        } else {
            out.push_str(part);
        }
    }
    assert_eq!(k, 6, "six revolute joints");
    RobotModel::from_urdf_str(&out, "ntu_friction", &ModelOptions::default()).unwrap()
}

pub fn planar_3r() -> RobotModel {
    load("planar_3r/planar_3r.urdf")
}

pub fn deg(x: f64) -> f64 {
    x.to_radians()
}

pub fn qv(v: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(v)
}

pub fn qdeg(v: &[f64]) -> DVector<f64> {
    DVector::from_iterator(v.len(), v.iter().map(|x| x.to_radians()))
}

/// world_from_frame0 of the NTU arms (link `base`).
pub fn world_from_base(model: &RobotModel) -> Isometry3<f64> {
    singular_control::frames::world_from_fixed_link(model, "base").unwrap()
}

/// A point given in D-H frame 0, in the world.
pub fn p0(model: &RobotModel, p: [f64; 3]) -> Vector3<f64> {
    let w = world_from_base(model);
    (w * nalgebra::Point3::new(p[0], p[1], p[2])).coords
}

/// A rotation given in D-H frame 0 (rows), in the world.
pub fn r0(model: &RobotModel, rows: [[f64; 3]; 3]) -> Rotation3<f64> {
    let w = world_from_base(model);
    let m = Matrix3::from_fn(|i, j| rows[i][j]);
    w.rotation.to_rotation_matrix() * Rotation3::from_matrix_unchecked(m)
}
