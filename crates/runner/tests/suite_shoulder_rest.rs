//! Goals that rest on the NTU shoulder's singular pose and then leave it along the lost
//! direction (the suite's `shoulder_rest` family): the need law turns the shoulder's
//! self-motion with the goal and stays within 1.3× the better of `osc_svf` and `osc_dls`
//! (geometric mean), where damping that self-motion left it at 1.65× on the same draw.

use std::path::Path;

use singular_runner::suite::{controller_set, generate, Family, Manifest, SuiteConfig};

mod common;

/// Not a seed the need law's defaults were chosen on (11, 12) nor a published one (7 and up
/// for the report, 2027, 4093 and 8111 held out).
const SEED: u64 = 3;
const CASES: usize = 12;

#[test]
fn leaving_a_shoulder_singular_rest_pose_tracks_with_the_baselines() {
    let cfg = SuiteConfig {
        seed: SEED,
        cases: CASES,
        families: vec![Family::ShoulderRest],
        robots_dir: Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots"),
        package_path: Vec::new(),
        only_cases: None,
    };
    let cases = generate(&cfg).expect("generate");
    assert_eq!(cases.len(), CASES);
    let set = controller_set(&[]).expect("set");
    let m = Manifest::new(cfg.seed, &cfg.families, &cases, &set);
    let report = common::run_local(&cases, &set, &m, &cfg, "suite_shoulder_rest");
    let family = report
        .families
        .iter()
        .find(|f| f.family == "shoulder_rest")
        .expect("the family's report");
    let mut log_sum = 0.0;
    for c in &family.per_case {
        let e = |row: &str| c.rms_position_mm[row];
        let (need, svf, dls) = (e("osc_type2"), e("osc_svf"), e("osc_dls"));
        assert!(need.is_finite(), "{}: osc_type2 RMS {need}", c.case);
        let ratio = need / svf.min(dls);
        println!(
            "{}: osc_type2 {need:.2} mm, osc_svf {svf:.2}, osc_dls {dls:.2} ({ratio:.2}×)",
            c.case
        );
        log_sum += ratio.ln();
    }
    let geomean = (log_sum / family.per_case.len() as f64).exp();
    println!("geometric mean {geomean:.3}× the better baseline");
    assert_eq!(family.per_case.len(), CASES);
    assert!(
        geomean <= 1.3,
        "osc_type2 is {geomean:.3}× the better baseline on leaving the shoulder's singular pose"
    );
}
