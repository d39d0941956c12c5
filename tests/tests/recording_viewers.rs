//! Pins that a recorded scenario opens in third-party readers: the Python `mcap` package with
//! the ROS 2 and protobuf decoders decodes every message, and Rerun's `mcap convert` shows a
//! Transform3D per URDF link, the URDF geometry, σ_min and tracking-error Scalars and the
//! mode-change TextLog.

use std::process::Command;

use singular_runner::{run_one, RunOptions, Scenario};
use singular_tests::{python_with, target_dir, workspace_root};

#[test]
fn recorded_boundary_scenario_opens_in_python_mcap_and_rerun() {
    let Some(python) = python_with(
        &["mcap", "mcap_ros2", "mcap_protobuf", "rerun"],
        "recording_viewers",
    ) else {
        return;
    };
    let rerun = python.parent().expect("venv bin").join("rerun");
    let s = Scenario::from_file(&workspace_root().join("scenarios/type2_boundary.toml"))
        .expect("scenario");
    let out = target_dir()
        .join("recording_viewers")
        .join("boundary_osc_type2.mcap");
    let r = run_one(
        &s,
        "osc_type2",
        &RunOptions {
            out: Some(out.clone()),
            ..Default::default()
        },
    )
    .expect("run");
    assert!(
        r.summary.mode_changes.len() >= 2,
        "scenario should change modes"
    );
    let links = "world,base,link1,link2,link3,link4,link5,link6,tool";
    let o = Command::new(&python)
        .arg(workspace_root().join("tests/py/check_scenario_recording.py"))
        .args([
            out.to_str().unwrap(),
            rerun.to_str().unwrap(),
            "ntu_arm_ideal",
            links,
        ])
        .output()
        .expect("python");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && stdout.contains("ALL CHECKS PASSED"),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
