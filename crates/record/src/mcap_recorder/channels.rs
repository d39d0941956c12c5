//! Channel registration: the schemas and channels `begin` adds, in a fixed order (so files stay
//! byte-identical), and the one function every topic writes a message through.

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use foxglove::schemas::{FrameTransforms, Log, PointCloud, SceneUpdate};
use foxglove::Encode;
use mcap::records::MessageHeader;

use crate::schemas::*;
use crate::{MeshRole, RecordError, RecordingHeader};

/// One registered channel and its running sequence number.
#[derive(Debug, Clone, Copy)]
pub(super) struct Chan {
    pub id: u16,
    pub seq: u32,
    pub topic: &'static str,
}

/// Every channel `begin` registers, with the series names of the JointState-shaped ones.
pub(super) struct Channels {
    pub robot_description: Chan,
    pub env_description: Option<Chan>,
    pub tf: Chan,
    pub joint_states: Chan,
    pub singularity: (Chan, Vec<String>),
    pub singularity_scaled: (Chan, Vec<String>),
    pub tracking_error: (Chan, Vec<String>),
    pub contact_force: (Chan, Vec<String>),
    pub contact_markers: Chan,
    pub contact_points: Chan,
    pub health: (Chan, Vec<String>),
    pub log: Chan,
    pub meshes_visual: Option<Chan>,
    pub meshes_collision: Option<Chan>,
    /// Every channel as registered, in order, for a [`MessageTap`](crate::MessageTap).
    pub registry: Vec<Registered>,
}

/// A registered channel and its schema, as a tap sees it.
pub(super) struct Registered {
    pub id: u16,
    pub topic: &'static str,
    pub message_encoding: String,
    pub schema: (String, String, Vec<u8>),
    pub metadata: BTreeMap<String, String>,
}

impl Registered {
    pub(super) fn view(&self) -> crate::TapChannel<'_> {
        crate::TapChannel {
            id: self.id,
            topic: self.topic,
            message_encoding: &self.message_encoding,
            schema_name: &self.schema.0,
            schema_encoding: &self.schema.1,
            schema_data: &self.schema.2,
            metadata: &self.metadata,
        }
    }
}

impl Channels {
    /// (channel id, topic) of every channel, for the writer thread's errors.
    pub(super) fn sample_topics(&self) -> Vec<(u16, &'static str)> {
        let mut chans = vec![
            self.robot_description,
            self.tf,
            self.joint_states,
            self.singularity.0,
            self.singularity_scaled.0,
            self.tracking_error.0,
            self.contact_force.0,
            self.contact_markers,
            self.contact_points,
            self.health.0,
            self.log,
        ];
        chans.extend(self.env_description);
        chans.extend(self.meshes_visual);
        chans.extend(self.meshes_collision);
        chans.iter().map(|c| (c.id, c.topic)).collect()
    }
}

/// A closure-free error builder for writer failures on `target`.
pub(super) fn mcap_err(target: &str, what: &str) -> impl FnOnce(mcap::McapError) -> RecordError {
    let target = target.to_owned();
    let what = what.to_owned();
    move |source| RecordError::Mcap {
        target,
        what,
        source,
    }
}

