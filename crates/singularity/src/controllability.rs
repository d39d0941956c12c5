//! Type-1 / Type-2 classification of a singular configuration (Mamunuzzaman and Mareczek (2023) Lemma 4.2 and the
//! direction-rotation test, theory §4.3). Analysis-time code: allocates.
//!
//! At a corank-1 singular q with singular pair (u_s, v_s):
//! * **(a) Lemma 4.2.** Φ = det J; g = ∇_qΦ · v_s. g = 0 on the singular set means null-space
//!   motion keeps the arm singular (internal motion exists): Type-1; otherwise Type-2. At
//!   corank 1, ∇Φ = ±(∏_{j<n} σ_j)·∇σ_s, so the test is done on the signed smallest singular
//!   value of the scaled J̃, `∂σ̃_s/∂q_k = ũ_sᵀ (∂J̃/∂q_k) ṽ_s` (analytic ∂J/∂q_k), which is
//!   dimensionless and also defined for non-square J; g itself is reported for square J. The
//!   Lemma is **degenerate** when ∇σ̃_s ≈ 0 (a repeated factor) or at corank ≥ 2 (then ∇Φ = 0
//!   identically): reported as [`ControllabilityType::Degenerate`] instead of guessing.
//! * **(b) Null step.** Along q ± h v_s, σ̃_min grows linearly (order 1) when the null motion
//!   leaves the singular set (Type-2) and at second order or not at all when it stays (Type-1);
//!   the order is estimated from h and h/2. The rotation of u_s after the step δ = 0.05 rad
//!   (theory table) and the growth of σ_min are reported.
//!
//! Verdict: Type-1 when (a) gives g ≈ 0 and (b) stays singular; Type-2 when (a) gives g ≠ 0 and
//! (b) grows linearly; `Degenerate` when the Lemma is degenerate or the two tests disagree;
//! `NotSingular` when q has full rank (project onto the singular set first).

use nalgebra::{DMatrix, DVector, Matrix6xX};
use singular_kinematics::{forward_kinematics, tip_jacobian, KinematicsData};
use singular_model::RobotModel;

use crate::adjugate::adjugate_from_svd;
use crate::svd::{svd_into, Svd};
use crate::{AnalysisParams, TaskSpace};

/// Verdict of [`controllability`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControllabilityType {
    /// Internal (self-)motion exists: null motion keeps the arm singular and can steer the
    /// singular direction (Mamunuzzaman and Mareczek (2023) Type-1; e.g. the shoulder s2 = 0).
    Type1,
    /// No internal motion: null motion leaves the singular set (e.g. the wrist, the NTU-like
    /// boundary).
    Type2,
    /// The Lemma is degenerate (repeated factor, ∇det J ≈ 0, corank ≥ 2) or the two tests
    /// disagree: no verdict (e.g. the ideal arm's boundary, s4²).
    Degenerate,
    /// The configuration has full rank.
    NotSingular,
}

/// Tolerances and steps of [`controllability_with`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllabilityParams {
    /// Null step δ of the direction-rotation test (rad). Default 0.05 (theory §4.3 table).
    pub null_step: f64,
    /// Step h of the growth-order estimate (rad); h/2 is used too. Default 1e-3: small enough
    /// for the linear term to dominate, large enough to stay far above rounding.
    pub order_step: f64,
    /// |∂σ̃_s/∂v_s| ≤ `lemma_tolerance`·max(1, σ̃_1) counts as zero (Type-1). Default 1e-7
    /// (exactly singular Type-1 points give ~1e-16; the Type-2 stand-in cases ≥ 1e-3).
    pub lemma_tolerance: f64,
    /// ‖∇σ̃_s‖ ≤ `degenerate_tolerance`·max(1, σ̃_1) makes the Lemma degenerate. Default 1e-7.
    pub degenerate_tolerance: f64,
}

impl Default for ControllabilityParams {
    fn default() -> Self {
        ControllabilityParams {
            null_step: 0.05,
            order_step: 1e-3,
            lemma_tolerance: 1e-7,
            degenerate_tolerance: 1e-7,
        }
    }
}

