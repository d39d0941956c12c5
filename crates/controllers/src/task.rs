//! Task rows, unit scaling and tracking errors shared by every controller.
//!
//! The task Jacobian is the row selection of the 6×n world Jacobian `(v; ω)`. Scaling is
//! `W = diag(1/L, 1/L, 1/L, 1, 1, 1)` restricted to the task rows (theory §2, §4.4):
//! every velocity-level method inverts `J̃ = W J` and maps `ẋ̃ = W ẋ`, so that `q̇ = J̃# ẋ̃` and
//! thresholds apply to the scaled σ̃ of the analysis.

use nalgebra::{DMatrix, DVector, Rotation3, Vector3, Vector6};
use serde::{Deserialize, Serialize};
use singular_analysis::TaskSpace;

use crate::goal::trajectory::{stack, Reference};
use crate::orientation::orientation_error;

/// Which task rows a controller uses (serde: `task = "full"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TaskSelection {
    /// All six rows `(v; ω)`.
    #[default]
    Full,
    /// `(v_x, v_y, ω_z)`: planar arms in the x–y plane.
    Planar,
    /// `(v_x, v_y, v_z)`: position only.
    Position,
    /// `(v_x, v_y)`: planar position (planar 2R).
    PlanarPosition,
}

impl TaskSelection {
    /// The row mask.
    pub fn task_space(self) -> TaskSpace {
        match self {
            TaskSelection::Full => TaskSpace::full(),
            TaskSelection::Planar => TaskSpace::planar(),
            TaskSelection::Position => TaskSpace {
                rows: [true, true, true, false, false, false],
            },
            TaskSelection::PlanarPosition => TaskSpace {
                rows: [true, true, false, false, false, false],
            },
        }
    }
}

/// Row selection and scaling of one task: `rows[i]` is the 6-vector index of task row i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskMap {
    rows: [usize; 6],
    m: usize,
    space: TaskSpace,
}

impl TaskMap {
    /// From a row mask.
    pub fn new(space: TaskSpace) -> Self {
        let mut rows = [0usize; 6];
        let mut m = 0;
        for (i, on) in space.rows.iter().enumerate() {
            if *on {
                rows[m] = i;
                m += 1;
            }
        }
        TaskMap { rows, m, space }
    }

    /// Task dimension m.
    pub fn dim(&self) -> usize {
        self.m
    }

    /// The row mask.
    pub fn space(&self) -> TaskSpace {
        self.space
    }

    /// 6-vector indices of the task rows, in order.
    pub fn rows(&self) -> &[usize] {
        self.rows.get(..self.m).unwrap_or(&[])
    }

    /// W entry of task row i: `1/L` for linear rows, 1 for angular rows.
    #[inline]
    pub fn weight(&self, i: usize, length: f64) -> f64 {
        match self.rows.get(i) {
            Some(&r) if r < 3 => 1.0 / length,
            _ => 1.0,
        }
    }

    /// `(J 6×n) => J_task (m×n)`, optionally scaled by W. `out` must be m×n.
    pub fn jacobian(
        &self,
        j6: &nalgebra::Matrix6xX<f64>,
        length: Option<f64>,
        out: &mut DMatrix<f64>,
    ) {
        let m = self.m.min(out.nrows());
        if m == 0 || out.nrows() != m {
            return;
        }
        let mut w = [1.0f64; 6];
        for (i, wi) in w.iter_mut().enumerate().take(m) {
            *wi = length.map_or(1.0, |l| self.weight(i, l));
        }
        let rows = self.rows();
        // column-major: one 6-row column of J per m-row column of the output
        for (oc, jc) in out
            .as_mut_slice()
            .chunks_exact_mut(m)
            .zip(j6.as_slice().chunks_exact(6))
        {
            for ((o, &r), wi) in oc.iter_mut().zip(rows).zip(&w) {
                if let Some(x) = jc.get(r) {
                    *o = x * wi;
                }
            }
        }
    }

    /// `(v 6) => v_task (m)`, optionally scaled by W. `out` must have length ≥ m.
    pub fn select(&self, v: &Vector6<f64>, length: Option<f64>, out: &mut DVector<f64>) {
        for (i, &r) in self.rows().iter().enumerate() {
            if i >= out.len() {
                break;
            }
            let w = length.map_or(1.0, |l| self.weight(i, l));
            out[i] = v[r] * w;
        }
    }

    /// `(v_task m) => v 6` (unselected rows 0), optionally unscaling by W⁻¹.
    pub fn expand(&self, v: &DVector<f64>, length: Option<f64>) -> Vector6<f64> {
        let mut out = Vector6::zeros();
        for (i, &r) in self.rows().iter().enumerate() {
            if let Some(x) = v.get(i) {
                let w = length.map_or(1.0, |l| self.weight(i, l));
                out[r] = x / w;
            }
        }
        out
    }
}

/// Tracking error of one step, world frame: `e = (p_d − p; log(R_d Rᵀ))` and
/// `ė = ẋ_d − ẋ`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingError {
    /// `(e_p; e_o)` (m; rad).
    pub pose: Vector6<f64>,
    /// `ẋ_d − J q̇` (m/s; rad/s).
    pub twist: Vector6<f64>,
}

impl TrackingError {
    /// `(p, R, ẋ, reference) => error`.
    pub fn new(
        position: &Vector3<f64>,
        rotation: &Rotation3<f64>,
        twist: &Vector6<f64>,
        reference: &Reference,
    ) -> Self {
        let ep = reference.position - position;
        let eo = orientation_error(rotation, &reference.rotation);
        TrackingError {
            pose: stack(&ep, &eo),
            twist: reference.twist() - twist,
        }
    }

    /// `‖e_p‖` (m).
    pub fn position_norm(&self) -> f64 {
        self.pose.fixed_rows::<3>(0).norm()
    }

    /// `‖e_o‖` (rad).
    pub fn orientation_norm(&self) -> f64 {
        self.pose.fixed_rows::<3>(3).norm()
    }

    /// Position and orientation error norms restricted to the task rows: rows outside the task
    /// (e.g. z and roll/pitch for a planar arm) are not controlled and not reported.
    pub fn task_norms(&self, map: &TaskMap) -> (f64, f64) {
        let (mut p, mut o) = (0.0, 0.0);
        for &r in map.rows() {
            if r < 3 {
                p += self.pose[r] * self.pose[r];
            } else {
                o += self.pose[r] * self.pose[r];
            }
        }
        (p.sqrt(), o.sqrt())
    }
}

/// Current tip position, rotation and twist from the kinematics.
pub(crate) fn tip_state(
    kin: &singular_kinematics::KinematicsData,
) -> (Vector3<f64>, Rotation3<f64>, Vector6<f64>) {
    let iso = kin.world_from_tip;
    (
        iso.translation.vector,
        iso.rotation.to_rotation_matrix(),
        kin.tip_twist,
    )
}
