//! Pins determinism: the same scenario run twice gives byte-identical MCAP files (sim-time
//! stamps, no wall clock), on both engines, and `compare` (one shared prepare) records the same
//! bytes as separate runs.

use singular_runner::{run_one, RunOptions, Scenario};
use singular_tests::{target_dir, workspace_root};

fn run_twice(scenario: &str, label: &str) -> (Vec<u8>, Vec<u8>) {
    let s = Scenario::from_file(&workspace_root().join(scenario)).expect("scenario");
    let dir = target_dir().join("determinism");
    std::fs::create_dir_all(&dir).unwrap();
    let mut files = Vec::new();
    for k in 0..2 {
        let out = dir.join(format!("{}_{label}_{k}.mcap", s.name));
        let opts = RunOptions {
            out: Some(out.clone()),
            ..Default::default()
        };
        run_one(&s, label, &opts).expect("run");
        files.push(std::fs::read(&out).expect("recording"));
    }
    (files.remove(0), files.remove(0))
}

#[test]
fn same_scenario_twice_gives_identical_bytes_ideal() {
    let (a, b) = run_twice("tests/fixtures/quick.toml", "osc_type2");
    assert!(a.len() > 1000);
    assert!(
        a == b,
        "recordings differ ({} vs {} bytes)",
        a.len(),
        b.len()
    );
}

#[test]
fn same_scenario_twice_gives_identical_bytes_rapier() {
    let text = std::fs::read_to_string(workspace_root().join("tests/fixtures/quick.toml"))
        .unwrap()
        .replace("engine = \"ideal\"", "engine = \"rapier\"");
    let path = target_dir().join("determinism").join("quick_rapier.toml");
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(
        &path,
        text.replace(
            "../../robots",
            &workspace_root().join("robots").display().to_string(),
        ),
    )
    .unwrap();
    let s = Scenario::from_file(&path).expect("scenario");
    let mut files = Vec::new();
    for k in 0..2 {
        let out = path.with_file_name(format!("quick_rapier_{k}.mcap"));
        run_one(
            &s,
            "dls",
            &RunOptions {
                out: Some(out.clone()),
                ..Default::default()
            },
        )
        .expect("run");
        files.push(std::fs::read(&out).unwrap());
    }
    assert!(files[0] == files[1], "rapier recordings differ");
}

#[test]
fn compare_sharing_one_prepare_records_what_separate_runs_record() {
    // `compare` parses, compiles and solves the start once for all its controllers
    let s =
        Scenario::from_file(&workspace_root().join("tests/fixtures/quick.toml")).expect("scenario");
    let labels = s.labels();
    assert!(labels.len() >= 2, "{labels:?}");
    let dir = target_dir().join("determinism").join("compare");
    std::fs::create_dir_all(&dir).unwrap();
    let out = singular_runner::compare(&s, &labels, Some(&dir), None, None);
    for (label, run) in &out.runs {
        run.as_ref().expect("compare run");
        let shared = std::fs::read(dir.join(format!("{}_{label}.mcap", s.name))).unwrap();
        let alone_path = dir.join(format!("alone_{label}.mcap"));
        run_one(
            &s,
            label,
            &RunOptions {
                out: Some(alone_path.clone()),
                ..Default::default()
            },
        )
        .expect("run");
        let alone = std::fs::read(&alone_path).unwrap();
        assert!(shared == alone, "{label}: compare and run_one differ");
    }
}
