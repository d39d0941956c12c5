//! The closed loop of one scenario under one controller:
//! sense → kinematics → analysis → control → actuate → step → record.
//!
//! About 520 lines: preparing a run (model, IK start, environment, recorder) and the loop that
//! drives [`singular_control::stack::ControlStack`] share the scenario's error context; the loop itself is
//! `run_one`, whose stages are the methods of `RunLoop`; the per-step tick is the stack's.

use std::ops::ControlFlow;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3};
use singular_control::goal::{Reference, Trajectory};
use singular_control::stack::{world_from_tip_at, ControlStack, StackError};
use singular_model::{ModelOptions, RobotModel, UrdfSource};
use singular_record::{
    FrameEdge, LogLevel, McapOptions, McapRecorder, MessageTap, RecordRate, Recorder,
    RecordingHeader,
};

use crate::meshes::link_meshes;
use crate::observe::{collect_arm_contacts, RecordingSampler, StepView, SummaryObserver};
use crate::path_metrics::PathObserver;
use crate::scenario::{Engine, Scenario, ShapeSpec};
use crate::trace::Trace;
use crate::RunnerError;

/// Options of one run.
pub struct RunOptions<'a> {
    /// Where to write the MCAP (None: no recording).
    pub out: Option<PathBuf>,
    /// Set to stop the run cleanly (SIGINT/SIGTERM); the recording is finished.
    pub interrupt: Option<&'a AtomicBool>,
    /// Called every ~1 % of the run with the fraction done.
    pub progress: Option<&'a (dyn Fn(f64) + Sync)>,
    /// Keep the per-step trace (for plots); off saves memory on long runs.
    pub keep_trace: bool,
    /// The scenario's [`prepare`] output, shared by the runs of one scenario (`compare` builds
    /// it once for all its controllers). `None`: the run prepares its own. It must come from
    /// `prepare` of the same scenario.
    pub prepared: Option<&'a Prepared>,
    /// Makes a second reader of everything the recording writes (a live view); it gets the
    /// messages on the recorder's writer thread, never on the control thread. Needs `out`.
    pub tap: Option<&'a (dyn Fn() -> Box<dyn MessageTap> + Sync)>,
    /// Pace the run against the wall clock: `f` simulated seconds per second (1 = real time).
    /// `None`: as fast as it goes.
    pub pace: Option<f64>,
}

impl Default for RunOptions<'_> {
    fn default() -> Self {
        RunOptions {
            out: None,
            interrupt: None,
            progress: None,
            keep_trace: true,
            prepared: None,
            tap: None,
            pace: None,
        }
    }
}

/// The result of one run.
pub struct RunOutput {
    /// Metrics.
    pub summary: crate::trace::RunSummary,
    /// Per-step trace (empty when not kept).
    pub trace: Trace,
    /// The recording written, if any.
    pub recording: Option<PathBuf>,
    /// Summed contact normal force per step (N), for contact expectations.
    pub contact_force: Vec<f64>,
}

/// Everything built once for a scenario: the parsed URDF and the model.
pub struct Prepared {
    /// The parsed URDF.
    pub urdf: UrdfSource,
    /// The model.
    pub model: RobotModel,
    /// Initial q.
    pub q0: DVector<f64>,
}

/// Parses the URDF once and builds the model and the initial state.
pub fn prepare(s: &Scenario) -> Result<Prepared, RunnerError> {
    let in_scenario = |e: singular_model::ModelError| RunnerError::Scenario {
        file: s.source.display().to_string(),
        message: format!("robot.urdf: {e}"),
    };
    let mut urdf = UrdfSource::from_file(s.resolve_urdf()?).map_err(in_scenario)?;
    let model = urdf
        .compile(&ModelOptions {
            tip: s.robot.tip.clone(),
            lock: s.robot.lock.iter().map(|(k, v)| (k.clone(), *v)).collect(),
        })
        .map_err(in_scenario)?;
    if s.sim.engine == Engine::Rapier {
        urdf.resolve_collision_meshes(&s.package_path())
            .map_err(in_scenario)?;
    }
    let n = model.dof();
    let q0 = match (&s.sim.initial_q, &s.sim.initial_q_deg) {
        (Some(q), _) => q.clone(),
        (None, Some(d)) => d.iter().map(|x| x.to_radians()).collect(),
        (None, None) => vec![0.0; n],
    };
    if q0.len() != n {
        return Err(RunnerError::Scenario {
            file: s.source.display().to_string(),
            message: format!(
                "sim.initial_q: expected {n} values (one per joint of {}), got {}",
                model.name(),
                q0.len()
            ),
        });
    }
    let mut q0 = DVector::from_vec(q0);
    if s.sim.start_on_goal {
        let goal = s
            .goal
            .build(&model, &world_from_tip_at(&model, &q0))
            .map_err(|e| ctrl_err(s, "goal", e))?;
        let r = goal.sample(0.0);
        let target = Isometry3::from_parts(
            Translation3::from(r.position),
            UnitQuaternion::from_rotation_matrix(&r.rotation),
        );
        let (q, residual) = singular_kinematics::solve_ik_multistart(
            &model,
            &target,
            &q0,
            s.robot.task.task_space().rows,
        );
        if !(residual < 1e-6) {
            return Err(RunnerError::Scenario {
                file: s.source.display().to_string(),
                message: format!("sim.start_on_goal: inverse kinematics from the initial q did not reach the goal's start pose (residual {residual:.3e})"),
            });
        }
        q0 = q;
    }
    Ok(Prepared { urdf, model, q0 })
}

