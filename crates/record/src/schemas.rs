//! The recording format: topics, schema names and texts, series names. Versioned by
//! [`SCHEMA_VERSION`].
//!
//! Every schema is written out explicitly here (ROS 2 `.msg` text) or taken from the official
//! Foxglove protobuf descriptors shipped in the `foxglove` crate. Nothing is derived from Rust
//! field order.

/// Version of the recording layout (topics, series names and their order, units). Written to the
/// `singular` metadata record as `schema_version` and to every channel's metadata as
/// `singular.schema_version`. Bump it whenever a topic, a series name or a series' order changes.
pub const SCHEMA_VERSION: u32 = 1;

/// Name of the MCAP metadata record carrying the run description.
pub const METADATA_NAME: &str = "singular";

/// The MCAP header `library` string. Constant, so files do not depend on when they were written.
pub const LIBRARY: &str = concat!(
    "singular-record/",
    env!("CARGO_PKG_VERSION"),
    " (mcap-rust 0.26)"
);

/// Topic of the robot URDF (`std_msgs/msg/String`, CDR), one message at t = 0.
pub const TOPIC_ROBOT_DESCRIPTION: &str = "/robot_description";
/// Topic of the environment URDF (`std_msgs/msg/String`, CDR), one message at t = 0.
pub const TOPIC_ENV_ROBOT_DESCRIPTION: &str = "/env/robot_description";
/// Frame tree (`foxglove.FrameTransforms`, protobuf).
pub const TOPIC_TF: &str = "/tf";
/// Joint state q, q̇, τ (`sensor_msgs/msg/JointState`, CDR).
pub const TOPIC_JOINT_STATES: &str = "/joint_states";
/// Raw singularity metrics as named series (JointState-shaped, `position[]` = values).
pub const TOPIC_SINGULARITY: &str = "/singularity";
/// Scaled singular values as named series (JointState-shaped).
pub const TOPIC_SINGULARITY_SCALED: &str = "/singularity/scaled";
/// Tracking errors as named series (JointState-shaped).
pub const TOPIC_TRACKING_ERROR: &str = "/tracking_error";
/// Contact normal force per link, total and contact count as named series (JointState-shaped).
pub const TOPIC_CONTACT_FORCE: &str = "/contacts/force";
/// Contact arrows (`foxglove.SceneUpdate`, protobuf).
pub const TOPIC_CONTACT_MARKERS: &str = "/contacts/markers";
/// Contact points with force and depth (`foxglove.PointCloud`, protobuf; fields `x y z force
/// depth`, all float64, world frame). Rerun shows it as Points3D, Foxglove as a point cloud.
pub const TOPIC_CONTACT_POINTS: &str = "/contacts/points";
/// Health counters as named series (JointState-shaped).
pub const TOPIC_HEALTH: &str = "/health";
/// Text log (`foxglove.Log`, protobuf).
pub const TOPIC_LOG: &str = "/log";
/// The robot's visual meshes (`foxglove.SceneUpdate`, protobuf), one message at t = 0: one
/// entity per link (id `visual/<link>`, frame `<link>`, frame-locked) whose models are embedded
/// binary STL ([`MESH_MEDIA_TYPE`]). Registered only when the header has visual meshes.
pub const TOPIC_ROBOT_MESHES_VISUAL: &str = "/robot_meshes/visual";
/// The robot's collision meshes, as [`TOPIC_ROBOT_MESHES_VISUAL`] (entity ids
/// `collision/<link>`). Registered only when the header has collision meshes.
pub const TOPIC_ROBOT_MESHES_COLLISION: &str = "/robot_meshes/collision";
/// Media type of the embedded meshes: binary STL, which Foxglove's and Lichtblick's 3D panel
/// (`ModelPrimitive.data`) and Rerun (`Asset3D`) both read.
pub const MESH_MEDIA_TYPE: &str = "model/stl";

/// ROS 2 schema name of `std_msgs/msg/String`.
pub const ROS_STRING_NAME: &str = "std_msgs/msg/String";
/// ROS 2 `.msg` text of `std_msgs/msg/String`.
pub const ROS_STRING_TEXT: &str = "string data\n";

/// ROS 2 schema name of `sensor_msgs/msg/JointState`.
pub const ROS_JOINT_STATE_NAME: &str = "sensor_msgs/msg/JointState";
/// ROS 2 concatenated `.msg` text of `sensor_msgs/msg/JointState` with its dependencies, in the
/// format `ros2 bag` writes (`MSG:` sections separated by a line of 80 `=`).
pub const ROS_JOINT_STATE_TEXT: &str = "\
std_msgs/Header header

string[] name
float64[] position
float64[] velocity
float64[] effort

================================================================================
MSG: std_msgs/Header
builtin_interfaces/Time stamp
string frame_id

================================================================================
MSG: builtin_interfaces/Time
int32 sec
uint32 nanosec
";

/// Schema encoding for ROS 2 `.msg` text.
pub const ENCODING_ROS2MSG: &str = "ros2msg";
/// Message encoding for ROS 2 CDR.
pub const ENCODING_CDR: &str = "cdr";

/// Series names on [`TOPIC_SINGULARITY`] for `m` singular values, in order:
/// `sigma_1 .. sigma_m` (descending), `sigma_min`, `manipulability`, `condition_number`, `det_j`,
/// `region`. Non-finite values (an infinite condition number, a missing det) are NaN.
pub fn singularity_series_names(m: usize) -> Vec<String> {
    let mut names = sigma_names(m);
    names.extend(
        ["manipulability", "condition_number", "det_j", "region"]
            .iter()
            .map(|s| (*s).to_owned()),
    );
    names
}

/// Series names on [`TOPIC_SINGULARITY_SCALED`]: `sigma_1 .. sigma_m`, `sigma_min`.
pub fn singularity_scaled_series_names(m: usize) -> Vec<String> {
    sigma_names(m)
}

fn sigma_names(m: usize) -> Vec<String> {
    let mut names: Vec<String> = (1..=m).map(|i| format!("sigma_{i}")).collect();
    names.push("sigma_min".to_owned());
    names
}

/// Series names on [`TOPIC_TRACKING_ERROR`]: position error (m) and orientation error
/// (rotation vector, rad), world frame, each with its norm.
pub const TRACKING_SERIES: [&str; 8] = [
    "pos_x", "pos_y", "pos_z", "pos_norm", "rot_x", "rot_y", "rot_z", "rot_norm",
];

/// Series names on [`TOPIC_CONTACT_FORCE`]: one per link (summed normal force, N) then these two.
pub const CONTACT_SUMMARY_SERIES: [&str; 2] = ["total", "count"];

/// Series names on [`TOPIC_HEALTH`].
pub const HEALTH_SERIES: [&str; 3] = ["non_finite", "saturations", "saturated_joints"];
