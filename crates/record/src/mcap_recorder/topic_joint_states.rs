//! `/joint_states` (`sensor_msgs/msg/JointState`, CDR): joint names, q, q̇, τ.

use super::channels::{write_msg, Chan, MsgSink};
use crate::cdr::JointStateTemplate;
use crate::{RecordError, Sample};

/// The joint names are encoded once, in the template.
pub(super) struct JointStatesTopic {
    chan: Chan,
    msg: JointStateTemplate,
}

impl JointStatesTopic {
    pub(super) fn new(chan: Chan, joint_names: &[String]) -> Self {
        let n = joint_names.len();
        let msg = JointStateTemplate::new(joint_names, [n, n, n]);
        Self { chan, msg }
    }

    pub(super) fn write<S: MsgSink>(
        &mut self,
        w: &mut S,
        target: &str,
        s: &Sample<'_>,
        t_ns: u64,
    ) -> Result<(), RecordError> {
        self.msg.set_time(t_ns);
        self.msg.set(0, s.q.iter().copied());
        self.msg.set(1, s.qd.iter().copied());
        self.msg.set(2, s.tau.iter().copied());
        write_msg(w, target, &mut self.chan, t_ns, self.msg.bytes())
    }
}