/// Checks that the robot loads and every controller and the goal build (for `validate`).
pub fn check_buildable(s: &Scenario) -> Result<(), RunnerError> {
    let p = prepare(s)?;
    s.goal
        .build(&p.model, &world_from_tip_at(&p.model, &p.q0))
        .map_err(|e| ctrl_err(s, "goal", e))?;
    for (label, spec) in &s.controllers {
        build_stack(s, &p, label, spec, &p.q0)?;
    }
    if s.sim.engine == Engine::Ideal && !s.obstacles.is_empty() {
        return Err(RunnerError::Scenario {
            file: s.source.display().to_string(),
            message: "obstacles: the ideal engine has no contacts; use engine = \"rapier\"".into(),
        });
    }
    Ok(())
}

fn ctrl_err(s: &Scenario, field: &str, e: impl std::fmt::Display) -> RunnerError {
    RunnerError::Scenario {
        file: s.source.display().to_string(),
        message: format!("{field}: {e}"),
    }
}

fn obstacle_pose(position: &[f64; 3], rpy_deg: &[f64; 3]) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(position[0], position[1], position[2]),
        UnitQuaternion::from_euler_angles(
            rpy_deg[0].to_radians(),
            rpy_deg[1].to_radians(),
            rpy_deg[2].to_radians(),
        ),
    )
}

/// A URDF of the static obstacles (one fixed link each), so both viewers draw them.
pub fn obstacles_urdf(s: &Scenario) -> Option<String> {
    if s.obstacles.is_empty() {
        return None;
    }
    let mut u =
        String::from("<?xml version=\"1.0\"?>\n<robot name=\"env\">\n  <link name=\"world\"/>\n");
    for (i, o) in s.obstacles.iter().enumerate() {
        let geom = match &o.shape {
            ShapeSpec::Box { half_extents: h } => format!(
                "<box size=\"{} {} {}\"/>",
                2.0 * h[0],
                2.0 * h[1],
                2.0 * h[2]
            ),
            ShapeSpec::Cylinder {
                radius,
                half_height,
            } => format!(
                "<cylinder radius=\"{radius}\" length=\"{}\"/>",
                2.0 * half_height
            ),
            ShapeSpec::Sphere { radius } => format!("<sphere radius=\"{radius}\"/>"),
        };
        let p = o.position;
        let r = o.rpy_deg.map(f64::to_radians);
        u += &format!(
            "  <link name=\"env_{i}\"><visual><geometry>{geom}</geometry><material name=\"env\"><color rgba=\"0.6 0.5 0.4 1\"/></material></visual><collision><geometry>{geom}</geometry></collision></link>\n  <joint name=\"env_joint_{i}\" type=\"fixed\"><parent link=\"world\"/><child link=\"env_{i}\"/><origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/></joint>\n",
            p[0], p[1], p[2], r[0], r[1], r[2]
        );
    }
    u += "</robot>\n";
    Some(u)
}

