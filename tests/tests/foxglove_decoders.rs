//! Pins that Foxglove's own decoding stack reads a recorded contact run: the Node check
//! (`tests/js/check_foxglove_decoders.mjs`: `@mcap/core`, `@foxglove/rosmsg2-serialization`,
//! `protobufjs` with the schemas from the file) decodes every message and finds the run's JSON
//! summary in it: joint names, tf frame ids = URDF link names, the σ_min series, contact forces;
//! and, for the published UR5 recorded with `--mesh-embedding all`, the embedded meshes: one
//! `foxglove.SceneUpdate` per mesh topic whose models are the URDF's visual and collision meshes
//! as binary STL.
//!
//! Without Node the trials show as ignored, with the reason, in the summary (`harness = false`);
//! `SINGULAR_REQUIRE_JS=1` makes them fail.

use std::process::Command;

use std::path::Path;

use singular_runner::{run_one, MeshEmbedding, RunOptions, Scenario};
use singular_tests::{
    example_robot_data_share, js_unavailable, node_with_modules, python_with, run_trials,
    target_dir, workspace_root, Trial,
};

/// The scenario `rel` with its duration line `from` replaced by `to` and recorded every step
/// (its `rate_hz` removed), so the summary's per-step figures can be recomputed from the file.
fn shortened(rel: &str, from: &str, to: &str) -> Scenario {
    let path = workspace_root().join(rel);
    let original = std::fs::read_to_string(&path).unwrap();
    let text = original.replace(from, to).replace("rate_hz = 250\n", "");
    assert!(
        text.contains(to) && !text.contains("rate_hz"),
        "{rel}: scenario duration or recording rate not found"
    );
    Scenario::from_str(&text, &path).expect("scenario")
}

/// Runs the Node check on `out` with the run's summary; `extra` are further arguments.
fn node_check(
    node: &Path,
    js: &Path,
    out: &Path,
    summary: &singular_runner::RunSummary,
    extra: &[&str],
) {
    let json = out.with_extension("json");
    std::fs::write(&json, serde_json::to_string_pretty(summary).unwrap()).unwrap();
    let o = Command::new(node)
        .current_dir(js)
        .arg("check_foxglove_decoders.mjs")
        .arg(out)
        .arg(&json)
        .args(extra)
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

fn foxglove_decoders_read_a_contact_run_and_agree_with_its_summary() {
    let Some((node, js)) = node_with_modules("foxglove_decoders") else {
        return;
    };
    // The wall-press scenario, shortened (contact from the start).
    let s = shortened(
        "scenarios/contact_press_wall.toml",
        "duration = 2.2",
        "duration = 0.8",
    );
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
    node_check(&node, &js, &out, &r.summary, &[]);
}

fn foxglove_decoders_read_the_embedded_meshes_of_a_published_arm() {
    let Some((node, js)) = node_with_modules("foxglove_decoders_meshes") else {
        return;
    };
    let Some(python) = python_with(&["mcap"], "foxglove_decoders_meshes") else {
        return;
    };
    let Some(share) = example_robot_data_share(&python, "foxglove_decoders_meshes") else {
        return;
    };
    // The UR5 table press, its first 0.3 s recorded every step, with every mesh embedded.
    let mut s = shortened(
        "scenarios/published/ur5_press_table.toml",
        "duration = 3.0",
        "duration = 0.3",
    );
    s.robot.package_path.push(share);
    s.mesh_embedding = MeshEmbedding::All;
    let dir = target_dir().join("foxglove_decoders");
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("ur5_press_table_osc_type2.mcap");
    let opts = RunOptions {
        out: Some(out.clone()),
        ..Default::default()
    };
    let r = run_one(&s, "osc_type2", &opts).expect("run");
    node_check(&node, &js, &out, &r.summary, &["--meshes", "all"]);
}

fn main() -> std::process::ExitCode {
    run_trials(
        vec![
            Trial::test(
                "foxglove_decoders_read_a_contact_run_and_agree_with_its_summary",
                || {
                    foxglove_decoders_read_a_contact_run_and_agree_with_its_summary();
                    Ok(())
                },
            ),
            Trial::test(
                "foxglove_decoders_read_the_embedded_meshes_of_a_published_arm",
                || {
                    foxglove_decoders_read_the_embedded_meshes_of_a_published_arm();
                    Ok(())
                },
            ),
        ],
        js_unavailable(false),
    )
}
