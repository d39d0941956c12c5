//! Shared fixtures for the singularity tests (not a test file itself): robots, deterministic
//! random numbers, one-call analysis, and the D-H frame 0 of the NTU arms.
#![allow(dead_code)]

use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use singular_analysis::{analyze, AnalysisParams, SingularityData, TaskSpace};
use singular_kinematics::{forward_kinematics, tip_jacobian, world_from_link, KinematicsData};
use singular_model::{ModelOptions, RobotModel};

pub const DEG: f64 = std::f64::consts::PI / 180.0;

pub fn robots_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

pub fn load(rel: &str) -> RobotModel {
    let p = robots_dir().join(rel);
    RobotModel::from_file(&p, &ModelOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

pub fn ntu() -> RobotModel {
    load("ntu_arm/ntu_arm.urdf")
}
pub fn ntu_ideal() -> RobotModel {
    load("ntu_arm/ntu_arm_ideal.urdf")
}
pub fn planar_3r() -> RobotModel {
    load("planar_3r/planar_3r.urdf")
}
pub fn puma() -> RobotModel {
    load("puma560/puma560.urdf")
}

pub fn dv(v: &[f64]) -> DVector<f64> {
    DVector::from_column_slice(v)
}

/// A deterministic pseudo-random generator (xorshift).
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
    pub fn matrix(&mut self, m: usize, n: usize) -> DMatrix<f64> {
        DMatrix::from_fn(m, n, |_, _| self.range(-1.0, 1.0))
    }
}

/// FK + tip Jacobian at q.
pub fn kin_at(model: &RobotModel, q: &DVector<f64>) -> KinematicsData {
    let mut kin = KinematicsData::new(model);
    forward_kinematics(model, &mut kin, q);
    tip_jacobian(model, &mut kin);
    kin
}

/// One analysis at q (cold start, default parameters).
pub fn analysis(
    model: &RobotModel,
    task: TaskSpace,
    q: &DVector<f64>,
) -> (KinematicsData, SingularityData) {
    let kin = kin_at(model, q);
    let mut data = SingularityData::new(model, task);
    data.warm_start = false;
    analyze(model, &kin, &AnalysisParams::for_model(model), &mut data);
    (kin, data)
}

/// Rotation world ← D-H frame 0 (link `base`) of the NTU arms (identity when there is no
/// `base` link).
pub fn world_from_base(model: &RobotModel, kin: &KinematicsData) -> Matrix3<f64> {
    match model.link_id("base") {
        Some(id) => *world_from_link(model, kin, id)
            .rotation
            .to_rotation_matrix()
            .matrix(),
        None => Matrix3::identity(),
    }
}

/// A twist-like 6-vector (v; ω) in world coordinates expressed in frame 0.
pub fn six_in_frame0(r: &Matrix3<f64>, x: &[f64]) -> DVector<f64> {
    let v = r.transpose() * Vector3::new(x[0], x[1], x[2]);
    let w = r.transpose() * Vector3::new(x[3], x[4], x[5]);
    dv(&[v.x, v.y, v.z, w.x, w.y, w.z])
}

/// The 6×n tip Jacobian in frame 0.
pub fn jacobian_frame0(model: &RobotModel, kin: &KinematicsData) -> DMatrix<f64> {
    let r = world_from_base(model, kin);
    let n = model.dof();
    let mut j = DMatrix::zeros(6, n);
    for c in 0..n {
        let col: Vec<f64> = kin.jacobian.column(c).iter().copied().collect();
        let x = six_in_frame0(&r, &col);
        j.set_column(c, &x);
    }
    j
}

/// |a·b| for unit vectors: 1 means equal up to sign.
pub fn same_direction(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a.dot(b) / (a.norm() * b.norm())).abs()
}

pub fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!(
        (a - b).abs() <= tol,
        "{what}: got {a}, expected {b} (tol {tol})"
    );
}
