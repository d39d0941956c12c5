//! The ideal plant of the controllers' tests: a [`ControlStack`] ticking `singular_sim::IdealEnv` (RK4
//! on the model's own dynamics, joint stops on unless asked otherwise), and the per-tick log
//! the tests and the stand-in table read.

use nalgebra::{DVector, Vector3};
use singular_control::{
    controller::Controller,
    goal::{Goal, Trajectory},
    solution::{CommandKind, Diagnostics, ModeTracker, Status, Transition},
    spec::ControllerSpec,
    stack::ControlStack,
};
use singular_model::RobotModel;
use singular_sim::{Environment, IdealEnv, IdealOptions};

/// Control period of every test loop (s).
pub const DT: f64 = 1e-3;

/// One logged tick.
#[derive(Debug, Clone, PartialEq)]
pub struct TickLog {
    /// Time (s).
    pub t: f64,
    /// Status of the controller.
    pub status: Status,
    /// Task-row position error ‖p_d − p‖ (m) at t.
    pub position_error: f64,
    /// Task-row orientation error (rad) at t.
    pub orientation_error: f64,
    /// Full 3-D position error vector p_d − p (m, world).
    pub position_error_vec: Vector3<f64>,
    /// Scaled σ̃_min.
    pub sigma_min_scaled: f64,
    /// Boundary indicator.
    pub boundary_indicator: f64,
    /// max_i |command_i| / limit_i (velocity or effort) before the plant.
    pub limit_ratio: f64,
    /// ‖N_cᵀ τ_0‖ (N·m).
    pub null_torque_norm: f64,
    /// q at t.
    pub q: DVector<f64>,
    /// The diagnostics of the step.
    pub diagnostics: Diagnostics,
}

/// Result of [`Plant::run`].
#[derive(Debug, Clone)]
pub struct RunLog {
    /// Every tick.
    pub ticks: Vec<TickLog>,
    /// Mode changes `(t, transition)`.
    pub transitions: Vec<(f64, Transition)>,
    /// A non-finite state or command was seen.
    pub nonfinite: bool,
}

impl RunLog {
    /// RMS of the position error over the ticks with `t0 ≤ t ≤ t1` (m).
    pub fn rms_position_error(&self, t0: f64, t1: f64) -> f64 {
        let (mut s, mut n) = (0.0, 0usize);
        for k in self.ticks.iter().filter(|k| k.t >= t0 && k.t <= t1) {
            s += k.position_error * k.position_error;
            n += 1;
        }
        if n == 0 {
            0.0
        } else {
            (s / n as f64).sqrt()
        }
    }

    /// RMS over the whole run (m).
    pub fn rms(&self) -> f64 {
        self.rms_position_error(f64::NEG_INFINITY, f64::INFINITY)
    }

    /// Largest position error (m).
    pub fn max_position_error(&self) -> f64 {
        self.ticks
            .iter()
            .map(|k| k.position_error)
            .fold(0.0, f64::max)
    }

    /// Largest |command|/limit ratio.
    pub fn max_limit_ratio(&self) -> f64 {
        self.ticks.iter().map(|k| k.limit_ratio).fold(0.0, f64::max)
    }

    /// `(first, last)` time a status was reported, if ever.
    pub fn window(&self, status: Status) -> Option<(f64, f64)> {
        let first = self.ticks.iter().find(|k| k.status == status)?.t;
        let last = self.ticks.iter().rev().find(|k| k.status == status)?.t;
        Some((first, last))
    }

    /// Number of ticks with a status.
    pub fn count(&self, status: Status) -> usize {
        self.ticks.iter().filter(|k| k.status == status).count()
    }
}

/// A control stack on the ideal engine; `q`, `qd` is the engine's state after the last tick.
pub struct Plant<G: Trajectory = Goal> {
    /// The stack (controller, goal, the kinematics and analysis of the last tick).
    pub stack: ControlStack<G>,
    /// The engine.
    pub env: IdealEnv,
    /// Joint positions.
    pub q: DVector<f64>,
    /// Joint velocities.
    pub qd: DVector<f64>,
    /// The engine refused a command or reached a non-finite state.
    pub failed: bool,
}

