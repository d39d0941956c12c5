//! Support for the cross-crate tests: locating the workspace and a Python interpreter with the
//! third-party checkers (Pinocchio, the `mcap` readers, the `rerun` CLI) installed.
//!
//! The interpreter lives in `target/pyvenv`, created on first use from
//! `tests/py/requirements.txt`. When pip cannot reach its index the caller gets `None` and must
//! print a loud `SKIPPED` line; with `SINGULAR_REQUIRE_PY=1` (CI) it panics instead, so a missing
//! checker can never pass silently. The Node checks install `tests/js` with `npm ci` on first
//! use the same way, and show as ignored, with the reason, where Node or Chromium is missing.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Mutex;

pub use libtest_mimic::Trial;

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

/// Why the Node checks cannot run here (`node`, `npm`, and with `chromium` the browser), or
/// `None` when they can. Cheap: it runs `node --version` and looks for files, and installs
/// nothing. Under `SINGULAR_REQUIRE_JS=1` (CI) it is always `None`, so a missing tool fails the
/// test instead. The harness-less Node tests mark their trials ignored with this reason, so
/// the skip shows in `cargo test`'s own summary.
pub fn js_unavailable(chromium: bool) -> Option<String> {
    if std::env::var("SINGULAR_REQUIRE_JS").as_deref() == Ok("1") {
        return None;
    }
    let runs = |program: &str| {
        Command::new(program)
            .arg("--version")
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false)
    };
    if !runs("node") {
        return Some("no `node` on PATH (apt-get install nodejs npm)".to_owned());
    }
    if !js_modules_current(&workspace_root().join("tests/js")) && !runs("npm") {
        return Some(
            "tests/js needs `npm ci` and there is no `npm` (apt-get install npm)".to_owned(),
        );
    }
    let browser = chromium_path();
    if chromium && !browser.is_file() {
        return Some(format!(
            "no Chromium at {} (apt-get install chromium, or set CHROMIUM)",
            browser.display()
        ));
    }
    None
}

/// `$CHROMIUM`, else Debian's `/usr/bin/chromium`.
pub fn chromium_path() -> PathBuf {
    PathBuf::from(std::env::var_os("CHROMIUM").unwrap_or("/usr/bin/chromium".into()))
}

/// Whether every dependency pinned in `tests/js/package.json` is installed at its version.
fn js_modules_current(js: &Path) -> bool {
    let read = |p: PathBuf| -> Option<serde_json::Value> {
        serde_json::from_str(&std::fs::read_to_string(p).ok()?).ok()
    };
    let Some(pkg) = read(js.join("package.json")) else {
        return false;
    };
    let Some(deps) = pkg["dependencies"].as_object() else {
        return false;
    };
    deps.iter().all(|(name, version)| {
        read(js.join("node_modules").join(name).join("package.json"))
            .is_some_and(|installed| installed["version"] == *version)
    })
}

