//! Shared fixtures for the kinematics tests (not a test file itself).
#![allow(dead_code)]

use nalgebra::DVector;
use singular_model::{sample, ModelOptions, RobotModel};

pub fn robots_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

pub fn load(rel: &str) -> RobotModel {
    let p = robots_dir().join(rel);
    RobotModel::from_file(&p, &ModelOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

pub fn ntu_ideal() -> RobotModel {
    load("ntu_arm/ntu_arm_ideal.urdf")
}
pub fn ntu() -> RobotModel {
    load("ntu_arm/ntu_arm.urdf")
}

/// Every robot in robots/ plus chains built in code (2, 3, 6, 7 DOF and one with prismatic joints).
pub fn all_robots() -> Vec<(String, RobotModel)> {
    let prismatic = RobotModel::from_urdf_str(
        &sample::serial_chain_urdf(7, true),
        "<chain7p>",
        &ModelOptions::default(),
    )
    .expect("prismatic chain");
    vec![
        ("ntu_arm".into(), ntu()),
        ("ntu_arm_ideal".into(), ntu_ideal()),
        ("planar_3r".into(), load("planar_3r/planar_3r.urdf")),
        ("puma560".into(), load("puma560/puma560.urdf")),
        ("planar_2r".into(), sample::planar_2r()),
        ("chain7".into(), sample::serial_chain(7)),
        ("chain7_prismatic".into(), prismatic),
    ]
}

/// A deterministic pseudo-random generator (xorshift), so tests need no extra dependency.
pub struct Rng(pub u64);
impl Rng {
    pub fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    /// A q inside the limits (±π for unlimited joints).
    pub fn q(&mut self, model: &RobotModel) -> DVector<f64> {
        DVector::from_iterator(
            model.dof(),
            model.joints().iter().map(|j| {
                let lo = j.limits.lower.max(-std::f64::consts::PI);
                let hi = j.limits.upper.min(std::f64::consts::PI);
                self.range(lo, hi)
            }),
        )
    }
    pub fn vec(&mut self, n: usize, scale: f64) -> DVector<f64> {
        DVector::from_iterator(n, (0..n).map(|_| self.range(-scale, scale)))
    }
}

pub fn dv(v: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(v)
}