fn build_env(
    s: &Scenario,
    p: &Prepared,
) -> Result<Box<dyn singular_sim::Environment>, RunnerError> {
    let zeros = DVector::zeros(p.model.dof());
    let mut env: Box<dyn singular_sim::Environment> = match s.sim.engine {
        Engine::Ideal => Box::new(singular_sim::IdealEnv::new(
            &p.model,
            &singular_sim::IdealOptions {
                dt: s.sim.dt,
                // the stops rapier enforces (`ArmOptions::joint_limits`, on by default)
                position_limits: true,
            },
        )?),
        Engine::Rapier => {
            let mut opts = singular_sim::RapierOptions {
                dt: s.sim.dt,
                ..Default::default()
            };
            opts.arm.mesh_collision = match s.robot.mesh_collision {
                crate::scenario::MeshCollisionSpec::ConvexHull => {
                    singular_sim::MeshCollision::ConvexHull
                }
                crate::scenario::MeshCollisionSpec::Trimesh => singular_sim::MeshCollision::TriMesh,
            };
            let mut env = singular_sim::RapierEnv::new(&p.urdf.robot, &p.model, &opts)?;
            for o in &s.obstacles {
                let shape = match &o.shape {
                    ShapeSpec::Box { half_extents: h } => singular_sim::Shape::Box {
                        half_extents: Vector3::new(h[0], h[1], h[2]),
                    },
                    ShapeSpec::Cylinder {
                        radius,
                        half_height,
                    } => singular_sim::Shape::Cylinder {
                        radius: *radius,
                        half_height: *half_height,
                    },
                    ShapeSpec::Sphere { radius } => singular_sim::Shape::Sphere { radius: *radius },
                };
                env.add_obstacle(&singular_sim::Obstacle {
                    shape,
                    pose: obstacle_pose(&o.position, &o.rpy_deg),
                    friction: o.friction,
                })?;
            }
            Box::new(env)
        }
    };
    env.set_state(&p.q0, &zeros)?;
    Ok(env)
}

fn header(
    s: &Scenario,
    p: &Prepared,
    label: &str,
    spec: &singular_control::spec::ControllerSpec,
    m: usize,
) -> (RecordingHeader, Vec<Isometry3<f64>>) {
    let links = p.model.links();
    let mut frames: Vec<FrameEdge> = links
        .windows(2)
        .map(|w| FrameEdge::new(&w[0].name, &w[1].name))
        .collect();
    let mut fixed = Vec::new();
    if links[0].name != "world" {
        // the obstacles hang from "world": tie the arm's root to it
        frames.push(FrameEdge::new("world", &links[0].name));
        fixed.push(Isometry3::identity());
    }
    for w in p.model.welded_links() {
        frames.push(FrameEdge::new(&w.parent_link, &w.name));
        fixed.push(w.parent_from_link);
    }
    for (i, o) in s.obstacles.iter().enumerate() {
        frames.push(FrameEdge::new("world", format!("env_{i}")));
        fixed.push(obstacle_pose(&o.position, &o.rpy_deg));
    }
    let h = RecordingHeader {
        urdf_text: p.urdf.text.clone(),
        env_urdf_text: obstacles_urdf(s),
        joint_names: p.model.joint_names().map(str::to_string).collect(),
        link_names: links.iter().map(|l| l.name.clone()).collect(),
        frames,
        singular_value_count: m,
        scenario_text: s.text.clone(),
        controller: label.to_string(),
        controller_params_json: serde_json::to_string(spec).unwrap_or_else(|_| "{}".into()),
        program_version: format!("singular {}", env!("CARGO_PKG_VERSION")),
        ..Default::default()
    };
    (h, fixed)
}

