//! Pins the type-II paper's comparison, with the literal type-II reconstruction (`variant = "paper"`), on the NTU arm (ideal variant, ideal rigid-body loop, RK4 at
//! 1 kHz, joint stops and limits on) with the stand-in scenarios of theory §6.5:
//! * B (boundary, 5 cm beyond reach and back): RMS osc_type2 < osc_svf < osc_dls; fold-back
//!   reported in the window where the desired trajectory is outside the regular region;
//! * I (y0 line, literal) and I' (x0 line): every method tracks (RMS < 0.1 mm); the collapsed
//!   mode is reported around the crossing; on I' the ranking holds too (on the literal I all
//!   three are within 2 µm and DLS ties type-II, so no ranking is asserted there);
//! * I (arriving on the q1 = q3 = 0 branch, our reconstruction): RMS osc_type2 < osc_svf <
//!   osc_dls, and with null-space motion the error at the exit of the internal region is
//!   smaller than without;
//! * everywhere: no NaN, torques within the model's limits.
//!
//! Gains: K_p = 400 1/s², K_v = 40 1/s (task space, critically damped) for every controller;
//! type-I parameters DLS λ_max = 0.1, ε = 0.05; SVF ν = 10, σ0 = 0.005 (theory §6.5).

mod common;

use common::plant::{Plant, RunLog};
use common::stand_in::{self, Scenario};
use common::*;
use nalgebra::DVector;
use singular_control::{
    solution::Status,
    spec::ControllerSpec,
    torque::osc_type2::{OscType2Params, Type2Variant},
};

fn run(model: &singular_model::RobotModel, spec: &ControllerSpec, sc: &Scenario) -> RunLog {
    let ctrl = spec.build(model).unwrap();
    let log = Plant::new(model, ctrl, sc.goal.clone()).run(&sc.q0, &DVector::zeros(6), sc.duration);
    assert!(
        !log.nonfinite,
        "{} on {}: non-finite state",
        spec.kind(),
        sc.name
    );
    assert_eq!(log.ticks.len(), (sc.duration / 1e-3).round() as usize + 1);
    assert!(
        log.max_limit_ratio() <= 1.0 + 1e-12,
        "{}: torque beyond limits",
        spec.kind()
    );
    log
}

/// The paper's type-II law with default parameters.
fn paper(p: OscType2Params) -> ControllerSpec {
    ControllerSpec::OscType2(OscType2Params {
        variant: Type2Variant::Paper,
        ..p
    })
}

fn type1_and_type2(model: &singular_model::RobotModel, sc: &Scenario) -> [(String, RunLog); 3] {
    let kinds = ["osc_type2", "osc_svf", "osc_dls"];
    kinds.map(|k| {
        let spec = if k == "osc_type2" {
            paper(Default::default())
        } else {
            ControllerSpec::default_for(k).unwrap()
        };
        let log = run(model, &spec, sc);
        println!(
            "{:3} {k:10} RMS {:.6} m  max {:.6} m  modes {:?}",
            sc.name,
            log.rms(),
            log.max_position_error(),
            log.transitions
                .iter()
                .map(|(t, tr)| format!("{t:.3} {}", tr.to.name()))
                .collect::<Vec<_>>()
        );
        (k.to_string(), log)
    })
}

#[test]
fn boundary_scenario_b_ranking_and_fold_back_window() {
    let model = ntu_ideal();
    let sc = stand_in::boundary(&model, 0.05).unwrap();
    let [(_, t2), (_, svf), (_, dls)] = type1_and_type2(&model, &sc);
    assert!(
        t2.rms() < svf.rms() && svf.rms() < dls.rms(),
        "ranking: type2 {} svf {} dls {}",
        t2.rms(),
        svf.rms(),
        dls.rms()
    );
    // fold-back while the desired point is outside the regular region (≈ 0.51 s – 1.09 s);
    // the pure threshold starts it once the elbow is inside the boundary region (measured
    // 0.66 s; the joints are held short of their position limits, and the elbow's upper limit
    // is the straight arm)
    let (a, b) = t2
        .window(Status::BoundaryFoldBack)
        .expect("fold-back must be reported");
    println!("B fold-back window {a:.3} – {b:.3} s");
    assert!(
        (0.55..0.8).contains(&a) && (1.0..1.15).contains(&b),
        "fold-back window {a} – {b}"
    );
    assert!(t2.count(Status::Resuming) > 0);
    // no other mode inside the window, tracking again at the end
    assert!(t2
        .ticks
        .iter()
        .filter(|k| k.t > a && k.t < b)
        .all(|k| k.status == Status::BoundaryFoldBack));
    assert_eq!(t2.ticks.last().unwrap().status.mode(), Status::Tracking);
    // the type-II error is bounded by the unreachable overshoot (5 cm) plus a margin
    assert!(t2.max_position_error() < 0.06);
}

