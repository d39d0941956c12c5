//! What the viewers need besides the MCAP file: the Rerun blueprint, the Rerun extras script and
//! the Foxglove layout, shipped inside the crate so a built binary carries them.
//!
//! - [`RERUN_BLUEPRINT`]: `rerun/singular.rbl`, written by `rerun/make_blueprint.py` with the
//!   Rerun Python SDK (application id [`RERUN_APPLICATION_ID`]).
//! - [`RERUN_EXTRAS_PY`]: `rerun/singular_extras.py`, which reads a recording with the official
//!   `mcap` readers and writes a second `.rrd` with what Rerun's MCAP importer does not draw:
//!   contact arrows, the desired-frame triad, the tip and desired paths, σ_min with the singular
//!   region marked, tracking-error norms, q/q̇/τ against their limits, contact force.
//! - [`FOXGLOVE_LAYOUT`]: `foxglove/singular_layout.json`, a layout to import into Foxglove, for
//!   the shipped 6-DOF arms; [`foxglove_layout`] writes the same layout for any arm (its joint
//!   names and counts), which `singular view` writes next to each recording.

/// The application id the blueprint is made for; `rerun mcap convert --application-id` must
/// match it for the blueprint to apply.
pub const RERUN_APPLICATION_ID: &str = "singular";

/// The Rerun blueprint (`.rbl`).
pub const RERUN_BLUEPRINT: &[u8] = include_bytes!("../rerun/singular.rbl");

/// The Rerun extras script (Python; needs `rerun-sdk`, `mcap`, `mcap-ros2-support`,
/// `mcap-protobuf-support`).
pub const RERUN_EXTRAS_PY: &str = include_str!("../rerun/singular_extras.py");

/// The Foxglove layout (JSON) for the shipped 6-DOF arms: [`foxglove_layout`] of `joint1..joint6`,
/// m = 6, 8 links (`tests/viewers.rs` pins that, and rewrites the file under
/// `SINGULAR_BLESS_LAYOUT=1`).
pub const FOXGLOVE_LAYOUT: &str = include_str!("../foxglove/singular_layout.json");

/// Version of the Rerun SDK the blueprint was written with (`rerun-sdk` on PyPI).
pub const RERUN_SDK_VERSION: &str = "0.46.1";

/// What the Foxglove layout needs to know about an arm: the series indices of its recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LayoutArm {
    /// The actuated joints, in recording order (the `/joint_states` names).
    pub joint_names: Vec<String>,
    /// Singular values per sample ([`crate::RecordingHeader::singular_value_count`]).
    pub singular_value_count: usize,
    /// Number of links ([`crate::RecordingHeader::link_names`]): `/contacts/force` has one
    /// series per link, then `total`.
    pub link_count: usize,
}

impl LayoutArm {
    /// The arm of a recording, from its `singular` metadata record (`joint_names`,
    /// `link_names`, `singular_value_count`); `None` when the file has no such record.
    pub fn from_recording(mcap_bytes: &[u8]) -> Result<Option<Self>, String> {
        let summary = mcap::Summary::read(mcap_bytes)
            .map_err(|e| format!("not a readable MCAP file: {e}"))?
            .ok_or_else(|| "the MCAP file has no summary (an unfinished recording)".to_owned())?;
        let Some(idx) = summary
            .metadata_indexes
            .iter()
            .find(|i| i.name == crate::schemas::METADATA_NAME)
        else {
            return Ok(None);
        };
        let rec = mcap::read::metadata(mcap_bytes, idx)
            .map_err(|e| format!("metadata record `{}`: {e}", idx.name))?;
        let get = |k: &str| rec.metadata.get(k).map(String::as_str).unwrap_or("");
        let names = |k: &str| -> Result<Vec<String>, String> {
            serde_json::from_str(get(k))
                .map_err(|e| format!("metadata `{k}` is not a JSON list of names: {e}"))
        };
        let m: usize = get("singular_value_count")
            .parse()
            .map_err(|e| format!("metadata `singular_value_count`: {e}"))?;
        Ok(Some(LayoutArm {
            joint_names: names("joint_names")?,
            singular_value_count: m,
            link_count: names("link_names")?.len(),
        }))
    }
}

