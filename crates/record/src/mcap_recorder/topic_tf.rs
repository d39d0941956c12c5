//! `/tf` (`foxglove.FrameTransforms`): `parent_from_child` for every frame edge, then
//! `world → tool_desired` when the sample has a desired pose. The frame-id fields are encoded
//! once ([`super::pb_tf`]); a sample encodes only its stamp and poses.

use super::channels::{write_msg, Chan, MsgSink};
use super::pb_tf::{frame_ids, timestamp_field, transform};
use crate::{RecordError, RecordingHeader, Sample};

pub(super) struct TfTopic {
    chan: Chan,
    /// The encoded id fields of each frame edge, in order.
    edge_ids: Vec<Vec<u8>>,
    /// Those of `world → desired`, when the header names a desired frame.
    desired_ids: Option<Vec<u8>>,
    /// The encoded timestamp field of the current sample.
    ts_field: Vec<u8>,
}

impl TfTopic {
    pub(super) fn new(chan: Chan, header: &RecordingHeader) -> Self {
        Self {
            chan,
            edge_ids: header
                .frames
                .iter()
                .map(|e| frame_ids(&e.parent, &e.child))
                .collect(),
            desired_ids: header
                .desired_frame
                .as_ref()
                .map(|child| frame_ids(&header.world_frame, child)),
            ts_field: Vec::with_capacity(16),
        }
    }

    pub(super) fn write<S: MsgSink>(
        &mut self,
        w: &mut S,
        target: &str,
        s: &Sample<'_>,
        t_ns: u64,
        buf: &mut Vec<u8>,
    ) -> Result<(), RecordError> {
        timestamp_field(&mut self.ts_field, t_ns);
        buf.clear();
        for (ids, iso) in self.edge_ids.iter().zip(s.frame_transforms) {
            transform(buf, &self.ts_field, ids, iso);
        }
        if let (Some(ids), Some(iso)) = (&self.desired_ids, &s.tip_desired) {
            transform(buf, &self.ts_field, ids, iso);
        }
        write_msg(w, target, &mut self.chan, t_ns, buf)
    }
}
