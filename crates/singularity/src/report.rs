//! The analysis stage: `(J, params) => SingularityReport`.

use nalgebra::{DMatrix, DVectorView};
use singular_kinematics::KinematicsData;
use singular_model::RobotModel;

use crate::adjugate::determinant_in_place;
use crate::classify::{classify_312, classify_generic, Classification, ReachModel};
use crate::structure312::ArmStructure;
use crate::svd::{svd_pair_into, svd_pair_update_into, Svd};
use crate::{AnalysisParams, TaskSpace};

/// Full report of one state, raw J (SI) and unit-scaled J̃ = W J.
#[derive(Debug, Clone)]
pub struct SingularityReport {
    /// SVD of the raw task Jacobian (m×n).
    pub raw: Svd,
    /// SVD of the scaled task Jacobian.
    pub scaled: Svd,
    /// Numerical rank (scaled): the number of σ̃_i > `rank_tolerance`·max(1, σ̃_1).
    pub rank: usize,
    /// σ_min raw (m/rad or rad/rad mixed units).
    pub sigma_min: f64,
    /// σ_min scaled (dimensionless).
    pub sigma_min_scaled: f64,
    /// w = Π σ_i (raw) (= |det J| when square).
    pub manipulability: f64,
    /// w scaled.
    pub manipulability_scaled: f64,
    /// κ = σ_1/σ_min (raw), `f64::INFINITY` when σ_min is an exact zero to working precision
    /// (at or below [`Svd::null_level`]).
    pub condition_number: f64,
    /// 1/κ ∈ [0, 1] (scaled); 0 when σ̃_min is an exact zero (or for a zero matrix).
    pub inverse_condition_scaled: f64,
    /// det J for square task Jacobians (raw): the closed form s2·c5·f1·f2 for detected 3-1-2
    /// arms (equal to the LU value to ~1e-15), LU with partial pivoting otherwise.
    pub det: Option<f64>,
    /// Classification.
    pub classification: Classification,
    /// False when the Jacobian held non-finite entries (read as 0 for this report).
    pub input_finite: bool,
}

impl SingularityReport {
    /// Buffers for an m×n task Jacobian (a regular, all-zero report).
    pub fn new(m: usize, n: usize) -> Self {
        SingularityReport {
            raw: Svd::new(m, n),
            scaled: Svd::new(m, n),
            rank: 0,
            sigma_min: 0.0,
            sigma_min_scaled: 0.0,
            manipulability: 0.0,
            manipulability_scaled: 0.0,
            condition_number: f64::INFINITY,
            inverse_condition_scaled: 0.0,
            det: (m == n).then_some(0.0),
            classification: Classification::regular(),
            input_finite: true,
        }
    }

    /// Number of vanishing singular values: min(m, n) − rank.
    pub fn corank(&self) -> usize {
        self.raw.sigma.len().saturating_sub(self.rank)
    }

    /// Singular task directions: the raw u_i for i ≥ rank (world frame, task rows), the
    /// directions the end effector cannot move in.
    pub fn singular_task_directions(&self) -> impl Iterator<Item = DVectorView<'_, f64>> + '_ {
        self.raw.task_directions(self.rank)
    }

    /// Null joint directions: the raw v_i for i ≥ rank (the null space, including the
    /// redundancy null space when n > m).
    pub fn null_joint_directions(&self) -> impl Iterator<Item = DVectorView<'_, f64>> + '_ {
        self.raw.joint_directions(self.rank)
    }

    /// `(σ_i, u_i, v_i)` (raw) for the vanishing singular values, i in rank..min(m, n).
    pub fn vanishing(
        &self,
    ) -> impl Iterator<Item = (f64, DVectorView<'_, f64>, DVectorView<'_, f64>)> + '_ {
        self.raw.singular_triples(self.rank)
    }
}

/// Buffers of the analysis, sized once from the model and the task space.
#[derive(Debug, Clone)]
pub struct SingularityData {
    /// The task Jacobian (m×n) of the last analysis.
    pub task_jacobian: DMatrix<f64>,
    /// The unit-scaled task Jacobian J̃ = W J (m×n) of the last analysis.
    pub scaled_jacobian: DMatrix<f64>,
    /// The report of the last analysis.
    pub report: SingularityReport,
    /// The task space this data was sized for.
    pub task: TaskSpace,
    /// The 3-1-2 structure, when detected (full task, 6-DOF arms only).
    pub arm: Option<ArmStructure>,
    /// The generic reach test (used when `arm` is `None`).
    pub reach: ReachModel,
    /// Continuation mode (default true): each analysis starts its Jacobi sweeps from the
    /// previous V (raw and scaled), about half the rotations along a trajectory. The report
    /// differs from a cold start only by rounding and, for repeated singular values, by the basis
    /// inside their subspace (which then continues smoothly from the previous step). Set false
    /// for an analysis that is a pure function of J.
    pub warm_start: bool,
    lu: DMatrix<f64>,
}