/// Result of [`controllability`]: the verdict and the numbers behind it.
#[derive(Debug, Clone)]
pub struct Controllability {
    /// The verdict.
    pub kind: ControllabilityType,
    /// min(m, n) − rank (scaled rank, `AnalysisParams::rank_tolerance`).
    pub corank: usize,
    /// Null vector v_s (raw J, unit, sign of the [`Svd`] convention).
    pub null_vector: DVector<f64>,
    /// Singular task direction u_s (raw J, task rows, world frame).
    pub singular_direction: DVector<f64>,
    /// ∇_q det J (square J only).
    pub det_gradient: Option<DVector<f64>>,
    /// Lemma 4.2 value g = ∇_q det J · v_s (square J only; theory §4.3 column "∇Φ·v_6").
    pub lemma_value: Option<f64>,
    /// ∇_q σ̃_s: gradient of the signed smallest scaled singular value (1/rad).
    pub sigma_gradient: DVector<f64>,
    /// ∇_q σ̃_s · v_s (1/rad): the Lemma in singular-value form.
    pub sigma_rate: f64,
    /// True when ‖∇σ̃_s‖ ≈ 0 or corank ≥ 2.
    pub lemma_degenerate: bool,
    /// Raw σ_min(q + δ v_s) − σ_min(q) at δ = `null_step`.
    pub sigma_growth: f64,
    /// Angle (rad) between u_s(q) and u_s(q + δ v_s).
    pub rotation_angle: f64,
    /// Estimated order p of σ̃_min(q ± h v_s) − σ̃_min(q) ~ h^p (∞ when it stays at rounding).
    pub growth_order: f64,
    /// Whether tests (a) and (b) agree.
    pub tests_agree: bool,
}

/// `(q) => Controllability` with default [`ControllabilityParams`].
pub fn controllability(
    model: &RobotModel,
    q: &DVector<f64>,
    task: TaskSpace,
    params: &AnalysisParams,
) -> Controllability {
    controllability_with(model, q, task, params, &ControllabilityParams::default())
}

/// One state's task Jacobians and SVDs.
struct Eval {
    raw: DMatrix<f64>,
    scaled: DMatrix<f64>,
    svd: Svd,
    svd_scaled: Svd,
}

fn evaluate(
    model: &RobotModel,
    kin: &mut KinematicsData,
    q: &DVector<f64>,
    task: TaskSpace,
    l: f64,
) -> Eval {
    forward_kinematics(model, kin, q);
    tip_jacobian(model, kin);
    let (raw, scaled) = task_rows(&kin.jacobian, task, l);
    let (m, n) = raw.shape();
    let mut svd = Svd::new(m, n);
    let mut svd_scaled = Svd::new(m, n);
    svd_into(&raw, &mut svd);
    svd_into(&scaled, &mut svd_scaled);
    Eval {
        raw,
        scaled,
        svd,
        svd_scaled,
    }
}

/// Task rows of a 6×n matrix, raw and scaled.
fn task_rows(j: &Matrix6xX<f64>, task: TaskSpace, l: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let rows: Vec<usize> = task.selected().collect();
    let n = j.ncols();
    let raw = DMatrix::from_fn(rows.len(), n, |r, c| {
        rows.get(r).map_or(0.0, |&row| j[(row, c)])
    });
    let scaled = DMatrix::from_fn(rows.len(), n, |r, c| {
        rows.get(r)
            .map_or(0.0, |&row| TaskSpace::weight(row, l) * j[(row, c)])
    });
    (raw, scaled)
}