#[test]
fn boundary_scenario_b_enters_the_region_and_folds_back_as_in_fig_8() {
    // the type-II paper's Fig. 5 and 8: (1) approach under the full-rank OSC, (2) inside the
    // boundary region (indicator < ε_b) the fold-back takes over, (3) the arm is pulled back
    // out of the region while the fold-back lasts, and tracks again at the end
    let model = ntu_ideal();
    let sc = stand_in::boundary(&model, 0.05).unwrap();
    let log = run(&model, &paper(Default::default()), &sc);
    let eb = OscType2Params::default().epsilon_boundary;
    let inside = |k: &common::plant::TickLog| k.boundary_indicator < eb;
    let first_in = log
        .ticks
        .iter()
        .position(inside)
        .expect("the arm must enter the boundary region");
    assert!(
        log.ticks[..first_in]
            .iter()
            .all(|k| k.status != Status::BoundaryFoldBack),
        "the fold-back starts inside the region, not before it"
    );
    let (a, b) = log.window(Status::BoundaryFoldBack).unwrap();
    let in_fold: Vec<_> = log.ticks.iter().filter(|k| k.t >= a && k.t <= b).collect();
    let time_inside = in_fold.iter().filter(|k| inside(k)).count() as f64 * 1e-3;
    let last_inside = in_fold.iter().rposition(|k| inside(k)).unwrap_or(0);
    println!(
        "B: enters the region at {:.3} s, fold-back {a:.3} – {b:.3} s, {time_inside:.3} s inside under it, out at {:.3} s",
        log.ticks[first_in].t,
        in_fold[(last_inside + 1).min(in_fold.len() - 1)].t
    );
    assert!(
        time_inside > 0.0,
        "moves within the region under the fold-back"
    );
    assert!(
        last_inside + 1 < in_fold.len() && in_fold[last_inside + 1..].iter().all(|k| !inside(k)),
        "the fold-back brings the arm back out of the region before it ends"
    );
    assert_eq!(log.ticks.last().unwrap().status.mode(), Status::Tracking);
}

#[test]
fn boundary_scenario_with_smaller_overshoots() {
    // honest side results (printed): at 1 cm, since every law holds the elbow short of its
    // stop at the straight arm, SVF tracks better than the paper's fold-back (6.06 mm against
    // 6.62 mm RMS); both stay well below DLS (25.9 mm). When the desired only touches full
    // reach (0 cm) SVF also tracks better (the fold-back keeps the elbow ≥ ~10° bent)
    let model = ntu_ideal();
    let sc = stand_in::boundary(&model, 0.01).unwrap();
    let [(_, t2), (_, svf), (_, dls)] = type1_and_type2(&model, &sc);
    println!("B(1 cm): type2 {:.6} svf {:.6}", t2.rms(), svf.rms());
    assert!(t2.rms() < dls.rms() && svf.rms() < dls.rms());
    let sc = stand_in::boundary(&model, 0.0).unwrap();
    let [(_, t2), (_, svf), (_, dls)] = type1_and_type2(&model, &sc);
    assert!(t2.rms() < dls.rms() && svf.rms() < dls.rms());
    println!("B(0 cm): type2 {:.6} svf {:.6}", t2.rms(), svf.rms());
}

#[test]
fn internal_scenarios_literal_lines_are_tracked_by_every_method() {
    let model = ntu_ideal();
    for sc in [
        stand_in::internal_y(&model).unwrap(),
        stand_in::internal_x(&model).unwrap(),
    ] {
        let [(_, t2), (_, svf), (_, dls)] = type1_and_type2(&model, &sc);
        for l in [&t2, &svf, &dls] {
            assert!(l.rms() < 1e-4, "{}: rms {}", sc.name, l.rms());
        }
        let (a, b) = t2
            .window(Status::InternalCollapsed)
            .expect("collapsed mode must be reported");
        println!("{} collapsed window {a:.3} – {b:.3} s", sc.name);
        assert!(
            a < 0.75 && b > 0.75,
            "the crossing (t = 0.75 s) lies in the collapsed window"
        );
        assert!(t2
            .ticks
            .iter()
            .filter(|k| k.t > a && k.t < b)
            .all(|k| k.status == Status::InternalCollapsed));
    }
}

#[test]
fn internal_scenario_from_the_aligned_branch_ranking_and_null_space_benefit() {
    let model = ntu_ideal();
    let sc = stand_in::internal_aligned(&model).unwrap();
    let [(_, t2), (_, svf), (_, dls)] = type1_and_type2(&model, &sc);
    assert!(
        t2.rms() < svf.rms() && svf.rms() < dls.rms(),
        "ranking: type2 {} svf {} dls {}",
        t2.rms(),
        svf.rms(),
        dls.rms()
    );
    let (a, b) = t2.window(Status::InternalCollapsed).unwrap();
    println!(
        "I(aligned) collapsed window {a:.3} – {b:.3} s; potential at 0.8 s {:.4}",
        t2.ticks[800].diagnostics.potential
    );
    assert!(a < 0.75 && b > 0.8 && b < 1.5);
    // without the null-space potential the singular direction is never turned away
    let spec = paper(OscType2Params {
        null_space_motion: false,
        ..Default::default()
    });
    let off = run(&model, &spec, &sc);
    let exit = t2
        .ticks
        .iter()
        .position(|k| k.t > a && k.status != Status::InternalCollapsed)
        .unwrap();
    let e_on = t2.ticks[exit].position_error;
    let e_off = off.ticks[exit].position_error;
    println!("error at the exit of the internal region (t = {:.3} s): with null motion {e_on:.5} m, without {e_off:.5} m; RMS {:.5} vs {:.5}", t2.ticks[exit].t, t2.rms(), off.rms());
    assert!(e_on < e_off && t2.rms() < off.rms());
    // optional blending runs and stays in the same error class
    let spec = paper(OscType2Params {
        blend: true,
        ..Default::default()
    });
    let blended = run(&model, &spec, &sc);
    println!("with blending: RMS {:.5}", blended.rms());
    assert!(blended.rms() < 2.0 * t2.rms());
}
