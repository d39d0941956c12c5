//! The JointState-shaped named series: `/singularity`, `/singularity/scaled`,
//! `/tracking_error`, `/contacts/force` and `/health`. `name[]` holds the series names,
//! `position[]` the values, `velocity[]` and `effort[]` stay empty.

use super::channels::{write_msg, Chan, MsgSink};
use crate::cdr::JointStateTemplate;
use crate::{RecordError, Sample, TrackingError};

/// One named-series topic: the names are encoded once, in the template.
pub(super) struct SeriesTopic {
    chan: Chan,
    msg: JointStateTemplate,
}

impl SeriesTopic {
    pub(super) fn new((chan, names): (Chan, Vec<String>)) -> Self {
        let msg = JointStateTemplate::new(&names, [names.len(), 0, 0]);
        Self { chan, msg }
    }

    pub(super) fn write<S: MsgSink>(
        &mut self,
        w: &mut S,
        target: &str,
        t_ns: u64,
        values: &[f64],
    ) -> Result<(), RecordError> {
        self.msg.set_time(t_ns);
        self.msg.set(0, values.iter().copied());
        write_msg(w, target, &mut self.chan, t_ns, self.msg.bytes())
    }
}

/// Series values: infinities (e.g. κ at a singularity) become NaN, which both viewers show as a gap.
fn series(v: f64) -> f64 {
    if v.is_finite() {
        v
    } else {
        f64::NAN
    }
}

/// `/singularity`: σ₁..σₘ, σ_min, manipulability, κ, det J (NaN when absent), region code.
pub(super) fn singularity_values(values: &mut Vec<f64>, s: &Sample<'_>) {
    let sg = &s.singularity;
    values.clear();
    values.extend(sg.singular_values.iter().copied().map(series));
    values.extend([
        series(sg.sigma_min),
        series(sg.manipulability),
        series(sg.condition_number),
        series(sg.det_j.unwrap_or(f64::NAN)),
        f64::from(sg.region_code),
    ]);
}

/// `/singularity/scaled`: scaled σ₁..σₘ, σ_min.
pub(super) fn singularity_scaled_values(values: &mut Vec<f64>, s: &Sample<'_>) {
    let sg = &s.singularity;
    values.clear();
    values.extend(sg.singular_values_scaled.iter().copied().map(series));
    values.push(series(sg.sigma_min_scaled));
}

/// `/tracking_error`: position and orientation error with their norms.
pub(super) fn tracking_values(values: &mut Vec<f64>, s: &Sample<'_>) {
    let TrackingError {
        position: p,
        orientation: r,
    } = s.tracking;
    values.clear();
    values.extend([p.x, p.y, p.z, p.norm(), r.x, r.y, r.z, r.norm()].map(series));
}

/// `/contacts/force`: summed normal force per link, total, count.
pub(super) fn contact_force_values(values: &mut Vec<f64>, s: &Sample<'_>, link_count: usize) {
    values.clear();
    values.resize(link_count, 0.0);
    let mut total = 0.0;
    for c in s.contacts {
        if let Some(v) = values.get_mut(c.link) {
            *v += c.force;
        }
        total += c.force;
    }
    values.extend([series(total), s.contacts.len() as f64]);
}

/// `/health`: cumulative non-finite and saturation counts, joints saturated in this step.
pub(super) fn health_values(values: &mut Vec<f64>, s: &Sample<'_>) {
    let h = s.health;
    values.clear();
    values.extend([
        h.non_finite as f64,
        h.saturations as f64,
        f64::from(h.saturated_joints),
    ]);
}
