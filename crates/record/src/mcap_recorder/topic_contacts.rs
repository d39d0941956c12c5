//! `/contacts/markers` (`foxglove.SceneUpdate`: one arrow per contact along its normal, length
//! ∝ force) and `/contacts/points` (`foxglove.PointCloud`: `x y z force depth`, float64).

use foxglove::schemas::packed_element_field::NumericType;
use foxglove::schemas::{
    ArrowPrimitive, Color, PackedElementField, PointCloud, Pose, Quaternion, SceneEntity,
    SceneUpdate, Vector3 as FgVector3,
};
use nalgebra::{UnitQuaternion, Vector3};

use super::channels::{write_msg, Chan, MsgSink};
use super::pb::{encode_pb, fg_quat, fg_vec, timestamp};
use super::pb_tf::bytes_field;
use super::McapOptions;
use crate::schemas::{TOPIC_CONTACT_MARKERS, TOPIC_CONTACT_POINTS};
use crate::{RecordError, Sample};

/// The field number of `data` in `foxglove.PointCloud` (its last field).
const POINT_CLOUD_DATA_FIELD: u64 = 6;

/// Fields of each `/contacts/points` point, all float64.
const CLOUD_FIELDS: [&str; 5] = ["x", "y", "z", "force", "depth"];

pub(super) struct ContactTopics {
    markers: Chan,
    points: Chan,
    scene_msg: SceneUpdate,
    cloud_msg: PointCloud,
    cloud_data: Vec<u8>,
}

impl ContactTopics {
    pub(super) fn new(markers: Chan, points: Chan, world_frame: &str) -> Self {
        let scene_msg = SceneUpdate {
            deletions: Vec::new(),
            entities: vec![SceneEntity {
                frame_id: world_frame.to_owned(),
                id: "contacts".to_owned(),
                ..Default::default()
            }],
        };
        let cloud_msg = PointCloud {
            frame_id: world_frame.to_owned(),
            pose: Some(Pose {
                position: Some(FgVector3::default()),
                orientation: Some(Quaternion {
                    w: 1.0,
                    ..Default::default()
                }),
            }),
            point_stride: CLOUD_FIELDS.len() as u32 * 8,
            fields: CLOUD_FIELDS
                .iter()
                .zip(0u32..)
                .map(|(name, i)| PackedElementField {
                    name: (*name).to_owned(),
                    offset: 8 * i,
                    r#type: NumericType::Float64 as i32,
                })
                .collect(),
            ..Default::default()
        };
        Self {
            markers,
            points,
            scene_msg,
            cloud_msg,
            cloud_data: Vec::new(),
        }
    }

    /// The marker entity is replaced every sample (empty when there is no contact).
    pub(super) fn write_markers<S: MsgSink>(
        &mut self,
        w: &mut S,
        target: &str,
        opts: &McapOptions,
        s: &Sample<'_>,
        t_ns: u64,
        buf: &mut Vec<u8>,
    ) -> Result<(), RecordError> {
        let ts = timestamp(t_ns);
        if let Some(entity) = self.scene_msg.entities.first_mut() {
            entity.timestamp = Some(ts);
            entity.arrows.clear();
            for c in s.contacts {
                let len = (c.force.abs() * opts.contact_arrow_m_per_n)
                    .clamp(0.02, opts.contact_arrow_max_m.max(0.02));
                let len = if len.is_finite() { len } else { 0.02 };
                let head = 0.25 * len;
                entity.arrows.push(ArrowPrimitive {
                    pose: Some(Pose {
                        position: Some(fg_vec(&c.point_world.coords)),
                        orientation: Some(fg_quat(&arrow_rotation(&c.normal_world))),
                    }),
                    shaft_length: len - head,
                    shaft_diameter: 0.006,
                    head_length: head,
                    head_diameter: 0.015,
                    color: Some(Color {
                        r: 1.0,
                        g: 0.35,
                        b: 0.1,
                        a: 1.0,
                    }),
                });
            }
        }
        encode_pb(&self.scene_msg, buf, TOPIC_CONTACT_MARKERS)?;
        write_msg(w, target, &mut self.markers, t_ns, buf)
    }

    /// `data` (field 6) is the last field of `foxglove.PointCloud`, so the message is encoded
    /// without it and the points are appended as prost would append them, from a reused buffer.
    pub(super) fn write_points<S: MsgSink>(
        &mut self,
        w: &mut S,
        target: &str,
        s: &Sample<'_>,
        t_ns: u64,
        buf: &mut Vec<u8>,
    ) -> Result<(), RecordError> {
        let data = &mut self.cloud_data;
        data.clear();
        for c in s.contacts {
            let p = &c.point_world;
            for v in [p.x, p.y, p.z, c.force, c.depth] {
                data.extend_from_slice(&v.to_le_bytes());
            }
        }
        self.cloud_msg.timestamp = Some(timestamp(t_ns));
        encode_pb(&self.cloud_msg, buf, TOPIC_CONTACT_POINTS)?;
        bytes_field(buf, POINT_CLOUD_DATA_FIELD, data);
        write_msg(w, target, &mut self.points, t_ns, buf)
    }
}

/// Rotation taking the arrow's +x axis onto `n` (identity for a degenerate normal).
fn arrow_rotation(n: &Vector3<f64>) -> UnitQuaternion<f64> {
    let norm = n.norm();
    if !(norm.is_finite() && norm > 1e-12) {
        return UnitQuaternion::identity();
    }
    let dir = n / norm;
    UnitQuaternion::rotation_between(&Vector3::x(), &dir).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    })
}
