//! Scenario expectations, checked after the runs: each failure is one line naming the claim.

use crate::run::RunOutput;
use crate::scenario::{HandleClaim, Scenario};
use crate::trace::{RunSummary, Trace};
use singular_control::solution::Status;

/// Total time (s) the run reported `status` (from its mode changes: the status before the first
/// change is that change's `from`, or the final status when nothing changed; `saturated`
/// counts as `tracking`).
pub fn status_time(sm: &RunSummary, duration: f64, status: &str) -> f64 {
    let mut total = 0.0;
    let first = sm
        .mode_changes
        .first()
        .map_or(sm.final_status.as_str(), |m| m.from);
    let (mut since, mut current) = (0.0, first);
    for m in &sm.mode_changes {
        if current == status {
            total += m.t - since;
        }
        since = m.t;
        current = m.to;
    }
    if current == status {
        total += (duration - since).max(0.0);
    }
    total
}

/// The last time (s) the run reported `status` (its end when it still does; `None` when it
/// never did), from its mode changes as in [`status_time`].
pub fn status_last_seen(sm: &RunSummary, duration: f64, status: &str) -> Option<f64> {
    let first = sm
        .mode_changes
        .first()
        .map_or(sm.final_status.as_str(), |m| m.from);
    let mut current = first;
    let mut last = None;
    for m in &sm.mode_changes {
        if current == status {
            last = Some(m.t);
        }
        current = m.to;
    }
    if current == status {
        last = Some(duration);
    }
    last
}

/// True when some uninterrupted stretch of `boundary_fold_back` steps of `trace` contains a
/// step inside the boundary region and ends outside it.
pub fn folds_back(trace: &Trace) -> bool {
    let code = Status::BoundaryFoldBack.code();
    let n = trace.status.len().min(trace.in_boundary_region.len());
    let mut inside = false;
    for k in 0..n {
        if trace.status[k] != code {
            inside = false;
            continue;
        }
        inside |= trace.in_boundary_region[k];
        let last = k + 1 == n || trace.status[k + 1] != code;
        if last && inside && !trace.in_boundary_region[k] {
            return true;
        }
    }
    false
}

/// Fraction of the steps after settling (the first 10 % skipped) whose summed contact force is
/// inside `[lo, hi]`, and how many steps that was.
fn in_band_fraction(contact_force: &[f64], lo: f64, hi: f64) -> (f64, usize) {
    let skip = contact_force.len() / 10;
    let tail = &contact_force[skip.min(contact_force.len())..];
    let out = tail.iter().filter(|f| **f < lo || **f > hi).count();
    let inside = if tail.is_empty() {
        0.0
    } else {
        1.0 - out as f64 / tail.len() as f64
    };
    (inside, tail.len())
}

