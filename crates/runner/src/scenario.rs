//! The scenario file format (`scenarios/*.toml`, version 1), deserialised with serde
//! (`deny_unknown_fields`) and validated into errors that name the file and the field.
//!
//! Kept in one file (about 630 lines): every field's type, default, documentation and check
//! sit side by side, so the format and its validation cannot drift apart.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::RunnerError;

/// Current scenario format version.
pub const SCENARIO_VERSION: u32 = 1;

/// Longest simulated duration (s).
pub const MAX_DURATION_S: f64 = 3600.0;

/// Most control steps of one run: an hour at 1 kHz. A run keeps a trace of about
/// 66 + 16·n bytes per step (n joints), so this bounds one run's memory to ~0.6 GB at n = 6.
pub const MAX_STEPS: usize = 3_600_000;

/// Most control steps of one `compare`, summed over its controllers (their traces live
/// together): five controllers for an hour at 1 kHz, ~2.9 GB of trace at n = 6.
pub const MAX_COMPARE_STEPS: usize = 18_000_000;

/// Largest scenario file read (1 MiB; shipped ones are a few kB).
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;

/// Most static obstacles (each is a rapier collider and a `/contacts` entry).
pub const MAX_OBSTACLES: usize = 1000;

/// A whole scenario file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Format version, must be 1.
    pub version: u32,
    /// Short name (used for output files).
    pub name: String,
    /// What the scenario reproduces.
    #[serde(default)]
    pub description: String,
    /// The arm.
    pub robot: RobotSpec,
    /// Engine and timing.
    pub sim: SimSpec,
    /// The reference.
    pub goal: singular_control::goal::GoalSpec,
    /// Controllers to run, by label (a label is the name in tables, plots and `--controller`).
    pub controllers: BTreeMap<String, singular_control::spec::ControllerSpec>,
    /// Static obstacles (rapier engine only).
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
    /// Recording.
    #[serde(default)]
    pub recording: Option<RecordingSpec>,
    /// Expectations that make `run` fail when broken.
    #[serde(default)]
    pub expect: Expectations,
    /// The file the scenario was read from (set by the loader).
    #[serde(skip)]
    pub source: PathBuf,
    /// The file's text (for the recording's metadata).
    #[serde(skip)]
    pub text: String,
    /// Which of the robot's meshes a recording embeds: a run setting, not part of the file
    /// (the command line's `--mesh-embedding`; default the visual meshes).
    #[serde(skip)]
    pub mesh_embedding: crate::MeshEmbedding,
}

/// The arm.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// URDF path, relative to the scenario file, or a `package://name/...` URI found through
    /// the package search path (`singular_model::resolve_uri`: the scenario's directory and its
    /// parents, `package_path`, `--package-path`, `ROS_PACKAGE_PATH`).
    pub urdf: PathBuf,
    /// Tip link (default: end of the single chain).
    #[serde(default)]
    pub tip: Option<String>,
    /// Lock values (rad or m) of joints off the chain, by name; the others are locked at 0.
    #[serde(default)]
    pub lock: BTreeMap<String, f64>,
    /// Directories searched for `package://` URIs (the robot file and its collision meshes),
    /// relative to the scenario file; the CLI's `--package-path` adds to them.
    #[serde(default)]
    pub package_path: Vec<PathBuf>,
    /// Collision meshes as `convex_hull` (default) or `trimesh` (rapier engine).
    #[serde(default)]
    pub mesh_collision: MeshCollisionSpec,
    /// Task rows: `full` (6) or `planar` (x, y, yaw).
    #[serde(default)]
    pub task: singular_control::task::TaskSelection,
}

/// How collision meshes become shapes.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum MeshCollisionSpec {
    /// The convex hull of each mesh.
    #[default]
    ConvexHull,
    /// The triangle mesh itself.
    Trimesh,
}

/// Which engine.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Engine {
    /// rapier3d-f64 multibody with contacts.
    Rapier,
    /// The model's own forward dynamics, RK4, no contacts.
    Ideal,
}

