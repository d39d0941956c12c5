//! Pins the scenarios on published arms (scenarios/published/, robots from the pip package
//! `example-robot-data` found through the package search path): each runs in rapier with its
//! collision meshes under every controller, without NaN and to the end, and its `[expect]`
//! block holds; the pressing scenario touches the table through the arm's meshes.

use std::path::PathBuf;

use singular_runner::{check_expectations, compare, Scenario};
use singular_tests::{example_robot_data_share, python_with, workspace_root};

/// The `share` directory holding `example-robot-data`, or `None` (after a loud SKIPPED line;
/// a panic under `SINGULAR_REQUIRE_PY=1`).
fn share() -> Option<PathBuf> {
    let what = "published_scenarios";
    let python = python_with(&["pinocchio"], what)?;
    example_robot_data_share(&python, what)
}

/// Runs every controller of `file`; returns, per label, (rms error m, contact steps).
fn run_published(file: &str) -> Vec<(String, f64, usize)> {
    let Some(share) = share() else {
        return Vec::new();
    };
    let path = workspace_root().join("scenarios/published").join(file);
    let mut s = Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    s.robot.package_path.push(share);
    let labels = s.labels();
    let out = compare(&s, &labels, None, None, None);
    let mut runs = Vec::new();
    let mut figures = Vec::new();
    for (label, r) in &out.runs {
        let r = r
            .as_ref()
            .unwrap_or_else(|e| panic!("{file}: {label}: {e}"));
        assert_eq!(
            r.summary.nan_count, 0,
            "{file}: {label} produced non-finite values"
        );
        assert_eq!(
            r.summary.steps as usize,
            s.steps(),
            "{file}: {label} stopped early ({})",
            r.summary.final_status
        );
        let in_contact = r.contact_force.iter().filter(|f| **f > 0.0).count();
        figures.push((label.clone(), r.summary.rms_position_error, in_contact));
        runs.push((label.clone(), r));
    }
    for (l, rms, c) in &figures {
        eprintln!("{file}: {l}: rms {:.2} mm, {c} steps in contact", rms * 1e3);
    }
    let fails = check_expectations(&s, &runs);
    assert!(fails.is_empty(), "{file}: {fails:#?}");
    figures
}

#[test]
fn ur5_wrist() {
    run_published("ur5_wrist.toml");
}

#[test]
fn ur5_elbow() {
    run_published("ur5_elbow.toml");
}

#[test]
fn ur5_press_table_touches_the_table_through_its_meshes() {
    for (label, _, in_contact) in run_published("ur5_press_table.toml") {
        assert!(
            in_contact > 500,
            "{label}: only {in_contact} steps in contact with the table"
        );
    }
}

#[test]
fn panda_line() {
    run_published("panda_line.toml");
}

#[test]
fn xarm7_friction() {
    run_published("xarm7_friction.toml");
}

#[test]
fn pr2_torso_line() {
    run_published("pr2_torso_line.toml");
}

#[test]
fn z1_shoulder() {
    run_published("z1_shoulder.toml");
}

#[test]
fn every_published_scenario_is_tested() {
    let tested = [
        "ur5_wrist.toml",
        "ur5_elbow.toml",
        "ur5_press_table.toml",
        "panda_line.toml",
        "z1_shoulder.toml",
        "xarm7_friction.toml",
        "pr2_torso_line.toml",
    ];
    for entry in std::fs::read_dir(workspace_root().join("scenarios/published")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().to_string();
        if name.ends_with(".toml") {
            assert!(
                tested.contains(&name.as_str()),
                "scenario {name} has no test"
            );
        }
    }
}
