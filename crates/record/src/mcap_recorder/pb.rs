//! Small protobuf helpers shared by the topics that use Foxglove's schemas.

use foxglove::schemas::{Quaternion, Timestamp, Vector3 as FgVector3};
use foxglove::Encode;
use nalgebra::{UnitQuaternion, Vector3};

use crate::RecordError;

/// Encodes a protobuf message into the reusable `buf`.
pub(super) fn encode_pb<T: Encode>(
    msg: &T,
    buf: &mut Vec<u8>,
    topic: &'static str,
) -> Result<(), RecordError> {
    buf.clear();
    msg.encode(buf).map_err(|e| RecordError::Encode {
        topic,
        message: e.to_string(),
    })
}

pub(super) fn timestamp(t_ns: u64) -> Timestamp {
    let sec = u32::try_from(t_ns / 1_000_000_000).unwrap_or(u32::MAX);
    Timestamp::new(sec, (t_ns % 1_000_000_000) as u32)
}

pub(super) fn fg_vec(v: &Vector3<f64>) -> FgVector3 {
    FgVector3 {
        x: v.x,
        y: v.y,
        z: v.z,
    }
}

pub(super) fn fg_quat(q: &UnitQuaternion<f64>) -> Quaternion {
    let c = &q.coords; // [i, j, k, w]
    Quaternion {
        x: c.x,
        y: c.y,
        z: c.z,
        w: c.w,
    }
}