impl SingularityData {
    /// Allocates for `model` and `task`, detects the 3-1-2 structure ([`ArmStructure::detect`],
    /// full task only) and builds the generic reach test.
    pub fn new(model: &RobotModel, task: TaskSpace) -> Self {
        let m = task.dim();
        let n = model.dof();
        let arm = if task.is_full() {
            ArmStructure::detect(model)
        } else {
            None
        };
        SingularityData {
            task_jacobian: DMatrix::zeros(m, n),
            scaled_jacobian: DMatrix::zeros(m, n),
            report: SingularityReport::new(m, n),
            task,
            arm,
            reach: ReachModel::new(model, task),
            warm_start: true,
            lu: DMatrix::zeros(m, n),
        }
    }
}

/// `(J, params) => report`: SVD of the raw and scaled task Jacobian, measures, classification.
/// Prerequisite: `singular_kinematics::tip_jacobian` (and `forward_kinematics`) at the same q.
///
/// Stored in `data.report` (and `data.task_jacobian`, `data.scaled_jacobian`). No allocation
/// after [`SingularityData::new`], no panic, finite values everywhere (`condition_number` may be
/// `f64::INFINITY`; non-finite Jacobian entries are read as 0 and flagged in `input_finite`).
pub fn analyze(
    model: &RobotModel,
    kin: &KinematicsData,
    params: &AnalysisParams,
    data: &mut SingularityData,
) {
    let _ = model;
    let (m, n) = data.task_jacobian.shape();
    let l = params.length();
    // task rows and their scaled copy
    let mut finite = true;
    for (r, row) in data.task.selected().enumerate().take(m) {
        let w = TaskSpace::weight(row, l);
        for c in 0..n {
            let mut x = kin.jacobian.get((row, c)).copied().unwrap_or(0.0);
            if !x.is_finite() {
                finite = false;
                x = 0.0;
            }
            if let Some(t) = data.task_jacobian.get_mut((r, c)) {
                *t = x;
            }
            if let Some(t) = data.scaled_jacobian.get_mut((r, c)) {
                *t = w * x;
            }
        }
    }
    let rep = &mut data.report;
    rep.input_finite = finite;
    if data.warm_start && finite {
        svd_pair_update_into(
            &data.task_jacobian,
            &data.scaled_jacobian,
            &mut rep.raw,
            &mut rep.scaled,
        );
    } else {
        svd_pair_into(
            &data.task_jacobian,
            &data.scaled_jacobian,
            &mut rep.raw,
            &mut rep.scaled,
        );
    }

    // measures
    let k = m.min(n);
    rep.rank = rep.scaled.rank(params.rank_tolerance);
    rep.sigma_min = rep.raw.sigma_min();
    rep.sigma_min_scaled = rep.scaled.sigma_min();
    rep.manipulability = rep.raw.sigma.iter().product();
    rep.manipulability_scaled = rep.scaled.sigma.iter().product();
    // σ at or below the null level (2·max(m,n)·ε·σ_1) is an exact zero to working precision
    let s1 = rep.raw.sigma_max();
    rep.condition_number = if rep.sigma_min > rep.raw.null_level() && rep.sigma_min > 0.0 {
        s1 / rep.sigma_min
    } else {
        f64::INFINITY
    };
    let s1s = rep.scaled.sigma_max();
    rep.inverse_condition_scaled = if s1s > 0.0 && rep.sigma_min_scaled > rep.scaled.null_level() {
        (rep.sigma_min_scaled / s1s).clamp(0.0, 1.0)
    } else {
        0.0
    };
    // 3-1-2 arms: the closed form s2·c5·f1·f2 is det J (to ~1e-15); others: LU
    let factors = data.arm.as_ref().map(|arm| arm.factors(&kin.q));
    rep.det = match (&factors, m == n) {
        (Some(f), true) if finite => Some(f.product()),
        (_, true) => {
            data.lu.copy_from(&data.task_jacobian);
            let d = determinant_in_place(&mut data.lu);
            Some(if d.is_finite() { d } else { 0.0 })
        }
        _ => None,
    };

    // classification: boundary first, then internal
    let deficient = rep.rank < k;
    rep.classification = match (&data.arm, &factors) {
        (Some(arm), Some(f)) => classify_312(arm, f, rep.sigma_min_scaled, deficient, params),
        _ => classify_generic(
            data.reach.indicator(kin),
            rep.sigma_min_scaled,
            deficient,
            params,
        ),
    };
}
