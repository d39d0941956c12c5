//! Pins virtual control's local controllability at the planar 3R's Type-1 singularity
//! (Mamunuzzaman and Mareczek 2023): from next to θ2 = π, 0.1 m lines in a fan of 12 directions
//! of the plane are each tracked no worse than by damped least squares (RMS position error),
//! every line is completed, and θ2 passes through π in some of them; on fans of 24 directions
//! from other starts, no direction is worse than DLS beyond the 0.1 mm tie, and θ2 passes
//! through π exactly where the wrist's line runs at the fold point (within 25° of it), never
//! where it runs away from it.

use std::f64::consts::PI;

use singular_runner::{run_one, RunOptions, Scenario};
use singular_tests::{target_dir, workspace_root};

/// The showcase's start (θ = (0.3, π − 0.05, 0.5), unit links).
const Q0: [f64; 3] = [0.3, PI - 0.05, 0.5];

/// Ties: within this of DLS's RMS error (m) counts as no worse (the suite's tie).
const TIE: f64 = 1e-4;

fn scenario(k: usize) -> Scenario {
    fan_line(Q0, 2.0 * PI * k as f64 / 12.0 + 0.1, &format!("fan_{k}")).0
}

/// A 0.1 m line in 1 s from `q0` along `angle`, and the angle (rad) between the line and the
/// direction from the wrist (end of link 2) to the fold point (the base, where θ2 = π puts it).
fn fan_line(q0: [f64; 3], angle: f64, name: &str) -> (Scenario, f64) {
    let (a1, a2) = (q0[0], q0[0] + q0[1]);
    let a3 = a2 + q0[2];
    let p = [
        a1.cos() + a2.cos() + a3.cos(),
        a1.sin() + a2.sin() + a3.sin(),
    ];
    let wrist = [a1.cos() + a2.cos(), a1.sin() + a2.sin()];
    let to_fold = (-wrist[1]).atan2(-wrist[0]);
    let off_fold = (angle - to_fold).sin().atan2((angle - to_fold).cos()).abs();
    let to = [p[0] + 0.1 * angle.cos(), p[1] + 0.1 * angle.sin()];
    let urdf = workspace_root().join("robots/planar_3r/planar_3r.urdf");
    let text = format!(
        "version = 1\nname = \"{name}\"\n[robot]\nurdf = \"{}\"\ntask = \"planar\"\n\
         [sim]\nengine = \"ideal\"\ndt = 0.001\nduration = 1.5\ninitial_q = [{}, {}, {}]\n\
         [goal]\nkind = \"line\"\nto = [{}, {}, 0.0]\nduration = 1.0\n\
         [controllers.virtual_control]\nkind = \"virtual_control\"\ntask = \"planar\"\n\
         [controllers.dls]\nkind = \"dls\"\ntask = \"planar\"\n",
        urdf.display(),
        q0[0],
        q0[1],
        q0[2],
        to[0],
        to[1]
    );
    let dir = target_dir().join("virtual_control_fan");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    (
        Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}")),
        off_fold,
    )
}

#[test]
fn every_direction_of_the_fan_is_tracked_no_worse_than_dls() {
    let mut crossed = 0;
    for k in 0..12 {
        let s = scenario(k);
        let vc = run_one(&s, "virtual_control", &RunOptions::default()).unwrap();
        let dls = run_one(&s, "dls", &RunOptions::default()).unwrap();
        let (a, b) = (
            vc.summary.rms_position_error,
            dls.summary.rms_position_error,
        );
        println!(
            "direction {k}: virtual control {:.2} mm (path {:.2} mm), DLS {:.2} mm (path {:.2} mm)",
            a * 1e3,
            vc.summary.max_path_deviation * 1e3,
            b * 1e3,
            dls.summary.max_path_deviation * 1e3
        );
        assert_eq!(vc.summary.nan_count, 0);
        assert!(a <= b, "direction {k}: {a} m worse than DLS's {b} m");
        assert!(
            vc.summary.completion_time.is_some(),
            "direction {k}: line not completed ({:.3})",
            vc.summary.path_completion
        );
        let q2 = &vc.trace.q[1];
        if q2.iter().any(|q| *q < PI) && q2.iter().any(|q| *q > PI) {
            crossed += 1;
        }
    }
    assert!(
        crossed >= 1,
        "θ2 passed through π in {crossed} of 12 directions"
    );
}

#[test]
fn other_fans_cross_where_the_line_runs_at_the_fold_point_and_track_no_worse_than_dls() {
    // starts (θ1, π − θ2, θ3) and direction offsets that no default was chosen on
    let fans = [
        ([-1.2, PI - 0.045, 1.4], 0.31),
        ([2.0, PI - 0.07, -0.8], 0.41),
        ([0.9, PI - 0.035, 2.5], 0.13),
    ];
    for (f, (q0, offset)) in fans.iter().enumerate() {
        for k in 0..24 {
            let angle = 2.0 * PI * k as f64 / 24.0 + offset;
            let (s, off_fold) = fan_line(*q0, angle, &format!("fan{f}_{k}"));
            let vc = run_one(&s, "virtual_control", &RunOptions::default()).unwrap();
            let dls = run_one(&s, "dls", &RunOptions::default()).unwrap();
            let (a, b) = (
                vc.summary.rms_position_error,
                dls.summary.rms_position_error,
            );
            let q2 = &vc.trace.q[1];
            let crossed = q2.iter().any(|q| *q < PI) && q2.iter().any(|q| *q > PI);
            println!(
                "fan {f} direction {k} ({:.0}° off the fold point): virtual control {:.2} mm, \
                 DLS {:.2} mm, crossed {crossed}",
                off_fold.to_degrees(),
                a * 1e3,
                b * 1e3
            );
            assert_eq!(vc.summary.nan_count, 0);
            assert!(
                a <= b + TIE,
                "fan {f} direction {k}: {a} m against DLS's {b} m"
            );
            assert!(
                vc.summary.completion_time.is_some(),
                "fan {f} direction {k}: line not completed ({:.3})",
                vc.summary.path_completion
            );
            if off_fold < 25f64.to_radians() {
                assert!(crossed, "fan {f} direction {k}: θ2 did not pass through π");
            }
            if off_fold > 90f64.to_radians() {
                assert!(
                    !crossed,
                    "fan {f} direction {k}: θ2 passed through π needlessly"
                );
            }
        }
    }
}