/// `node` and the installed `tests/js/node_modules` (Foxglove's decoders, playwright-core), for
/// the Node checks, running `npm ci` in `tests/js` first when a pinned package is missing or at
/// another version (as [`python_with`] installs the Python checkers). `None` (after a loud
/// message) when that is impossible; panics instead when `SINGULAR_REQUIRE_JS=1`.
pub fn node_with_modules(test: &str) -> Option<(PathBuf, PathBuf)> {
    let _guard = SETUP.lock().unwrap_or_else(|e| e.into_inner());
    let js = workspace_root().join("tests/js");
    let node_ok = Command::new("node")
        .arg("--version")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false);
    if node_ok && !js_modules_current(&js) {
        let _ = Command::new("npm")
            .args(["ci", "--no-audit", "--no-fund", "--loglevel=error"])
            .current_dir(&js)
            .status();
    }
    if node_ok && js_modules_current(&js) {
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

/// Runs `trials` under libtest's command line (filters, `--list`, `--include-ignored`, ...), one
/// at a time unless `--test-threads` says otherwise,
/// each marked ignored, with `reason` as its kind, when `reason` is set: a Node check that
/// cannot run here shows as `ignored` in the summary, not as a pass.
pub fn run_trials(
    trials: Vec<libtest_mimic::Trial>,
    reason: Option<String>,
) -> std::process::ExitCode {
    let mut args = libtest_mimic::Arguments::from_args();
    // one at a time unless asked otherwise: each drives a browser or a run on the same cores
    args.test_threads.get_or_insert(1);
    let trials = trials
        .into_iter()
        .map(|t| match &reason {
            Some(r) => t.with_kind(format!("ignored: {r}")).with_ignored_flag(true),
            None => t,
        })
        .collect();
    libtest_mimic::run(&args, trials).exit_code()
}

/// The `share` directory of the pip package `example-robot-data` in the venv of `python`
/// (`<site-packages>/cmeel.prefix/share`, which holds `example-robot-data/robots/...`): the
/// package-path entry that resolves its `package://example-robot-data/...` URIs. Installs
/// `tests/py/requirements.txt` when the package is missing (it has no Python module for
/// [`python_with`] to probe); `None` (after a loud `SKIPPED` line) when that fails, and a panic
/// instead under `SINGULAR_REQUIRE_PY=1`.
pub fn example_robot_data_share(python: &Path, test: &str) -> Option<PathBuf> {
    let _guard = SETUP.lock().unwrap_or_else(|e| e.into_inner());
    let found = share_dir(python);
    if found.is_some() {
        return found;
    }
    let req = workspace_root().join("tests/py/requirements.txt");
    let _ = Command::new(python)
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
    let found = share_dir(python);
    if found.is_none() {
        let msg = format!("SKIPPED: {test}: pip could not install example-robot-data");
        if std::env::var("SINGULAR_REQUIRE_PY").as_deref() == Ok("1") {
            panic!("{msg} and SINGULAR_REQUIRE_PY=1");
        }
        eprintln!("\n=========\n{msg}\n=========\n");
    }
    found
}

fn share_dir(python: &Path) -> Option<PathBuf> {
    let out = Command::new(python)
        .args([
            "-c",
            "import sysconfig; print(sysconfig.get_paths()['purelib'])",
        ])
        .output()
        .ok()?;
    let purelib = String::from_utf8(out.stdout).ok()?;
    let share = Path::new(purelib.trim()).join("cmeel.prefix/share");
    share
        .join("example-robot-data/robots")
        .is_dir()
        .then_some(share)
}

/// `count` random vectors with entry `i` uniform in `[lower[i], upper[i]]`, each bound
/// clipped to ±3 (continuous joints: ±3 rad).
pub fn random_vectors(lower: &[f64], upper: &[f64], count: usize, seed: &mut u64) -> Vec<Vec<f64>> {
    // the fuzzers' generator, continued from `seed` (which is advanced)
    let mut rng = SplitMix(*seed);
    let out = (0..count)
        .map(|_| {
            lower
                .iter()
                .zip(upper)
                .map(|(&l, &u)| rng.range(l.max(-3.0), u.min(3.0)))
                .collect()
        })
        .collect();
    *seed = rng.0;
    out
}

/// Runs `tests/py/pinocchio_check.py` with the JSON `request` and returns its JSON reply;
/// panics (naming `what`) when the script fails.
pub fn pinocchio_reference(
    python: &Path,
    request: &serde_json::Value,
    what: &str,
) -> serde_json::Value {
    use std::io::Write;
    use std::process::Stdio;
    let script = workspace_root().join("tests/py/pinocchio_check.py");
    let mut child = Command::new(python)
        .arg(&script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn python");
    child
        .stdin
        .take()
        .expect("stdin")
        .write_all(request.to_string().as_bytes())
        .expect("write request");
    let out = child.wait_with_output().expect("python output");
    assert!(out.status.success(), "pinocchio script failed on {what}");
    serde_json::from_slice(&out.stdout).expect("json")
}

/// Case count of a fuzz campaign: `SINGULAR_FUZZ_CASES` when set (the long mode, e.g.
/// `1000000`), else `default` (the short version CI runs). Panics on an unparsable value, so a
/// typo cannot silently run the short version.
pub fn fuzz_cases(default: usize) -> usize {
    match std::env::var("SINGULAR_FUZZ_CASES") {
        Ok(v) => v
            .replace('_', "")
            .parse()
            .unwrap_or_else(|_| panic!("SINGULAR_FUZZ_CASES={v:?} is not a count")),
        Err(_) => default,
    }
}

/// Wall-clock budget of a fuzz campaign: `SINGULAR_FUZZ_SECONDS` when set. A campaign that
/// reaches it stops early and reports how many of its cases it ran, so a long mode on a busy
/// machine ends with an honest count instead of being killed without one.
pub fn fuzz_deadline() -> Option<std::time::Instant> {
    let v = std::env::var("SINGULAR_FUZZ_SECONDS").ok()?;
    let s: f64 = v
        .parse()
        .unwrap_or_else(|_| panic!("SINGULAR_FUZZ_SECONDS={v:?} is not a number"));
    Some(std::time::Instant::now() + std::time::Duration::from_secs_f64(s))
}

/// Seed of a fuzz campaign: `SINGULAR_FUZZ_SEED` when set, else a fixed default, so CI is
/// reproducible and a long run can explore another stream.
pub fn fuzz_seed() -> u64 {
    match std::env::var("SINGULAR_FUZZ_SEED") {
        Ok(v) => v
            .parse()
            .unwrap_or_else(|_| panic!("SINGULAR_FUZZ_SEED={v:?} is not a u64")),
        Err(_) => 0x5eed_0017,
    }
}

/// SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators",
/// 2014): a tiny allocation-free generator for the fuzzers' inner loops.
#[derive(Debug, Clone)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// A tmpfs mounted by [`mount_tmpfs`]; unmounted on drop, so a failed assertion does not leave
/// it behind.
pub struct Tmpfs(PathBuf);

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// Mounts a tmpfs of `size` (e.g. `"256k"`) at `dir` (created; a stale mount there is
/// unmounted first). Needs root: `None` after a loud `SKIPPED` line naming `test` when the
/// mount fails, and a panic instead when `SINGULAR_REQUIRE_MOUNT=1` (`.ci/run`).
pub fn mount_tmpfs(dir: &Path, size: &str, test: &str) -> Option<Tmpfs> {
    use std::process::Stdio;
    let _ = Command::new("umount")
        .arg(dir)
        .stderr(Stdio::null())
        .status();
    let _ = std::fs::create_dir_all(dir);
    let ok = Command::new("mount")
        .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
        .arg(dir)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if ok {
        return Some(Tmpfs(dir.to_path_buf()));
    }
    let msg = format!(
        "SKIPPED: {test}: cannot mount a tmpfs at {} (needs root)",
        dir.display()
    );
    if std::env::var("SINGULAR_REQUIRE_MOUNT").as_deref() == Ok("1") {
        panic!("{msg} and SINGULAR_REQUIRE_MOUNT=1");
    }
    eprintln!("\n=========\n{msg}\n=========\n");
    None
}
