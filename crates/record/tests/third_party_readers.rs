//! Pins compatibility with third-party readers: the official Python `mcap`, `mcap_ros2` and
//! `mcap_protobuf` decoders decode every message, and Rerun (`rerun mcap convert` +
//! `rerun rrd print`) turns the recording into Transform3D, URDF geometry, named Scalars and
//! TextLog. Needs Python 3 and PyPI; without them the test prints `SKIPPED: ...` and returns,
//! unless `SINGULAR_REQUIRE_PY=1`, when it fails.

mod common;

use std::path::Path;
use std::process::Command;

use common::*;
use singular_record::{McapOptions, McapRecorder, Recorder};
use singular_tests::{python_with, target_dir};

#[test]
fn python_and_rerun_read_the_recording() {
    // the shared venv helper: installs tests/py/requirements.txt into target/pyvenv; skips loudly
    // or, with SINGULAR_REQUIRE_PY=1, fails
    let Some(python) = python_with(
        &["mcap", "mcap_ros2", "mcap_protobuf", "rerun"],
        "record third-party readers",
    ) else {
        return;
    };
    let work = target_dir().join("record-third-party");
    std::fs::create_dir_all(&work).unwrap();
    let path = work.join("run.mcap");

    let steps = run(300, 0.001);
    let mut rec = McapRecorder::create(
        &path,
        McapOptions {
            flush_interval_s: Some(0.05),
            ..McapOptions::default()
        },
    )
    .unwrap();
    drive(&mut rec, &steps).unwrap();
    rec.finish().unwrap();

    // A killed run: the first 60 % of a finished file's bytes, no summary, no footer.
    let bytes = std::fs::read(&path).unwrap();
    let killed = work.join("killed.mcap.partial");
    std::fs::write(&killed, &bytes[..bytes.len() * 6 / 10]).unwrap();

    let n = steps.len();
    let region_changes = 1 + steps
        .windows(2)
        .filter(|w| w[0].region_code != w[1].region_code)
        .count();
    let mut expected = serde_json::Map::new();
    for (topic, count) in [
        ("/robot_description", 1),
        ("/env/robot_description", 1),
        ("/tf", n),
        ("/joint_states", n),
        ("/singularity", n),
        ("/singularity/scaled", n),
        ("/tracking_error", n),
        ("/contacts/force", n),
        ("/contacts/markers", n),
        ("/contacts/points", n),
        ("/health", n),
        ("/log", 2 + region_changes),
    ] {
        expected.insert(topic.to_owned(), count.into());
    }

    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/py/check_readers.py");
    let rerun = python.with_file_name("rerun");
    let out = Command::new(&python)
        .arg(&script)
        .arg(&path)
        .arg(&killed)
        .arg(&rerun)
        .arg(serde_json::Value::Object(expected).to_string())
        .output()
        .expect("run check_readers.py");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{stdout}");
    eprintln!("{stderr}");
    assert!(
        out.status.success(),
        "check_readers.py failed:\n{stdout}\n{stderr}"
    );
    assert!(stdout.contains("ALL CHECKS PASSED"), "{stdout}");
}
