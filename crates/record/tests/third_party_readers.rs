//! Pins compatibility with third-party readers: the official Python `mcap`, `mcap_ros2` and
//! `mcap_protobuf` decoders decode every message, and Rerun (`rerun mcap convert` +
//! `rerun rrd print`) turns the recording into Transform3D, URDF geometry, named Scalars and
//! TextLog. Needs Python 3 and PyPI; without them the test prints `SKIPPED: ...` and returns,
//! unless `SINGULAR_REQUIRE_PY=1`, when it fails.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::*;
use record::{McapOptions, McapRecorder, Recorder};

/// The versions this crate was verified against (same pins as `tests/py/requirements.txt`).
const PY_PACKAGES: [&str; 4] = [
    "mcap==1.6.0",
    "mcap-ros2-support==0.6.0",
    "mcap-protobuf-support==0.6.0",
    "rerun-sdk==0.41.0",
];
const PY_IMPORTS: &str = "import mcap, mcap_ros2, mcap_protobuf, rerun";

fn target_dir() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(d) => PathBuf::from(d),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target"),
    }
}

fn require_py() -> bool {
    std::env::var("SINGULAR_REQUIRE_PY").is_ok_and(|v| v == "1")
}

/// Skips (returns `None`) or, with `SINGULAR_REQUIRE_PY=1`, fails.
fn unavailable(why: &str) -> Option<PathBuf> {
    if require_py() {
        panic!("SINGULAR_REQUIRE_PY=1 but the Python readers are unavailable: {why}");
    }
    eprintln!("\n*** SKIPPED: third-party reader check did NOT run: {why} ***\n");
    println!("SKIPPED: third-party reader check did NOT run: {why}");
    None
}

fn venv_ok(python: &Path) -> bool {
    python.exists()
        && Command::new(python)
            .args(["-c", PY_IMPORTS])
            .output()
            .is_ok_and(|o| o.status.success())
}

/// The venv's python, creating `<target>/pyvenv` (or `$SINGULAR_PYVENV`) and installing the
/// readers if missing.
fn python_env() -> Option<PathBuf> {
    let venv = match std::env::var_os("SINGULAR_PYVENV") {
        Some(v) => PathBuf::from(v),
        None => target_dir().join("pyvenv"),
    };
    let python = venv.join("bin/python");
    if venv_ok(&python) {
        return Some(python);
    }
    let base = std::env::var("PYTHON").unwrap_or_else(|_| "python3".to_owned());
    match Command::new(&base).args(["-m", "venv"]).arg(&venv).status() {
        Ok(s) if s.success() => {}
        Ok(s) => return unavailable(&format!("`{base} -m venv` exited with {s}")),
        Err(e) => return unavailable(&format!("cannot run `{base}`: {e}")),
    }
    let out = Command::new(&python)
        .args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
        ])
        .args(PY_PACKAGES)
        .output();
    match out {
        Ok(o) if o.status.success() && venv_ok(&python) => Some(python),
        Ok(o) => unavailable(&format!(
            "pip install {} failed: {}",
            PY_PACKAGES.join(" "),
            String::from_utf8_lossy(&o.stderr)
                .lines()
                .last()
                .unwrap_or("")
        )),
        Err(e) => unavailable(&format!("cannot run pip: {e}")),
    }
}

#[test]
fn python_and_rerun_read_the_recording() {
    let Some(python) = python_env() else { return };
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
