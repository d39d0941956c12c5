//! Shared fixtures for the sim tests: robots from `robots/`, a deterministic random source,
//! the model's energy, and the NTU arm falling onto a table.
#![allow(dead_code)]

use std::path::PathBuf;

use nalgebra::{DVector, Vector3};
use singular_kinematics::{forward_kinematics, mass_matrix, DynamicsData, KinematicsData};
use singular_model::{ModelOptions, RobotModel, UrdfSource};

/// Every robot shipped in `robots/`.
pub const ROBOTS: [&str; 4] = [
    "ntu_arm/ntu_arm.urdf",
    "ntu_arm/ntu_arm_ideal.urdf",
    "planar_3r/planar_3r.urdf",
    "puma560/puma560.urdf",
];

pub const NTU: &str = "ntu_arm/ntu_arm.urdf";

/// The engine's machine epsilon, as f64 (2.2e-16 in the default build, 1.2e-7 with `f32`).
#[allow(clippy::unnecessary_cast)] // an f32 -> f64 widening in the f32 build
pub const ENGINE_EPS: f64 = singular_sim::Real::EPSILON as f64;

/// A bound written for the f64 engine, or `eps_multiple` machine epsilons of the engine's
/// precision, whichever is larger: the f64 build keeps its bound, the f32 build gets one
/// scaled to its rounding.
pub fn tol(f64_bound: f64, eps_multiple: f64) -> f64 {
    f64_bound.max(eps_multiple * ENGINE_EPS)
}

pub fn robot_path(rel: &str) -> PathBuf {
    // the workspace's `robots/`, from this crate or from the workspace's test crate
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .map(|dir| dir.join("robots"))
        .find(|dir| dir.is_dir())
        .expect("the workspace's robots/ folder")
        .join(rel)
}

/// Parses once and compiles.
pub fn load(rel: &str) -> (UrdfSource, RobotModel) {
    let src = UrdfSource::from_file(robot_path(rel)).expect("urdf parses");
    let model = src
        .compile(&ModelOptions::default())
        .expect("model compiles");
    (src, model)
}

/// A tiny deterministic generator (no extra dev-dependency).
pub struct Lcg(pub u64);

impl Lcg {
    /// Uniform in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }

    /// A configuration strictly inside the joint limits (continuous joints: [-π, π]).
    pub fn q(&mut self, model: &RobotModel) -> DVector<f64> {
        DVector::from_iterator(
            model.dof(),
            model.joints().iter().map(|j| {
                let lo = j.limits.lower.max(-std::f64::consts::PI);
                let hi = j.limits.upper.min(std::f64::consts::PI);
                let m = 0.05 * (hi - lo);
                self.range(lo + m, hi - m)
            }),
        )
    }
}

/// The model's total mechanical energy `½ q̇ᵀ M q̇ − Σ mᵢ g·cᵢ` (J).
pub struct Energy {
    kin: KinematicsData,
    dy: DynamicsData,
}

impl Energy {
    pub fn new(model: &RobotModel) -> Self {
        Energy {
            kin: KinematicsData::new(model),
            dy: DynamicsData::new(model),
        }
    }

    /// (kinetic, potential).
    pub fn of(&mut self, model: &RobotModel, q: &DVector<f64>, qd: &DVector<f64>) -> (f64, f64) {
        forward_kinematics(model, &mut self.kin, q);
        mass_matrix(model, &self.kin, &mut self.dy);
        let ke = 0.5 * qd.dot(&(&self.dy.mass_matrix * qd));
        let g: Vector3<f64> = model.gravity();
        let pe: f64 = model
            .bodies()
            .iter()
            .enumerate()
            .map(|(i, b)| {
                let c = self.kin.body_pos[i] + self.kin.body_rot[i] * b.com;
                -b.mass * g.dot(&c)
            })
            .sum();
        (ke, pe)
    }
}

/// Relative error `|a − b| / max(|b|, floor)`.
pub fn rel(a: &DVector<f64>, b: &DVector<f64>, floor: f64) -> f64 {
    (a - b).norm() / b.norm().max(floor)
}

/// The raised pose the NTU arm is released from in the falling-arm tests.
pub const RAISED: [f64; 6] = [0.3, -0.5, 0.4, -1.0, -0.7, 0.6];

/// The NTU arm in rapier, released without torque from [`RAISED`] above a table whose top is at
/// z = −0.3: it falls onto the table. Returns the environment and the table.
pub fn ntu_over_table(
    options: &singular_sim::RapierOptions,
) -> (singular_sim::RapierEnv, singular_sim::ObstacleId) {
    use singular_sim::Environment;
    let (src, model) = load(NTU);
    let mut env = singular_sim::RapierEnv::new(&src.robot, &model, options).unwrap();
    let table = env
        .add_obstacle(&singular_sim::Obstacle::cuboid(
            Vector3::new(1.0, 1.0, 0.05),
            nalgebra::Isometry3::translation(0.0, 0.0, -0.35),
        ))
        .unwrap();
    env.set_state(&DVector::from_row_slice(&RAISED), &DVector::zeros(6))
        .unwrap();
    (env, table)
}
