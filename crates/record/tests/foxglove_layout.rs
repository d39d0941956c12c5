//! Pins the Foxglove layout generator: the shipped `foxglove/singular_layout.json` is its output
//! for the shipped 6-DOF arms, and for any other arm every joint is plotted under its own name
//! with the series indices of that arm's recording (read back from the recording itself).
//!
//! `SINGULAR_BLESS_LAYOUT=1` rewrites the shipped file.

mod common;

use std::io::Cursor;

use serde_json::Value;
use singular_record::schemas::{singularity_series_names, TOPIC_ROBOT_MESHES_VISUAL};
use singular_record::viewers::{foxglove_layout, LayoutArm, FOXGLOVE_LAYOUT};
use singular_record::{McapOptions, McapRecorder, Recorder};

fn paths(layout: &Value, panel: &str) -> Vec<(String, String)> {
    layout["configById"][panel]["paths"]
        .as_array()
        .expect("paths")
        .iter()
        .map(|p| {
            (
                p["value"].as_str().unwrap_or("").to_owned(),
                p["label"].as_str().unwrap_or("").to_owned(),
            )
        })
        .collect()
}

#[test]
fn the_shipped_layout_is_the_generator_output_for_the_shipped_arms() {
    let arm = LayoutArm {
        joint_names: (1..=6).map(|i| format!("joint{i}")).collect(),
        singular_value_count: 6,
        link_count: 8,
    };
    let text = foxglove_layout(&arm);
    if std::env::var("SINGULAR_BLESS_LAYOUT").as_deref() == Ok("1") {
        let dst = concat!(env!("CARGO_MANIFEST_DIR"), "/foxglove/singular_layout.json");
        std::fs::write(dst, &text).expect("write the shipped layout");
    }
    // as JSON values: the key order of the text depends on serde_json's features
    let generated: Value = serde_json::from_str(&text).expect("generated JSON");
    let shipped: Value = serde_json::from_str(FOXGLOVE_LAYOUT).expect("shipped JSON");
    assert!(
        generated == shipped,
        "foxglove/singular_layout.json differs from foxglove_layout(): rerun with SINGULAR_BLESS_LAYOUT=1"
    );
}

#[test]
fn a_seven_joint_arm_gets_every_joint_by_name_and_its_own_indices() {
    let names: Vec<String> = (1..=7).map(|i| format!("panda_joint{i}")).collect();
    let arm = LayoutArm {
        joint_names: names.clone(),
        singular_value_count: 6,
        link_count: 11,
    };
    let layout: Value = serde_json::from_str(&foxglove_layout(&arm)).expect("JSON");
    for (panel, field) in [
        ("Plot!q", "position"),
        ("Plot!qd", "velocity"),
        ("Plot!tau", "effort"),
    ] {
        let want: Vec<(String, String)> = names
            .iter()
            .enumerate()
            .map(|(i, n)| (format!("/joint_states.{field}[{i}]"), n.clone()))
            .collect();
        assert_eq!(paths(&layout, panel), want, "{panel}");
    }
    let sigma_min = singularity_series_names(6)
        .iter()
        .position(|s| s == "sigma_min")
        .unwrap();
    assert_eq!(
        paths(&layout, "Plot!sigma")[0].0,
        format!("/singularity.position[{sigma_min}]")
    );
    assert_eq!(
        paths(&layout, "Plot!force")[0].0,
        "/contacts/force.position[11]"
    );
    assert_eq!(
        layout["configById"]["3D!arm"]["topics"][TOPIC_ROBOT_MESHES_VISUAL]["visible"],
        Value::Bool(true)
    );
}

#[test]
fn the_arm_is_read_back_from_a_recording() {
    let header = common::header();
    let mut rec = McapRecorder::new(Cursor::new(Vec::new()), McapOptions::default()).unwrap();
    rec.begin(&header).unwrap();
    rec.finish().unwrap();
    let bytes = rec.into_inner().unwrap().into_inner();
    let arm = LayoutArm::from_recording(&bytes)
        .unwrap()
        .expect("metadata record");
    assert_eq!(arm.joint_names, header.joint_names);
    assert_eq!(arm.singular_value_count, header.singular_value_count);
    assert_eq!(arm.link_count, header.link_names.len());
    assert!(LayoutArm::from_recording(b"not an mcap").is_err());
}
