//! Pins `singular view` end to end: it converts a recorded run with a sim-time duration timeline
//! and the shipped blueprint, and the Rerun web viewer, served on localhost and opened in
//! headless Chromium, draws the arm in the 3D view (a pixel count of the arm's URDF colours) and
//! the singular-region overlay in the σ_min plot; and that the published UR5 and Panda, whose
//! geometry is meshes, are drawn from the meshes embedded in their recordings (a pixel count of
//! the embedded meshes' colour, which falls to near zero for the same UR5 run recorded with
//! `--mesh-embedding none`).
//!
//! Without Node or Chromium the trials show as ignored, with the reason, in the summary (this
//! file has its own harness, `harness = false`); `SINGULAR_REQUIRE_JS=1` makes them fail.
//!
//! `SINGULAR_BLESS_IMAGES=1` copies the screenshots to `docs/images/rerun_view.png` and
//! `docs/images/rerun_ur5.png` (what
//! `docs/images/regenerate.sh` does).

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

use serde_json::Value;
use singular_tests::{
    chromium_path, example_robot_data_share, js_unavailable, node_with_modules, python_with,
    run_trials, target_dir, workspace_root, Trial,
};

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
    let p = chromium_path();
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

/// What one recording looks like in the web viewer.
struct Shot {
    stats: Value,
    png: PathBuf,
}

impl Shot {
    fn arm(&self) -> u64 {
        self.stats["arm_pixels"].as_u64().unwrap_or(0)
    }
    fn singular(&self) -> u64 {
        self.stats["singular_pixels"].as_u64().unwrap_or(0)
    }
}

/// The tools the browser checks need, found (and installed) once per test.
struct Tools {
    python: PathBuf,
    node: PathBuf,
    js: PathBuf,
    chromium: PathBuf,
}

fn tools(test: &str) -> Option<Tools> {
    let python = python_with(
        &["rerun", "mcap", "mcap_ros2", "mcap_protobuf", "numpy"],
        test,
    )?;
    let (Some((node, js)), Some(chromium)) = (node_with_modules(test), chromium()) else {
        return None;
    };
    Some(Tools {
        python,
        node,
        js,
        chromium,
    })
}

/// Records `run` (the arguments after `singular run`) into `dir/name.mcap`, converts it with
/// `singular view --print`, serves it to the Rerun web viewer on localhost and takes the
/// screenshot once the 3D view shows `min_arm` pixels of `colour` and `min_warm` warm ones and
/// the σ_min plot `min_singular` singular-region pixels (or the time is up).
fn shot(
    t: &Tools,
    dir: &Path,
    name: &str,
    run: &[&str],
    colour: &str,
    [min_arm, min_singular, min_warm]: [u64; 3],
) -> Shot {
    let mcap = dir.join(format!("{name}.mcap"));
    let mut args = vec!["run"];
    args.extend_from_slice(run);
    args.extend_from_slice(&["--out", mcap.to_str().unwrap()]);
    singular(&args);

    // `singular view --print`: converts and prints the viewer command.
    let rerun = t.python.with_file_name("rerun");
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
    assert!(
        dir.join(format!("{name}.foxglove.json")).is_file(),
        "the Foxglove layout of the recording"
    );
    // Serve all three files to the web viewer on localhost. The pip `rerun` is a launcher that
    // starts the real binary as a child; start that binary directly so the guard can stop it.
    let o = Command::new(&t.python)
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
    let png = dir.join(format!("{name}.png"));
    let o = Command::new(&t.node)
        .current_dir(&t.js)
        .env("CHROMIUM", &t.chromium)
        .arg("screenshot_rerun.mjs")
        .arg(&url)
        .arg(&png)
        .args(["240", colour])
        .args([min_arm, min_singular, min_warm].map(|m| m.to_string()))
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
    Shot { stats, png }
}

