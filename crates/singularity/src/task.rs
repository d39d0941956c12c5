//! Task-space row selection and analysis parameters.

use singular_model::RobotModel;

/// Which rows of the 6×n geometric Jacobian `(v; ω)` form the task (m ≤ 6 rows, in order).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TaskSpace {
    /// `rows[i]` selects row i of `(v_x, v_y, v_z, ω_x, ω_y, ω_z)`.
    pub rows: [bool; 6],
}

impl TaskSpace {
    /// All six rows.
    pub fn full() -> Self {
        TaskSpace { rows: [true; 6] }
    }
    /// `(v_x, v_y, ω_z)`: a planar arm in the x–y plane.
    pub fn planar() -> Self {
        TaskSpace {
            rows: [true, true, false, false, false, true],
        }
    }
    /// `(v_x, v_y, v_z)`: position only.
    pub fn position() -> Self {
        TaskSpace {
            rows: [true, true, true, false, false, false],
        }
    }
    /// Task dimension m.
    pub fn dim(&self) -> usize {
        self.rows.iter().filter(|r| **r).count()
    }
    /// Number of selected angular rows (ω).
    pub fn angular_dim(&self) -> usize {
        self.rows.iter().skip(3).filter(|r| **r).count()
    }
    /// True when all six rows are selected.
    pub fn is_full(&self) -> bool {
        self.rows.iter().all(|r| *r)
    }
    /// Indices (0..6) of the selected rows of the 6×n Jacobian, in task order.
    pub fn selected(&self) -> impl Iterator<Item = usize> + '_ {
        self.rows
            .iter()
            .enumerate()
            .filter(|(_, r)| **r)
            .map(|(i, _)| i)
    }
    /// Unit-scaling weight of Jacobian row `row` (0..6): `1/L` for linear rows, 1 for angular.
    pub fn weight(row: usize, characteristic_length: f64) -> f64 {
        if row < 3 {
            1.0 / characteristic_length
        } else {
            1.0
        }
    }
}

/// Thresholds and scales of the analysis (theory §4.4, §6.1; STAND-IN defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalysisParams {
    /// Characteristic length L (m) of the unit scaling W = diag(1/L,1/L,1/L,1,1,1); default
    /// `model.reach()` (0.55 m for the NTU arm). A non-positive or non-finite value is read as
    /// 1 m.
    pub characteristic_length: f64,
    /// Relative rank tolerance: σ̃_i counts as zero when σ̃_i ≤ `rank_tolerance` · max(1, σ̃_1)
    /// (scaled J̃, dimensionless). Default 1e-9: far above the ~1e-16 noise of an exactly
    /// singular J, far below any σ̃ a controller acts on.
    pub rank_tolerance: f64,
    /// Near-singular region: scaled σ̃_min below this (dimensionless; STAND-IN ε_i = 0.035,
    /// theory §6.1: reached at q2 ≈ 6° or q5 ≈ 80° on the stand-in arm).
    pub near_singular_threshold: f64,
    /// Boundary region: boundary indicator below this (dimensionless; STAND-IN ε_b = sin 5° =
    /// 0.0872). Also the "near zero" threshold of each normalised 3-1-2 factor (within about 5°
    /// of its zero set).
    pub boundary_threshold: f64,
}

impl AnalysisParams {
    /// Defaults for `model` (L = reach).
    pub fn for_model(model: &RobotModel) -> Self {
        AnalysisParams {
            characteristic_length: model.reach(),
            rank_tolerance: 1e-9,
            near_singular_threshold: 0.035,
            boundary_threshold: 5f64.to_radians().sin(),
        }
    }

    /// L as used by the analysis (1 m when the field is not a positive finite number).
    pub fn length(&self) -> f64 {
        let l = self.characteristic_length;
        if l.is_finite() && l > 0.0 {
            l
        } else {
            1.0
        }
    }
}
