//! The one error type of this crate.

/// Everything that can go wrong building or stepping an environment.
///
/// Build-time problems (a URDF the loader cannot represent) are rejected once, in the
/// constructor; step-time problems are numerical health, reported and never a panic.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The URDF and the compiled model disagree, or the URDF uses something the loader does
    /// not support (mesh collision geometry, a joint kind, a link off the chain, ...).
    #[error("cannot build the rapier arm from URDF: {element}: {message}")]
    Unsupported {
        /// The URDF element (`link "name"`, `joint "name"`, ...).
        element: String,
        /// What is wrong with it.
        message: String,
    },
    /// A slice or vector passed in has the wrong length.
    #[error("{what} has length {got}, expected {expected}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// The model's dof (or the required length).
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// A state given to `set_state` contains NaN or ±inf.
    #[error("non-finite {what} at joint {joint}")]
    NonFiniteInput {
        /// `"q"` or `"qd"`.
        what: &'static str,
        /// Joint index (model order).
        joint: usize,
    },
    /// The simulated state became non-finite during a step. The environment restored the last
    /// finite state, so the caller can stop cleanly (or try again with a smaller dt).
    #[error("the simulated state became non-finite at t = {time} s (joint {joint})")]
    NonFiniteState {
        /// Simulation time at the start of the failed step (s).
        time: f64,
        /// First offending joint (model order), or `usize::MAX` when rapier quarantined a body.
        joint: usize,
    },
    /// The model's mass matrix is not positive definite (ideal engine).
    #[error("the mass matrix is not positive definite at t = {time} s (pivot {pivot})")]
    SingularMassMatrix {
        /// Simulation time (s).
        time: f64,
        /// The Cholesky pivot that failed.
        pivot: usize,
    },
    /// A shape or mass for an obstacle or loose object is invalid.
    #[error("invalid {what}: {message}")]
    InvalidObject {
        /// `"obstacle"` or `"dynamic object"`.
        what: &'static str,
        /// Why.
        message: String,
    },
    /// An option is out of range.
    #[error("invalid option {name}: {message}")]
    InvalidOption {
        /// Option name.
        name: &'static str,
        /// Why.
        message: String,
    },
    /// A handle stored in [`crate::ArmHandles`] no longer resolves in the rapier sets (the user
    /// removed a body or joint of the arm).
    #[error("the arm's rapier {what} is missing from the sets")]
    MissingHandle {
        /// `"multibody joint"`, `"rigid body"`, ...
        what: &'static str,
    },
}
