//! Runs a scenario under several controllers in parallel (rayon), one MCAP each if asked.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use rayon::prelude::*;

use crate::run::{prepare, recording_path, run_one, RunOptions, RunOutput};
use crate::scenario::Scenario;
use crate::RunnerError;

/// The outputs of a comparison, in the order of `labels`.
pub struct CompareOutput {
    /// (label, result) pairs.
    pub runs: Vec<(String, Result<RunOutput, RunnerError>)>,
}

/// Runs `labels` of `s` in parallel. `record_dir`: write `<dir>/<scenario>_<label>.mcap`.
pub fn compare(
    s: &Scenario,
    labels: &[String],
    record_dir: Option<&Path>,
    interrupt: Option<&AtomicBool>,
    progress: Option<&(dyn Fn(&str, f64) + Sync)>,
) -> CompareOutput {
    // parsed, compiled and solved for its start once; a scenario that fails to prepare is
    // left to each run, which reports the same error under its label
    let prepared = prepare(s).ok();
    let runs = labels
        .par_iter()
        .map(|label| {
            let out = record_dir
                .map(|d| recording_path(&d.join(format!("{}_{{controller}}.mcap", s.name)), label));
            let cb = progress.map(|p| move |f: f64| p(label, f));
            let cb_ref: Option<&(dyn Fn(f64) + Sync)> =
                cb.as_ref().map(|c| c as &(dyn Fn(f64) + Sync));
            let opts = RunOptions {
                out,
                interrupt,
                progress: cb_ref,
                keep_trace: true,
                prepared: prepared.as_ref(),
                ..Default::default()
            };
            (label.clone(), run_one(s, label, &opts))
        })
        .collect();
    CompareOutput { runs }
}
