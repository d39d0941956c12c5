//! Pins that Foxglove's own decoding stack reads a recorded contact run: the Node check
//! (`tests/js/check_foxglove_decoders.mjs`: `@mcap/core`, `@foxglove/rosmsg2-serialization`,
//! `protobufjs` with the schemas from the file) decodes every message and finds the run's JSON
//! summary in it: joint names, tf frame ids = URDF link names, the σ_min series, contact forces.

use std::process::Command;

use singular_runner::{run_one, RunOptions, Scenario};
use singular_tests::{node_with_modules, target_dir, workspace_root};

#[test]
fn foxglove_decoders_read_a_contact_run_and_agree_with_its_summary() {
    let Some((node, js)) = node_with_modules("foxglove_decoders") else {
        return;
    };
    // The wall-press scenario, shortened (contact from the start) and recorded every step, so
    // the summary's per-step figures can be recomputed from the file.
    let path = workspace_root().join("scenarios/contact_press_wall.toml");
    let original = std::fs::read_to_string(&path).unwrap();
    let text = original
        .replace("duration = 2.2", "duration = 0.8")
        .replace("rate_hz = 250\n", "");
    assert!(
        text.contains("duration = 0.8") && !text.contains("rate_hz"),
        "scenario duration or recording rate not found"
    );
    let s = Scenario::from_str(&text, &path).expect("scenario");
    let dir = target_dir().join("foxglove_decoders");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("press_wall_osc_type2.mcap");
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
        r.summary.contact_fraction > 0.2 && r.summary.max_contact_force > 1.0,
        "the run should press on the wall: {:?}",
        r.summary
    );
    let summary = dir.join("press_wall_osc_type2.json");
    std::fs::write(&summary, serde_json::to_string_pretty(&r.summary).unwrap()).unwrap();
    let o = Command::new(node)
        .current_dir(&js)
        .arg("check_foxglove_decoders.mjs")
        .arg(&out)
        .arg(&summary)
        .output()
        .expect("node");
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && stdout.contains("ALL CHECKS PASSED"),
        "node check failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    println!("{stdout}");
}
