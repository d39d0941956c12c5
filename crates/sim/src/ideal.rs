//! [`IdealEnv`]: the model's own dynamics integrated with RK4: no contacts, no solver, joint
//! stops only when asked for. The reference that the rapier engine is compared against, and
//! the one ideal plant of the workspace (the controllers' tests and tables run on it).

use nalgebra::{DMatrix, DVector, Isometry3};
use singular_kinematics::{
    cholesky_factor, cholesky_solve_in_place, forward_dynamics, forward_kinematics, mass_matrix,
    world_from_link, DynamicsData, KinematicsData,
};
use singular_model::{LinkId, RobotModel};

use crate::environment::{check_len, check_state, fit};
use crate::{Actuation, Contact, Environment, SimError, StepReport};

/// Settings of the ideal engine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdealOptions {
    /// Time step (s). Default 1 ms.
    pub dt: f64,
    /// Inelastic position stops at the model's joint limits. Default false.
    ///
    /// An active stop holds its joint with the dynamically consistent reaction (inside every
    /// RK4 stage, `q̈ ← q̈ − M⁻¹ e_i q̈_i / (M⁻¹)_ii` for a joint at a limit accelerating
    /// outwards: the other joints feel it through M⁻¹), and reaching a stop after a step clamps
    /// q and applies the matching inelastic impulse `q̇ ← q̇ − M⁻¹ e_i q̇_i / (M⁻¹)_ii`. In
    /// velocity mode a stop clamps q and the outward velocity.
    pub position_limits: bool,
}