impl Engine {
    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Engine::Rapier => "rapier",
            Engine::Ideal => "ideal",
        }
    }
}

/// Engine and timing.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SimSpec {
    /// Engine.
    pub engine: Engine,
    /// Control and physics step (s), > 0.
    pub dt: f64,
    /// Duration (s), > 0 and ≤ 3600.
    pub duration: f64,
    /// Initial joint positions (rad / m).
    #[serde(default)]
    pub initial_q: Option<Vec<f64>>,
    /// Initial joint positions in degrees (revolute joints).
    #[serde(default)]
    pub initial_q_deg: Option<Vec<f64>>,
    /// Refine the initial q (used as the seed) by inverse kinematics onto the goal's pose at
    /// t = 0, so the run starts on the reference. Default false.
    #[serde(default)]
    pub start_on_goal: bool,
}

/// A static obstacle.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Name (for contact reports).
    #[serde(default)]
    pub name: String,
    /// Shape.
    pub shape: ShapeSpec,
    /// Position in the world (m).
    #[serde(default)]
    pub position: [f64; 3],
    /// Orientation roll-pitch-yaw in degrees.
    #[serde(default)]
    pub rpy_deg: [f64; 3],
    /// Friction coefficient.
    #[serde(default = "default_friction")]
    pub friction: f64,
}

fn default_friction() -> f64 {
    0.5
}

/// Obstacle shapes.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// Box with half extents (m).
    Box {
        /// Half extents.
        half_extents: [f64; 3],
    },
    /// Cylinder along z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Half height (m).
        half_height: f64,
    },
    /// Sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
}

/// Recording options.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RecordingSpec {
    /// Output path (relative to the working directory); `{controller}` is replaced by the label.
    pub path: PathBuf,
    /// Recording rate (Hz); default every step.
    #[serde(default)]
    pub rate_hz: Option<f64>,
}

