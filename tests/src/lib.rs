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
    // Reinstall when a module is missing or the pins changed since the last install.
    let req = workspace_root().join("tests/py/requirements.txt");
    let pins = std::fs::read_to_string(&req).unwrap_or_default();
    let stamp = venv.join("requirements.installed");
    let stale = std::fs::read_to_string(&stamp).ok().as_deref() != Some(pins.as_str());
    // Once per process at most (pip without network is slow to give up).
    static TRIED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);
    let missing = !imports_ok(&python, modules);
    if python.exists()
        && (stale || missing)
        && !TRIED.swap(true, std::sync::atomic::Ordering::SeqCst)
    {
        let installed = Command::new(&python)
            .args([
                "-m",
                "pip",
                "install",
                "--quiet",
                "--disable-pip-version-check",
                "-r",
            ])
            .arg(&req)
            .status()
            .is_ok_and(|s| s.success());
        if installed {
            let _ = std::fs::write(&stamp, &pins);
        }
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

/// `node` and the installed `tests/js/node_modules` (Foxglove's decoders, playwright-core), for
/// the Node checks. `None` (after a loud message) when either is missing; panics instead when
/// `SINGULAR_REQUIRE_JS=1` (CI, after `npm ci` in `tests/js`).
pub fn node_with_modules(test: &str) -> Option<(PathBuf, PathBuf)> {
    let js = workspace_root().join("tests/js");
    let node_ok = Command::new("node")
        .arg("--version")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if node_ok && js.join("node_modules/@mcap/core").is_dir() {
        return Some((PathBuf::from("node"), js));
    }
    let msg = format!(
        "SKIPPED: {test}: needs `node` and `npm ci` in {} (node found: {node_ok})",
        js.display()
    );
    if std::env::var("SINGULAR_REQUIRE_JS").as_deref() == Ok("1") {
        panic!("{msg} and SINGULAR_REQUIRE_JS=1");
    }
    eprintln!("\n=========\n{msg}\n=========\n");
    None
}
