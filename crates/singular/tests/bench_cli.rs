//! Pins `singular bench --json`: its shape and the stage names other tools read, on the NTU arm
//! and on published arms loaded with `--tip` and `--package-path` (the Panda's contact stage on
//! the table put under its lowest link); stages an arm cannot set up listed with a reason instead
//! of failing the bench; `--rounds` keeping each stage's smallest median of its rounds; bad
//! `--seconds` and a branching URDF without `--tip` as one-line errors, bad `--rounds` refused.

use std::process::{Command, Output};

use serde_json::Value;
use singular_tests::{example_robot_data_share, python_with, workspace_root};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_singular"))
        .current_dir(workspace_root())
        .args(args)
        .output()
        .expect("spawn singular")
}

/// Runs `singular bench --json --seconds 0.01 <extra>` and checks the shape every run must
/// have: the keys, a finite positive median and a count for every stage, a reason for every
/// skipped stage, no stage both measured and skipped. Returns the measured and skipped names.
fn bench_json(extra: &[&str]) -> (Value, Vec<String>, Vec<String>) {
    let mut args = vec!["bench", "--json", "--seconds", "0.01"];
    args.extend_from_slice(extra);
    let o = run(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{args:?}: {err}");
    let v: Value = serde_json::from_slice(&o.stdout).expect("bench --json prints JSON");
    assert!(v["robot"].is_string(), "{v}");
    assert!(v["dof"].as_u64().is_some_and(|n| n > 0), "{v}");
    let rounds = v["rounds"].as_u64().expect("rounds") as usize;
    assert!(rounds >= 1, "{v}");
    let mut measured = Vec::new();
    for s in v["stages"].as_array().expect("stages") {
        let name = s["stage"].as_str().expect("stage name").to_owned();
        let ns = s["median_ns"].as_f64().expect("median_ns");
        assert!(ns.is_finite() && ns > 0.0, "{name}: median {ns}");
        assert!(
            s["iterations"].as_u64().is_some_and(|k| k > 0),
            "{name}: {s}"
        );
        // one median per round, the smallest of them reported
        let per_round: Vec<f64> = s["round_medians_ns"]
            .as_array()
            .expect("round_medians_ns")
            .iter()
            .map(|x| x.as_f64().expect("a round's median"))
            .collect();
        assert_eq!(per_round.len(), rounds, "{name}: {s}");
        assert_eq!(
            per_round.iter().copied().fold(f64::INFINITY, f64::min),
            ns,
            "{name}: {s}"
        );
        measured.push(name);
    }
    let mut skipped = Vec::new();
    for s in v["skipped"].as_array().expect("skipped") {
        let name = s["stage"].as_str().expect("stage name").to_owned();
        let reason = s["reason"].as_str().expect("reason");
        assert!(
            !reason.trim().is_empty() && !reason.contains('\n'),
            "{name}: {reason:?}"
        );
        assert!(
            !measured.contains(&name),
            "{name} both measured and skipped"
        );
        skipped.push(name);
    }
    (v, measured, skipped)
}

/// The stage names `bench/peers.py` and other readers of `singular bench --json` look up.
const READ_BY_TOOLS: [&str; 9] = [
    "fk_jacobian",
    "mass_matrix",
    "rnea",
    "singularity_analysis",
    "svd_damped_step",
    "rapier_step_free",
    "rapier_step_contact",
    "record_sample",
    "closed_loop_tick",
];

#[test]
fn ntu_arm_has_every_stage_the_tools_read() {
    let (v, measured, skipped) = bench_json(&[]);
    assert_eq!(v["robot"], "ntu_arm");
    for name in READ_BY_TOOLS {
        assert!(
            measured.iter().any(|m| m == name),
            "no {name} in {measured:?}"
        );
    }
    assert!(
        measured.iter().any(|m| m.starts_with("tick/osc_type2")),
        "{measured:?}"
    );
    assert!(skipped.is_empty(), "the NTU arm skips {skipped:?}");
}

#[test]
fn rounds_keep_every_stage_and_its_smallest_median() {
    let (one, single, _) = bench_json(&[]);
    assert_eq!(one["rounds"], 1);
    let (v, measured, skipped) = bench_json(&["--rounds", "2"]);
    assert_eq!(v["rounds"], 2);
    assert_eq!(measured, single, "the same stages in the same order");
    assert!(skipped.is_empty(), "{skipped:?}");
    for b in v["stages"].as_array().unwrap() {
        let per_round = b["round_medians_ns"].as_array().unwrap();
        assert!(per_round.iter().all(|x| x.as_f64().unwrap() > 0.0), "{b}");
    }
}

#[test]
fn bad_rounds_are_refused_with_the_flag_named() {
    for bad in ["0", "101", "-1", "two"] {
        let o = run(&["bench", "--json", &format!("--rounds={bad}")]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_ne!(o.status.code(), Some(0), "--rounds {bad}: {err}");
        assert!(err.contains("--rounds"), "--rounds {bad}: {err}");
        assert!(o.stdout.is_empty(), "--rounds {bad}: {:?}", o.stdout);
    }
}

#[test]
fn published_arms_bench_with_tip_and_package_path() {
    let what = "bench_cli";
    let Some(python) = python_with(&["pinocchio"], what) else {
        return;
    };
    let Some(share) = example_robot_data_share(&python, what) else {
        return;
    };
    let robots = share.join("example-robot-data/robots");
    let share = share.to_string_lossy().to_string();
    for (rel, tip, dof) in [
        ("ur_description/urdf/ur5_robot.urdf", "tool0", 6),
        ("panda_description/urdf/panda.urdf", "panda_link8", 7),
    ] {
        let urdf = robots.join(rel).to_string_lossy().to_string();
        // a branching tree without --tip: one line naming the file
        let o = run(&["bench", "--json", "--seconds", "0.01", "--robot", &urdf]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{rel} without --tip: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{rel}: {err}");
        assert!(
            err.contains(rel.rsplit('/').next().unwrap()),
            "{rel}: {err}"
        );
        let (v, measured, skipped) =
            bench_json(&["--robot", &urdf, "--tip", tip, "--package-path", &share]);
        assert_eq!(v["dof"], dof, "{rel}");
        // every stage the tools read runs on both arms: the Panda cannot reach the table under
        // its root, so its contact stage rests it on the table put under its lowest link
        for name in READ_BY_TOOLS {
            assert!(
                measured.iter().any(|m| m == name),
                "{rel}: no {name} in {measured:?} (skipped {skipped:?})"
            );
        }
        // sc_adjoint needs a square J: refused on the 7-joint Panda, with the reason
        let sc = "step/sc_adjoint (controller only)";
        assert_eq!(
            skipped.iter().any(|m| m == sc),
            dof == 7,
            "{rel}: {skipped:?}"
        );
        eprintln!("{rel}: {} stages, skipped {skipped:?}", measured.len());
    }
}

#[test]
fn bad_seconds_are_one_line_errors() {
    for bad in ["nan", "0", "-0.5", "11", "inf"] {
        let o = run(&["bench", "--json", &format!("--seconds={bad}")]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "--seconds {bad}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "--seconds {bad}: {err}");
        assert!(err.contains("--seconds"), "--seconds {bad}: {err}");
        assert!(
            o.stdout.is_empty(),
            "--seconds {bad} printed {:?}",
            o.stdout
        );
    }
}
