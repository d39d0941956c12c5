//! Pins the command line end to end: exit codes, one-line errors naming the file and field for
//! every bad input in tests/bad_inputs, the JSON keys of analyze/run/compare, plots written,
//! unwritable outputs rejected, and SIGINT finishing a readable recording.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

use serde_json::Value;
use singular_tests::{python_with, target_dir, workspace_root};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_singular"));
    c.current_dir(workspace_root());
    c
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("spawn singular")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

fn scratch(name: &str) -> PathBuf {
    let d = target_dir().join("cli-tests").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

#[test]
fn every_bad_input_is_one_line_naming_file_and_field() {
    let table = std::fs::read_to_string(workspace_root().join("tests/bad_inputs/expected.tsv"))
        .expect("table");
    let mut n = 0;
    for line in table
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let cols: Vec<&str> = line.split('\t').collect();
        let (file, option, expected) = (cols[0], cols[1], cols[2]);
        let path = format!("tests/bad_inputs/{file}");
        let mut args = vec!["validate", path.as_str()];
        for o in option.split(';') {
            if let Some(t) = o.strip_prefix("tip=") {
                args.extend(["--tip", t]);
            } else if let Some(l) = o.strip_prefix("lock=") {
                args.extend(["--lock", l]);
            }
        }
        let o = run(&args);
        let err = stderr(&o);
        assert_eq!(
            o.status.code(),
            Some(1),
            "{file}: exit code {:?}, stderr {err}",
            o.status.code()
        );
        assert!(!err.contains("panicked"), "{file}: panicked: {err}");
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{file}: not one line: {err}"
        );
        let named = option
            .split(';')
            .find_map(|o| o.strip_prefix("names="))
            .unwrap_or(file);
        assert!(err.contains(named), "{file}: does not name {named}: {err}");
        assert!(err.contains(expected), "{file}: {err:?} lacks {expected:?}");
        n += 1;
    }
    assert!(n >= 30, "only {n} fixtures");
}

