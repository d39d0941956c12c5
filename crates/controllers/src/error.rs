//! The one error type of this crate: invalid parameters and specs, found at build time.
//!
//! A step never returns an error: reaching a singularity is a [`crate::solution::Status`].

/// Why a controller or goal could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControllerError {
    /// A parameter is out of its valid range (negative, zero where positive is required, NaN…).
    #[error("invalid parameter `{field}` = {value}: {reason}")]
    InvalidParameter {
        /// Field name as written in the scenario TOML (`damping`, `k_p`, …).
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What the valid range is.
        reason: &'static str,
    },
    /// The method needs a square task Jacobian (m = n) and this model/task is not.
    #[error("{method} needs a square task Jacobian, got {rows}×{dof}")]
    NotSquare {
        /// Controller kind.
        method: &'static str,
        /// Task dimension m.
        rows: usize,
        /// Degrees of freedom n.
        dof: usize,
    },
    /// The model or task has an unsupported shape (no dof, empty task, …).
    #[error("unsupported model/task: {reason}")]
    Unsupported {
        /// What is wrong.
        reason: String,
    },
    /// A link name in a goal spec does not exist in the model.
    #[error("unknown link `{name}`")]
    UnknownLink {
        /// The name.
        name: String,
    },
    /// A goal frame must be fixed to the root (world) to be resolved at build time.
    #[error("link `{name}` moves with the joints; goal frames must be fixed to the root")]
    MovingFrame {
        /// The name.
        name: String,
    },
    /// A goal spec is malformed (too few waypoints, zero radius, …).
    #[error("invalid goal: {reason}")]
    InvalidGoal {
        /// What is wrong.
        reason: String,
    },
}

/// Checks that `value` is finite and `> 0`.
pub(crate) fn positive(field: &'static str, value: f64) -> Result<f64, ControllerError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(ControllerError::InvalidParameter {
            field,
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Checks that `value` is finite and `>= 0`.
pub(crate) fn non_negative(field: &'static str, value: f64) -> Result<f64, ControllerError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(ControllerError::InvalidParameter {
            field,
            value,
            reason: "must be finite and >= 0",
        })
    }
}

/// Checks that `value` is `> 0` (infinity allowed: "no limit").
pub(crate) fn positive_or_inf(field: &'static str, value: f64) -> Result<f64, ControllerError> {
    if !value.is_nan() && value > 0.0 {
        Ok(value)
    } else {
        Err(ControllerError::InvalidParameter {
            field,
            value,
            reason: "must be > 0 (inf allowed)",
        })
    }
}

/// Checks that `value` is finite and `>= 1`.
pub(crate) fn at_least_one(field: &'static str, value: f64) -> Result<f64, ControllerError> {
    if value.is_finite() && value >= 1.0 {
        Ok(value)
    } else {
        Err(ControllerError::InvalidParameter {
            field,
            value,
            reason: "must be finite and >= 1",
        })
    }
}

/// Checks that `value` is finite and in `[0, 1]`.
pub(crate) fn unit_interval(field: &'static str, value: f64) -> Result<f64, ControllerError> {
    if value.is_finite() && (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(ControllerError::InvalidParameter {
            field,
            value,
            reason: "must be in [0, 1]",
        })
    }
}