/// Expectations checked after a run.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Expectations {
    /// Every controller's RMS position error must be below this (m).
    #[serde(default)]
    pub max_rms_position_error: Option<f64>,
    /// Per-controller RMS position error bounds (m), by label.
    #[serde(default)]
    pub max_rms_position_error_by: BTreeMap<String, f64>,
    /// Labels in increasing RMS position error (the type-II paper's ranking claim).
    #[serde(default)]
    pub ranking: Vec<String>,
    /// Every controller must finish without NaN and within limits.
    #[serde(default = "yes")]
    pub no_nan: bool,
    /// Pairs `[a, b]`: the exit error of a is smaller than that of b.
    #[serde(default)]
    pub smaller_exit_error: Vec<[String; 2]>,
    /// Runs that must enter a singularity-handling status: a label (any handling status) or
    /// `[label, status]` (that specific handling status, e.g. `"boundary_fold_back"`).
    #[serde(default)]
    pub must_handle: Vec<HandleClaim>,
    /// A ranking step holds only when the smaller RMS is below `(1 − ranking_margin)` times the
    /// larger one (a margin above numerical noise). Default 0.
    #[serde(default)]
    pub ranking_margin: f64,
    /// `[a, b, r]`: RMS position error of a ≤ r × that of b.
    #[serde(default)]
    pub rms_ratio_below: Vec<(String, String, f64)>,
    /// `[a, b]`: the contact in-band fraction of a (band `contact_force_band`) exceeds b's.
    #[serde(default)]
    pub in_band_above: Vec<[String; 2]>,
    /// `[label, status, min_s, max_s]`: total time the controller reports `status` lies in
    /// `[min_s, max_s]` (s).
    #[serde(default)]
    pub status_time: Vec<(String, String, f64, f64)>,
    /// `[label, region, min_s, max_s]`: total time the arm spends in `region` lies in
    /// `[min_s, max_s]` (s); `region` is `"singular"` (the summary's
    /// `time_in_singular_region`) or `"boundary"` (`time_in_boundary_region`).
    #[serde(default)]
    pub region_time: Vec<(String, String, f64, f64)>,
    /// Labels whose run folds back at the boundary as in the type-II paper's Fig. 8: some
    /// uninterrupted stretch of `boundary_fold_back` steps contains a step inside the boundary
    /// region and ends outside it (the arm entered the region, moved within it under the
    /// fold-back, and was brought back out).
    #[serde(default)]
    pub folds_back: Vec<String>,
    /// `[label, n]`: at most n status changes over the run (no limit cycle).
    #[serde(default)]
    pub max_mode_changes: Vec<(String, usize)>,
    /// `[label, status]`: the controller never reports `status`.
    #[serde(default)]
    pub never_see: Vec<[String; 2]>,
    /// `[label, status, t]`: the controller does not report `status` after `t` (s); a mode
    /// left in time (no dead end once the goal is reachable again).
    #[serde(default)]
    pub left_by: Vec<(String, String, f64)>,
    /// `[label, status]`: under `label`, the controller reports `status` (its snake-case name,
    /// e.g. `"self_motion"`) at least once.
    #[serde(default)]
    pub must_see: Vec<[String; 2]>,
    /// `[label, joint (1-based), value]`: under `label`, joint `joint` passes through `value`
    /// (rad), e.g. the planar 3R's θ2 = π.
    #[serde(default)]
    pub crosses: Vec<(String, usize, f64)>,
    /// Minimum and maximum summed contact normal force (N) while in contact, after settling.
    #[serde(default)]
    pub contact_force_band: Option<[f64; 2]>,
    /// Fraction of the steps after settling whose summed force must lie in the band (default 0.9).
    #[serde(default = "default_in_band")]
    pub contact_in_band_fraction: f64,
    /// Labels the contact band applies to (default: every controller).
    #[serde(default)]
    pub contact_labels: Vec<String>,
    /// `[label, max_path_deviation_m, max_path_orientation_deviation_rad, completed_by_s]`: the
    /// tip stays within these distances of the goal's geometric path and completes the path
    /// (`completion_time` ≤ `completed_by_s`), see `singular_runner::path_metrics`.
    #[serde(default)]
    pub path_kept: Vec<(String, f64, f64, f64)>,
}

impl Default for Expectations {
    fn default() -> Self {
        Expectations {
            max_rms_position_error: None,
            max_rms_position_error_by: BTreeMap::new(),
            ranking: Vec::new(),
            no_nan: true,
            smaller_exit_error: Vec::new(),
            must_handle: Vec::new(),
            ranking_margin: 0.0,
            rms_ratio_below: Vec::new(),
            in_band_above: Vec::new(),
            status_time: Vec::new(),
            region_time: Vec::new(),
            folds_back: Vec::new(),
            max_mode_changes: Vec::new(),
            never_see: Vec::new(),
            left_by: Vec::new(),
            crosses: Vec::new(),
            must_see: Vec::new(),
            contact_force_band: None,
            contact_in_band_fraction: default_in_band(),
            contact_labels: Vec::new(),
            path_kept: Vec::new(),
        }
    }
}

/// One `must_handle` entry: a label, or `[label, status]`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum HandleClaim {
    /// Any singularity-handling status.
    Any(String),
    /// This handling status.
    Mode([String; 2]),
}

impl HandleClaim {
    /// The controller label.
    pub fn label(&self) -> &String {
        match self {
            HandleClaim::Any(l) => l,
            HandleClaim::Mode([l, _]) => l,
        }
    }
}

fn default_in_band() -> f64 {
    0.9
}

