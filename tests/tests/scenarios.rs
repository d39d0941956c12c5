//! Pins every shipped scenario's claim: each file in scenarios/ runs under all its controllers
//! and its `[expect]` block holds (rankings, exit errors, contact bands, no NaN, limits).

use singular_runner::{check_expectations, compare, Scenario};
use singular_tests::workspace_root;

fn check(file: &str) {
    let path = workspace_root().join("scenarios").join(file);
    let s = Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let labels = s.labels();
    let out = compare(&s, &labels, None, None, None);
    let mut runs = Vec::new();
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
        runs.push((label.clone(), r));
    }
    let table: Vec<String> = runs
        .iter()
        .map(|(l, r)| {
            format!(
                "{l}: rms {:.3} mm, exit {:?}",
                r.summary.rms_position_error * 1e3,
                r.summary.exit_errors
            )
        })
        .collect();
    let fails = check_expectations(&s, &runs);
    assert!(fails.is_empty(), "{file}: {fails:#?}\n{table:#?}");
}

macro_rules! scenario_tests {
    ($($name:ident => $file:expr),* $(,)?) => {
        $( #[test] fn $name() { check($file); } )*
        #[test]
        fn every_scenario_file_is_tested() {
            let listed = [$($file),*];
            for entry in std::fs::read_dir(workspace_root().join("scenarios")).unwrap() {
                let name = entry.unwrap().file_name().to_string_lossy().to_string();
                if name.ends_with(".toml") {
                    assert!(listed.contains(&name.as_str()), "scenario {name} has no test");
                }
            }
        }
    };
}

scenario_tests! {
    type2_boundary => "type2_boundary.toml",
    type2_internal => "type2_internal.toml",
    type2_internal_x => "type2_internal_x.toml",
    type2_experiment => "type2_experiment.toml",
    type2_recovery => "type2_recovery.toml",
    type2_torque_bound => "type2_torque_bound.toml",
    controllability_planar3r_type1 => "controllability_planar3r_type1.toml",
    controllability_planar3r_type2 => "controllability_planar3r_type2.toml",
    controllability_planar3r_type2_pass => "controllability_planar3r_type2_pass.toml",
    sc_adjoint_patterns => "sc_adjoint_patterns.toml",
    puma560_wrist => "puma560_wrist.toml",
    sc_adjoint_wrist_pass => "sc_adjoint_wrist_pass.toml",
    sc_adjoint_shoulder_pass => "sc_adjoint_shoulder_pass.toml",
    sc_adjoint_shoulder_rotation_pass => "sc_adjoint_shoulder_rotation_pass.toml",
    sc_adjoint_wrist_self_motion => "sc_adjoint_wrist_self_motion.toml",
    sc_adjoint_wrist_boundary => "sc_adjoint_wrist_boundary.toml",
    sc_adjoint_shoulder_boundary => "sc_adjoint_shoulder_boundary.toml",
    sc_adjoint_elbow_reflect => "sc_adjoint_elbow_reflect.toml",
    contact_wipe_table => "contact_wipe_table.toml",
    contact_press_wall => "contact_press_wall.toml",
}
