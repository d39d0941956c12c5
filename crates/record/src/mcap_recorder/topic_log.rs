//! `/log` (`foxglove.Log`): [`Recorder::log`](crate::Recorder::log) lines and the automatic
//! region-change lines.

use foxglove::schemas::Log;

use super::channels::{write_msg, Chan, MsgSink};
use super::pb::{encode_pb, timestamp};
use crate::schemas::{METADATA_NAME, TOPIC_LOG};
use crate::{LogLevel, RecordError, SingularitySample};

pub(super) struct LogTopic {
    chan: Chan,
    last_region: Option<(i32, String)>,
}

impl LogTopic {
    pub(super) fn new(chan: Chan) -> Self {
        Self {
            chan,
            last_region: None,
        }
    }

    pub(super) fn write<S: MsgSink>(
        &mut self,
        w: &mut S,
        target: &str,
        t_ns: u64,
        level: LogLevel,
        text: &str,
        buf: &mut Vec<u8>,
    ) -> Result<(), RecordError> {
        use foxglove::schemas::log::Level;
        let level = match level {
            LogLevel::Debug => Level::Debug,
            LogLevel::Info => Level::Info,
            LogLevel::Warning => Level::Warning,
            LogLevel::Error => Level::Error,
        };
        let msg = Log {
            timestamp: Some(timestamp(t_ns)),
            level: level as i32,
            message: text.to_owned(),
            name: METADATA_NAME.to_owned(),
            file: String::new(),
            line: 0,
        };
        encode_pb(&msg, buf, TOPIC_LOG)?;
        write_msg(w, target, &mut self.chan, t_ns, buf)
    }

    /// Logs the region when it differs from the last sample's (and for the first sample).
    pub(super) fn write_region_change<S: MsgSink>(
        &mut self,
        w: &mut S,
        target: &str,
        t_ns: u64,
        sg: &SingularitySample<'_>,
        buf: &mut Vec<u8>,
    ) -> Result<(), RecordError> {
        let changed = match &self.last_region {
            Some((code, label)) => *code != sg.region_code || label != sg.region,
            None => true,
        };
        if !changed {
            return Ok(());
        }
        let text = match &self.last_region {
            Some((code, label)) => format!(
                "region {} (code {}) -> {} (code {})",
                label, code, sg.region, sg.region_code
            ),
            None => format!("region {} (code {})", sg.region, sg.region_code),
        };
        self.last_region = Some((sg.region_code, sg.region.to_owned()));
        self.write(w, target, t_ns, LogLevel::Info, &text, buf)
    }
}