impl<G: Trajectory> Plant<G> {
    /// `controller` tracking `goal` on `model` at rest at q = 0, joint stops on.
    pub fn new(model: &RobotModel, controller: Box<dyn Controller>, goal: G) -> Self {
        Self::with_stops(model, controller, goal, true)
    }

    /// As [`Plant::new`], joint stops on or off.
    pub fn with_stops(
        model: &RobotModel,
        controller: Box<dyn Controller>,
        goal: G,
        position_limits: bool,
    ) -> Self {
        let options = IdealOptions {
            dt: DT,
            position_limits,
        };
        Plant {
            stack: ControlStack::new(model, controller, goal, DT).unwrap(),
            env: IdealEnv::new(model, &options).unwrap(),
            q: DVector::zeros(model.dof()),
            qd: DVector::zeros(model.dof()),
            failed: false,
        }
    }

    /// Sets the state of the engine.
    pub fn set_state(&mut self, q: &DVector<f64>, qd: &DVector<f64>) {
        self.env.set_state(q, qd).unwrap();
        self.q.copy_from(q);
        self.qd.copy_from(qd);
    }

    /// One tick at `t`: the stack at the current state, the command held over one period.
    pub fn tick(&mut self, t: f64) -> Status {
        let sol = self.stack.tick(t, &self.q, &self.qd);
        let applied = match sol.kind {
            CommandKind::JointVelocity => self.env.apply_velocities(sol.command.as_slice()),
            CommandKind::JointTorque => self.env.apply_torques(sol.command.as_slice()),
        };
        let status = sol.status;
        if applied.is_err() || self.env.step().is_err() {
            self.failed = true;
        } else {
            self.env.read_state(&mut self.q, &mut self.qd);
        }
        status
    }

    /// Runs from `(q0, q̇0)` for `duration` seconds (controller state reset first) and logs
    /// every tick; stops at the first non-finite state or command.
    pub fn run(&mut self, q0: &DVector<f64>, qd0: &DVector<f64>, duration: f64) -> RunLog {
        self.set_state(q0, qd0);
        self.stack.reset();
        let steps = (duration / DT).round() as usize;
        let mut log = RunLog {
            ticks: Vec::with_capacity(steps + 1),
            transitions: Vec::new(),
            nonfinite: false,
        };
        let mut modes = ModeTracker::default();
        let limits: Vec<(f64, f64)> = self
            .stack
            .model()
            .joints()
            .iter()
            .map(|j| (j.limits.velocity, j.limits.effort))
            .collect();
        for k in 0..=steps {
            let t = k as f64 * DT;
            let q_before = self.q.clone();
            let status = self.tick(t);
            let sol = self.stack.solution();
            let d = sol.diagnostics;
            let ratio = sol
                .command
                .iter()
                .zip(&limits)
                .map(|(c, (v, e))| {
                    c.abs()
                        / match sol.kind {
                            CommandKind::JointVelocity => *v,
                            CommandKind::JointTorque => *e,
                        }
                })
                .fold(0.0, f64::max);
            let finite = !self.failed && sol.command.iter().all(|x| x.is_finite());
            let reference = self.stack.goal().sample(t);
            let p = self.stack.kinematics().world_from_tip.translation.vector;
            if let Some(tr) = modes.update(status) {
                log.transitions.push((t, tr));
            }
            let report = &self.stack.analysis().report;
            log.ticks.push(TickLog {
                t,
                status,
                position_error: d.position_error,
                orientation_error: d.orientation_error,
                position_error_vec: reference.position - p,
                sigma_min_scaled: report.sigma_min_scaled,
                boundary_indicator: report.classification.boundary_indicator,
                limit_ratio: ratio,
                null_torque_norm: d.null_torque_norm,
                q: q_before,
                diagnostics: d,
            });
            if !finite || status == Status::InvalidInput {
                log.nonfinite = true;
                break;
            }
        }
        log
    }
}

/// Builds `spec` for `model` and runs it on `goal` from rest at `q0` (joint stops on).
pub fn run_spec(
    model: &RobotModel,
    spec: &ControllerSpec,
    goal: Goal,
    q0: &DVector<f64>,
    duration: f64,
) -> RunLog {
    let ctrl = spec.build(model).unwrap();
    let mut plant = Plant::new(model, ctrl, goal);
    plant.run(q0, &DVector::zeros(model.dof()), duration)
}
