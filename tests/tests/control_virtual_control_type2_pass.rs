//! Pins virtual control's pass through the planar 3R's Type-2 singularity θ2 = 0
//! (Mamunuzzaman and Mareczek 2023, local accessibility): on random circles that touch the
//! workspace boundary of links 1–2 from inside (the wrist reaches full stretch once, at speeds
//! the joints can follow), θ2 passes through 0, `escape_through` is reported, the path is
//! completed, and the RMS error is below damped least squares' and below the same law with the
//! pass switched off (`type2_pass = false`), which turns the arm back on its branch.

use singular_control::solution::Status;
use singular_runner::{run_one, RunOptions, Scenario};
use singular_tests::{target_dir, workspace_root, SplitMix as Draws};

/// Case `k`: the wrist (end of link 2, unit links) runs along a circle of radius ρ inside the
/// disk of radius 2, touching its edge at angle α, from −β to +β about the touch point, with
/// the tip's yaw fixed; the arm starts on the elbow branch `elbow` at the circle's start.
fn scenario(k: usize, draws: &mut Draws) -> Scenario {
    use std::f64::consts::PI;
    let alpha = draws.range(-PI, PI);
    let rho = draws.range(0.3, 1.2);
    let beta = draws.range(0.5, 1.0);
    let yaw = alpha + draws.range(-1.5, 1.5);
    let duration = draws.range(1.2, 2.5);
    let elbow = if draws.unit() < 0.5 { 1.0 } else { -1.0 };
    let turn = if draws.unit() < 0.5 { 1.0 } else { -1.0 };
    let (e1, e2) = ([alpha.cos(), alpha.sin()], [-alpha.sin(), alpha.cos()]);
    let centre = [(2.0 - rho) * e1[0], (2.0 - rho) * e1[1]];
    // the circle's start (angle −β, its sense given by the normal ±z)
    let th = -beta * turn;
    let w = [
        centre[0] + rho * (th.cos() * e1[0] + th.sin() * e2[0]),
        centre[1] + rho * (th.cos() * e1[1] + th.sin() * e2[1]),
    ];
    let q2 = elbow * ((w[0] * w[0] + w[1] * w[1] - 2.0) / 2.0).acos();
    let q1 = w[1].atan2(w[0]) - q2.sin().atan2(1.0 + q2.cos());
    let q3 = yaw - q1 - q2;
    let tip_centre = [centre[0] + yaw.cos(), centre[1] + yaw.sin()];
    let urdf = workspace_root().join("robots/planar_3r/planar_3r.urdf");
    let laws = ["virtual_control", "dls"]
        .iter()
        .map(|kind| format!("[controllers.{kind}]\nkind = \"{kind}\"\ntask = \"planar\"\n"))
        .collect::<String>();
    let text = format!(
        "version = 1\nname = \"type2_pass_{k}\"\n[robot]\nurdf = \"{}\"\ntask = \"planar\"\n\
         [sim]\nengine = \"ideal\"\ndt = 0.001\nduration = {}\ninitial_q = [{q1}, {q2}, {q3}]\n\
         [goal]\nkind = \"circle\"\ncenter = [{}, {}, 0.0]\nradius = {rho}\n\
         normal = [0.0, 0.0, {turn}]\nreference_direction = [{}, {}, 0.0]\n\
         start_angle = {}\nrevolutions = {}\nduration = {duration}\n{laws}\
         [controllers.hold]\nkind = \"virtual_control\"\ntask = \"planar\"\ntype2_pass = false\n",
        urdf.display(),
        duration + 0.5,
        tip_centre[0],
        tip_centre[1],
        e1[0],
        e1[1],
        -beta,
        beta / PI,
    );
    let dir = target_dir().join("virtual_control_type2_pass");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("type2_pass_{k}.toml"));
    std::fs::write(&path, text).unwrap();
    Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn virtual_control_passes_type2_touches_and_tracks_better_than_dls_and_the_hold() {
    let mut draws = Draws(20_231_005);
    for k in 0..10 {
        let s = scenario(k, &mut draws);
        let opts = RunOptions::default();
        let vc = run_one(&s, "virtual_control", &opts).unwrap();
        let dls = run_one(&s, "dls", &opts).unwrap();
        let hold = run_one(&s, "hold", &opts).unwrap();
        let (a, b, h) = (
            vc.summary.rms_position_error,
            dls.summary.rms_position_error,
            hold.summary.rms_position_error,
        );
        println!(
            "case {k}: virtual control {:.3} mm, DLS {:.3} mm, without the pass {:.3} mm",
            a * 1e3,
            b * 1e3,
            h * 1e3
        );
        assert_eq!(vc.summary.nan_count, 0, "case {k}");
        let q2 = &vc.trace.q[1];
        let (q2_start, q2_end) = (q2[0], q2[q2.len() - 1]);
        assert!(
            q2_start * q2_end < 0.0,
            "case {k}: θ2 did not pass through 0 ({q2_start} -> {q2_end})"
        );
        assert!(
            vc.trace
                .status
                .iter()
                .any(|c| *c == Status::EscapeThrough.code()),
            "case {k}: escape_through never reported"
        );
        assert!(
            vc.summary.completion_time.is_some(),
            "case {k}: path not completed ({:.3})",
            vc.summary.path_completion
        );
        assert!(a < b, "case {k}: {a} m, not below DLS's {b} m");
        assert!(a < h, "case {k}: {a} m, not below the hold's {h} m");
    }
}
