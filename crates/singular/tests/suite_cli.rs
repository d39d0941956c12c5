//! Pins `singular suite` end to end: two runs of one seed write identical reports, shards by
//! hand merge into the local run's JSON byte for byte, bad flags are one-line errors, and on a
//! local Ray cluster of 2 workers with one worker killed mid-run the merged report equals the
//! local run's exactly.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use singular_tests::{python_with, target_dir, workspace_root};

/// 10 cases (one per family) × 5 controllers = 50 units. Seed 5 is a test seed; the published
/// suite uses seed 7.
const SUITE: [&str; 8] = [
    "--seed",
    "5",
    "--cases",
    "10",
    "--no-default-sweeps",
    "--sweep",
    "osc_dls.lambda_max=0.3",
    "--robots",
];

fn robots() -> String {
    workspace_root().join("robots").display().to_string()
}

fn suite(extra: &[&str], out: &Path) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_singular"));
    c.current_dir(workspace_root())
        .arg("suite")
        .args(SUITE)
        .arg(robots())
        .arg("--out")
        .arg(out)
        .args(extra);
    c.output().expect("spawn singular")
}

fn scratch(name: &str) -> PathBuf {
    let d = target_dir().join("suite-tests").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

fn ok(o: &Output, what: &str) {
    assert!(
        o.status.success(),
        "{what} failed: {}\n{}",
        String::from_utf8_lossy(&o.stderr),
        String::from_utf8_lossy(&o.stdout)
    );
}

fn summary(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("report/summary.json")).expect("summary.json")
}

/// The local run all the other forms are compared with (run once per test process).
fn local() -> PathBuf {
    static LOCAL: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    LOCAL
        .get_or_init(|| {
            let d = scratch("local");
            ok(&suite(&[], &d), "local suite");
            d
        })
        .clone()
}

#[test]
fn same_seed_same_report_and_shards_merge_byte_identical() {
    let a = local();
    let units = std::fs::read_dir(a.join("units")).expect("units").count();
    // the first 10 families are torque families: osc_type2, osc_svf, osc_dls, osc_type2_paper
    // and the one sweep point
    assert_eq!(units, 50, "10 cases × 5 controllers");
    // a second local run of the same seed, from scratch
    let b = scratch("local_again");
    ok(&suite(&[], &b), "second local suite");
    assert_eq!(
        summary(&a),
        summary(&b),
        "two runs of one seed must write the same report"
    );
    for f in ["boundary_radial.md", "all.json", "summary.md"] {
        let x = std::fs::read(a.join("report").join(f)).expect("report file");
        let y = std::fs::read(b.join("report").join(f)).expect("report file");
        assert!(x == y, "{f} differs between two runs of one seed");
    }
    // by hand: three shards in three directories, then merge
    let shards: Vec<PathBuf> = (0..3).map(|i| scratch(&format!("shard{i}"))).collect();
    for (i, d) in shards.iter().enumerate() {
        ok(&suite(&["--shard", &format!("{i}/3")], d), "shard");
        assert!(!d.join("report").exists(), "a shard alone writes no report");
    }
    let merged = scratch("merged");
    let o = Command::new(env!("CARGO_BIN_EXE_singular"))
        .arg("suite")
        .arg("merge")
        .args(&shards)
        .arg("--out")
        .arg(&merged)
        .output()
        .expect("merge");
    ok(&o, "merge");
    assert_eq!(
        summary(&merged),
        summary(&a),
        "merged shards must equal the local run byte for byte"
    );
    // merging an incomplete set is an error naming the count
    let o = Command::new(env!("CARGO_BIN_EXE_singular"))
        .args(["suite", "merge"])
        .arg(&shards[0])
        .arg("--out")
        .arg(scratch("incomplete"))
        .output()
        .expect("merge");
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("units have no result") && err.lines().count() == 1,
        "{err}"
    );
}

#[test]
fn bad_suite_flags_are_one_line_errors() {
    let d = scratch("bad");
    for (args, needle) in [
        (vec!["--shard", "3/3"], "--shard"),
        (vec!["--sweep", "osc_dls.lambda_max"], "--sweep"),
        (vec!["--sweep", "osc_dls.no_such=1"], "no_such"),
        (vec!["--families", "elbow"], "unknown family"),
    ] {
        let o = suite(&args, &d);
        assert_eq!(o.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains(needle) && err.trim().lines().count() == 1,
            "{args:?}: {err}"
        );
    }
}

#[test]
fn ray_with_a_worker_killed_equals_the_local_run() {
    let Some(python) = python_with(&["ray"], "suite on Ray") else {
        return;
    };
    let a = local();
    let out = scratch("ray");
    let o = Command::new(python)
        .current_dir(workspace_root())
        .arg(workspace_root().join("tools/ray_suite.py"))
        .arg("--singular")
        .arg(env!("CARGO_BIN_EXE_singular"))
        .arg("--robots")
        .arg(robots())
        .arg("--out")
        .arg(&out)
        .args(["--workers", "2", "--kill-one-worker", "--"])
        .args(&SUITE[..7])
        .env("RAY_DISABLE_USAGE_STATS", "1")
        .output()
        .expect("spawn ray_suite.py");
    let stdout = String::from_utf8_lossy(&o.stdout);
    ok(&o, "ray_suite.py");
    assert!(
        stdout.contains("killed worker process"),
        "no worker was killed: {stdout}"
    );
    assert_eq!(
        summary(&out),
        summary(&a),
        "the Ray report must equal the local run's byte for byte"
    );
}