/// Opens the MCAP recorder of `opts.out` (creating its directory), or the no-op recorder.
fn open_recorder(s: &Scenario, opts: &RunOptions<'_>) -> Result<Box<dyn Recorder>, RunnerError> {
    let Some(path) = &opts.out else {
        return Ok(Box::new(()));
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| RunnerError::Output {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?;
    }
    let rate = match s.recording.as_ref().and_then(|r| r.rate_hz) {
        Some(hz) => RecordRate::Hz(hz),
        None => RecordRate::EveryStep,
    };
    let mut rec = McapRecorder::create(
        path,
        McapOptions {
            rate,
            ..Default::default()
        },
    )?;
    if let Some(make) = opts.tap {
        rec.set_tap(make());
    }
    Ok(Box::new(rec))
}

/// Builds the control stack of controller `label` for the prepared scenario, starting at the
/// engine's state `q0`.
pub fn build_stack(
    s: &Scenario,
    p: &Prepared,
    label: &str,
    spec: &singular_control::spec::ControllerSpec,
    q0: &DVector<f64>,
) -> Result<ControlStack, RunnerError> {
    ControlStack::from_specs(&p.model, spec, &s.goal, q0, s.sim.dt).map_err(|e| match e {
        StackError::Controller(e) => ctrl_err(s, &format!("controllers.{label}"), e),
        StackError::Goal(e) => ctrl_err(s, "goal", e),
        e => ctrl_err(s, "sim", e),
    })
}

fn all_finite(v: &DVector<f64>) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Runs scenario `s` under the controller labelled `label`: the stack's tick, the engine, and
/// the observers (summary and trace, contacts, recording sampler).
pub fn run_one(s: &Scenario, label: &str, opts: &RunOptions<'_>) -> Result<RunOutput, RunnerError> {
    let spec = controller_spec(s, label)?;
    check_live_options(opts)?;
    let owned;
    let p = match opts.prepared {
        Some(p) => p,
        None => {
            owned = prepare(s)?;
            &owned
        }
    };
    let mut run = RunLoop::start(s, p, label, spec, opts)?;
    let started = Instant::now();
    for k in 0..run.steps {
        if opts.interrupt.is_some_and(|f| f.load(Ordering::Relaxed)) {
            run.obs.summary_mut().interrupted = true;
            break;
        }
        if let Some(f) = opts.pace {
            pace_to(k as f64 * s.sim.dt / f, started);
        }
        if run.step(k).is_break() {
            break;
        }
    }
    run.finish(p, started)
}

/// `--pace` is a finite number > 0, and `--live` comes with a recording.
fn check_live_options(opts: &RunOptions<'_>) -> Result<(), RunnerError> {
    if let Some(f) = opts.pace.filter(|f| !(f.is_finite() && *f > 0.0)) {
        return Err(RunnerError::Invalid {
            field: "--pace".into(),
            message: format!("must be a finite number > 0 (got {f})"),
        });
    }
    if opts.tap.is_some() && opts.out.is_none() {
        return Err(RunnerError::Invalid {
            field: "--live".into(),
            message:
                "serves the recording as it is written, so the run must record (drop --no-record)"
                    .into(),
        });
    }
    Ok(())
}

/// Waits until the wall clock since `started` reaches `wall_s` seconds (no allocation).
fn pace_to(wall_s: f64, started: Instant) {
    let due = std::time::Duration::try_from_secs_f64(wall_s).unwrap_or_default();
    if let Some(wait) = due.checked_sub(started.elapsed()) {
        std::thread::sleep(wait);
    }
}

/// `(scenario, label) => the controller's spec`, or an error naming the labels there are.
fn controller_spec<'s>(
    s: &'s Scenario,
    label: &str,
) -> Result<&'s singular_control::spec::ControllerSpec, RunnerError> {
    s.controllers
        .get(label)
        .ok_or_else(|| RunnerError::Invalid {
            field: "--controller".into(),
            message: format!(
                "unknown controller \"{label}\" in {} (labels: {})",
                s.source.display(),
                s.labels().join(", ")
            ),
        })
}

/// The state of one run's loop: the engine, the stack, the observers and the recorder, with
/// every buffer sized once at [`RunLoop::start`].
struct RunLoop<'r> {
    s: &'r Scenario,
    label: &'r str,
    model: &'r RobotModel,
    progress: Option<&'r (dyn Fn(f64) + Sync)>,
    env: Box<dyn singular_sim::Environment>,
    stack: ControlStack,
    q: DVector<f64>,
    qd: DVector<f64>,
    obs: SummaryObserver,
    path: PathObserver,
    sampler: RecordingSampler,
    recorder: Box<dyn Recorder>,
    log_line: String,
    steps: usize,
    last_progress: usize,
    final_status: &'static str,
    stop_error: Option<RunnerError>,
    out: Option<PathBuf>,
    /// This tick's reference and pose error `(p_d − p, e_o)`, from [`RunLoop::control`].
    reference: Reference,
    errors: (Vector3<f64>, Vector3<f64>),
}