/// The Foxglove layout (JSON) for recordings of `arm`: the 3D panel with both URDF layers
/// (source *Topic*), the embedded meshes, the contact arrows and points and the `tool_desired`
/// frame; plots of σ_min (raw, scaled) with the status code, the tracking-error norms, q, q̇ and
/// τ of every joint under its URDF name, and the total contact force; the log panel on `/log`.
///
/// [`FOXGLOVE_LAYOUT`] is this layout for the shipped 6-DOF arms (`joint1..joint6`, m = 6,
/// 8 links).
pub fn foxglove_layout(arm: &LayoutArm) -> String {
    use crate::schemas::*;
    use serde_json::{json, Value};
    let plot = |title: &str, paths: Vec<(String, String)>| {
        json!({
            "foxglovePanelTitle": title,
            "title": title,
            "paths": paths.into_iter().map(|(value, label)| json!({
                "value": value, "enabled": true, "timestampMethod": "receiveTime", "label": label,
            })).collect::<Vec<Value>>(),
            "showXAxisLabels": true,
            "showYAxisLabels": true,
            "showLegend": true,
            "legendDisplay": "floating",
            "showPlotValuesInLegend": false,
            "isSynced": true,
            "xAxisVal": "timestamp",
            "sidebarDimension": 240,
        })
    };
    let urdf_layer = |instance: &str, label: &str, topic: &str, order: u32| {
        json!({
            "layerId": "foxglove.Urdf", "instanceId": instance, "label": label, "visible": true,
            "frameLocked": true, "sourceType": "topic", "topic": topic, "url": "", "filePath": "",
            "parameter": "", "framePrefix": "", "displayMode": "visual",
            "fallbackColor": "#c8c8c8", "showAxis": false, "showOutlines": true, "opacity": 1,
            "order": order,
        })
    };
    let m = arm.singular_value_count;
    let raw = singularity_series_names(m);
    let scaled = singularity_scaled_series_names(m);
    let at = |names: &[String], n: &str| names.iter().position(|s| s == n).unwrap_or(0);
    let tracking = |n: &str| TRACKING_SERIES.iter().position(|s| *s == n).unwrap_or(0);
    let joints = |field: &str| -> Vec<(String, String)> {
        arm.joint_names
            .iter()
            .enumerate()
            .map(|(i, name)| (format!("{TOPIC_JOINT_STATES}.{field}[{i}]"), name.clone()))
            .collect()
    };
    let three_d = json!({
        "foxglovePanelTitle": "arm (visual geometry), desired tool frame, contacts",
        "followTf": "world",
        "followMode": "follow-pose",
        // the embedded meshes are Z-up in their link frames (URDF); the panel's default
        // "y_up" would turn every STL model by +90° about x
        "scene": {"transforms": {"showLabel": false, "axisScale": 0.5}, "meshUpAxis": "z_up"},
        "transforms": {"frame:tool_desired": {"visible": true, "showLabel": true}},
        "topics": {
            TOPIC_CONTACT_MARKERS: {"visible": true},
            TOPIC_CONTACT_POINTS: {"visible": true, "colorField": "force", "colorMode": "colormap", "colorMap": "turbo", "pointSize": 8},
            TOPIC_ROBOT_MESHES_VISUAL: {"visible": true},
            TOPIC_ROBOT_MESHES_COLLISION: {"visible": false},
        },
        "layers": {
            "grid": {
                "layerId": "foxglove.Grid", "instanceId": "grid", "label": "Grid", "visible": true,
                "frameLocked": true, "frameId": "world", "size": 2, "divisions": 20, "lineWidth": 1,
                "color": "#248eff", "position": [0, 0, 0], "rotation": [0, 0, 0], "order": 1,
            },
            "robot": urdf_layer("robot", "arm (/robot_description)", TOPIC_ROBOT_DESCRIPTION, 2),
            "environment": urdf_layer("environment", "environment (/env/robot_description)", TOPIC_ENV_ROBOT_DESCRIPTION, 3),
        },
        "cameraState": {
            "perspective": true, "distance": 1.9, "phi": 60, "thetaOffset": 45,
            "targetOffset": [0.3, 0, 0.3], "target": [0, 0, 0], "targetOrientation": [0, 0, 0, 1],
            "fovy": 45, "near": 0.01, "far": 5000,
        },
    });
    let p =
        |topic: &str, i: usize, label: &str| (format!("{topic}.position[{i}]"), label.to_owned());
    let config = json!({
        "3D!arm": three_d,
        "Plot!sigma": plot("sigma_min (raw, scaled) and region code", vec![
            p(TOPIC_SINGULARITY, at(&raw, "sigma_min"), "sigma_min"),
            p(TOPIC_SINGULARITY_SCALED, at(&scaled, "sigma_min"), "sigma_min scaled"),
            p(TOPIC_SINGULARITY, at(&raw, "region"), "region (0 regular, 1 near, 2 singular)"),
        ]),
        "Plot!tracking": plot("tracking error", vec![
            p(TOPIC_TRACKING_ERROR, tracking("pos_norm"), "position [m]"),
            p(TOPIC_TRACKING_ERROR, tracking("rot_norm"), "orientation [rad]"),
        ]),
        "Plot!q": plot("q [rad]", joints("position")),
        "Plot!qd": plot("q-dot [rad/s]", joints("velocity")),
        "Plot!tau": plot("tau [N m]", joints("effort")),
        "Plot!force": plot("contact force [N]", vec![p(TOPIC_CONTACT_FORCE, arm.link_count, "total")]),
        "RosOut!log": {"foxglovePanelTitle": "mode log (/log)", "searchTerms": [], "minLogLevel": 1, "topicToRender": TOPIC_LOG},
    });
    let row = |a: Value, b: Value, pct: u32| json!({"first": a, "second": b, "direction": "row", "splitPercentage": pct});
    let col = |a: Value, b: Value, pct: u32| json!({"first": a, "second": b, "direction": "column", "splitPercentage": pct});
    let tree = row(
        col(json!("3D!arm"), json!("RosOut!log"), 78),
        col(
            row(json!("Plot!sigma"), json!("Plot!tracking"), 50),
            col(
                row(json!("Plot!q"), json!("Plot!qd"), 50),
                row(json!("Plot!tau"), json!("Plot!force"), 50),
                50,
            ),
            34,
        ),
        52,
    );
    let layout = json!({
        "configById": config,
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1},
        "layout": tree,
    });
    let mut text = serde_json::to_string_pretty(&layout).unwrap_or_default();
    text.push('\n');
    text
}
