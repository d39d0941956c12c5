//! The run header: validating a [`RecordingHeader`], the `singular` metadata record, the URDF
//! attachments and the robot descriptions published at t = 0.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::io::{Seek, Write};

use mcap::records::Metadata;

use super::channels::{json_strings, mcap_err, write_msg, Channels, MsgSink};
use super::pb::encode_pb;
use super::topic_meshes::scene_update;
use crate::cdr;
use crate::schemas::*;
use crate::{MeshRole, RecordError, RecordingHeader};

pub(super) fn validate_header(h: &RecordingHeader) -> Result<(), RecordError> {
    let bad = |reason: String| Err(RecordError::InvalidHeader { reason });
    if h.world_frame.is_empty() {
        return bad("world_frame is empty".to_owned());
    }
    for (i, e) in h.frames.iter().enumerate() {
        if e.parent.is_empty() || e.child.is_empty() {
            return bad(format!("frame edge {i} has an empty frame id"));
        }
    }
    if let Some(d) = &h.desired_frame {
        if d.is_empty() {
            return bad("desired_frame is empty".to_owned());
        }
        if h.frames.iter().any(|e| &e.child == d) {
            return bad(format!(
                "desired_frame `{d}` is also the child of a frame edge"
            ));
        }
    }
    if !h.controller_params_json.trim().is_empty() {
        if let Err(e) = serde_json::from_str::<serde_json::Value>(&h.controller_params_json) {
            return bad(format!("controller_params_json is not JSON: {e}"));
        }
    }
    Ok(())
}

/// The run description first, so a reader finds it even in a truncated file: the metadata
/// record, then the URDF attachments.
pub(super) fn write_run_description<W: Write + Seek>(
    w: &mut mcap::Writer<W>,
    header: &RecordingHeader,
    rate_text: &str,
    target: &str,
) -> Result<(), RecordError> {
    let metadata = Metadata {
        name: METADATA_NAME.to_owned(),
        metadata: run_metadata(header, rate_text),
    };
    w.write_metadata(&metadata)
        .map_err(mcap_err(target, "metadata"))?;
    attach(w, "robot.urdf", &header.urdf_text)
        .map_err(mcap_err(target, "attachment robot.urdf"))?;
    if let Some(env) = &header.env_urdf_text {
        attach(w, "env.urdf", env).map_err(mcap_err(target, "attachment env.urdf"))?;
    }
    Ok(())
}

/// The robot (and environment) URDF on their description topics at t = 0, then the embedded
/// meshes.
pub(super) fn write_descriptions<S: MsgSink>(
    w: &mut S,
    header: &RecordingHeader,
    ch: &mut Channels,
    target: &str,
    buf: &mut Vec<u8>,
) -> Result<(), RecordError> {
    cdr::encode_string(buf, &header.urdf_text);
    write_msg(w, target, &mut ch.robot_description, 0, buf)?;
    if let (Some(env), Some(chan)) = (&header.env_urdf_text, ch.env_description.as_mut()) {
        cdr::encode_string(buf, env);
        write_msg(w, target, chan, 0, buf)?;
    }
    for (role, chan, topic) in [
        (
            MeshRole::Visual,
            ch.meshes_visual.as_mut(),
            TOPIC_ROBOT_MESHES_VISUAL,
        ),
        (
            MeshRole::Collision,
            ch.meshes_collision.as_mut(),
            TOPIC_ROBOT_MESHES_COLLISION,
        ),
    ] {
        let Some(chan) = chan else { continue };
        encode_pb(&scene_update(header, role, topic)?, buf, topic)?;
        write_msg(w, target, chan, 0, buf)?;
    }
    Ok(())
}

fn run_metadata(h: &RecordingHeader, rate_text: &str) -> BTreeMap<String, String> {
    let frames: Vec<serde_json::Value> = h
        .frames
        .iter()
        .map(|e| serde_json::json!([e.parent, e.child]))
        .collect();
    let mut m = BTreeMap::new();
    let mut put = |k: &str, v: String| {
        m.insert(k.to_owned(), v);
    };
    put("schema_version", SCHEMA_VERSION.to_string());
    put("recorder", LIBRARY.to_owned());
    put("program_version", h.program_version.clone());
    put("controller", h.controller.clone());
    put("controller_params", h.controller_params_json.clone());
    put("scenario", h.scenario_text.clone());
    put("joint_names", json_strings(&h.joint_names));
    put("link_names", json_strings(&h.link_names));
    put("frames", serde_json::Value::from(frames).to_string());
    put("world_frame", h.world_frame.clone());
    put("desired_frame", h.desired_frame.clone().unwrap_or_default());
    put("singular_value_count", h.singular_value_count.to_string());
    put("record_rate", rate_text.to_owned());
    put(
        "time_base",
        "log_time = publish_time = simulation time in ns since t = 0".to_owned(),
    );
    m
}

fn attach<W: Write + Seek>(
    w: &mut mcap::Writer<W>,
    name: &str,
    text: &str,
) -> Result<(), mcap::McapError> {
    w.attach(&mcap::Attachment {
        log_time: 0,
        create_time: 0,
        name: name.to_owned(),
        media_type: "application/xml".to_owned(),
        data: Cow::Borrowed(text.as_bytes()),
    })
}
