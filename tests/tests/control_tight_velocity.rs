//! Pins per-joint velocity saturation in the torque laws: a joint whose velocity limit is tight
//! (below a fifth of the arm's median) is held to it on its own, as the velocity laws hold it,
//! and the task motion it cannot give is re-solved in the other joints; arms without a tight
//! joint are unchanged.

use singular_runner::{run_one, RunOptions, Scenario};
use singular_tests::{target_dir, workspace_root};

/// The NTU arm with joint 1's velocity limit `v1` (rad/s; the others 3 rad/s), written next to
/// the test's scenario, and a line that asks joint 1 for about 2 rad/s.
fn scenario(v1: f64) -> Scenario {
    let src = workspace_root().join("robots/ntu_arm/ntu_arm_ideal.urdf");
    let text = std::fs::read_to_string(&src).expect("urdf");
    let first = r#"velocity="3.0" effort="40.0"/>"#;
    assert!(text.contains(first), "joint 1's limit");
    let urdf = text.replacen(first, &format!(r#"velocity="{v1}" effort="40.0"/>"#), 1);
    let dir = target_dir().join("tight_velocity");
    std::fs::create_dir_all(&dir).unwrap();
    let urdf_path = dir.join(format!("ntu_joint1_{v1}.urdf"));
    std::fs::write(&urdf_path, urdf).unwrap();
    let text = format!(
        "version = 1\nname = \"tight_velocity\"\n[robot]\nurdf = \"{}\"\n\
         [sim]\nengine = \"ideal\"\ndt = 0.001\nduration = 1.2\n\
         initial_q_deg = [0.0, -30.0, 0.0, -90.0, 0.0, 0.0]\n\
         [goal]\nkind = \"line\"\nfrom = [-0.4531088913245535, 0.08480762113533168, 0.0]\n\
         to = [-0.4531088913245535, 0.08480762113533168, -0.12]\nduration = 0.5\nstart_time = 0.2\n\
         [controllers.dls]\nkind = \"dls\"\n[controllers.osc_dls]\nkind = \"osc_dls\"\n\
         [controllers.osc_svf]\nkind = \"osc_svf\"\n[controllers.osc_type2]\nkind = \"osc_type2\"\n",
        urdf_path.display()
    );
    Scenario::from_str(&text, &dir.join(format!("line_{v1}.toml"))).expect("scenario")
}

fn summary(s: &Scenario, label: &str) -> singular_runner::RunSummary {
    run_one(s, label, &RunOptions::default())
        .expect("run")
        .summary
}

#[test]
fn torque_laws_hold_a_tight_joint_to_its_limit_and_track_as_the_velocity_law() {
    let s = scenario(0.3);
    let dls = summary(&s, "dls");
    println!(
        "dls: {:.2} mm, {} violations",
        dls.rms_position_error * 1e3,
        dls.limit_violations
    );
    assert_eq!(dls.limit_violations, 0);
    // the line needs more than joint 1 can give: the velocity law loses part of it
    assert!(dls.rms_position_error > 0.01, "{}", dls.rms_position_error);
    for kind in ["osc_dls", "osc_svf", "osc_type2"] {
        let sm = summary(&s, kind);
        println!(
            "{kind}: {:.2} mm, {} violations, max q̇ {:.3}",
            sm.rms_position_error * 1e3,
            sm.limit_violations,
            sm.max_joint_velocity
        );
        assert_eq!(
            sm.limit_violations, 0,
            "{kind} drove joint 1 past 0.3 rad/s"
        );
        assert_eq!(sm.nan_count, 0, "{kind}");
        assert!(
            sm.rms_position_error <= 1.15 * dls.rms_position_error,
            "{kind}: {} against dls {}",
            sm.rms_position_error,
            dls.rms_position_error
        );
    }
}

#[test]
fn the_line_is_tracked_when_no_joint_is_tight() {
    // the arm as published (every joint 3 rad/s): joint 1 peaks near 2 rad/s and nothing is held
    let s = scenario(3.0);
    for kind in ["osc_dls", "osc_svf", "osc_type2"] {
        let sm = summary(&s, kind);
        assert_eq!(sm.limit_violations, 0, "{kind}");
        assert!(
            sm.max_joint_velocity > 1.5,
            "{kind}: {}",
            sm.max_joint_velocity
        );
        assert!(
            sm.rms_position_error < 1e-3,
            "{kind}: {}",
            sm.rms_position_error
        );
    }
}
