//! Joint position limits inside the control law, for every controller kind: saturation in the
//! null space (after F. Flacco, A. De Luca and O. Khatib, "Motion control of redundant robots
//! under joint constraints: saturation in the null space", 2012).
//!
//! Each limited joint i has a kept interval `[q_lo,i, q_hi,i]`, its URDF limits moved inwards by
//! the margin `m_i = min(`[`STOP_MARGIN`]`, (upper − lower)/4)` (rad or m). From it:
//!
//! ```text
//! velocity bounds   q̇_hi,i = clamp(k_q (q_hi,i − q_i), ±q̇_max,i)
//!                   q̇_lo,i = clamp(k_q (q_lo,i − q_i), ±q̇_max,i)       (k_q = STOP_RATE, 1/s)
//! acceleration      q̈_hi,i = k_a (q̇_hi,i − q̇_i),  q̈_lo,i = k_a (q̇_lo,i − q̇_i)  (k_a = STOP_ACCEL_RATE, 1/s)
//! ```
//!
//! (the torque bound makes a joint at its bound a critically damped second-order approach,
//! `ω² = k_a k_q`, `2ζω = k_a`, ζ = 1 for the defaults). A command `c` (q̇ of a velocity law, or
//! the q̈ = M⁻¹(τ − b − g − D q̇) a torque law would produce) is then repaired joint by joint,
//! the worst violation first (at most n passes):
//!
//! ```text
//! c_i ← clamp(c_i, lo_i, hi_i),  δ = new c_i − old c_i,  i joins the held set H
//! c_F ← c_F + J̃_Fᵀ (J̃_F J̃_Fᵀ + λ² I)⁻¹ (−J̃_i δ)      (F: joints not held, λ = STOP_DAMPING on σ̃)
//! ```
//!
//! so the task motion the held joint loses is re-solved in the remaining joints (damped, so a
//! re-solve near a singularity of the remaining joints stays bounded). A torque command becomes
//! `τ ← τ + M Δq̈` with the total change Δq̈, which produces exactly that q̈ on the model. The
//! method's own handling of singular directions is untouched: only the residual of the held
//! joints is redistributed.

use nalgebra::{DMatrix, DVector, Matrix6, Vector6};
use singular_model::RobotModel;

use crate::linalg::{cholesky, cholesky_solve, MAX_TASK};

/// How far inside its URDF limits a joint is held (rad or m), at most a quarter of its range.
/// [STAND-IN]
pub const STOP_MARGIN: f64 = 0.02;
/// Rate k_q of the velocity bound towards a stop (1/s). [STAND-IN]
pub const STOP_RATE: f64 = 10.0;
/// Rate k_a at which a torque law's joint acceleration follows the velocity bound (1/s).
/// [STAND-IN]
pub const STOP_ACCEL_RATE: f64 = 40.0;
/// Damping λ of the re-solve in the remaining joints (on the scaled σ̃). [STAND-IN]
pub const STOP_DAMPING: f64 = 0.05;

/// The kept joint intervals and the buffers of the repair, sized once for a model.
#[derive(Debug, Clone)]
pub(crate) struct JointStops {
    /// Lower limit + margin (−∞ for a joint without limits).
    lower: Vec<f64>,
    /// Upper limit − margin (+∞ for a joint without limits).
    upper: Vec<f64>,
    /// Some joint has finite limits.
    any: bool,
    held: Vec<bool>,
    lo: DVector<f64>,
    hi: DVector<f64>,
    /// The joint accelerations of a torque command, then the change applied to them.
    qdd: DVector<f64>,
    total: DVector<f64>,
    delta: DVector<f64>,
}

impl JointStops {
    /// From the model's position limits.
    pub fn from_model(model: &RobotModel) -> Self {
        let n = model.dof();
        let (mut lower, mut upper) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for j in model.joints() {
            let (lo, hi) = (j.limits.lower, j.limits.upper);
            if lo.is_finite() && hi.is_finite() && hi > lo {
                let m = STOP_MARGIN.min(0.25 * (hi - lo));
                lower.push(lo + m);
                upper.push(hi - m);
            } else {
                lower.push(f64::NEG_INFINITY);
                upper.push(f64::INFINITY);
            }
        }
        JointStops {
            any: lower.iter().any(|x| x.is_finite()),
            lower,
            upper,
            held: vec![false; n],
            lo: DVector::zeros(n),
            hi: DVector::zeros(n),
            qdd: DVector::zeros(n),
            total: DVector::zeros(n),
            delta: DVector::zeros(n),
        }
    }

    /// `(q_i, q̇_max,i) => (q̇_lo,i, q̇_hi,i)`: the velocity bounds of joint i.
    fn velocity_bounds(&self, i: usize, q: f64, qd_max: f64) -> (f64, f64) {
        let hi = (STOP_RATE * (self.upper[i] - q)).min(qd_max).max(-qd_max);
        let lo = (STOP_RATE * (self.lower[i] - q)).max(-qd_max).min(qd_max);
        (lo, hi.max(lo))
    }

