//! Support for the cross-crate tests: locating the workspace and a Python interpreter with the
//! third-party checkers (Pinocchio, the `mcap` readers, the `rerun` CLI) installed.
//!
//! The interpreter lives in `target/pyvenv`, created on first use from
//! `tests/py/requirements.txt`. When pip cannot reach its index the caller gets `None` and must
//! print a loud `SKIPPED` line; with `SINGULAR_REQUIRE_PY=1` (CI) it panics instead, so a missing
//! checker can never pass silently.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

/// The workspace root.
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .expect("workspace root")
}

/// The cargo target directory.
pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"))
}

static SETUP: Mutex<()> = Mutex::new(());

fn imports_ok(python: &Path, modules: &[&str]) -> bool {
    let code = modules
        .iter()
        .map(|m| format!("import {m}"))
        .collect::<Vec<_>>()
        .join("; ");
    Command::new(python)
        .args(["-c", &code])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

/// A Python interpreter that can import every module in `modules`, installing
/// `tests/py/requirements.txt` into `target/pyvenv` if needed. `None` (after a loud message)
/// when that is impossible; panics instead when `SINGULAR_REQUIRE_PY=1`.
pub fn python_with(modules: &[&str], test: &str) -> Option<PathBuf> {
    let _guard = SETUP.lock().unwrap_or_else(|e| e.into_inner());
    let venv = target_dir().join("pyvenv");
    let python = venv.join("bin").join("python");
    if !python.exists() {
        let _ = Command::new("python3")
            .arg("-m")
            .arg("venv")
            .arg(&venv)
            .status();
    }
    if python.exists() && !imports_ok(&python, modules) {
        let req = workspace_root().join("tests/py/requirements.txt");
        let _ = Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
                "-r",
            ])
            .arg(&req)
            .status();
    }
    if python.exists() && imports_ok(&python, modules) {
        return Some(python);
    }
    let msg = format!(
        "SKIPPED: {test}: cannot get a Python with {modules:?} (pip could not install tests/py/requirements.txt into {})",
        venv.display()
    );
    if std::env::var("SINGULAR_REQUIRE_PY").as_deref() == Ok("1") {
        panic!("{msg} and SINGULAR_REQUIRE_PY=1");
    }
    eprintln!("\n=========\n{msg}\n=========\n");
    None
}