/// `(q) => Controllability`: tests (a) and (b) of the module docs at q. Allocates.
pub fn controllability_with(
    model: &RobotModel,
    q: &DVector<f64>,
    task: TaskSpace,
    params: &AnalysisParams,
    cp: &ControllabilityParams,
) -> Controllability {
    let n = model.dof();
    let l = params.length();
    let mut kin = KinematicsData::new(model);
    let e0 = evaluate(model, &mut kin, q, task, l);
    let (m, _) = e0.raw.shape();
    let k = m.min(n);
    let rank = e0.svd_scaled.rank(params.rank_tolerance);
    let corank = k.saturating_sub(rank);
    let s = k.saturating_sub(1);
    let col = |mat: &DMatrix<f64>, i: usize| -> DVector<f64> {
        if i < mat.ncols() {
            mat.column(i).into_owned()
        } else {
            DVector::zeros(mat.nrows())
        }
    };
    let v_s = col(&e0.svd.v, s);
    let u_s = col(&e0.svd.u, s);
    let ut = col(&e0.svd_scaled.u, s);
    let vt = col(&e0.svd_scaled.v, s);
    let sigma1 = e0.svd_scaled.sigma_max().max(1.0);

    // (a) analytic gradients
    let mut dj = Matrix6xX::zeros(n);
    let mut sigma_gradient = DVector::zeros(n);
    let mut det_gradient = DVector::zeros(n);
    let square = m == n;
    let mut adj = DMatrix::zeros(m, m);
    if square {
        adjugate_from_svd(&e0.svd, &mut adj);
    }
    for kk in 0..n {
        singular_kinematics::jacobian_derivative(model, &kin, kk, &mut dj);
        let (dj_raw, dj_scaled) = task_rows(&dj, task, l);
        sigma_gradient[kk] = ut.dot(&(&dj_scaled * &vt));
        if square {
            // ∂ det J / ∂q_k = tr(adj(J) ∂J/∂q_k)
            det_gradient[kk] = (&adj * &dj_raw).trace();
        }
    }
    let sigma_rate = sigma_gradient.dot(&vt);
    let lemma_degenerate = corank >= 2 || sigma_gradient.norm() <= cp.degenerate_tolerance * sigma1;
    let lemma_type1 = sigma_rate.abs() <= cp.lemma_tolerance * sigma1;

    // (b) null steps
    let sigma_at = |kin: &mut KinematicsData, step: f64| -> f64 {
        let qs = q + &v_s * step;
        evaluate(model, kin, &qs, task, l).svd_scaled.sigma_min()
    };
    let s0 = e0.svd_scaled.sigma_min();
    let h = cp.order_step;
    let mean_growth = |kin: &mut KinematicsData, step: f64| -> f64 {
        0.5 * (sigma_at(kin, step) + sigma_at(kin, -step)) - s0
    };
    let g_h = mean_growth(&mut kin, h);
    let g_h2 = mean_growth(&mut kin, 0.5 * h);
    let noise = 1e-11 * sigma1;
    let growth_order = if g_h <= noise {
        f64::INFINITY
    } else {
        (g_h / g_h2.max(noise * 1e-3)).log2()
    };
    let stays_singular = growth_order >= 1.5;
    let e1 = evaluate(model, &mut kin, &(q + &v_s * cp.null_step), task, l);
    let u1 = col(&e1.svd.u, s);
    let rotation_angle = u_s.dot(&u1).abs().min(1.0).acos();
    let sigma_growth = e1.svd.sigma_min() - e0.svd.sigma_min();
    let _ = (&e0.scaled, &e1.raw, &e1.scaled);

    let tests_agree = lemma_type1 == stays_singular;
    let kind = if corank == 0 {
        ControllabilityType::NotSingular
    } else if lemma_degenerate || !tests_agree {
        ControllabilityType::Degenerate
    } else if lemma_type1 {
        ControllabilityType::Type1
    } else {
        ControllabilityType::Type2
    };
    Controllability {
        kind,
        corank,
        null_vector: v_s.clone(),
        singular_direction: u_s,
        det_gradient: square.then(|| det_gradient.clone()),
        lemma_value: square.then(|| det_gradient.dot(&v_s)),
        sigma_gradient,
        sigma_rate,
        lemma_degenerate,
        sigma_growth,
        rotation_angle,
        growth_order,
        tests_agree,
    }
}
