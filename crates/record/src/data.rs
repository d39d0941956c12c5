//! Plain data handed to a [`Recorder`](crate::Recorder): the header (once) and a sample (per step).
//!
//! Everything here is plain `f64`, slices and nalgebra types, so the recorder depends on no other
//! workspace crate. Units are SI (m, rad, s, N, N·m) unless a field says otherwise.

use nalgebra::{Isometry3, Point3, Vector3};

/// One edge of the frame tree: `parent_from_child` is published on `/tf` for every sample.
///
/// Frame ids are URDF link names (plus `world` and any extra frames), because both Foxglove's URDF
/// layer and Rerun's URDF importer place a link's geometry at the tf frame of the same name.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct FrameEdge {
    /// Parent frame id (a URDF link name, or `world`).
    pub parent: String,
    /// Child frame id (a URDF link name).
    pub child: String,
}

impl FrameEdge {
    /// An edge `parent → child`.
    pub fn new(parent: impl Into<String>, child: impl Into<String>) -> Self {
        Self {
            parent: parent.into(),
            child: child.into(),
        }
    }
}

/// Everything that is fixed for one run. Passed once to [`Recorder::begin`](crate::Recorder::begin).
///
/// Build it with struct-update syntax from [`RecordingHeader::default`].
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingHeader {
    /// The robot's URDF text. Published on `/robot_description` and attached as `robot.urdf`.
    pub urdf_text: String,
    /// Optional second URDF for the environment (obstacles, table). Published on
    /// `/env/robot_description` and attached as `env.urdf`. Its links need tf edges too
    /// (e.g. `world → table`), which go into [`frames`](Self::frames) like any other edge.
    pub env_urdf_text: Option<String>,
    /// Actuated joints in model order. `Sample::{q, qd, tau}` have this length.
    pub joint_names: Vec<String>,
    /// Links in model order. [`ContactSample::link`] indexes this list, and `/contacts/force`
    /// has one series per entry.
    pub link_names: Vec<String>,
    /// The frame tree: every URDF joint's `parent link → child link` (fixed joints included), plus
    /// the root edge (e.g. `world → base_link`), environment edges (e.g. `world → table`) and any
    /// extra frames the caller wants to show (e.g. `world → target`).
    /// [`Sample::frame_transforms`] gives `parent_from_child` for each edge, in this order.
    pub frames: Vec<FrameEdge>,
    /// Name of the world frame (default `world`). The desired tool pose and contact markers are
    /// expressed in it.
    pub world_frame: String,
    /// Frame id under which [`Sample::tip_desired`] is published as `world_frame → desired_frame`
    /// (default `tool_desired`). `None` disables it.
    pub desired_frame: Option<String>,
    /// Number of singular values per sample (`min(6, n)`, fixed for a run). Their series are named
    /// `sigma_1 .. sigma_m` (largest first), see [`crate::schemas::singularity_series_names`].
    pub singular_value_count: usize,
    /// The scenario file's contents, verbatim (MCAP metadata `scenario`).
    pub scenario_text: String,
    /// Controller name (MCAP metadata `controller`).
    pub controller: String,
    /// Controller parameters as a JSON document (MCAP metadata `controller_params`). Must be valid
    /// JSON, or empty.
    pub controller_params_json: String,
    /// Version of the program that produced the run, e.g. `git describe` (MCAP metadata
    /// `program_version`). Never a date or wall-clock time: files must stay deterministic.
    pub program_version: String,
    /// The robot's meshes, embedded so that the 3D views draw the arm without its package
    /// path: each one becomes a binary STL model in a `foxglove.SceneUpdate` at t = 0, on
    /// `/robot_meshes/visual` or `/robot_meshes/collision` (a topic is added only when it has a
    /// mesh, after every other channel). Empty: no mesh topic.
    pub meshes: Vec<LinkMesh>,
}

/// Which geometry of a URDF link a [`LinkMesh`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MeshRole {
    /// A `<visual>` mesh (topic `/robot_meshes/visual`).
    Visual,
    /// A `<collision>` mesh (topic `/robot_meshes/collision`).
    Collision,
}

