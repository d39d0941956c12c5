//! Pins virtual control's local controllability at the planar 3R's Type-1 singularity
//! (Mamunuzzaman and Mareczek 2023): from next to θ2 = π, 0.1 m lines in a fan of 12 directions
//! of the plane are each tracked no worse than by damped least squares (RMS position error),
//! every line is completed, and θ2 passes through π in some of them.

use std::f64::consts::PI;

use singular_runner::{run_one, RunOptions, Scenario};
use singular_tests::{target_dir, workspace_root};

/// The showcase's start (θ = (0.3, π − 0.05, 0.5), unit links).
const Q0: [f64; 3] = [0.3, PI - 0.05, 0.5];

fn scenario(k: usize) -> Scenario {
    let (a1, a2) = (Q0[0], Q0[0] + Q0[1]);
    let a3 = a2 + Q0[2];
    let p = [
        a1.cos() + a2.cos() + a3.cos(),
        a1.sin() + a2.sin() + a3.sin(),
    ];
    // the directions are offset from the showcase's, which the defaults were chosen on
    let angle = 2.0 * PI * k as f64 / 12.0 + 0.1;
    let to = [p[0] + 0.1 * angle.cos(), p[1] + 0.1 * angle.sin()];
    let urdf = workspace_root().join("robots/planar_3r/planar_3r.urdf");
    let text = format!(
        "version = 1\nname = \"fan_{k}\"\n[robot]\nurdf = \"{}\"\ntask = \"planar\"\n\
         [sim]\nengine = \"ideal\"\ndt = 0.001\nduration = 1.5\ninitial_q = [{}, {}, {}]\n\
         [goal]\nkind = \"line\"\nto = [{}, {}, 0.0]\nduration = 1.0\n\
         [controllers.virtual_control]\nkind = \"virtual_control\"\ntask = \"planar\"\n\
         [controllers.dls]\nkind = \"dls\"\ntask = \"planar\"\n",
        urdf.display(),
        Q0[0],
        Q0[1],
        Q0[2],
        to[0],
        to[1]
    );
    let dir = target_dir().join("virtual_control_fan");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("fan_{k}.toml"));
    std::fs::write(&path, text).unwrap();
    Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"))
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
