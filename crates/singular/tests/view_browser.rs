//! Pins `singular view` end to end: it converts a recorded run with a sim-time duration timeline
//! and the shipped blueprint, and the Rerun web viewer, served on localhost and opened in
//! headless Chromium, draws the arm in the 3D view (a pixel count of the arm's URDF colours) and
//! the singular-region overlay in the σ_min plot.
//!
//! `SINGULAR_BLESS_IMAGES=1` copies the screenshot to `docs/images/rerun_view.png` (what
//! `docs/images/regenerate.sh` does).

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use serde_json::Value;
use singular_tests::{node_with_modules, python_with, target_dir, workspace_root};

/// Kills the viewer server when the test ends, however it ends.
struct Server(Child);

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("free port")
}

fn singular(args: &[&str]) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_singular"))
        .current_dir(workspace_root())
        .args(args)
        .output()
        .expect("spawn singular");
    assert!(
        o.status.success(),
        "singular {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn chromium() -> Option<PathBuf> {
    let p = PathBuf::from(std::env::var_os("CHROMIUM").unwrap_or("/usr/bin/chromium".into()));
    if p.is_file() {
        return Some(p);
    }
    let msg = format!("SKIPPED: view_browser: no Chromium at {}", p.display());
    if std::env::var("SINGULAR_REQUIRE_JS").as_deref() == Ok("1") {
        panic!("{msg} and SINGULAR_REQUIRE_JS=1");
    }
    eprintln!("\n=========\n{msg}\n=========\n");
    None
}

#[test]
fn rerun_web_viewer_shows_the_arm_and_the_singular_region() {
    let Some(python) = python_with(
        &["rerun", "mcap", "mcap_ros2", "mcap_protobuf", "numpy"],
        "view_browser",
    ) else {
        return;
    };
    let (Some((node, js)), Some(chromium)) = (node_with_modules("view_browser"), chromium()) else {
        return;
    };
    let rerun = python.with_file_name("rerun");
    let dir = target_dir().join("view-browser");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mcap = dir.join("boundary_osc_type2.mcap");
    singular(&[
        "run",
        "scenarios/type2_boundary.toml",
        "--controller",
        "osc_type2",
        "--out",
        mcap.to_str().unwrap(),
    ]);

    // `singular view --print`: converts and prints the viewer command.
    let printed = singular(&[
        "view",
        mcap.to_str().unwrap(),
        "--rerun",
        rerun.to_str().unwrap(),
        "--print",
    ]);
    let line = printed.lines().last().unwrap_or("").to_owned();
    let files: Vec<&str> = line.split_whitespace().skip(1).collect();
    assert_eq!(files.len(), 3, "viewer command: {line}");
    for f in &files {
        assert!(Path::new(f).is_file(), "{f} missing (from: {line})");
    }
    assert!(files[2].ends_with("singular.rbl"), "blueprint last: {line}");
    // Serve all three files to the web viewer on localhost. The pip `rerun` is a launcher that
    // starts the real binary as a child; start that binary directly so the guard can stop it.
    let o = Command::new(&python)
        .args([
            "-c",
            "import os, rerun_cli; print(os.path.join(os.path.dirname(rerun_cli.__file__), 'rerun'))",
        ])
        .output()
        .expect("python");
    let rerun_bin = PathBuf::from(String::from_utf8_lossy(&o.stdout).trim());
    assert!(rerun_bin.is_file(), "rerun binary {}", rerun_bin.display());
    let (web_port, grpc_port) = (free_port(), free_port());
    let _server = Server(
        Command::new(&rerun_bin)
            .args(["--web-viewer", "--bind", "127.0.0.1"])
            .args(["--web-viewer-port", &web_port.to_string()])
            .args(["--port", &grpc_port.to_string()])
            .args(&files)
            .env("BROWSER", "true") // do not open a desktop browser
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("rerun --web-viewer"),
    );
    let url = format!(
        "http://127.0.0.1:{web_port}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{grpc_port}%2Fproxy"
    );
    let png = dir.join("rerun_view.png");
    let o = Command::new(node)
        .current_dir(&js)
        .env("CHROMIUM", &chromium)
        .arg("screenshot_rerun.mjs")
        .arg(&url)
        .arg(&png)
        .arg("240")
        .output()
        .expect("node");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "screenshot failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let stats: Value = serde_json::from_str(stdout.lines().last().unwrap_or("{}")).expect("json");
    println!("screenshot {}: {stats}", png.display());
    let arm = stats["arm_pixels"].as_u64().unwrap_or(0);
    let singular_px = stats["singular_pixels"].as_u64().unwrap_or(0);
    assert!(arm > 2000, "3D view shows no arm: {stats}");
    assert!(
        singular_px > 50,
        "σ_min plot shows no singular region: {stats}"
    );
    if std::env::var("SINGULAR_BLESS_IMAGES").as_deref() == Ok("1") {
        let dst = workspace_root().join("docs/images/rerun_view.png");
        std::fs::create_dir_all(dst.parent().unwrap()).unwrap();
        std::fs::copy(&png, &dst).unwrap();
        println!("copied to {}", dst.display());
    }
}
