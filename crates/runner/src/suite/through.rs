//! The through-singularity families: straight lines exactly through a random singular pose
//! (a translation with the orientation held, or a rotation with the position held), run with
//! the velocity-level methods and judged by the path, not the clock: the largest distance of
//! the tip from the geometric path and whether the path was completed within the run, which
//! lasts [`THROUGH_TAIL`] past the goal's end.

use std::collections::BTreeMap;

use serde::Serialize;

use super::families::{CaseDraft, Draw, GoalDraft};
use super::units::{Manifest, UnitResult};
use crate::singular_lines::{
    singular_line, LineMotion, LineStart, SingularLineRequest, SingularSet,
};

/// The velocity-level methods the through families run (default parameters).
pub const THROUGH_KINDS: [&str; 4] = ["sc_adjoint", "dls", "svf", "virtual_control"];

/// Seconds the run lasts past the goal's end: the time a self-motion may take (a wrist flip of
/// π at 3 rad/s is about 1 s).
pub const THROUGH_TAIL: f64 = 1.5;

/// Largest path deviation (m) for a case to count as on the path.
pub const ON_PATH: f64 = 1e-3;

impl Draw<'_> {
    /// A line through a random pose of `set`: half the draws translate 4–8 cm either side, half
    /// rotate 0.2–0.4 rad either side, over 1.0–1.6 s after a 0.2 s hold; with `in_range` the
    /// direction lies in range J at the singular pose.
    pub(super) fn through(&mut self, set: SingularSet, in_range: bool) -> Option<CaseDraft> {
        let motion = if self.rng.uniform() < 0.5 {
            LineMotion::Translation
        } else {
            LineMotion::Rotation
        };
        let mut req = SingularLineRequest::new(set, motion, LineStart::Through);
        req.half_length = match motion {
            LineMotion::Translation => self.rng.range(0.04, 0.08),
            LineMotion::Rotation => self.rng.range(0.2, 0.4),
        };
        req.attempts = 20;
        req.in_range = in_range;
        let seed = self.rng.next_u64();
        let line = singular_line(self.model, &req, seed)?;
        let duration = (self.rng.range(1.0, 1.6) * 1000.0).round() / 1000.0;
        let start_time = 0.2;
        Some(CaseDraft {
            seed_q: line.q_start.clone(),
            orientation: line.from.rotation,
            goal: GoalDraft::Line {
                from: line.from.translation.vector,
                to: line.to.translation.vector,
                duration,
                start_time,
                to_orientation: Some(line.to.rotation),
            },
            duration: ((start_time + duration + THROUGH_TAIL) * 1000.0).round() / 1000.0,
            wall: None,
        })
    }
}

/// One method on one through family.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ThroughRow {
    /// Controller label.
    pub label: String,
    /// Cases with a result.
    pub cases: usize,
    /// Share of the cases that completed the path (tip within 1 mm of its end) within the run.
    pub completion_rate: f64,
    /// Share of the cases whose largest path deviation is ≤ [`ON_PATH`].
    pub on_path_rate: f64,
    /// Share of the cases on the path and completed.
    pub on_path_and_completed_rate: f64,
    /// Geometric mean of the largest path deviation (mm).
    pub geomean_max_path_deviation_mm: f64,
    /// The largest path deviation of any case (mm).
    pub worst_max_path_deviation_mm: f64,
    /// Geometric mean of the largest orientation deviation from the path (mrad).
    pub geomean_max_path_orientation_deviation_mrad: f64,
    /// Mean path completion (0..1).
    pub mean_path_completion: f64,
    /// Cases with a non-finite value or a failed run.
    pub nan_cases: usize,
}

/// A through family's table.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ThroughReport {
    /// Family name.
    pub family: String,
    /// Cases.
    pub cases: usize,
    /// Draws rejected before the cases.
    pub rejected_draws: u64,
    /// One row per method.
    pub rows: Vec<ThroughRow>,
}

fn geomean(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        return f64::NAN;
    }
    (xs.iter().map(|x| x.max(1e-12).ln()).sum::<f64>() / xs.len() as f64).exp()
}

/// The tables of the velocity-level families of `m`.
pub fn through_reports(m: &Manifest, results: &BTreeMap<String, UnitResult>) -> Vec<ThroughReport> {
    let mut out = Vec::new();
    for name in &m.families {
        if !super::Family::from_name(name).is_some_and(|f| f.velocity_level()) {
            continue;
        }
        let cases: Vec<&super::units::ManifestCase> =
            m.cases.iter().filter(|c| c.family == *name).collect();
        let rows = THROUGH_KINDS
            .iter()
            .map(|label| {
                let rs: Vec<&UnitResult> = m
                    .units
                    .iter()
                    .filter(|u| u.label == *label && cases.iter().any(|c| c.name == u.case))
                    .filter_map(|u| results.get(&u.id))
                    .collect();
                let n = rs.len().max(1) as f64;
                let failed = |r: &UnitResult| r.nan_count > 0 || r.error.is_some();
                let done = |r: &UnitResult| !failed(r) && r.completion_time.is_some();
                let on = |r: &UnitResult| !failed(r) && r.max_path_deviation <= ON_PATH;
                let dev: Vec<f64> = rs
                    .iter()
                    .map(|r| if failed(r) { 1.0 } else { r.max_path_deviation } * 1e3)
                    .collect();
                let ori: Vec<f64> = rs
                    .iter()
                    .map(|r| if failed(r) { 1.0 } else { r.max_path_orientation_deviation } * 1e3)
                    .collect();
                ThroughRow {
                    label: label.to_string(),
                    cases: rs.len(),
                    completion_rate: rs.iter().filter(|r| done(r)).count() as f64 / n,
                    on_path_rate: rs.iter().filter(|r| on(r)).count() as f64 / n,
                    on_path_and_completed_rate: rs.iter().filter(|r| on(r) && done(r)).count()
                        as f64
                        / n,
                    geomean_max_path_deviation_mm: geomean(&dev),
                    worst_max_path_deviation_mm: dev.iter().copied().fold(0.0, f64::max),
                    geomean_max_path_orientation_deviation_mrad: geomean(&ori),
                    mean_path_completion: rs.iter().map(|r| r.path_completion).sum::<f64>() / n,
                    nan_cases: rs.iter().filter(|r| failed(r)).count(),
                }
            })
            .collect();
        out.push(ThroughReport {
            family: name.clone(),
            cases: cases.len(),
            rejected_draws: cases.iter().map(|c| c.rejected).sum(),
            rows,
        });
    }
    out
}

/// The markdown of the through tables.
pub fn through_markdown(reports: &[ThroughReport]) -> String {
    let mut s = String::new();
    for t in reports {
        s += &format!(
            "### {} ({} cases, {} rejected draws; path judged, not timing)\n\n| method | completed | on path (≤ 1 mm) | on path and completed | geomean max path dev mm | worst mm | geomean max ori dev mrad | mean completion | NaN |\n|---|---|---|---|---|---|---|---|---|\n",
            t.family, t.cases, t.rejected_draws
        );
        for r in &t.rows {
            s += &format!(
                "| {} | {:.0} % | {:.0} % | {:.0} % | {:.3} | {:.2} | {:.3} | {:.3} | {} |\n",
                r.label,
                r.completion_rate * 100.0,
                r.on_path_rate * 100.0,
                r.on_path_and_completed_rate * 100.0,
                r.geomean_max_path_deviation_mm,
                r.worst_max_path_deviation_mm,
                r.geomean_max_path_orientation_deviation_mrad,
                r.mean_path_completion,
                r.nan_cases
            );
        }
        s.push('\n');
    }
    s
}