/// One mesh of a URDF link, as triangles in the link frame.
///
/// The caller applies the `<origin>` and `scale` of the URDF element to the vertices, so the
/// mesh is drawn at the tf frame named [`link`](Self::link) as it is.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkMesh {
    /// The link (and tf frame) the mesh belongs to.
    pub link: String,
    /// Visual or collision geometry.
    pub role: MeshRole,
    /// Where it came from (the URI as the URDF writes it); kept in the entity's metadata.
    pub source: String,
    /// Vertices in the link frame (m).
    pub vertices: Vec<[f32; 3]>,
    /// Triangles as indices into [`vertices`](Self::vertices), counter-clockwise seen from
    /// outside.
    pub triangles: Vec<[u32; 3]>,
    /// RGBA colour in 0..1 (the URDF material's, or a default grey).
    pub color: [f32; 4],
}

impl Default for RecordingHeader {
    fn default() -> Self {
        Self {
            urdf_text: String::new(),
            env_urdf_text: None,
            joint_names: Vec::new(),
            link_names: Vec::new(),
            frames: Vec::new(),
            world_frame: "world".to_owned(),
            desired_frame: Some("tool_desired".to_owned()),
            singular_value_count: 0,
            scenario_text: String::new(),
            controller: String::new(),
            controller_params_json: String::new(),
            program_version: String::new(),
            meshes: Vec::new(),
        }
    }
}

/// Singularity analysis of the Jacobian at this step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SingularitySample<'a> {
    /// Singular values of the Jacobian, descending, length
    /// [`RecordingHeader::singular_value_count`].
    pub singular_values: &'a [f64],
    /// Singular values of the scaled (unit-consistent) Jacobian, descending, same length.
    pub singular_values_scaled: &'a [f64],
    /// Smallest singular value (raw).
    pub sigma_min: f64,
    /// Smallest singular value of the scaled Jacobian.
    pub sigma_min_scaled: f64,
    /// Yoshikawa manipulability `sqrt(det(J Jᵀ))`.
    pub manipulability: f64,
    /// Condition number `σ_max / σ_min`; `inf` at a singularity (recorded as NaN).
    pub condition_number: f64,
    /// `det(J)` for square Jacobians, `None` otherwise (recorded as NaN).
    pub det_j: Option<f64>,
    /// Region/status as a small integer (recorded as the `region` series).
    pub region_code: i32,
    /// Region/status label. A change of label is logged on `/log` automatically.
    pub region: &'a str,
}

/// Tool tracking error at this step (desired minus actual, in the world frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackingError {
    /// Position error in m (world frame). Its norm is recorded as `pos_norm`.
    pub position: Vector3<f64>,
    /// Orientation error as a rotation vector in rad (world frame). Its norm is `rot_norm`.
    pub orientation: Vector3<f64>,
}

impl Default for TrackingError {
    fn default() -> Self {
        Self {
            position: Vector3::zeros(),
            orientation: Vector3::zeros(),
        }
    }
}

/// One contact point between a robot link and anything else.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSample {
    /// Index into [`RecordingHeader::link_names`].
    pub link: usize,
    /// Contact point in the world frame (m).
    pub point_world: Point3<f64>,
    /// Contact normal in the world frame (unit vector); the marker arrow points along it.
    pub normal_world: Vector3<f64>,
    /// Penetration depth (m, positive when penetrating).
    pub depth: f64,
    /// Normal force magnitude (N).
    pub force: f64,
}

/// Cumulative health counters of the run, as of this step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct HealthCounters {
    /// Non-finite values detected so far (state, Jacobian or command), cumulative.
    pub non_finite: u64,
    /// Actuator saturation events so far (joint-steps whose command was clipped), cumulative.
    pub saturations: u64,
    /// Joints whose command was clipped in this step.
    pub saturated_joints: u32,
}

/// What the recorder sees after one simulation step. All slices are borrowed from the caller.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Sample<'a> {
    /// Simulation time in s (finite, ≥ 0). Becomes MCAP `log_time` in ns.
    pub t: f64,
    /// Joint positions (rad or m), in [`RecordingHeader::joint_names`] order.
    pub q: &'a [f64],
    /// Joint velocities.
    pub qd: &'a [f64],
    /// Applied joint torques/forces.
    pub tau: &'a [f64],
    /// `parent_from_child` for each [`RecordingHeader::frames`] edge, same order.
    pub frame_transforms: &'a [Isometry3<f64>],
    /// Desired tool pose, `world_from_tool_desired`. Published as the desired frame if both this
    /// and [`RecordingHeader::desired_frame`] are set.
    pub tip_desired: Option<Isometry3<f64>>,
    /// Singularity metrics.
    pub singularity: SingularitySample<'a>,
    /// Tracking error.
    pub tracking: TrackingError,
    /// Contacts of robot links at this step.
    pub contacts: &'a [ContactSample],
    /// Health counters.
    pub health: HealthCounters,
}