impl Default for IdealOptions {
    fn default() -> Self {
        IdealOptions {
            dt: 1e-3,
            position_limits: false,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Torque,
    Velocity,
}

/// Most RK4 sub-steps one step is split into (see `IdealEnv::substeps`).
pub const MAX_SUBSTEPS: usize = 64;

/// The model integrated exactly as the controllers see it.
///
/// - Torque mode: `q̈ = M(q)⁻¹ (τ − b(q, q̇) − g(q) − D q̇)` (CRBA + RNEA + Cholesky from the
///   `kinematics` crate, `D` the URDF `<dynamics damping>`), classical RK4 with the torque held
///   over the step. Local error O(dt⁵): at 1 ms it is the reference for the rapier engine. With
///   damping, the step is split into as many RK4 sub-steps as keep the damping's stiffness
///   inside RK4's stability interval (at most 64, `MAX_SUBSTEPS`); without, it is one step.
///   Damping stiffer than 64 sub-steps can hold (light links with heavy damping, as on some
///   published hands) diverges: the step returns [`SimError::NonFiniteState`] and leaves the
///   state it started from.
/// - Velocity mode: ideal tracking, `q̇ = q̇_cmd` (clamped to the velocity limits) and
///   `q ← q + dt q̇` (exact for a held command).
///
/// Joint dry friction (URDF `<dynamics friction>`, N·m or N), torque mode only: after the
/// RK4 step, the friction torques `F` are the box-bounded solution `|Fᵢ| ≤ fᵢ` that stops as
/// many frictional joints as the bound allows: `q̇⁺ = q̇* + W F` with `W = dt (M + ½dt D)⁻¹`
/// (the response of the step's end velocity to a torque held over the step, damping
/// included to second order), `Fᵢ = −fᵢ sign(q̇⁺ᵢ)` on a sliding joint and `q̇⁺ᵢ = 0` with
/// `|Fᵢ| ≤ fᵢ` on a sticking one, solved by projected Gauss–Seidel on the coupled system
/// (as rapier's solver does with its per-DoF friction rows, impulse bound `fᵢ dt`); the held
/// torque moves q by `½dt W F`, so a sticking joint does not creep. Skipped entirely when
/// every friction is 0. Velocity mode tracks the command exactly, friction or not.
///
/// Joint position limits: inelastic stops with [`IdealOptions::position_limits`], otherwise
/// none. Not modelled: contacts.
pub struct IdealEnv {
    model: RobotModel,
    link_ids: Vec<LinkId>,
    kin: KinematicsData,
    dyn_: DynamicsData,
    /// Kinematics at the current state, for [`Environment::world_from_links`].
    kin_now: KinematicsData,
    q: DVector<f64>,
    qd: DVector<f64>,
    time: f64,
    dt: f64,
    mode: Mode,
    tau: Vec<f64>,
    qd_cmd: Vec<f64>,
    actuation: Actuation,
    // RK4 scratch, sized once
    tau_eff: DVector<f64>,
    q_stage: DVector<f64>,
    qd_stage: DVector<f64>,
    k_q: [DVector<f64>; 4],
    k_v: [DVector<f64>; 4],
    q_new: DVector<f64>,
    qd_new: DVector<f64>,
    /// The state at the start of a split step, restored if a sub-step fails.
    q_start: DVector<f64>,
    qd_start: DVector<f64>,
    /// Scratch for the damping stiffness bound (a column of M⁻¹).
    unit: DVector<f64>,
    /// Whether any joint has viscous damping (then the step may be split, see `substeps`).
    damped: bool,
    /// Whether any joint has dry friction (then the step ends with `friction_stage`).
    frictional: bool,
    /// The friction stage's response matrix `W = dt (M + ½dt D)⁻¹` (n×n).
    w: DMatrix<f64>,
    /// The friction stage's torques F (n).
    f_torque: DVector<f64>,
    // joint stops
    stops: bool,
    lower: Vec<f64>,
    upper: Vec<f64>,
    /// `M⁻¹ e_i`, the column of a stop reaction.
    col: DVector<f64>,
}

impl IdealEnv {
    /// An ideal engine for `model` at q = 0, q̇ = 0 (gravity: `model.gravity()`).
    pub fn new(model: &RobotModel, options: &IdealOptions) -> Result<Self, SimError> {
        if !(options.dt.is_finite() && options.dt > 0.0) {
            return Err(SimError::InvalidOption {
                name: "dt",
                message: format!("must be finite and > 0 (got {})", options.dt),
            });
        }
        let n = model.dof();
        let link_ids = model
            .links()
            .iter()
            .filter_map(|l| model.link_id(&l.name))
            .collect();
        let z = || DVector::zeros(n);
        let model_damped = model.joints().iter().any(|j| j.damping != 0.0);
        let mut env = IdealEnv {
            model: model.clone(),
            link_ids,
            kin: KinematicsData::new(model),
            dyn_: DynamicsData::new(model),
            kin_now: KinematicsData::new(model),
            q: z(),
            qd: z(),
            time: 0.0,
            dt: options.dt,
            mode: Mode::Torque,
            tau: vec![0.0; n],
            qd_cmd: vec![0.0; n],
            actuation: Actuation::default(),
            tau_eff: z(),
            q_stage: z(),
            qd_stage: z(),
            k_q: [z(), z(), z(), z()],
            k_v: [z(), z(), z(), z()],
            q_new: z(),
            qd_new: z(),
            q_start: z(),
            qd_start: z(),
            unit: z(),
            damped: model_damped,
            frictional: model.joints().iter().any(|j| j.friction > 0.0),
            w: DMatrix::zeros(n, n),
            f_torque: z(),
            stops: options.position_limits,
            lower: model.lower_limits().collect(),
            upper: model.upper_limits().collect(),
            col: z(),
        };
        forward_kinematics(&env.model, &mut env.kin_now, &env.q);
        Ok(env)
    }

    /// The model this engine integrates.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// `(q_stage, q̇_stage) => (k_q[s], k_v[s]) = (q̇, q̈)`.
    fn derivative(&mut self, s: usize) -> Result<(), SimError> {
        // a stage that left the finite numbers (a sub-step count too small for the damping's
        // stiffness) is reported as such, not as the NaN mass matrix it would give
        if let Some(joint) = first_non_finite(&self.q_stage, &self.qd_stage) {
            return Err(SimError::NonFiniteState {
                time: self.time,
                joint,
            });
        }
        forward_kinematics(&self.model, &mut self.kin, &self.q_stage);
        for ((te, &t), (j, &v)) in self
            .tau_eff
            .iter_mut()
            .zip(&self.tau)
            .zip(self.model.joints().iter().zip(self.qd_stage.iter()))
        {
            *te = t - j.damping * v;
        }
        forward_dynamics(
            &self.model,
            &self.kin,
            &mut self.dyn_,
            &self.qd_stage,
            &self.tau_eff,
        )
        .map_err(|e| SimError::SingularMassMatrix {
            time: self.time,
            pivot: e.pivot,
        })?;
        self.k_q[s].copy_from(&self.qd_stage);
        self.k_v[s].copy_from(&self.dyn_.qdd);
        if self.stops {
            self.stop_reaction(s);
        }
        Ok(())
    }

    /// The reaction of the active joint stops on `k_v[s]` at the stage state (the factor of M
    /// is the stage's): a joint at or beyond a limit whose acceleration points outwards is
    /// held, `q̈ ← q̈ − M⁻¹ e_i q̈_i / (M⁻¹)_ii`; three passes, as one hold can push another
    /// joint into its stop.
    fn stop_reaction(&mut self, s: usize) {
        for _pass in 0..3 {
            let mut any = false;
            for i in 0..self.q_stage.len() {
                let (x, a) = (self.q_stage[i], self.k_v[s][i]);
                if (x >= self.upper[i] && a > 0.0) || (x <= self.lower[i] && a < 0.0) {
                    any = true;
                    self.col.fill(0.0);
                    self.col[i] = 1.0;
                    singular_kinematics::cholesky_solve_in_place(&self.dyn_.chol, &mut self.col);
                    let mii = self.col[i];
                    if mii > 0.0 {
                        self.k_v[s].axpy(-a / mii, &self.col, 1.0);
                    }
                }
            }
            if !any {
                break;
            }
        }
    }

    /// Inelastic stop after a torque step: clamp q to the limits and remove the outward
    /// velocity of a stopped joint by the dynamically consistent impulse
    /// `q̇ ← q̇ − M⁻¹ e_i q̇_i / (M⁻¹)_ii` (M at the clamped state).
    fn stop_impulse(&mut self) {
        let mut factored = false;
        for i in 0..self.q.len() {
            let (lo, hi) = (self.lower[i], self.upper[i]);
            let out = if self.q[i] > hi {
                self.q[i] = hi;
                self.qd[i] > 0.0
            } else if self.q[i] < lo {
                self.q[i] = lo;
                self.qd[i] < 0.0
            } else {
                (self.q[i] >= hi && self.qd[i] > 0.0) || (self.q[i] <= lo && self.qd[i] < 0.0)
            };
            if !out {
                continue;
            }
            if !factored {
                forward_kinematics(&self.model, &mut self.kin, &self.q);
                singular_kinematics::mass_matrix(&self.model, &self.kin, &mut self.dyn_);
                if singular_kinematics::cholesky_factor(&mut self.dyn_).is_err() {
                    self.qd[i] = 0.0;
                    continue;
                }
                factored = true;
            }
            self.col.fill(0.0);
            self.col[i] = 1.0;
            singular_kinematics::cholesky_solve_in_place(&self.dyn_.chol, &mut self.col);
            let mii = self.col[i];
            let s = if mii > 0.0 { self.qd[i] / mii } else { 0.0 };
            self.qd.axpy(-s, &self.col, 1.0);
            self.qd[i] = 0.0;
        }
    }

    /// Velocity-mode stop: clamp q to the limits and drop the outward velocity.
    fn stop_clamp(&mut self) {
        for i in 0..self.q.len() {
            let (lo, hi) = (self.lower[i], self.upper[i]);
            if self.q[i] < lo {
                self.q[i] = lo;
                self.qd[i] = self.qd[i].max(0.0);
            } else if self.q[i] > hi {
                self.q[i] = hi;
                self.qd[i] = self.qd[i].min(0.0);
            }
        }
    }

    /// `q_stage = q + h k_q[s]`, `q̇_stage = q̇ + h k_v[s]`.
    fn stage(&mut self, s: usize, h: f64) {
        self.q_stage.copy_from(&self.q);
        self.q_stage.axpy(h, &self.k_q[s], 1.0);
        self.qd_stage.copy_from(&self.qd);
        self.qd_stage.axpy(h, &self.k_v[s], 1.0);
    }

    /// Number of RK4 sub-steps for this step: 1 without damping; with damping, enough that
    /// `h · λ ≤ 2` where λ = Σᵢ Dᵢ (M⁻¹)ᵢᵢ ≥ the largest eigenvalue of M⁻¹D, inside RK4's real-axis
    /// stability interval (about 2.79). A URDF with heavy damping on light links (xArm 7:
    /// 10 N·m·s/rad) is otherwise a stiff system that explicit RK4 at 1 ms cannot integrate.
    /// Capped at [`MAX_SUBSTEPS`]; beyond it the state may still diverge, which the step
    /// reports as non-finite.
    fn substeps(&mut self) -> Result<usize, SimError> {
        if !self.damped {
            return Ok(1);
        }
        mass_matrix(&self.model, &self.kin_now, &mut self.dyn_);
        cholesky_factor(&mut self.dyn_).map_err(|e| SimError::SingularMassMatrix {
            time: self.time,
            pivot: e.pivot,
        })?;
        let mut lambda = 0.0;
        for (i, j) in self.model.joints().iter().enumerate() {
            if j.damping == 0.0 {
                continue;
            }
            self.unit.fill(0.0);
            self.unit[i] = 1.0;
            cholesky_solve_in_place(&self.dyn_.chol, &mut self.unit);
            lambda += j.damping * self.unit[i];
        }
        let n = (self.dt * lambda / 2.0).ceil();
        Ok(if n.is_finite() && n >= 1.0 {
            (n as usize).min(MAX_SUBSTEPS)
        } else {
            1
        })
    }

    /// `(q, q̇, τ) => (q_new, q̇_new)` over one step of `dt`, in [`Self::substeps`] RK4 steps.
    /// A split step advances `(q, q̇)` through its sub-steps; if one fails, the step's start
    /// state is put back, so a failed step leaves the last finite state as for one sub-step.
    fn integrate_torque(&mut self) -> Result<(), SimError> {
        let n = self.substeps()?;
        let h = self.dt / n as f64;
        if n > 1 {
            self.q_start.copy_from(&self.q);
            self.qd_start.copy_from(&self.qd);
        }
        for k in 0..n {
            if let Err(e) = self.rk4(h) {
                if k > 0 {
                    self.q.copy_from(&self.q_start);
                    self.qd.copy_from(&self.qd_start);
                }
                return Err(e);
            }
            if k + 1 < n {
                std::mem::swap(&mut self.q, &mut self.q_new);
                std::mem::swap(&mut self.qd, &mut self.qd_new);
            }
        }
        if n > 1 {
            // the last sub-step's result is in (q_new, q̇_new); q holds the one before it
            std::mem::swap(&mut self.q, &mut self.q_start);
            std::mem::swap(&mut self.qd, &mut self.qd_start);
        }
        Ok(())
    }

    /// Most projected Gauss–Seidel sweeps of the friction stage.
    const FRICTION_SWEEPS: usize = 50;

    /// `(q, q̇*, q_new*) => (q̇_new, q_new)`: the dry-friction torques of the step (see the
    /// type's documentation): `W = dt (M(q) + ½dt D)⁻¹` at the step's start state, then
    /// projected Gauss–Seidel `Fᵢ ← clamp(Fᵢ − q̇⁺ᵢ / Wᵢᵢ, −fᵢ, fᵢ)` over the frictional joints
    /// until no torque moves by more than 1e-12 fᵢ (at most 50 sweeps), `q̇⁺ = q̇* + W F`,
    /// `q_new += ½dt W F`.
    fn friction_stage(&mut self) -> Result<(), SimError> {
        let n = self.q.len();
        let dt = self.dt;
        mass_matrix(&self.model, &self.kin_now, &mut self.dyn_);
        for (i, j) in self.model.joints().iter().enumerate() {
            self.dyn_.mass_matrix[(i, i)] += 0.5 * dt * j.damping;
        }
        cholesky_factor(&mut self.dyn_).map_err(|e| SimError::SingularMassMatrix {
            time: self.time,
            pivot: e.pivot,
        })?;
        for c in 0..n {
            self.unit.fill(0.0);
            self.unit[c] = dt;
            cholesky_solve_in_place(&self.dyn_.chol, &mut self.unit);
            self.w.set_column(c, &self.unit);
        }
        // q̇⁺ is kept in `unit`, updated with every change of F
        self.unit.copy_from(&self.qd_new);
        self.f_torque.fill(0.0);
        for _sweep in 0..Self::FRICTION_SWEEPS {
            let mut moved = false;
            for (i, j) in self.model.joints().iter().enumerate() {
                let f = j.friction;
                let wii = self.w[(i, i)];
                if f <= 0.0 || wii <= 0.0 {
                    continue;
                }
                let old = self.f_torque[i];
                let new = (old - self.unit[i] / wii).clamp(-f, f);
                let d = new - old;
                if d != 0.0 {
                    self.f_torque[i] = new;
                    self.unit.axpy(d, &self.w.column(i), 1.0);
                    moved |= d.abs() > 1e-12 * f;
                }
            }
            if !moved {
                break;
            }
        }
        // position: the torque held over the step, ½dt of its velocity change
        for i in 0..n {
            let dv = self.unit[i] - self.qd_new[i];
            self.q_new[i] += 0.5 * dt * dv;
        }
        self.qd_new.copy_from(&self.unit);
        Ok(())
    }

    fn rk4(&mut self, h: f64) -> Result<(), SimError> {
        self.q_stage.copy_from(&self.q);
        self.qd_stage.copy_from(&self.qd);
        self.derivative(0)?;
        self.stage(0, 0.5 * h);
        self.derivative(1)?;
        self.stage(1, 0.5 * h);
        self.derivative(2)?;
        self.stage(2, h);
        self.derivative(3)?;
        self.q_new.copy_from(&self.q);
        self.qd_new.copy_from(&self.qd);
        for (s, w) in [(0, 1.0), (1, 2.0), (2, 2.0), (3, 1.0)] {
            self.q_new.axpy(h * w / 6.0, &self.k_q[s], 1.0);
            self.qd_new.axpy(h * w / 6.0, &self.k_v[s], 1.0);
        }
        Ok(())
    }
}

/// The first joint whose position or velocity is not finite.
fn first_non_finite(q: &DVector<f64>, qd: &DVector<f64>) -> Option<usize> {
    q.iter()
        .zip(qd.iter())
        .position(|(q, v)| !q.is_finite() || !v.is_finite())
}

impl Environment for IdealEnv {
    fn dof(&self) -> usize {
        self.model.dof()
    }

    fn read_state(&self, q: &mut DVector<f64>, qd: &mut DVector<f64>) {
        fit(q, self.q.len());
        fit(qd, self.qd.len());
        q.copy_from(&self.q);
        qd.copy_from(&self.qd);
    }

    fn set_state(&mut self, q: &DVector<f64>, qd: &DVector<f64>) -> Result<(), SimError> {
        let n = self.dof();
        check_state("q", q, n)?;
        check_state("qd", qd, n)?;
        self.q.copy_from(q);
        self.qd.copy_from(qd);
        forward_kinematics(&self.model, &mut self.kin_now, &self.q);
        Ok(())
    }

    fn apply_torques(&mut self, tau: &[f64]) -> Result<Actuation, SimError> {
        check_len("tau", tau.len(), self.dof())?;
        let mut a = Actuation::default();
        for ((out, &t), j) in self.tau.iter_mut().zip(tau).zip(self.model.joints()) {
            *out = a.clamp(t, j.limits.effort);
        }
        self.mode = Mode::Torque;
        self.actuation = a;
        Ok(a)
    }

    fn apply_velocities(&mut self, qd_cmd: &[f64]) -> Result<Actuation, SimError> {
        check_len("qd_cmd", qd_cmd.len(), self.dof())?;
        let mut a = Actuation::default();
        for ((out, &v), j) in self.qd_cmd.iter_mut().zip(qd_cmd).zip(self.model.joints()) {
            *out = a.clamp(v, j.limits.velocity);
        }
        self.tau.iter_mut().for_each(|t| *t = 0.0);
        self.mode = Mode::Velocity;
        self.actuation = a;
        Ok(a)
    }

    fn step(&mut self) -> Result<StepReport, SimError> {
        match self.mode {
            Mode::Torque => {
                self.integrate_torque()?;
                if self.frictional {
                    self.friction_stage()?;
                }
            }
            Mode::Velocity => {
                for ((v, &c), (qn, &q)) in self
                    .qd_new
                    .iter_mut()
                    .zip(&self.qd_cmd)
                    .zip(self.q_new.iter_mut().zip(self.q.iter()))
                {
                    *v = c;
                    *qn = q + self.dt * c;
                }
            }
        }
        if let Some(joint) = first_non_finite(&self.q_new, &self.qd_new) {
            return Err(SimError::NonFiniteState {
                time: self.time,
                joint,
            });
        }
        std::mem::swap(&mut self.q, &mut self.q_new);
        std::mem::swap(&mut self.qd, &mut self.qd_new);
        if self.stops {
            match self.mode {
                Mode::Torque => self.stop_impulse(),
                Mode::Velocity => self.stop_clamp(),
            }
        }
        self.time += self.dt;
        forward_kinematics(&self.model, &mut self.kin_now, &self.q);
        Ok(StepReport {
            time: self.time,
            actuation: self.actuation,
            contacts: 0,
            max_depth: 0.0,
        })
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn dt(&self) -> f64 {
        self.dt
    }

    fn contacts(&self) -> &[Contact] {
        &[]
    }

    fn world_from_links(&self, out: &mut [Isometry3<f64>]) {
        for (id, o) in self.link_ids.iter().zip(out.iter_mut()) {
            *o = world_from_link(&self.model, &self.kin_now, *id);
        }
    }

    fn applied_torques(&self) -> Option<&[f64]> {
        match self.mode {
            Mode::Torque => Some(&self.tau),
            Mode::Velocity => None,
        }
    }
}