#[test]
fn analyze_json_has_every_key_and_rejects_bad_q() {
    let o = run(&[
        "analyze",
        "--robot",
        "robots/ntu_arm/ntu_arm_ideal.urdf",
        "--q",
        "0,0,0,-1.5707963267948966,0,0",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).expect("json");
    for key in [
        "joint_names",
        "q",
        "qd",
        "tip_position",
        "tip_rotation",
        "jacobian",
        "mass_matrix",
        "gravity_torque",
        "coriolis_torque",
        "bias_acceleration",
        "singular_values",
        "scaled_singular_values",
        "rank",
        "manipulability",
        "condition_number",
        "det_jacobian",
        "singular_directions",
        "null_space",
        "adjugate",
        "classification",
        "controllability",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(v["rank"], 5);
    assert_eq!(v["classification"]["kind"], "singular");
    assert_eq!(v["classification"]["singularity"], "internal");
    assert_eq!(v["classification"]["factors"][0], "shoulder");
    assert_eq!(v["jacobian"].as_array().unwrap().len(), 6);
    for (q, needle) in [
        ("0,0,nan,0,0,0", "--q: value 3 is not finite"),
        ("0,0,0", "--q: expected 6 values"),
        ("0,a,0,0,0,0", "--q: value 2"),
    ] {
        let o = run(&[
            "analyze",
            "--robot",
            "robots/ntu_arm/ntu_arm_ideal.urdf",
            "--q",
            q,
        ]);
        assert_eq!(o.status.code(), Some(1));
        assert!(stderr(&o).contains(needle), "{q}: {}", stderr(&o));
    }
}

#[test]
fn run_writes_a_recording_and_json_summary() {
    let dir = scratch("run");
    let out = dir.join("quick.mcap");
    let o = run(&[
        "run",
        "tests/fixtures/quick.toml",
        "--controller",
        "osc_type2",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).expect("json");
    for key in ["scenario", "engine", "duration"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let c = &v["controllers"][0];
    for key in [
        "controller",
        "rms_position_error",
        "max_position_error",
        "rms_orientation_error",
        "max_orientation_error",
        "min_sigma",
        "time_in_singular_region",
        "time_in_boundary_region",
        "max_joint_velocity",
        "max_torque",
        "nan_count",
        "limit_violations",
        "joint_limit_steps",
        "mode_changes",
        "final_status",
    ] {
        assert!(c.get(key).is_some(), "missing {key}");
    }
    assert_eq!(c["controller"], "osc_type2");
    let bytes = std::fs::read(&out).expect("recording exists");
    let summary = mcap::Summary::read(&bytes)
        .expect("readable")
        .expect("has a summary");
    let topics: Vec<&str> = summary
        .channels
        .values()
        .map(|c| c.topic.as_str())
        .collect();
    for t in [
        "/tf",
        "/joint_states",
        "/robot_description",
        "/singularity",
        "/tracking_error",
    ] {
        assert!(topics.contains(&t), "missing topic {t} in {topics:?}");
    }
    assert!(!dir.join("quick.mcap.partial").exists());
}

#[test]
fn compare_writes_plots_and_failed_expectations_exit_2() {
    let dir = scratch("compare");
    let o = run(&[
        "compare",
        "tests/fixtures/quick.toml",
        "--plots",
        dir.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).expect("json");
    assert_eq!(v["controllers"].as_array().unwrap().len(), 2);
    for f in [
        "compare.png",
        "compare.svg",
        "error_dls.png",
        "error_osc_type2.svg",
        "torque_dls.png",
        "report.md",
    ] {
        let p = dir.join(f);
        assert!(
            p.metadata().map(|m| m.len() > 100).unwrap_or(false),
            "{f} not written"
        );
    }
    // a broken expectation: exit 2, the claim named
    let text = std::fs::read_to_string(workspace_root().join("tests/fixtures/quick.toml"))
        .unwrap()
        .replace(
            "max_rms_position_error = 0.05",
            "max_rms_position_error = 1e-12",
        )
        .replace(
            "../../robots",
            &workspace_root().join("robots").display().to_string(),
        );
    let strict = dir.join("strict.toml");
    std::fs::write(&strict, text).unwrap();
    let o = run(&["run", strict.to_str().unwrap(), "--no-record"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("max_rms_position_error"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn unknown_controller_and_unwritable_output_are_clear_errors() {
    let o = run(&["run", "tests/fixtures/quick.toml", "--controller", "nope"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("--controller: unknown controller \"nope\""),
        "{}",
        stderr(&o)
    );
    // a path below a regular file cannot be created
    let dir = scratch("unwritable");
    let file = dir.join("a_file");
    std::fs::write(&file, b"x").unwrap();
    let bad = file.join("run.mcap");
    let o = run(&[
        "run",
        "tests/fixtures/quick.toml",
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("a_file"), "{err}");
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(!bad.exists());
}

fn wait_for(path: &Path, timeout: Duration) -> bool {
    let start = Instant::now();
    while start.elapsed() < timeout {
        if path.metadata().map(|m| m.len() > 0).unwrap_or(false) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    false
}

/// Spawns `singular args`, waits until `partial` is being written, sends `signal` and returns
/// the finished process's output (exit code 130 checked).
fn interrupt_after_start(args: &[&str], partial: &Path, signal: &str) -> Output {
    let child = bin()
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    assert!(
        wait_for(partial, Duration::from_secs(60)),
        "{args:?} never started recording"
    );
    std::thread::sleep(Duration::from_millis(1000));
    assert!(Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .expect("kill")
        .success());
    let o = child.wait_with_output().expect("wait");
    assert_eq!(
        o.status.code(),
        Some(130),
        "{signal}: exit {:?}: {}",
        o.status.code(),
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

#[test]
fn sigint_finishes_the_recording() {
    for signal in ["-INT", "-TERM"] {
        let dir = scratch(&format!("interrupt{signal}"));
        let out = dir.join("long.mcap");
        let partial = dir.join("long.mcap.partial");
        let o = interrupt_after_start(
            &[
                "run",
                "tests/fixtures/long_rapier.toml",
                "--out",
                out.to_str().unwrap(),
                "--json",
            ],
            &partial,
            signal,
        );
        let v: Value =
            serde_json::from_slice(&o.stdout).expect("json summary even when interrupted");
        assert_eq!(v["controllers"][0]["interrupted"], true);
        let bytes = std::fs::read(&out).expect("finished file renamed into place");
        let summary = mcap::Summary::read(&bytes)
            .expect("readable")
            .expect("summary written by finish()");
        assert!(summary.stats.map(|s| s.message_count > 10).unwrap_or(false));
        if let Some(py) = python_with(&["mcap"], "sigint_finishes_the_recording (python reader)") {
            let script = "import sys\nfrom mcap.reader import make_reader\nn=0\nwith open(sys.argv[1],'rb') as f:\n    for _ in make_reader(f).iter_messages():\n        n+=1\nprint(n)\n";
            let o = Command::new(py)
                .args(["-c", script, out.to_str().unwrap()])
                .output()
                .expect("python");
            assert!(
                o.status.success(),
                "python mcap reader failed: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            let count: u64 = String::from_utf8_lossy(&o.stdout)
                .trim()
                .parse()
                .expect("count");
            assert!(count > 10, "python read only {count} messages");
        }
    }
}

#[test]
fn map_draws_the_singular_sets_by_factor() {
    let dir = scratch("map");
    let out = dir.join("map.png");
    let o = run(&[
        "map",
        "--robot",
        "robots/ntu_arm/ntu_arm.urdf",
        "--x-joint",
        "2",
        "--y-joint",
        "5",
        "--q",
        "0,0,0,-1,0,0",
        "--resolution",
        "60",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).expect("json");
    let by = &v["stats"]["by_factor"];
    assert!(
        by[0].as_u64().unwrap() > 0,
        "shoulder set (q2 = 0) not drawn: {v}"
    );
    assert!(
        by[1].as_u64().unwrap() > 0,
        "wrist set (q5 = ±90°) not drawn: {v}"
    );
    assert!(out.metadata().map(|m| m.len() > 1000).unwrap_or(false));
    assert!(dir.join("map.svg").exists());
    let o = run(&[
        "map",
        "--robot",
        "robots/ntu_arm/ntu_arm.urdf",
        "--x-joint",
        "2",
        "--y-joint",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("--y-joint"), "{}", stderr(&o));
}

#[test]
fn sigint_during_compare_finishes_every_recording() {
    let dir = scratch("interrupt-compare");
    let partial = dir.join("long_rapier_osc.mcap.partial");
    interrupt_after_start(
        &[
            "compare",
            "tests/fixtures/long_rapier.toml",
            "--record",
            dir.to_str().unwrap(),
            "--json",
        ],
        &partial,
        "-INT",
    );
    let bytes = std::fs::read(dir.join("long_rapier_osc.mcap")).expect("finished recording");
    let summary = mcap::Summary::read(&bytes)
        .expect("readable")
        .expect("summary");
    assert!(summary.stats.map(|s| s.message_count > 10).unwrap_or(false));
    assert!(!partial.exists());
}

#[test]
fn usage_errors_exit_1_with_clap_message_and_help_exits_0() {
    for args in [
        &["run"][..],
        &["no-such-command"],
        &["run", "scenarios/type2_boundary.toml", "--no-such-flag"],
        &["analyze", "--robot"],
    ] {
        let o = run(args);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).starts_with("error: ") && stderr(&o).contains("--help"),
            "{args:?}: clap's message missing: {}",
            stderr(&o)
        );
    }
    for args in [&["--help"][..], &["run", "--help"], &["--version"]] {
        let o = run(args);
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert!(!o.stdout.is_empty(), "{args:?}: nothing on stdout");
    }
}
