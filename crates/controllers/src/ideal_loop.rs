//! An ideal closed loop for tests, examples and reports: rigid-body dynamics integrated by RK4
//! (torque controllers) or exact velocity tracking `q += q̇ dt` (velocity controllers).
//!
//! One tick `(q, q̇) => update_kinematics => analyze => controller.step => integrate`, with the
//! command held over the tick (zero-order hold) and `q̈ = M⁻¹(τ − b − g)` from
//! `kinematics::forward_dynamics`. Optional inelastic position stops at the model's joint
//! limits, modelled consistently: an active stop holds its joint with the dynamically
//! consistent reaction (the other joints feel it through M⁻¹), and reaching a stop applies the
//! matching inelastic impulse. This is the controllers' own reference plant: no contact, no friction, no rapier.
//!
//! [`IdealLoop::tick`] does not allocate; [`IdealLoop::run`] allocates only its log.

use nalgebra::{DVector, Isometry3};
use robot_model::RobotModel;
use singularity::{analyze, AnalysisParams, SingularityData, TaskSpace};

use kinematics::{
    forward_dynamics, forward_kinematics, update_kinematics, DynamicsData, KinematicsData,
};

use crate::controller::{Controller, StepContext};
use crate::solution::{CommandKind, ModeTracker, Status, Transition};
use crate::trajectory::Trajectory;

/// Settings of the ideal loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IdealLoopConfig {
    /// Control period (s). Default 1e-3 (1 kHz).
    pub dt: f64,
    /// RK4 substeps per control period (torque mode). Default 1.
    pub substeps: usize,
    /// Clamp q to the joint limits with an inelastic stop. Default true.
    pub position_limits: bool,
}

impl Default for IdealLoopConfig {
    fn default() -> Self {
        IdealLoopConfig {
            dt: 1e-3,
            substeps: 1,
            position_limits: true,
        }
    }
}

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
    pub position_error_vec: nalgebra::Vector3<f64>,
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
    pub diagnostics: crate::solution::Diagnostics,
}

/// Result of [`IdealLoop::run`].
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
        let mut it = self.ticks.iter().filter(|k| k.status == status);
        let first = it.next()?.t;
        let last = self
            .ticks
            .iter()
            .rev()
            .find(|k| k.status == status)
            .map(|k| k.t)?;
        Some((first, last))
    }

    /// Number of ticks with a status.
    pub fn count(&self, status: Status) -> usize {
        self.ticks.iter().filter(|k| k.status == status).count()
    }
}

