//! [`MessageTap`]: a second reader of everything [`McapRecorder`](crate::McapRecorder) writes,
//! for a live view of a run (the command line's Foxglove WebSocket server).

use std::collections::BTreeMap;

/// One channel as the recorder registers it in the MCAP file.
#[derive(Debug, Clone, Copy)]
pub struct TapChannel<'a> {
    /// The MCAP channel id (messages name it).
    pub id: u16,
    /// Topic.
    pub topic: &'a str,
    /// Message encoding (`cdr`, `protobuf`).
    pub message_encoding: &'a str,
    /// Schema name (e.g. `foxglove.FrameTransforms`).
    pub schema_name: &'a str,
    /// Schema encoding (`ros2msg`, `protobuf`).
    pub schema_encoding: &'a str,
    /// Schema data (the message definition text, or the protobuf `FileDescriptorSet`).
    pub schema_data: &'a [u8],
    /// The channel's metadata.
    pub metadata: &'a BTreeMap<String, String>,
}

/// Receives the channels and messages of a recording as they are written: the channels and the
/// t = 0 messages (robot descriptions, meshes) during [`Recorder::begin`](crate::Recorder::begin)
/// on the calling thread, every later message on the recorder's writer thread, in file order,
/// after it is written. The calling thread never waits for a tap; a tap that is slow delays the
/// writer thread (and so, once the ring of batches is full, the recording), so a tap must not
/// block: drop what it cannot pass on.
pub trait MessageTap: Send {
    /// A channel, before any of its messages.
    fn channel(&mut self, channel: &TapChannel<'_>);
    /// One message of channel `channel_id` at `log_time` (ns of simulation time).
    fn message(&mut self, channel_id: u16, log_time: u64, data: &[u8]);
}
