//! A small fixed-seed suite pins: cases and unit ids are fixed by the seed, every start is
//! reachable, shards merge into the whole byte for byte, a re-run resumes, and no controller
//! beats the unavoidable error of a boundary case.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use singular_runner::suite::{
    controller_set, generate, parse_sweep, read_results, run_units, suite_report, Family, Manifest,
    Shard, SuiteConfig,
};

/// The regression seed (seeds 7 and up are the published suite; keep them held out here).
const SEED: u64 = 3;

fn robots() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

/// The NTU arm's torque-law families (the published arms' are pinned where example-robot-data
/// is, the through families in their own test).
fn ntu_families() -> Vec<Family> {
    Family::ALL
        .iter()
        .copied()
        .filter(|f| !f.robot().is_published() && !f.velocity_level())
        .collect()
}

fn config() -> SuiteConfig {
    SuiteConfig {
        seed: SEED,
        cases: ntu_families().len(),
        families: ntu_families(),
        robots_dir: robots(),
        package_path: Vec::new(),
        only_cases: None,
    }
}

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn generation_is_fixed_by_the_seed_and_every_start_is_reachable() {
    let a = generate(&config()).expect("generate");
    let b = generate(&config()).expect("generate again");
    assert_eq!(a.len(), ntu_families().len());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.text, y.text, "{} differs between two generations", x.name);
        // the start solved by IK from the file's own text (start_on_goal)
        let s = singular_runner::Scenario::from_str(
            &format!(
                "{}\n[controllers.c]\nkind = \"osc_svf\"\n",
                x.text.replace(
                    singular_runner::suite::ROBOTS_PLACEHOLDER,
                    &robots().display().to_string()
                )
            ),
            Path::new("case.toml"),
        )
        .expect("case parses");
        singular_runner::prepare(&s)
            .unwrap_or_else(|e| panic!("{}: start unreachable: {e}", x.name));
    }
    let other = generate(&SuiteConfig {
        seed: SEED + 1,
        ..config()
    })
    .expect("generate");
    assert!(
        a.iter().zip(&other).all(|(x, y)| x.text != y.text),
        "another seed must give other cases"
    );
}

#[test]
fn shards_merge_into_the_local_run_and_a_rerun_resumes() {
    let cfg = config();
    let cases = generate(&cfg).expect("generate");
    let set =
        controller_set(&[parse_sweep("osc_dls.lambda_max=0.3").expect("sweep")]).expect("set");
    let m = Manifest::new(cfg.seed, &cfg.families, &cases, &set);
    // osc_type2, osc_svf, osc_dls, osc_type2_paper and the one sweep point
    assert_eq!(m.units.len(), cases.len() * 5);
    let whole = scratch("suite_whole");
    let counts = run_units(
        &cases,
        &set,
        &m.units,
        &cfg,
        &whole,
        Shard::ALL,
        None,
        None,
        None,
    )
    .expect("run");
    assert_eq!((counts.ran, counts.skipped), (m.units.len(), 0));
    let again = run_units(
        &cases,
        &set,
        &m.units,
        &cfg,
        &whole,
        Shard::ALL,
        None,
        None,
        None,
    )
    .expect("resume");
    assert_eq!(
        (again.ran, again.skipped),
        (0, m.units.len()),
        "a re-run must skip every finished unit"
    );

    let shards: Vec<PathBuf> = (0..3)
        .map(|i| scratch(&format!("suite_shard{i}")))
        .collect();
    let mut sizes = Vec::new();
    for (i, d) in shards.iter().enumerate() {
        let shard = Shard {
            index: i as u64,
            count: 3,
        };
        let c = run_units(&cases, &set, &m.units, &cfg, d, shard, None, None, None).expect("shard");
        sizes.push(c.ran);
    }
    assert_eq!(
        sizes.iter().sum::<usize>(),
        m.units.len(),
        "shards partition the units: {sizes:?}"
    );
    let local = serde_json::to_string_pretty(&suite_report(
        &m,
        &read_results(std::slice::from_ref(&whole)).expect("read"),
    ))
    .expect("json");
    let merged =
        serde_json::to_string_pretty(&suite_report(&m, &read_results(&shards).expect("read")))
            .expect("json");
    assert_eq!(
        local, merged,
        "merged shards must give the local run's report byte for byte"
    );

    let report = suite_report(&m, &read_results(&[whole]).expect("read"));
    assert_eq!(report.missing_units, 0);
    // the unavoidable error is a lower bound of every controller's RMS position error
    let mut checked = 0;
    for f in report
        .families
        .iter()
        .filter(|f| !f.family.starts_with("all"))
    {
        for c in &f.per_case {
            if let Some(u) = c.unavoidable_mm {
                for (row, e) in &c.rms_position_mm {
                    assert!(
                        *e >= u - 1e-9,
                        "{}: {row} has RMS {e} mm below the unavoidable {u} mm",
                        c.case
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 0, "no boundary case was checked");
    let by_family: BTreeMap<&str, &singular_runner::suite::FamilyReport> = report
        .families
        .iter()
        .map(|f| (f.family.as_str(), f))
        .collect();
    let radial = by_family["boundary_radial"];
    assert!(radial.mean_unavoidable_mm.is_some_and(|u| u >= 0.0));
}