impl<'r> RunLoop<'r> {
    /// `(scenario, prepared model, controller spec, options) => engine at q0, stack at the
    /// engine's state, observers, recorder with its header written`.
    fn start(
        s: &'r Scenario,
        p: &'r Prepared,
        label: &'r str,
        spec: &singular_control::spec::ControllerSpec,
        opts: &'r RunOptions<'_>,
    ) -> Result<Self, RunnerError> {
        let model = &p.model;
        let n = model.dof();
        let env = build_env(s, p)?;
        let mut q = DVector::zeros(n);
        let mut qd = DVector::zeros(n);
        env.read_state(&mut q, &mut qd);
        let stack = build_stack(s, p, label, spec, &q)?;
        let m = stack.analysis().report.raw.sigma.len();
        let steps = s.steps();
        let obs = SummaryObserver::new(label, steps, n, opts.keep_trace, !s.obstacles.is_empty());
        let path = PathObserver::new(stack.goal());
        let (mut hdr, fixed_frames) = header(s, p, label, spec, m);
        if opts.out.is_some() {
            // a missing mesh stops the run here, before the recording file is created
            hdr.meshes = link_meshes(s, p, s.mesh_embedding)?;
        }
        let sampler = RecordingSampler::new(model, &hdr, fixed_frames, m);
        let mut recorder = open_recorder(s, opts)?;
        recorder.begin(&hdr)?;
        let reference = stack.goal().sample(0.0);
        Ok(RunLoop {
            s,
            label,
            model,
            progress: opts.progress,
            env,
            stack,
            q,
            qd,
            obs,
            path,
            sampler,
            recorder,
            log_line: String::with_capacity(128),
            steps,
            last_progress: 0,
            final_status: "not_started",
            stop_error: None,
            out: opts.out.clone(),
            reference,
            errors: (Vector3::zeros(), Vector3::zeros()),
        })
    }

    /// One step `k` as its stages: sense → the stack's tick (kinematics, analysis, control) and
    /// the observers → actuate → the engine's step → contacts and the recording → progress.
    /// `Break` ends the run (non-finite state or command, engine or recorder error).
    fn step(&mut self, k: usize) -> ControlFlow<()> {
        let t = k as f64 * self.s.sim.dt;
        self.sense()?;
        self.control(t)?;
        self.actuate()?;
        self.engine_step()?;
        self.observe_and_record(t)?;
        self.report_progress(k);
        ControlFlow::Continue(())
    }

    /// `engine => q, q̇`, checked finite, and the joint-limit counters.
    fn sense(&mut self) -> ControlFlow<()> {
        self.env.read_state(&mut self.q, &mut self.qd);
        if !(all_finite(&self.q) && all_finite(&self.qd)) {
            self.obs.summary_mut().nan_count += 1;
            self.final_status = "non_finite_state";
            return ControlFlow::Break(());
        }
        self.obs.check_limits(self.model, &self.q, &self.qd);
        ControlFlow::Continue(())
    }

    /// `(t, q, q̇) => the stack's solution`, checked finite; the tracking and path observers,
    /// and a log line per mode change.
    fn control(&mut self, t: f64) -> ControlFlow<()> {
        let dt = self.s.sim.dt;
        self.stack.tick(t, &self.q, &self.qd);
        let sol = self.stack.solution();
        if !all_finite(&sol.command) {
            self.obs.summary_mut().nan_count += 1;
            self.final_status = "non_finite_command";
            return ControlFlow::Break(());
        }
        self.reference = self.stack.goal().sample(t);
        self.errors = self.stack.pose_error(&self.reference);
        let report = &self.stack.analysis().report;
        self.path
            .observe(t, &self.stack.kinematics().world_from_tip);
        let errors = (&self.errors.0, &self.errors.1);
        let changed = self
            .obs
            .after_tick(self.model, t, dt, sol, &self.q, &self.qd, errors, report);
        if let Some(tr) = changed {
            use std::fmt::Write as _;
            self.log_line.clear();
            let from = tr.from.map_or("start", |f| f.name());
            let _ = write!(self.log_line, "{}: {from} -> {}", self.label, tr.to.name());
            let _ = self.recorder.log(t, LogLevel::Info, &self.log_line);
        }
        ControlFlow::Continue(())
    }

    /// `solution => engine command` (counted when the engine clamps it).
    fn actuate(&mut self) -> ControlFlow<()> {
        let sol = self.stack.solution();
        match self.env.apply(singular_sim::solution_command(sol)) {
            Ok(act) if act.clamped > 0 => self.obs.clamped(),
            Ok(_) => {}
            Err(e) => {
                self.stop_error = Some(e.into());
                return ControlFlow::Break(());
            }
        }
        self.final_status = sol.status.name();
        ControlFlow::Continue(())
    }

