//! Pins the suite's published-arm families (pip `example-robot-data`, found through the
//! package path): every family draws a case whose start is reachable, each rapier twin re-runs
//! its ideal family's path, every unit runs without NaN, and the report holds the per-engine,
//! per-robot and twin tables.

use std::path::{Path, PathBuf};

use singular_runner::suite::{
    controller_set, generate, read_results, run_units, suite_report, Family, Manifest, Shard,
    SuiteConfig,
};
use singular_tests::{example_robot_data_share, python_with};

fn share() -> Option<PathBuf> {
    let what = "suite_published";
    let python = python_with(&["pinocchio"], what)?;
    example_robot_data_share(&python, what)
}

fn published() -> Vec<Family> {
    Family::ALL
        .iter()
        .copied()
        .filter(|f| f.robot().is_published())
        .collect()
}

#[test]
fn published_families_run_on_both_engines_and_pair_with_their_twins() {
    let Some(share) = share() else { return };
    let families = published();
    assert_eq!(
        families.len(),
        8,
        "UR5 wrist and elbow, Panda, xArm 7, two engines each"
    );
    let cfg = SuiteConfig {
        seed: 5,
        cases: families.len(),
        families: families.clone(),
        robots_dir: Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots"),
        package_path: vec![share],
        only_cases: None,
    };
    let cases = generate(&cfg).expect("generate");
    assert_eq!(cases.len(), families.len());
    for c in &cases {
        if let Some(ideal) = c.family.twin_of() {
            let twin = cases
                .iter()
                .find(|d| d.family == ideal)
                .expect("the ideal family is in the suite");
            assert_eq!(
                c.text
                    .replace(c.family.name(), ideal.name())
                    .replace("engine = \"rapier\"", "engine = \"ideal\""),
                twin.text,
                "{} must re-run {}'s path",
                c.name,
                twin.name
            );
        }
    }
    let set = controller_set(&[]).expect("set");
    let m = Manifest::new(cfg.seed, &cfg.families, &cases, &set);
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("suite_published");
    let _ = std::fs::remove_dir_all(&out);
    run_units(
        &cases,
        &set,
        &m.units,
        &cfg,
        &out,
        Shard::ALL,
        None,
        None,
        None,
    )
    .expect("run");
    let results = read_results(std::slice::from_ref(&out)).expect("read");
    assert_eq!(results.len(), m.units.len());
    for r in results.values() {
        assert!(
            r.error.is_none() && r.nan_count == 0,
            "{} under {}: {:?}",
            r.case,
            r.label,
            r.error
        );
        assert!(
            r.rms_position_error < 0.5,
            "{} under {}: {} m",
            r.case,
            r.label,
            r.rms_position_error
        );
    }
    let report = suite_report(&m, &results);
    for g in [
        "all_ideal",
        "all_rapier",
        "all_published",
        "robot_ur5",
        "robot_panda",
        "robot_xarm7",
    ] {
        let f = report
            .families
            .iter()
            .find(|f| f.family == g)
            .unwrap_or_else(|| panic!("no {g} table"));
        assert!(
            f.cases > 0 && f.rows.iter().all(|r| r.nan_cases == 0),
            "{g}"
        );
    }
    assert!(
        report.families.iter().all(|f| f.family != "all_ntu"),
        "no NTU table without an NTU family"
    );
    assert_eq!(report.twins.len(), 4);
    for t in &report.twins {
        assert_eq!(t.cases, 1, "{}", t.family);
        assert!(t
            .rapier_over_ideal
            .values()
            .all(|x| x.is_finite() && *x > 0.0));
    }
}