fn yes() -> bool {
    true
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

impl Scenario {
    /// Reads, parses and validates a scenario file.
    pub fn from_file(path: &Path) -> Result<Scenario, RunnerError> {
        let err = |message: String| RunnerError::Scenario {
            file: path.display().to_string(),
            message,
        };
        let file = std::fs::File::open(path).map_err(|e| err(format!("cannot read: {e}")))?;
        // bounded read: a device or a huge file is refused, never read whole
        let mut text = String::new();
        std::io::Read::read_to_string(
            &mut std::io::Read::take(file, MAX_SCENARIO_BYTES + 1),
            &mut text,
        )
        .map_err(|e| err(format!("cannot read: {e}")))?;
        if text.len() as u64 > MAX_SCENARIO_BYTES {
            return Err(err(format!(
                "the file is larger than the limit of {MAX_SCENARIO_BYTES} bytes (1 MiB)"
            )));
        }
        Self::from_str(&text, path)
    }

    /// Parses and validates scenario text; `path` names it in errors and anchors relative paths.
    #[allow(clippy::should_implement_trait)]
    pub fn from_str(text: &str, path: &Path) -> Result<Scenario, RunnerError> {
        let file = path.display().to_string();
        let mut s: Scenario = toml::from_str(text).map_err(|e| {
            let pos = e.span().map(|sp| {
                let before = &text[..sp.start.min(text.len())];
                let line = before.matches('\n').count() + 1;
                let col = sp.start - before.rfind('\n').map_or(0, |i| i + 1) + 1;
                format!("{line}:{col}: ")
            });
            RunnerError::Scenario {
                file: file.clone(),
                message: format!("{}{}", pos.unwrap_or_default(), one_line(e.message())),
            }
        })?;
        s.source = path.to_path_buf();
        s.text = text.to_string();
        s.validate()?;
        Ok(s)
    }

    fn err(&self, field: &str, message: impl Into<String>) -> RunnerError {
        RunnerError::Scenario {
            file: self.source.display().to_string(),
            message: format!("{field}: {}", message.into()),
        }
    }

    /// Checks every number and cross-field rule.
    pub fn validate(&self) -> Result<(), RunnerError> {
        if self.version != SCENARIO_VERSION {
            return Err(self.err(
                "version",
                format!(
                    "unsupported version {} (this program reads {SCENARIO_VERSION})",
                    self.version
                ),
            ));
        }
        let sim = &self.sim;
        if !(sim.dt.is_finite() && sim.dt > 0.0) {
            return Err(self.err(
                "sim.dt",
                format!("must be a finite number > 0 (got {})", sim.dt),
            ));
        }
        if sim.dt > 0.1 {
            return Err(self.err(
                "sim.dt",
                format!("{} s is too coarse for control (max 0.1 s)", sim.dt),
            ));
        }
        if !(sim.duration.is_finite() && sim.duration > 0.0) {
            return Err(self.err(
                "sim.duration",
                format!("must be a finite number > 0 (got {})", sim.duration),
            ));
        }
        if sim.duration > MAX_DURATION_S || sim.duration / sim.dt > MAX_STEPS as f64 {
            return Err(self.err(
                "sim.duration",
                format!(
                    "{} s at dt {} s is {:.3e} steps, beyond the limits of {MAX_DURATION_S} s and {MAX_STEPS} steps (an hour at 1 kHz)",
                    sim.duration,
                    sim.dt,
                    sim.duration / sim.dt
                ),
            ));
        }
        if sim.initial_q.is_some() && sim.initial_q_deg.is_some() {
            return Err(self.err(
                "sim.initial_q_deg",
                "give initial_q or initial_q_deg, not both",
            ));
        }
        for (field, v) in [
            ("sim.initial_q", &sim.initial_q),
            ("sim.initial_q_deg", &sim.initial_q_deg),
        ] {
            if let Some(v) = v {
                if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                    return Err(self.err(
                        &format!("{field}[{i}]"),
                        format!("is not finite ({})", v[i]),
                    ));
                }
            }
        }
        if self.controllers.is_empty() {
            return Err(self.err("controllers", "at least one controller is needed"));
        }
        if self.obstacles.len() > MAX_OBSTACLES {
            return Err(self.err(
                "obstacles",
                format!(
                    "{} obstacles, more than the limit of {MAX_OBSTACLES}",
                    self.obstacles.len()
                ),
            ));
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let f = format!("obstacles[{i}]");
            let nums: Vec<f64> = o
                .position
                .iter()
                .chain(o.rpy_deg.iter())
                .copied()
                .chain(std::iter::once(o.friction))
                .collect();
            if nums.iter().any(|x| !x.is_finite()) {
                return Err(self.err(&f, "non-finite position, rpy_deg or friction"));
            }
            let dims: Vec<f64> = match &o.shape {
                ShapeSpec::Box { half_extents } => half_extents.to_vec(),
                ShapeSpec::Cylinder {
                    radius,
                    half_height,
                } => vec![*radius, *half_height],
                ShapeSpec::Sphere { radius } => vec![*radius],
            };
            if dims.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                return Err(self.err(&format!("{f}.shape"), "dimensions must be finite and > 0"));
            }
        }
        if let Some(r) = &self.recording {
            if let Some(hz) = r.rate_hz {
                if !(hz.is_finite() && hz > 0.0) {
                    return Err(self.err("recording.rate_hz", format!("must be > 0 (got {hz})")));
                }
            }
        }
        for label in self
            .expect
            .ranking
            .iter()
            .chain(self.expect.must_handle.iter().map(HandleClaim::label))
            .chain(self.expect.smaller_exit_error.iter().flatten())
            .chain(
                self.expect
                    .rms_ratio_below
                    .iter()
                    .flat_map(|c| [&c.0, &c.1]),
            )
            .chain(self.expect.in_band_above.iter().flatten())
            .chain(self.expect.status_time.iter().map(|c| &c.0))
            .chain(self.expect.region_time.iter().map(|c| &c.0))
            .chain(self.expect.folds_back.iter())
            .chain(self.expect.max_mode_changes.iter().map(|c| &c.0))
            .chain(self.expect.never_see.iter().map(|c| &c[0]))
            .chain(self.expect.left_by.iter().map(|c| &c.0))
            .chain(self.expect.contact_labels.iter())
            .chain(self.expect.crosses.iter().map(|c| &c.0))
            .chain(self.expect.must_see.iter().map(|c| &c[0]))
            .chain(self.expect.path_kept.iter().map(|c| &c.0))
        {
            if !self.controllers.contains_key(label) {
                return Err(self.err(
                    "expect",
                    format!(
                        "unknown controller label \"{label}\" (labels: {})",
                        self.labels().join(", ")
                    ),
                ));
            }
        }
        let e = &self.expect;
        if !(e.ranking_margin.is_finite() && (0.0..1.0).contains(&e.ranking_margin)) {
            return Err(self.err(
                "expect.ranking_margin",
                format!("must be in [0, 1) (got {})", e.ranking_margin),
            ));
        }
        for (i, c) in e.rms_ratio_below.iter().enumerate() {
            if !(c.2.is_finite() && c.2 > 0.0) {
                return Err(self.err(
                    &format!("expect.rms_ratio_below[{i}]"),
                    format!("ratio must be > 0 (got {})", c.2),
                ));
            }
        }
        for (i, c) in e.left_by.iter().enumerate() {
            if !(c.2.is_finite() && c.2 >= 0.0) {
                return Err(self.err(
                    &format!("expect.left_by[{i}]"),
                    format!("time must be finite and ≥ 0 (got {})", c.2),
                ));
            }
        }
        for (i, c) in e.status_time.iter().enumerate() {
            if !(c.2.is_finite() && c.3.is_finite() && 0.0 <= c.2 && c.2 <= c.3) {
                return Err(self.err(
                    &format!("expect.status_time[{i}]"),
                    format!("need 0 ≤ min_s ≤ max_s (got {}, {})", c.2, c.3),
                ));
            }
        }
        for (i, c) in e.region_time.iter().enumerate() {
            if !(c.2.is_finite() && c.3.is_finite() && 0.0 <= c.2 && c.2 <= c.3) {
                return Err(self.err(
                    &format!("expect.region_time[{i}]"),
                    format!("need 0 ≤ min_s ≤ max_s (got {}, {})", c.2, c.3),
                ));
            }
            if !matches!(c.1.as_str(), "singular" | "boundary") {
                return Err(self.err(
                    &format!("expect.region_time[{i}]"),
                    format!("unknown region \"{}\" (regions: singular, boundary)", c.1),
                ));
            }
        }
        for (i, c) in e.path_kept.iter().enumerate() {
            if ![c.1, c.2, c.3].iter().all(|x| x.is_finite() && *x >= 0.0) {
                return Err(self.err(
                    &format!("expect.path_kept[{i}]"),
                    format!("need finite bounds ≥ 0 (got {}, {}, {})", c.1, c.2, c.3),
                ));
            }
        }
        let statuses = singular_control::solution::Status::ALL.map(|s| s.name());
        let named = e
            .must_handle
            .iter()
            .filter_map(|c| match c {
                HandleClaim::Mode([_, s]) => Some(s),
                HandleClaim::Any(_) => None,
            })
            .chain(e.status_time.iter().map(|c| &c.1))
            .chain(e.never_see.iter().map(|c| &c[1]))
            .chain(e.left_by.iter().map(|c| &c.1))
            .chain(e.must_see.iter().map(|c| &c[1]));
        for st in named {
            if !statuses.contains(&st.as_str()) {
                return Err(self.err(
                    "expect",
                    format!(
                        "unknown status \"{st}\" (statuses: {})",
                        statuses.join(", ")
                    ),
                ));
            }
        }
        if let Some(x) = self.expect.max_rms_position_error {
            if !(x.is_finite() && x > 0.0) {
                return Err(self.err(
                    "expect.max_rms_position_error",
                    format!("must be > 0 (got {x})"),
                ));
            }
        }
        Ok(())
    }

    /// Refuses a comparison of `controllers` runs whose traces together would exceed
    /// [`MAX_COMPARE_STEPS`] steps.
    pub fn check_compare(&self, controllers: usize) -> Result<(), RunnerError> {
        let total = self.steps().saturating_mul(controllers);
        if total > MAX_COMPARE_STEPS {
            return Err(self.err(
                "controllers",
                format!(
                    "{controllers} controllers × {} steps = {total} steps to keep in memory, beyond the limit of {MAX_COMPARE_STEPS}; compare fewer (--controllers) or shorten sim.duration",
                    self.steps()
                ),
            ));
        }
        Ok(())
    }

    /// Controller labels in file order (sorted).
    pub fn labels(&self) -> Vec<String> {
        self.controllers.keys().cloned().collect()
    }

    /// The package search path: `robot.package_path` resolved against the scenario's
    /// directory, then `ROS_PACKAGE_PATH`.
    pub fn package_path(&self) -> singular_model::PackagePath {
        let dir = self.source.parent().unwrap_or(Path::new("."));
        singular_model::PackagePath::new(
            self.robot
                .package_path
                .iter()
                .map(|p| {
                    if p.is_absolute() {
                        p.clone()
                    } else {
                        dir.join(p)
                    }
                })
                .collect(),
        )
    }

    /// The URDF file: a `package://` URI resolved through [`Scenario::package_path`], any
    /// other path against the scenario's directory.
    pub fn resolve_urdf(&self) -> Result<PathBuf, RunnerError> {
        let uri = self.robot.urdf.to_string_lossy();
        if !uri.starts_with("package://") {
            return Ok(self.urdf_path());
        }
        singular_model::resolve_uri(&uri, Some(&self.source), &self.package_path())
            .map_err(|m| self.err("robot.urdf", m))
    }

    /// The URDF path resolved against the scenario's directory.
    pub fn urdf_path(&self) -> PathBuf {
        if self.robot.urdf.is_absolute() {
            self.robot.urdf.clone()
        } else {
            self.source
                .parent()
                .unwrap_or(Path::new("."))
                .join(&self.robot.urdf)
        }
    }

    /// Number of control steps.
    pub fn steps(&self) -> usize {
        (self.sim.duration / self.sim.dt).round() as usize
    }
}