/// Returns the failed expectations (empty when all hold). `runs` are (label, output).
pub fn check_expectations(s: &Scenario, runs: &[(String, &RunOutput)]) -> Vec<String> {
    let e = &s.expect;
    let mut fails = Vec::new();
    let get = |label: &str| runs.iter().find(|(l, _)| l == label).map(|(_, r)| *r);
    for (label, r) in runs {
        let sm = &r.summary;
        if e.no_nan && sm.nan_count > 0 {
            fails.push(format!(
                "{label}: {} non-finite values (final status {})",
                sm.nan_count, sm.final_status
            ));
        }
        if let Some(max) = e.max_rms_position_error {
            if !(sm.rms_position_error <= max) {
                fails.push(format!(
                    "{label}: RMS position error {:.6} m > max_rms_position_error {max} m",
                    sm.rms_position_error
                ));
            }
        }
        if let Some(max) = e.max_rms_position_error_by.get(label) {
            if !(sm.rms_position_error <= *max) {
                fails.push(format!(
                    "{label}: RMS position error {:.6} m > {max} m",
                    sm.rms_position_error
                ));
            }
        }
        let band_applies = e.contact_labels.is_empty() || e.contact_labels.contains(label);
        if let (Some([lo, hi]), true) = (e.contact_force_band, band_applies) {
            // after the first contact has settled (skip 10 % of the run)
            let (inside, steps) = in_band_fraction(&r.contact_force, lo, hi);
            if !(inside >= e.contact_in_band_fraction) {
                fails.push(format!(
                    "{label}: summed contact force in [{lo}, {hi}] N in only {:.0} % of {} steps (need {:.0} %)",
                    inside * 100.0,
                    steps,
                    e.contact_in_band_fraction * 100.0
                ));
            }
        }
    }
    let keep = 1.0 - e.ranking_margin;
    for w in e.ranking.windows(2) {
        if let (Some(a), Some(b)) = (get(&w[0]), get(&w[1])) {
            if !(a.summary.rms_position_error < keep * b.summary.rms_position_error) {
                fails.push(format!(
                    "ranking: {} ({:.6} m) is not below {} ({:.6} m) by the margin {:.0} %",
                    w[0],
                    a.summary.rms_position_error,
                    w[1],
                    b.summary.rms_position_error,
                    e.ranking_margin * 100.0
                ));
            }
        }
    }
    for (a, b, ratio) in &e.rms_ratio_below {
        if let (Some(ra), Some(rb)) = (get(a), get(b)) {
            let (ea, eb) = (ra.summary.rms_position_error, rb.summary.rms_position_error);
            if !(ea <= ratio * eb) {
                fails.push(format!(
                    "{a}: RMS position error {ea:.6} m is not ≤ {ratio} × {b}'s {eb:.6} m"
                ));
            }
        }
    }
    if let Some([lo, hi]) = e.contact_force_band {
        for [a, b] in &e.in_band_above {
            if let (Some(ra), Some(rb)) = (get(a), get(b)) {
                let (fa, _) = in_band_fraction(&ra.contact_force, lo, hi);
                let (fb, _) = in_band_fraction(&rb.contact_force, lo, hi);
                if !(fa > fb) {
                    fails.push(format!(
                        "{a}: contact in [{lo}, {hi}] N for {:.1} % of the steps, not above {b}'s {:.1} %",
                        fa * 100.0,
                        fb * 100.0
                    ));
                }
            }
        }
    }
    for (label, status, lo, hi) in &e.status_time {
        if let Some(r) = get(label) {
            let t = status_time(&r.summary, s.sim.duration, status);
            if !(*lo <= t && t <= *hi) {
                fails.push(format!(
                    "{label}: reported {status} for {t:.3} s, outside [{lo}, {hi}] s"
                ));
            }
        }
    }
    for (label, region, lo, hi) in &e.region_time {
        if let Some(r) = get(label) {
            let t = if region == "boundary" {
                r.summary.time_in_boundary_region
            } else {
                r.summary.time_in_singular_region
            };
            if !(*lo <= t && t <= *hi) {
                fails.push(format!(
                    "{label}: {t:.3} s in the {region} region, outside [{lo}, {hi}] s"
                ));
            }
        }
    }
    for label in &e.folds_back {
        if let Some(r) = get(label) {
            if !folds_back(&r.trace) {
                fails.push(format!(
                    "{label}: no boundary fold-back that enters the boundary region and ends outside it ({:.3} s in the region)",
                    r.summary.time_in_boundary_region
                ));
            }
        }
    }
    for (label, max) in &e.max_mode_changes {
        if let Some(r) = get(label) {
            let n = r.summary.mode_changes.len();
            if n > *max {
                fails.push(format!("{label}: {n} status changes, more than {max}"));
            }
        }
    }
    for [label, status] in &e.never_see {
        if let Some(r) = get(label) {
            if status_time(&r.summary, s.sim.duration, status) > 0.0
                || r.summary.final_status == *status
            {
                fails.push(format!(
                    "{label}: reported {status}, which cannot occur here"
                ));
            }
        }
    }
    for [a, b] in &e.smaller_exit_error {
        if let (Some(ra), Some(rb)) = (get(a), get(b)) {
            // both errors at the moment a leaves its handling mode (+20 ms), as in the type-II paper's
            // comparison with and without null-space motion
            match crate::run::exit_indices(&ra.trace, 0.02).next() {
                None => fails.push(format!(
                    "exit error: {a} never left a singularity-handling mode"
                )),
                Some(i) => {
                    let norm = |e: &[f64; 3]| (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
                    let ea = ra.trace.position_error.get(i).map(norm).unwrap_or(f64::NAN);
                    let eb = rb.trace.position_error.get(i).map(norm).unwrap_or(f64::NAN);
                    if !(ea < eb) {
                        let t = ra.trace.t.get(i).copied().unwrap_or(f64::NAN);
                        fails.push(format!("exit error at t = {t:.3} s: {a} ({ea:.6} m) is not below {b} ({eb:.6} m)"));
                    }
                }
            }
        }
    }
    for (label, joint, value) in &e.crosses {
        if let Some(r) = get(label) {
            let series = joint.checked_sub(1).and_then(|j| r.trace.q.get(j));
            let crossed = series
                .is_some_and(|qs| qs.iter().any(|q| *q < *value) && qs.iter().any(|q| *q > *value));
            if !crossed {
                fails.push(format!(
                    "{label}: joint {joint} never passed through {value}"
                ));
            }
        }
    }
    for [label, status] in &e.must_see {
        if let Some(r) = get(label) {
            let seen = r.summary.final_status == *status
                || r.summary
                    .mode_changes
                    .iter()
                    .any(|m| m.to == *status || m.from == *status);
            if !seen {
                fails.push(format!("{label}: never reported status {status}"));
            }
        }
    }
    for (label, status, t) in &e.left_by {
        if let Some(r) = get(label) {
            if let Some(last) = status_last_seen(&r.summary, s.sim.duration, status) {
                if last > *t {
                    fails.push(format!(
                        "{label}: still reported {status} at {last:.3} s (left_by {t} s)"
                    ));
                }
            }
        }
    }
    for (label, max_dev, max_ori, by) in &e.path_kept {
        if let Some(r) = get(label) {
            let sm = &r.summary;
            if !(sm.max_path_deviation <= *max_dev) {
                fails.push(format!(
                    "{label}: left the path by {:.6} m, more than {max_dev} m",
                    sm.max_path_deviation
                ));
            }
            if !(sm.max_path_orientation_deviation <= *max_ori) {
                fails.push(format!(
                    "{label}: turned off the path's orientation by {:.6} rad, more than {max_ori} rad",
                    sm.max_path_orientation_deviation
                ));
            }
            match sm.completion_time {
                Some(t) if t <= *by => {}
                Some(t) => fails.push(format!(
                    "{label}: completed the path at {t:.3} s, later than {by} s"
                )),
                None => fails.push(format!(
                    "{label}: never completed the path (passed {:.1} % of it)",
                    sm.path_completion * 100.0
                )),
            }
        }
    }
    for claim in &e.must_handle {
        let Some(r) = get(claim.label()) else {
            continue;
        };
        match claim {
            HandleClaim::Any(label) => {
                if !r.trace.handling.iter().any(|h| *h) {
                    fails.push(format!(
                        "{label}: never entered a singularity-handling mode"
                    ));
                }
            }
            HandleClaim::Mode([label, status]) => {
                let handling = singular_control::solution::Status::ALL
                    .iter()
                    .any(|st| st.name() == status && crate::run::is_handling(*st));
                if !handling {
                    fails.push(format!(
                        "{label}: {status} is not a singularity-handling status"
                    ));
                } else if status_time(&r.summary, s.sim.duration, status) <= 0.0 {
                    fails.push(format!("{label}: never reported {status}"));
                }
            }
        }
    }
    fails
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trace of statuses (`f` fold-back, `t` tracking) and boundary-region flags (`1` inside).
    fn trace(status: &str, inside: &str) -> Trace {
        let code = |c| match c {
            'f' => Status::BoundaryFoldBack.code(),
            _ => Status::Tracking.code(),
        };
        Trace {
            status: status.chars().map(code).collect(),
            in_boundary_region: inside.chars().map(|c| c == '1').collect(),
            ..Default::default()
        }
    }

    #[test]
    fn folds_back_needs_a_fold_back_that_enters_the_region_and_ends_outside_it() {
        // in, then out, under one fold-back
        assert!(folds_back(&trace("ttffffftt", "001100000")));
        // the fold-back starts before the region and brings the arm out: still a fold-back
        assert!(folds_back(&trace("tffffft", "0001000")));
        // never in the region (folded back before it)
        assert!(!folds_back(&trace("ttfffftt", "00000000")));
        // still in the region when the fold-back ends
        assert!(!folds_back(&trace("ttffffftt", "000111111")));
        // in the region, but no fold-back reported there
        assert!(!folds_back(&trace("tttffftt", "11000000")));
        // the run ends inside the region under the fold-back
        assert!(!folds_back(&trace("ttfff", "00111")));
    }
}