fn fresh_dir(name: &str) -> PathBuf {
    let dir = target_dir().join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn bless(png: &Path, name: &str) {
    if std::env::var("SINGULAR_BLESS_IMAGES").as_deref() == Ok("1") {
        let dst = workspace_root().join("docs/images").join(name);
        std::fs::create_dir_all(dst.parent().unwrap()).unwrap();
        std::fs::copy(png, &dst).unwrap();
        println!("copied to {}", dst.display());
    }
}

fn rerun_web_viewer_shows_the_arm_and_the_singular_region() {
    let Some(t) = tools("view_browser") else {
        return;
    };
    let dir = fresh_dir("view-browser");
    let s = shot(
        &t,
        &dir,
        "boundary_osc_type2",
        &["scenarios/type2_boundary.toml", "--controller", "osc_type2"],
        "orange",
        [2000, 50, 0],
    );
    assert!(s.arm() > 2000, "3D view shows no arm: {}", s.stats);
    assert!(
        s.singular() > 50,
        "σ_min plot shows no singular region: {}",
        s.stats
    );
    bless(&s.png, "rerun_view.png");
}

/// Arm pixels a published arm must show with its embedded meshes (the UR5 and the Panda give
/// well over ten times this), and the most it may show without them.
const MESH_ARM_MIN: u64 = 3000;
const NO_MESH_ARM_MAX: u64 = 1000;
/// Warm pixels of the table the UR5 presses, drawn with or without meshes.
const TABLE_MIN: u64 = 2000;

fn rerun_web_viewer_draws_published_arms_from_their_embedded_meshes() {
    let Some(t) = tools("view_browser_meshes") else {
        return;
    };
    let Some(share) = example_robot_data_share(&t.python, "view_browser_meshes") else {
        return;
    };
    let share = share.to_str().unwrap().to_owned();
    let dir = fresh_dir("view-browser-meshes");
    let ur5 = [
        "scenarios/published/ur5_press_table.toml",
        "--controller",
        "osc_type2",
        "--package-path",
        share.as_str(),
    ];
    // pictured once the arm and the table (warm) are drawn
    let on = shot(
        &t,
        &dir,
        "ur5_press_table",
        &ur5,
        "steel",
        [MESH_ARM_MIN, 0, TABLE_MIN],
    );
    let mut off_args = ur5.to_vec();
    off_args.extend_from_slice(&["--mesh-embedding", "none"]);
    // the same run without meshes, pictured once the table is drawn: the viewer has the poses
    // and the table, and no arm
    let off = shot(
        &t,
        &dir,
        "ur5_press_table_no_meshes",
        &off_args,
        "steel",
        [0, 0, TABLE_MIN],
    );
    let panda = shot(
        &t,
        &dir,
        "panda_line",
        &[
            "scenarios/published/panda_line.toml",
            "--controller",
            "osc_type2",
            "--package-path",
            share.as_str(),
        ],
        "steel",
        [MESH_ARM_MIN, 0, 0],
    );
    assert!(
        on.arm() > MESH_ARM_MIN,
        "UR5: the 3D view shows no arm: {}",
        on.stats
    );
    assert!(
        off.arm() < NO_MESH_ARM_MAX,
        "UR5 without embedded meshes: the arm-pixel count should fall to near zero: {}",
        off.stats
    );
    assert!(
        panda.arm() > MESH_ARM_MIN,
        "Panda: the 3D view shows no arm: {}",
        panda.stats
    );
    bless(&on.png, "rerun_ur5.png");
}

fn main() -> std::process::ExitCode {
    run_trials(
        vec![
            Trial::test(
                "rerun_web_viewer_shows_the_arm_and_the_singular_region",
                || {
                    rerun_web_viewer_shows_the_arm_and_the_singular_region();
                    Ok(())
                },
            ),
            Trial::test(
                "rerun_web_viewer_draws_published_arms_from_their_embedded_meshes",
                || {
                    rerun_web_viewer_draws_published_arms_from_their_embedded_meshes();
                    Ok(())
                },
            ),
        ],
        js_unavailable(true),
    )
}
