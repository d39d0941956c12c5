//! One sample's path through the recorder: the run state `begin` fixes, the sample-rate filter,
//! the time and shape checks, and the order in which a kept sample's topics are written.

use super::channels::MsgSink;
use super::topic_contacts::ContactTopics;
use super::topic_joint_states::JointStatesTopic;
use super::topic_log::LogTopic;
use super::topic_series::{
    contact_force_values, health_values, singularity_scaled_values, singularity_values,
    tracking_values, SeriesTopic,
};
use super::topic_tf::TfTopic;
use super::{McapOptions, RecordRate};
use crate::{RecordError, Sample};

/// Largest simulation time the format can carry: ROS 2 `Time.sec` is an `i32`.
const MAX_TIME_S: f64 = i32::MAX as f64;

/// Everything fixed by `begin`, plus reusable buffers so `record` does not allocate.
pub(super) struct Run {
    pub(super) tf: TfTopic,
    pub(super) joint_states: JointStatesTopic,
    pub(super) singularity: SeriesTopic,
    pub(super) singularity_scaled: SeriesTopic,
    pub(super) tracking_error: SeriesTopic,
    pub(super) contact_force: SeriesTopic,
    pub(super) contacts: ContactTopics,
    pub(super) health: SeriesTopic,
    pub(super) log: LogTopic,
    pub(super) joint_count: usize,
    pub(super) link_count: usize,
    pub(super) frame_count: usize,
    pub(super) sigma_count: usize,
    pub(super) values: Vec<f64>,
    pub(super) buf: Vec<u8>,
    pub(super) last_bucket: Option<u64>,
    pub(super) last_flush_ns: u64,
    /// The time of a sample [`Recorder::wants`] already counted and kept.
    pub(super) decided_ns: Option<u64>,
}

/// Errors caused by the caller's data: nothing was written, the recorder stays usable.
pub(super) fn is_input_error(e: &RecordError) -> bool {
    matches!(
        e,
        RecordError::SampleShape { .. }
            | RecordError::ContactLink { .. }
            | RecordError::InvalidTime { .. }
    )
}

/// Decides whether the sample at `t_ns`, the `offered`-th (from 1), is kept.
pub(super) fn keep(rate: &RecordRate, offered: u64, run: &mut Run, t_ns: u64) -> bool {
    match *rate {
        RecordRate::EveryStep => true,
        RecordRate::EveryNth(k) => (offered - 1).is_multiple_of(u64::from(k.get())),
        RecordRate::Hz(hz) => {
            let period_ns = ((1e9 / hz).round() as u64).max(1);
            let bucket = t_ns / period_ns;
            if run.last_bucket == Some(bucket) {
                false
            } else {
                run.last_bucket = Some(bucket);
                true
            }
        }
    }
}

pub(super) fn to_ns(t: f64) -> Result<u64, RecordError> {
    if !(t.is_finite() && (0.0..MAX_TIME_S).contains(&t)) {
        return Err(RecordError::InvalidTime { t });
    }
    Ok((t * 1e9).round() as u64)
}

pub(super) fn check_shape(run: &Run, s: &Sample<'_>) -> Result<(), RecordError> {
    let n = run.joint_count;
    let m = run.sigma_count;
    let checks: [(&'static str, usize, usize); 6] = [
        ("q", n, s.q.len()),
        ("qd", n, s.qd.len()),
        ("tau", n, s.tau.len()),
        (
            "frame_transforms",
            run.frame_count,
            s.frame_transforms.len(),
        ),
        (
            "singularity.singular_values",
            m,
            s.singularity.singular_values.len(),
        ),
        (
            "singularity.singular_values_scaled",
            m,
            s.singularity.singular_values_scaled.len(),
        ),
    ];
    for (field, expected, actual) in checks {
        if expected != actual {
            return Err(RecordError::SampleShape {
                field,
                expected,
                actual,
            });
        }
    }
    for c in s.contacts {
        if c.link >= run.link_count {
            return Err(RecordError::ContactLink {
                index: c.link,
                count: run.link_count,
            });
        }
    }
    Ok(())
}

/// Writes one kept sample, topic by topic, in a fixed order.
pub(super) fn write_sample<S: MsgSink>(
    w: &mut S,
    target: &str,
    opts: &McapOptions,
    run: &mut Run,
    s: &Sample<'_>,
    t_ns: u64,
) -> Result<(), RecordError> {
    let Run { buf, values, .. } = run;
    run.tf.write(w, target, s, t_ns, buf)?;
    run.joint_states.write(w, target, s, t_ns)?;
    singularity_values(values, s);
    run.singularity.write(w, target, t_ns, values)?;
    singularity_scaled_values(values, s);
    run.singularity_scaled.write(w, target, t_ns, values)?;
    tracking_values(values, s);
    run.tracking_error.write(w, target, t_ns, values)?;
    contact_force_values(values, s, run.link_count);
    run.contact_force.write(w, target, t_ns, values)?;
    run.contacts.write_markers(w, target, opts, s, t_ns, buf)?;
    run.contacts.write_points(w, target, s, t_ns, buf)?;
    health_values(values, s);
    run.health.write(w, target, t_ns, values)?;
    run.log
        .write_region_change(w, target, t_ns, &s.singularity, buf)
}