/// Adds the schemas and channels of a run. Channel metadata documents the series layout for
/// readers that never saw this crate.
pub(super) fn register<W: Write + Seek>(
    w: &mut mcap::Writer<W>,
    header: &RecordingHeader,
    target: &str,
) -> Result<Channels, RecordError> {
    let mut schemas: Vec<(u16, (String, String, Vec<u8>))> = Vec::new();
    let s_string = w
        .add_schema(
            ROS_STRING_NAME,
            ENCODING_ROS2MSG,
            ROS_STRING_TEXT.as_bytes(),
        )
        .map_err(mcap_err(target, "schema std_msgs/msg/String"))?;
    schemas.push((s_string, ros2msg(ROS_STRING_NAME, ROS_STRING_TEXT)));
    let s_joint = w
        .add_schema(
            ROS_JOINT_STATE_NAME,
            ENCODING_ROS2MSG,
            ROS_JOINT_STATE_TEXT.as_bytes(),
        )
        .map_err(mcap_err(target, "schema sensor_msgs/msg/JointState"))?;
    schemas.push((s_joint, ros2msg(ROS_JOINT_STATE_NAME, ROS_JOINT_STATE_TEXT)));
    let s_tf = add_foxglove_schema::<FrameTransforms, W>(w, TOPIC_TF, target, &mut schemas)?;
    let s_scene =
        add_foxglove_schema::<SceneUpdate, W>(w, TOPIC_CONTACT_MARKERS, target, &mut schemas)?;
    let s_cloud =
        add_foxglove_schema::<PointCloud, W>(w, TOPIC_CONTACT_POINTS, target, &mut schemas)?;
    let s_log = add_foxglove_schema::<Log, W>(w, TOPIC_LOG, target, &mut schemas)?;
    let mut registry = Vec::new();

    let m = header.singular_value_count;
    let singularity_names = singularity_series_names(m);
    let singularity_scaled_names = singularity_scaled_series_names(m);
    let mut contact_force_names = header.link_names.clone();
    contact_force_names.extend(CONTACT_SUMMARY_SERIES.iter().map(|s| (*s).to_owned()));
    let tracking_names: Vec<String> = TRACKING_SERIES.iter().map(|s| (*s).to_owned()).collect();
    let health_names: Vec<String> = HEALTH_SERIES.iter().map(|s| (*s).to_owned()).collect();

    let mut add = |topic: &'static str,
                   schema: u16,
                   encoding: &str,
                   series: Option<(&[String], &str)>|
     -> Result<Chan, RecordError> {
        let mut meta = BTreeMap::new();
        meta.insert(
            "singular.schema_version".to_owned(),
            SCHEMA_VERSION.to_string(),
        );
        if let Some((names, units)) = series {
            meta.insert("singular.series".to_owned(), json_strings(names));
            meta.insert("singular.series_field".to_owned(), "position".to_owned());
            meta.insert("singular.units".to_owned(), units.to_owned());
        }
        let id = w
            .add_channel(schema, topic, encoding, &meta)
            .map_err(mcap_err(target, topic))?;
        if let Some((_, s)) = schemas.iter().find(|(sid, _)| *sid == schema) {
            registry.push(Registered {
                id,
                topic,
                message_encoding: encoding.to_owned(),
                schema: s.clone(),
                metadata: meta,
            });
        }
        Ok(Chan { id, seq: 0, topic })
    };
    let robot_description = add(TOPIC_ROBOT_DESCRIPTION, s_string, ENCODING_CDR, None)?;
    let env_description = match header.env_urdf_text {
        Some(_) => Some(add(
            TOPIC_ENV_ROBOT_DESCRIPTION,
            s_string,
            ENCODING_CDR,
            None,
        )?),
        None => None,
    };
    let tf = add(TOPIC_TF, s_tf, "protobuf", None)?;
    let joint_states = add(TOPIC_JOINT_STATES, s_joint, ENCODING_CDR, None)?;
    let singularity = add(
        TOPIC_SINGULARITY,
        s_joint,
        ENCODING_CDR,
        Some((
            &singularity_names,
            "sigma_*, manipulability: Jacobian units; condition_number: 1; det_j: \
             Jacobian units; region: code",
        )),
    )?;
    let singularity_scaled = add(
        TOPIC_SINGULARITY_SCALED,
        s_joint,
        ENCODING_CDR,
        Some((&singularity_scaled_names, "scaled Jacobian units")),
    )?;
    let tracking_error = add(
        TOPIC_TRACKING_ERROR,
        s_joint,
        ENCODING_CDR,
        Some((&tracking_names, "pos_*: m; rot_*: rad (world frame)")),
    )?;
    let contact_force = add(
        TOPIC_CONTACT_FORCE,
        s_joint,
        ENCODING_CDR,
        Some((&contact_force_names, "per link and total: N; count: 1")),
    )?;
    let contact_markers = add(TOPIC_CONTACT_MARKERS, s_scene, "protobuf", None)?;
    let contact_points = add(TOPIC_CONTACT_POINTS, s_cloud, "protobuf", None)?;
    let health = add(
        TOPIC_HEALTH,
        s_joint,
        ENCODING_CDR,
        Some((&health_names, "counts")),
    )?;
    let log = add(TOPIC_LOG, s_log, "protobuf", None)?;
    // the mesh topics last, and only when there are meshes: the channels above keep their ids
    let has = |role: MeshRole| header.meshes.iter().any(|m| m.role == role);
    let meshes_visual = match has(MeshRole::Visual) {
        true => Some(add(TOPIC_ROBOT_MESHES_VISUAL, s_scene, "protobuf", None)?),
        false => None,
    };
    let meshes_collision = match has(MeshRole::Collision) {
        true => Some(add(
            TOPIC_ROBOT_MESHES_COLLISION,
            s_scene,
            "protobuf",
            None,
        )?),
        false => None,
    };
    Ok(Channels {
        robot_description,
        env_description,
        tf,
        joint_states,
        singularity: (singularity, singularity_names),
        singularity_scaled: (singularity_scaled, singularity_scaled_names),
        tracking_error: (tracking_error, tracking_names),
        contact_force: (contact_force, contact_force_names),
        contact_markers,
        contact_points,
        health: (health, health_names),
        log,
        meshes_visual,
        meshes_collision,
        registry,
    })
}

