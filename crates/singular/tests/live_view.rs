//! Pins `singular run --live`: a client of Foxglove's own WebSocket library
//! (`tests/js/check_live.mjs`, `@foxglove/ws-protocol`) connects on loopback while the run goes,
//! subscribes to `/joint_states` and `/tf`, and receives, in order and byte for byte, the
//! messages the same run writes to its MCAP file; and Ctrl-C (SIGINT) ends a live run cleanly,
//! with exit code 130 and a finished recording.
//!
//! Without Node the trials show as ignored, with the reason, in the summary (`harness = false`);
//! `SINGULAR_REQUIRE_JS=1` makes them fail.

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use singular_tests::{
    js_unavailable, node_with_modules, run_trials, target_dir, workspace_root, Trial,
};

fn free_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("free port")
}

fn live_run(out: &Path, port: u16, pace: &str) -> Child {
    Command::new(env!("CARGO_BIN_EXE_singular"))
        .current_dir(workspace_root())
        .args([
            "run",
            "scenarios/type2_boundary.toml",
            "--controller",
            "osc_type2",
        ])
        .arg("--out")
        .arg(out)
        .args(["--live", &format!("127.0.0.1:{port}"), "--pace", pace])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn singular")
}

fn fresh_dir() -> PathBuf {
    let dir = target_dir().join("live-view");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn a_client_receives_what_the_recording_holds() {
    let Some((node, js)) = node_with_modules("live_view") else {
        return;
    };
    let out = fresh_dir().join("boundary_live.mcap");
    let _ = std::fs::remove_file(&out);
    let port = free_port();
    // half of real time: most of the run is still to come once the client is connected
    let run = live_run(&out, port, "0.5");
    let client = Command::new(node)
        .current_dir(&js)
        .arg("check_live.mjs")
        .arg(format!("ws://127.0.0.1:{port}"))
        .arg(&out)
        .output()
        .expect("node");
    let run = run.wait_with_output().expect("singular");
    assert!(
        run.status.success(),
        "live run failed: {}",
        String::from_utf8_lossy(&run.stderr)
    );
    let stdout = String::from_utf8_lossy(&client.stdout);
    assert!(
        client.status.success() && stdout.contains("ALL CHECKS PASSED"),
        "live check failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&client.stderr)
    );
    println!("{stdout}");
}

fn ctrl_c_ends_a_live_run_with_a_finished_recording() {
    let out = fresh_dir().join("boundary_live_interrupted.mcap");
    let _ = std::fs::remove_file(&out);
    // 1.8 s of simulation at a quarter of real time: still running after a second
    let mut run = live_run(&out, free_port(), "0.25");
    std::thread::sleep(Duration::from_millis(1500));
    let pid = run.id().to_string();
    let killed = Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .expect("kill");
    assert!(killed.success());
    let started = Instant::now();
    let status = loop {
        if let Some(s) = run.try_wait().expect("wait") {
            break s;
        }
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "the live run did not stop"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    assert_eq!(status.code(), Some(130), "interrupted exit code");
    let bytes = std::fs::read(&out).expect("the recording is finished under its name");
    let summary = mcap::Summary::read(&bytes)
        .expect("readable")
        .expect("summary");
    assert!(summary.stats.is_some_and(|s| s.message_count > 10));
}

fn main() -> std::process::ExitCode {
    run_trials(
        vec![
            Trial::test("a_client_receives_what_the_recording_holds", || {
                a_client_receives_what_the_recording_holds();
                Ok(())
            }),
            Trial::test("ctrl_c_ends_a_live_run_with_a_finished_recording", || {
                ctrl_c_ends_a_live_run_with_a_finished_recording();
                Ok(())
            }),
        ],
        js_unavailable(false),
    )
}
