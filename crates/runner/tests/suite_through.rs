//! Pins the suite's through-singularity families: each case is a line exactly through a
//! singular pose, run under the velocity-level methods only (and the torque laws never), and the
//! report judges them by the path: completion and path deviation per method, no NaN.

use std::path::Path;

use singular_runner::suite::{
    controller_set_for, generate, Family, Manifest, SuiteConfig, THROUGH_KINDS,
};

mod common;

fn through() -> Vec<Family> {
    Family::ALL
        .iter()
        .copied()
        .filter(|f| f.velocity_level())
        .collect()
}

#[test]
fn through_families_run_the_velocity_methods_and_report_the_path() {
    let families = through();
    assert!(!families.is_empty());
    let cfg = SuiteConfig {
        seed: 4,
        cases: 2 * families.len(),
        families: families.clone(),
        robots_dir: Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots"),
        package_path: Vec::new(),
        only_cases: None,
    };
    let cases = generate(&cfg).expect("generate");
    let set = controller_set_for(&[], &families).expect("set");
    let m = Manifest::new(cfg.seed, &cfg.families, &cases, &set);
    assert_eq!(m.units.len(), cases.len() * THROUGH_KINDS.len());
    assert!(m
        .units
        .iter()
        .all(|u| THROUGH_KINDS.contains(&u.label.as_str())));
    for c in &cases {
        assert!(
            c.text.contains("kind = \"line\""),
            "{}: a through case is a line",
            c.name
        );
    }
    let report = common::run_local(&cases, &set, &m, &cfg, "suite_through");
    assert_eq!(report.through.len(), families.len());
    assert!(
        report.families.iter().all(|f| f.cases == 0),
        "through cases stay out of the torque tables"
    );
    for t in &report.through {
        assert_eq!(t.rows.len(), THROUGH_KINDS.len());
        for r in &t.rows {
            assert_eq!(r.cases, t.cases, "{} {}", t.family, r.label);
            assert_eq!(r.nan_cases, 0, "{} {}", t.family, r.label);
            assert!(
                (0.0..=1.0).contains(&r.completion_rate)
                    && r.geomean_max_path_deviation_mm.is_finite(),
                "{} {}: {r:?}",
                t.family,
                r.label
            );
        }
    }
}