pub(super) fn json_strings(items: &[String]) -> String {
    serde_json::Value::from(items.to_vec()).to_string()
}

fn ros2msg(name: &str, text: &str) -> (String, String, Vec<u8>) {
    (
        name.to_owned(),
        ENCODING_ROS2MSG.to_owned(),
        text.as_bytes().to_vec(),
    )
}

fn add_foxglove_schema<T: Encode, W: Write + Seek>(
    w: &mut mcap::Writer<W>,
    topic: &'static str,
    target: &str,
    schemas: &mut Vec<(u16, (String, String, Vec<u8>))>,
) -> Result<u16, RecordError> {
    let Some(schema) = T::get_schema() else {
        return Err(RecordError::Encode {
            topic,
            message: "the foxglove crate gave no schema".to_owned(),
        });
    };
    let id = w
        .add_schema(&schema.name, &schema.encoding, &schema.data)
        .map_err(|source| RecordError::Mcap {
            target: target.to_owned(),
            what: format!("schema {}", schema.name),
            source,
        })?;
    schemas.push((
        id,
        (
            schema.name.to_string(),
            schema.encoding.to_string(),
            schema.data.to_vec(),
        ),
    ));
    Ok(id)
}

/// Where a topic's messages go: the [`mcap::Writer`] itself (during `begin`) or the batch of the
/// writer thread (every sample).
pub(super) trait MsgSink {
    /// Writes (or queues) one message on a registered channel.
    fn write_message(&mut self, header: &MessageHeader, data: &[u8]) -> mcap::McapResult<()>;
}

impl<W: Write + Seek> MsgSink for mcap::Writer<W> {
    fn write_message(&mut self, header: &MessageHeader, data: &[u8]) -> mcap::McapResult<()> {
        self.write_to_known_channel(header, data)
    }
}

/// The writer, and a tap that sees each message once it is written (the t = 0 messages).
pub(super) struct Tee<'a, W: Write + Seek> {
    pub writer: &'a mut mcap::Writer<W>,
    pub tap: Option<&'a mut (dyn crate::MessageTap + 'static)>,
}

impl<W: Write + Seek> MsgSink for Tee<'_, W> {
    fn write_message(&mut self, header: &MessageHeader, data: &[u8]) -> mcap::McapResult<()> {
        self.writer.write_to_known_channel(header, data)?;
        if let Some(tap) = self.tap.as_deref_mut() {
            tap.message(header.channel_id, header.log_time, data);
        }
        Ok(())
    }
}

/// Writes one message on `ch` at `t_ns` (log time = publish time) and advances its sequence.
pub(super) fn write_msg<S: MsgSink + ?Sized>(
    w: &mut S,
    target: &str,
    ch: &mut Chan,
    t_ns: u64,
    data: &[u8],
) -> Result<(), RecordError> {
    let header = MessageHeader {
        channel_id: ch.id,
        sequence: ch.seq,
        log_time: t_ns,
        publish_time: t_ns,
    };
    w.write_message(&header, data)
        .map_err(|source| RecordError::Mcap {
            target: target.to_owned(),
            what: ch.topic.to_owned(),
            source,
        })?;
    ch.seq = ch.seq.wrapping_add(1);
    Ok(())
}
