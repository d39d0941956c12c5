//! Singularity analysis of a serial arm's task Jacobian.
//!
//! One control step's analysis stage (MuJoCo-style `inputs => outputs`):
//! [`analyze`] `(J, params) => SingularityReport`: the SVD of the raw task Jacobian J (m×n, m ≤
//! 6 rows chosen by [`TaskSpace`], SI units) and of the unit-scaled J̃ = W J
//! (W = diag(1/L, 1/L, 1/L, 1, 1, 1) on the selected rows), numerical rank, σ_min, manipulability,
//! condition number, det J, and the [`Classification`] (regular / near-singular / singular,
//! boundary / internal, the named 3-1-2 factors). No allocation after
//! [`SingularityData::new`], no panic, finite values everywhere (`condition_number` may be
//! `f64::INFINITY`).
//!
//! By default (`SingularityData::warm_start`) each analysis continues the Jacobi sweeps from the
//! previous step's V (about half the rotations along a trajectory; same result up to rounding);
//! switch it off for a report that is a pure function of J.
//!
//! Building blocks, each in its own file:
//! * [`svd_into`] (and [`svd_pair_into`], [`svd_pair_update_into`]): one-sided Jacobi SVD on
//!   preallocated buffers with a deterministic sign convention;
//! * [`ArmStructure`]: 3-1-2 arms detected from the geometry, with the closed-form
//!   `det J = s2·c5·f1(q4)·f2(q4)` and the shoulder-centred blocks (theory §4.1);
//! * [`ArmJoints`]: the joints whose origins are the shoulder, elbow and wrist (from the
//!   3-1-2 geometry when detected, else by the number of joints);
//! * [`adjugate_from_svd`]: adj(J) with the det(U)·det(V) sign (theory §10);
//! * [`controllability`]: Type-1 / Type-2 by Lemma 4.2 and the null-step test (theory §4.3;
//!   analysis-time, allocates);
//! * [`decoupled_velocity`], [`decoupling`]: Mamunuzzaman and Mareczek's (2023) decoupled single integrators and the
//!   SVD-free (W*, K*) with the corrected K* (theory §11);
//! * the analytic ∂J/∂q_k the controllability tests use is `singular_kinematics::jacobian_derivative`.
//!
//! ```
//! use singular_kinematics::{forward_kinematics, tip_jacobian, KinematicsData};
//! use nalgebra::DVector;
//! use singular_analysis::{analyze, AnalysisParams, Region, SingularityData, TaskSpace};
//!
//! let model = singular_model::sample::planar(&[1.0, 1.0, 1.0]);
//! let params = AnalysisParams::for_model(&model);
//! let mut kin = KinematicsData::new(&model);
//! let mut data = SingularityData::new(&model, TaskSpace::planar());
//! // θ2 = π: the arm folded back (Mamunuzzaman and Mareczek (2023), Type-1)
//! forward_kinematics(&model, &mut kin, &DVector::from_vec(vec![0.3, std::f64::consts::PI, 0.5]));
//! tip_jacobian(&model, &mut kin);
//! analyze(&model, &kin, &params, &mut data);
//! assert_eq!(data.report.rank, 2);
//! assert_eq!(data.report.classification.region, Region::Singular);
//! ```
#![warn(missing_docs)]

mod adjugate;
mod arm_joints;
mod classify;
mod controllability;
mod decoupled;
mod report;
mod structure312;
mod svd;
mod task;

pub use adjugate::{adjugate_cofactor, adjugate_from_svd, determinant_in_place};
pub use arm_joints::ArmJoints;
pub use classify::{Classification, Factor, ReachModel, Region, SingularityKind};
pub use controllability::{
    controllability, controllability_with, Controllability, ControllabilityParams,
    ControllabilityType,
};
pub use decoupled::{decoupled_rates, decoupled_velocity, decoupling, k_star, Decoupling};
pub use report::{analyze, SingularityData, SingularityReport};
pub use structure312::{
    ArmStructure, FactorValues, Sinusoid, ELBOW_JOINT, SHOULDER_JOINT, WRIST_JOINT,
};
pub use svd::{svd_into, svd_pair_into, svd_pair_update_into, svd_update_into, svd_warm_into, Svd};
pub use task::{AnalysisParams, TaskSpace};

/// The names an analysis uses: `use singular_analysis::prelude::*;`.
pub mod prelude {
    pub use crate::{
        analyze, AnalysisParams, Classification, Region, SingularityData, SingularityKind,
        SingularityReport, Svd, TaskSpace,
    };
}