    /// The engine's step.
    fn engine_step(&mut self) -> ControlFlow<()> {
        if let Err(e) = self.env.step() {
            self.obs.summary_mut().nan_count += 1;
            self.final_status = "engine_error";
            self.stop_error = Some(e.into());
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    }

    /// `(engine contacts, stack state) => contact force per step, and the sample the recorder
    /// keeps` (`()` keeps none; MCAP decimates by rate), after the step.
    fn observe_and_record(&mut self, t: f64) -> ControlFlow<()> {
        let force_sum = collect_arm_contacts(self.env.contacts(), &mut self.sampler.contacts);
        if !self.s.obstacles.is_empty() {
            self.obs.contact_force.push(force_sum);
        }
        if !self.recorder.wants(t) {
            return ControlFlow::Continue(());
        }
        let sol = self.stack.solution();
        let reference = &self.reference;
        let view = StepView {
            t,
            q: &self.q,
            qd: &self.qd,
            tau: self.env.applied_torques().unwrap_or(sol.command.as_slice()),
            desired: Isometry3::from_parts(
                Translation3::from(reference.position),
                UnitQuaternion::from_rotation_matrix(&reference.rotation),
            ),
            error: self.errors,
            status: sol.status,
            health: self.obs.health,
        };
        let kin = self.stack.kinematics();
        let report = &self.stack.analysis().report;
        if let Err(e) = self
            .sampler
            .record(self.recorder.as_mut(), self.model, kin, report, &view)
        {
            self.stop_error = Some(e.into());
            return ControlFlow::Break(());
        }
        ControlFlow::Continue(())
    }

    /// Calls the progress callback every 1 % of the steps.
    fn report_progress(&mut self, k: usize) {
        if let Some(cb) = self.progress {
            let pct = (k + 1) * 100 / self.steps.max(1);
            if pct != self.last_progress {
                self.last_progress = pct;
                cb((k + 1) as f64 / self.steps.max(1) as f64);
            }
        }
    }

    /// `(observers, recorder) => summary (with path and contact metrics), trace, the finished
    /// recording`; the recording is finished whatever ended the loop, and the first error is
    /// returned.
    fn finish(self, p: &Prepared, started: Instant) -> Result<RunOutput, RunnerError> {
        let RunLoop {
            obs,
            path,
            mut recorder,
            final_status,
            stop_error,
            out,
            ..
        } = self;
        let (mut summary, trace, contact_force) = obs.finish();
        summary.final_status = final_status.to_string();
        summary.wall_time_s = started.elapsed().as_secs_f64();
        summary.exit_errors = exit_errors(&trace, 0.02);
        summary.initial_q = p.q0.iter().copied().collect();
        path.finish().write_into(&mut summary);
        let touching: Vec<f64> = contact_force.iter().copied().filter(|f| *f > 0.0).collect();
        if !contact_force.is_empty() {
            summary.contact_fraction = touching.len() as f64 / contact_force.len() as f64;
            summary.mean_contact_force = if touching.is_empty() {
                0.0
            } else {
                touching.iter().sum::<f64>() / touching.len() as f64
            };
            summary.max_contact_force = touching.iter().copied().fold(0.0, f64::max);
        }
        let finished = recorder.finish();
        if let Some(e) = stop_error {
            return Err(e);
        }
        finished?;
        Ok(RunOutput {
            summary,
            trace,
            recording: out,
            contact_force,
        })
    }
}

/// Position error norm `delay` seconds after each exit from a handling window.
pub fn exit_errors(trace: &Trace, delay: f64) -> Vec<f64> {
    exit_indices(trace, delay)
        .map(|j| {
            let e = trace.position_error[j];
            (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt()
        })
        .collect()
}

/// Step indices `delay` seconds after each exit from a singularity-handling mode.
pub(crate) fn exit_indices(trace: &Trace, delay: f64) -> impl Iterator<Item = usize> + '_ {
    (1..trace.handling.len())
        .filter(|&i| trace.handling[i - 1] && !trace.handling[i])
        .map(move |i| {
            let t_exit = trace.t[i] + delay;
            trace
                .t
                .iter()
                .position(|&t| t >= t_exit)
                .unwrap_or(trace.t.len() - 1)
        })
}

/// Output path for `label` when a template contains `{controller}`, or `dir/<scenario>_<label>.mcap`.
pub fn recording_path(template: &Path, label: &str) -> PathBuf {
    let s = template.display().to_string();
    if s.contains("{controller}") {
        PathBuf::from(s.replace("{controller}", label))
    } else {
        template.to_path_buf()
    }
}

/// Whether a status is a singularity-handling mode (shaded in plots; exit errors measured).
pub fn is_handling(status: singular_control::solution::Status) -> bool {
    use singular_control::solution::Status::*;
    matches!(
        status.mode(),
        NearSingular
            | BoundaryFoldBack
            | Resuming
            | InternalCollapsed
            | SelfMotion
            | EscapeThrough
            | BoundaryMotion
            | Reflect
    )
}