/// The loop's buffers: controller-side kinematics and analysis, plant-side dynamics, state.
pub struct IdealLoop {
    /// Kinematics the controller sees.
    pub kin: KinematicsData,
    /// Analysis the controller sees.
    pub analysis: SingularityData,
    /// Analysis parameters.
    pub analysis_params: AnalysisParams,
    /// Joint positions.
    pub q: DVector<f64>,
    /// Joint velocities.
    pub qd: DVector<f64>,
    plant_kin: KinematicsData,
    plant_dyn: DynamicsData,
    k: [DVector<f64>; 8],
    tmp_q: DVector<f64>,
    tmp_qd: DVector<f64>,
    tmp_col: DVector<f64>,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl IdealLoop {
    /// Buffers for `model` and the controller's `task`, default analysis parameters.
    pub fn new(model: &RobotModel, task: TaskSpace) -> Self {
        Self::with_params(model, task, AnalysisParams::for_model(model))
    }

    /// Buffers with explicit analysis parameters.
    pub fn with_params(
        model: &RobotModel,
        task: TaskSpace,
        analysis_params: AnalysisParams,
    ) -> Self {
        let n = model.dof();
        let z = || DVector::zeros(n);
        IdealLoop {
            kin: KinematicsData::new(model),
            analysis: SingularityData::new(model, task),
            analysis_params,
            q: z(),
            qd: z(),
            plant_kin: KinematicsData::new(model),
            plant_dyn: DynamicsData::new(model),
            k: [z(), z(), z(), z(), z(), z(), z(), z()],
            tmp_q: z(),
            tmp_qd: z(),
            tmp_col: z(),
            lower: model.lower_limits().collect(),
            upper: model.upper_limits().collect(),
        }
    }

    /// The tip pose at `q` (world).
    pub fn tip_pose(&mut self, model: &RobotModel, q: &DVector<f64>) -> Isometry3<f64> {
        forward_kinematics(model, &mut self.plant_kin, q);
        self.plant_kin.world_from_tip
    }

    /// Sense → kinematics → analysis at the current state (what the controller reads).
    pub fn sense(&mut self, model: &RobotModel) {
        update_kinematics(model, &mut self.kin, &self.q, &self.qd);
        analyze(model, &self.kin, &self.analysis_params, &mut self.analysis);
    }

    /// One tick at time `t`: sense, control, integrate over `cfg.dt`. Returns the status.
    /// Never allocates.
    pub fn tick(
        &mut self,
        model: &RobotModel,
        ctrl: &mut dyn Controller,
        goal: &dyn Trajectory,
        t: f64,
        cfg: &IdealLoopConfig,
    ) -> Status {
        self.sense(model);
        let ctx = StepContext {
            model,
            kin: &self.kin,
            analysis: &self.analysis,
            analysis_params: &self.analysis_params,
            goal,
            t,
            dt: cfg.dt,
        };
        let sol = ctrl.step(&ctx);
        let status = sol.status;
        match sol.kind {
            CommandKind::JointVelocity => {
                for i in 0..self.q.len() {
                    let v = sol.command.get(i).copied().unwrap_or(0.0);
                    self.qd[i] = v;
                    self.q[i] += v * cfg.dt;
                }
            }
            CommandKind::JointTorque => {
                let steps = cfg.substeps.max(1);
                let h = cfg.dt / steps as f64;
                for _ in 0..steps {
                    self.rk4(model, &sol.command, h, cfg.position_limits);
                }
            }
        }
        if cfg.position_limits {
            match sol.kind {
                CommandKind::JointVelocity => {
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
                CommandKind::JointTorque => self.stop_impulse(model),
            }
        }
        status
    }

    /// `f(q, q̇) = M⁻¹(τ − b − g)` into `self.k[slot]`, with the reaction of active joint stops
    /// when `stops` (a joint at or beyond a limit whose acceleration points outwards is held:
    /// `q̈ ← q̈ − M⁻¹ e_i q̈_i / (M⁻¹)_ii`, the dynamically consistent constraint force).
    fn accel(
        &mut self,
        model: &RobotModel,
        q: usize,
        tau: &DVector<f64>,
        slot: usize,
        stops: bool,
    ) {
        let (qv, qdv) = if q == 0 {
            (&self.q, &self.qd)
        } else {
            (&self.tmp_q, &self.tmp_qd)
        };
        forward_kinematics(model, &mut self.plant_kin, qv);
        if forward_dynamics(model, &self.plant_kin, &mut self.plant_dyn, qdv, tau).is_err() {
            self.plant_dyn.qdd.fill(f64::NAN);
        }
        self.k[slot].copy_from(&self.plant_dyn.qdd);
        if stops {
            for _pass in 0..3 {
                let mut any = false;
                for i in 0..qv.len() {
                    let (x, v, a) = (qv[i], qdv[i], self.k[slot][i]);
                    let at_hi = x >= self.upper[i] && (a > 0.0 || v > 0.0);
                    let at_lo = x <= self.lower[i] && (a < 0.0 || v < 0.0);
                    if (at_hi && a > 0.0) || (at_lo && a < 0.0) {
                        any = true;
                        self.tmp_col.fill(0.0);
                        self.tmp_col[i] = 1.0;
                        kinematics::cholesky_solve_in_place(
                            &self.plant_dyn.chol,
                            &mut self.tmp_col,
                        );
                        let mii = self.tmp_col[i];
                        if mii > 0.0 {
                            let s = a / mii;
                            for j in 0..qv.len() {
                                self.k[slot][j] -= self.tmp_col[j] * s;
                            }
                        }
                    }
                }
                if !any {
                    break;
                }
            }
        }
    }

    /// Inelastic stop after a step: clamp q to the limits and remove the outward velocity of
    /// the stopped joint by the dynamically consistent impulse `q̇ ← q̇ − M⁻¹ e_i q̇_i/(M⁻¹)_ii`.
    fn stop_impulse(&mut self, model: &RobotModel) {
        let n = self.q.len();
        let mut factored = false;
        for i in 0..n {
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
            if out {
                if !factored {
                    forward_kinematics(model, &mut self.plant_kin, &self.q);
                    kinematics::mass_matrix(model, &self.plant_kin, &mut self.plant_dyn);
                    if kinematics::cholesky_factor(&mut self.plant_dyn).is_err() {
                        self.qd[i] = 0.0;
                        continue;
                    }
                    factored = true;
                }
                self.tmp_col.fill(0.0);
                self.tmp_col[i] = 1.0;
                kinematics::cholesky_solve_in_place(&self.plant_dyn.chol, &mut self.tmp_col);
                let mii = self.tmp_col[i];
                let s = if mii > 0.0 { self.qd[i] / mii } else { 0.0 };
                for j in 0..n {
                    self.qd[j] -= self.tmp_col[j] * s;
                }
                self.qd[i] = 0.0;
            }
        }
    }

    /// One classical RK4 step of (q, q̇) with constant τ.
    fn rk4(&mut self, model: &RobotModel, tau: &DVector<f64>, h: f64, stops: bool) {
        let n = self.q.len();
        // k1
        self.accel(model, 0, tau, 0, stops);
        self.k[4].copy_from(&self.qd);
        // k2
        for i in 0..n {
            self.tmp_q[i] = self.q[i] + 0.5 * h * self.k[4][i];
            self.tmp_qd[i] = self.qd[i] + 0.5 * h * self.k[0][i];
        }
        self.k[5].copy_from(&self.tmp_qd);
        self.accel(model, 1, tau, 1, stops);
        // k3
        for i in 0..n {
            self.tmp_q[i] = self.q[i] + 0.5 * h * self.k[5][i];
            self.tmp_qd[i] = self.qd[i] + 0.5 * h * self.k[1][i];
        }
        self.k[6].copy_from(&self.tmp_qd);
        self.accel(model, 1, tau, 2, stops);
        // k4
        for i in 0..n {
            self.tmp_q[i] = self.q[i] + h * self.k[6][i];
            self.tmp_qd[i] = self.qd[i] + h * self.k[2][i];
        }
        self.k[7].copy_from(&self.tmp_qd);
        self.accel(model, 1, tau, 3, stops);
        for i in 0..n {
            self.q[i] +=
                h / 6.0 * (self.k[4][i] + 2.0 * self.k[5][i] + 2.0 * self.k[6][i] + self.k[7][i]);
            self.qd[i] +=
                h / 6.0 * (self.k[0][i] + 2.0 * self.k[1][i] + 2.0 * self.k[2][i] + self.k[3][i]);
        }
    }

    /// Runs `ctrl` on `goal` from `(q0, q̇0)` for `duration` seconds and logs every tick.
    #[allow(clippy::too_many_arguments)]
    pub fn run(
        &mut self,
        model: &RobotModel,
        ctrl: &mut dyn Controller,
        goal: &dyn Trajectory,
        q0: &DVector<f64>,
        qd0: &DVector<f64>,
        duration: f64,
        cfg: &IdealLoopConfig,
    ) -> RunLog {
        self.q.copy_from(q0);
        self.qd.copy_from(qd0);
        ctrl.reset();
        let steps = (duration / cfg.dt).round() as usize;
        let mut log = RunLog {
            ticks: Vec::with_capacity(steps + 1),
            transitions: Vec::new(),
            nonfinite: false,
        };
        let mut modes = ModeTracker::default();
        let limits: Vec<(f64, f64)> = model
            .joints()
            .iter()
            .map(|j| (j.limits.velocity, j.limits.effort))
            .collect();
        for k in 0..=steps {
            let t = k as f64 * cfg.dt;
            let q_before = self.q.clone();
            let status = self.tick(model, ctrl, goal, t, cfg);
            let sol = ctrl.solution();
            let d = sol.diagnostics;
            let ratio = sol
                .command
                .iter()
                .zip(&limits)
                .map(|(c, (v, e))| {
                    c.abs()
                        / if sol.kind == CommandKind::JointVelocity {
                            *v
                        } else {
                            *e
                        }
                })
                .fold(0.0, f64::max);
            let r = goal.sample(t);
            let p = self.kin.world_from_tip.translation.vector;
            if let Some(tr) = modes.update(status) {
                log.transitions.push((t, tr));
            }
            let finite = self.q.iter().chain(self.qd.iter()).all(|x| x.is_finite())
                && sol.command.iter().all(|x| x.is_finite());
            log.ticks.push(TickLog {
                t,
                status,
                position_error: d.position_error,
                orientation_error: d.orientation_error,
                position_error_vec: r.position - p,
                sigma_min_scaled: self.analysis.report.sigma_min_scaled,
                boundary_indicator: self.analysis.report.classification.boundary_indicator,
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

/// The stand-in scenarios of theory §6.5 on the NTU arm (ideal variant; positions given in
/// D-H frame 0 = link `base` and mapped to the world).
pub mod stand_in {
    use nalgebra::{
        DVector, Isometry3, Matrix3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
    };
    use robot_model::RobotModel;

    use crate::trajectory::{Goal, Line, MinJerk, OrientationProfile, Waypoints};
    use crate::ControllerError;

    /// A scenario: goal, start state and duration.
    #[derive(Debug, Clone)]
    pub struct Scenario {
        /// Name (`"B"`, `"I"`, `"I'"`).
        pub name: &'static str,
        /// The desired trajectory (world frame).
        pub goal: Goal,
        /// Start configuration (at rest).
        pub q0: DVector<f64>,
        /// Suggested duration (s).
        pub duration: f64,
    }

    fn frame0(model: &RobotModel) -> Result<Isometry3<f64>, ControllerError> {
        crate::frames::world_from_fixed_link(model, "base")
    }

    fn p0(w: &Isometry3<f64>, p: [f64; 3]) -> Vector3<f64> {
        (w * Point3::new(p[0], p[1], p[2])).coords
    }

    fn r0(w: &Isometry3<f64>, rows: [[f64; 3]; 3]) -> Rotation3<f64> {
        w.rotation.to_rotation_matrix()
            * Rotation3::from_matrix_unchecked(Matrix3::from_fn(|i, j| rows[i][j]))
    }

    fn ik(
        model: &RobotModel,
        p: Vector3<f64>,
        r: Rotation3<f64>,
        seed_deg: [f64; 6],
    ) -> Result<DVector<f64>, ControllerError> {
        let target = Isometry3::from_parts(
            Translation3::from(p),
            UnitQuaternion::from_rotation_matrix(&r),
        );
        let seed = DVector::from_iterator(6, seed_deg.iter().map(|d| d.to_radians()));
        let (q, residual) = kinematics::solve_ik(model, &target, &seed, [true; 6]);
        if residual < 1e-12 {
            Ok(q)
        } else {
            Err(ControllerError::InvalidGoal {
                reason: format!("stand-in scenario: IK did not converge (residual {residual:.1e})"),
            })
        }
    }

    /// **B (boundary)**: from p0 = p* − 0.15 r̂ (q0 = (0, 128.625°, 0, −87.134°, 0, 48.509°)) out
    /// to the unreachable p* + `overshoot`·r̂ in 0.8 s and back in 0.8 s, at fixed
    /// R* = `[[1,0,0],[0,0,1],[0,−1,0]]` (frame 0); p* = (0.65, 0, 0), r̂ = x0. theory default
    /// overshoot 0.05 m.
    pub fn boundary(model: &RobotModel, overshoot: f64) -> Result<Scenario, ControllerError> {
        let w = frame0(model)?;
        let r = r0(&w, [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]);
        let start = p0(&w, [0.5, 0.0, 0.0]);
        let out = p0(&w, [0.65 + overshoot, 0.0, 0.0]);
        let q0 = ik(model, start, r, [0.0, 128.625, 0.0, -87.134, 0.0, 48.509])?;
        Ok(Scenario {
            name: "B",
            goal: Goal::Waypoints(Waypoints::new(&[start, out], &[0.8], 0.0, true, 0.0, r)),
            q0,
            duration: 2.0,
        })
    }

    /// **I (internal, along y0)**: the y0 line through p* = (−0.35, 0, 0.3) from y = −0.1 to
    /// +0.1 in 1.5 s at fixed R* = `[[−1,0,0],[0,0,1],[0,1,0]]` (frame 0). Start: the IK solution
    /// at y = −0.1, q ≈ (89.66°, −19.47°, −91.0°, −86.18°, 19.52°, −3.94°) (every solution of
    /// this line has q1 ≈ ±90°: the singular direction has already been turned ⟂ y0 there).
    pub fn internal_y(model: &RobotModel) -> Result<Scenario, ControllerError> {
        let w = frame0(model)?;
        let r = r0(&w, [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]);
        let a = p0(&w, [-0.35, -0.1, 0.3]);
        let b = p0(&w, [-0.35, 0.1, 0.3]);
        let q0 = ik(model, a, r, [89.66, -19.47, -91.0, -86.18, 19.52, -3.94])?;
        Ok(Scenario {
            name: "I",
            goal: Goal::Line(Line {
                from: a,
                to: b,
                timing: MinJerk {
                    start: 0.0,
                    duration: 1.5,
                },
                orientation: OrientationProfile::Fixed(r),
            }),
            q0,
            duration: 2.0,
        })
    }

    /// **I (internal, from the q1 = q3 = 0 branch)**: arrive along x0 at the shoulder singularity
    /// p* = (−0.35, 0, 0.3) on the q1 = q3 = 0 branch (from x = −0.40, q ≈ (0, −9.6°, 0,
    /// −79.44°, 0, −0.96°), 0.75 s), then leave along y0 to y = +0.1 (0.75 s), fixed R*. At p*
    /// the singular direction u_s (v_y with ω_z) is aligned with the second leg: the null motion
    /// must turn it by 90° (q1 → 90°, q3 → −90°; V from 0.4455 to 0, theory §6.3). Our
    /// reconstruction of "starting from the q1 = q3 = 0 branch" (no IK solution of the y0 line
    /// itself lies on that branch).
    pub fn internal_aligned(model: &RobotModel) -> Result<Scenario, ControllerError> {
        let w = frame0(model)?;
        let r = r0(&w, [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]);
        let a = p0(&w, [-0.40, 0.0, 0.3]);
        let s = p0(&w, [-0.35, 0.0, 0.3]);
        let b = p0(&w, [-0.35, 0.1, 0.3]);
        let q0 = ik(model, a, r, [0.0, -9.6, 0.0, -79.44, 0.0, -0.96])?;
        Ok(Scenario {
            name: "I",
            goal: Goal::Waypoints(Waypoints::new(
                &[a, s, b],
                &[0.75, 0.75],
                0.0,
                false,
                0.0,
                r,
            )),
            q0,
            duration: 2.0,
        })
    }

    /// **I' (internal, easy)**: the x0 line from x = −0.40 to −0.30 through p*, fixed R*, 1.5 s;
    /// q1 = q3 = 0 and q2 passes through 0 (u_s ⟂ motion).
    pub fn internal_x(model: &RobotModel) -> Result<Scenario, ControllerError> {
        let w = frame0(model)?;
        let r = r0(&w, [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]]);
        let a = p0(&w, [-0.40, 0.0, 0.3]);
        let b = p0(&w, [-0.30, 0.0, 0.3]);
        let q0 = ik(model, a, r, [0.0, -9.6, 0.0, -79.44, 0.0, -0.96])?;
        Ok(Scenario {
            name: "I'",
            goal: Goal::Line(Line {
                from: a,
                to: b,
                timing: MinJerk {
                    start: 0.0,
                    duration: 1.5,
                },
                orientation: OrientationProfile::Fixed(r),
            }),
            q0,
            duration: 2.0,
        })
    }
}
