//! Shared by the suite tests: every unit of a manifest run locally into a fresh scratch
//! directory, and the report of the results.

use std::path::{Path, PathBuf};

use singular_runner::suite::{
    read_results, run_units, suite_report, Case, ControllerEntry, Manifest, Shard, SuiteConfig,
    SuiteReport,
};

/// `(cases, controllers, manifest, config, scratch name) => report`, the units run into
/// `CARGO_TARGET_TMPDIR/name` (emptied first).
pub fn run_local(
    cases: &[Case],
    set: &[ControllerEntry],
    m: &Manifest,
    cfg: &SuiteConfig,
    name: &str,
) -> SuiteReport {
    let out: PathBuf = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&out);
    run_units(
        cases,
        set,
        &m.units,
        cfg,
        &out,
        Shard::ALL,
        None,
        None,
        None,
    )
    .expect("run");
    suite_report(m, &read_results(std::slice::from_ref(&out)).expect("read"))
}