    /// `(q, q̇_cmd, J̃, q̇_max) => q̇_cmd` within the velocity bounds, the task motion of the held
    /// joints re-solved in the others. Returns the number of joints held.
    pub fn hold_velocity(
        &mut self,
        q: &DVector<f64>,
        qd_cmd: &mut DVector<f64>,
        j: &DMatrix<f64>,
        qd_max: &[f64],
    ) -> usize {
        if !self.any || q.len() != qd_cmd.len() || q.len() != self.lower.len() {
            return 0;
        }
        for i in 0..q.len() {
            let (lo, hi) = self.velocity_bounds(i, q[i], qd_max[i]);
            self.lo[i] = lo;
            self.hi[i] = hi;
        }
        self.total.fill(0.0);
        self.repair(qd_cmd, j)
    }

    /// `(q, q̇, τ, b + g + D q̇, M, chol M, J̃, q̇_max) => τ` whose joint accelerations on the
    /// model are within the acceleration bounds, the task acceleration of the held joints
    /// re-solved in the others (`τ += M Δq̈`). `q̇_max` bounds the velocity a joint is driven to
    /// (`inf` for none; the tight velocity limits of `JointLimitSet`), so a slow joint is
    /// saturated on its own as in the velocity laws. Returns the number of joints held.
    #[allow(clippy::too_many_arguments)]
    pub fn hold_torque(
        &mut self,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        tau: &mut DVector<f64>,
        bias: &DVector<f64>,
        mass: &DMatrix<f64>,
        chol: &DMatrix<f64>,
        j: &DMatrix<f64>,
        qd_max: &[f64],
    ) -> usize {
        let n = self.lower.len();
        let capped = qd_max.iter().any(|v| v.is_finite());
        if !(self.any || capped)
            || q.len() != n
            || qd.len() != n
            || tau.len() != n
            || bias.len() != n
            || qd_max.len() != n
        {
            return 0;
        }
        for i in 0..n {
            let (lo, hi) = self.velocity_bounds(i, q[i], qd_max[i]);
            self.lo[i] = STOP_ACCEL_RATE * (lo - qd[i]);
            self.hi[i] = STOP_ACCEL_RATE * (hi - qd[i]);
        }
        for i in 0..n {
            self.qdd[i] = tau[i] - bias[i];
        }
        singular_kinematics::cholesky_solve_in_place(chol, &mut self.qdd);
        self.total.fill(0.0);
        // (an empty vector does not allocate)
        let mut qdd = std::mem::replace(&mut self.qdd, DVector::zeros(0));
        let held = self.repair(&mut qdd, j);
        self.qdd = qdd;
        if held > 0 {
            // τ += M Δq̈
            for r in 0..n {
                let mut s = 0.0;
                for c in 0..n {
                    s += mass[(r, c)] * self.total[c];
                }
                tau[r] += s;
            }
        }
        held
    }

    /// `(c, J̃, [lo, hi]) => c` within the bounds, worst violation first; the change is also
    /// summed into `total`. Returns the number of joints held.
    fn repair(&mut self, c: &mut DVector<f64>, j: &DMatrix<f64>) -> usize {
        let n = c.len();
        self.held.fill(false);
        let mut count = 0;
        for _pass in 0..n {
            let mut worst = None;
            let mut worst_excess = 0.0;
            for i in 0..n {
                if self.held[i] {
                    continue;
                }
                let excess = (c[i] - self.hi[i]).max(self.lo[i] - c[i]);
                if excess > worst_excess {
                    worst_excess = excess;
                    worst = Some(i);
                }
            }
            let Some(i) = worst else {
                break;
            };
            let target = c[i].clamp(self.lo[i], self.hi[i]);
            let d = target - c[i];
            c[i] = target;
            self.total[i] += d;
            self.held[i] = true;
            count += 1;
            if self.resolve_in_free(j, i, d) {
                for k in 0..n {
                    if !self.held[k] {
                        c[k] += self.delta[k];
                        self.total[k] += self.delta[k];
                    }
                }
            }
        }
        count
    }

    /// `(J̃, i, δ) => delta_F = J̃_Fᵀ (J̃_F J̃_Fᵀ + λ² I)⁻¹ (−J̃_i δ)` on the joints not held.
    /// Returns false when nothing is free or the system did not factor.
    fn resolve_in_free(&mut self, j: &DMatrix<f64>, i: usize, d: f64) -> bool {
        let (m, n) = (j.nrows().min(MAX_TASK), j.ncols());
        if n != self.held.len() || self.held.iter().all(|h| *h) {
            return false;
        }
        let mut a = Matrix6::zeros();
        for r in 0..m {
            for s in 0..=r {
                let mut sum = 0.0;
                for k in 0..n {
                    if !self.held[k] {
                        sum += j[(r, k)] * j[(s, k)];
                    }
                }
                a[(r, s)] = sum;
                a[(s, r)] = sum;
            }
            a[(r, r)] += STOP_DAMPING * STOP_DAMPING;
        }
        let mut y = Vector6::zeros();
        for r in 0..m {
            y[r] = -j[(r, i)] * d;
        }
        if !cholesky(&mut a, m) {
            return false;
        }
        cholesky_solve(&a, m, &mut y);
        for k in 0..n {
            self.delta[k] = if self.held[k] {
                0.0
            } else {
                (0..m).map(|r| j[(r, k)] * y[r]).sum()
            };
        }
        true
    }
}
