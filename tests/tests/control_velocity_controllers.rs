//! Pins the velocity-level controllers in the closed loop `q += q̇ dt`: every kind tracks a
//! regular line on the NTU arm; approaching the boundary (scenario B) the DLS and SVF commands
//! stay bounded before the limit scaling and never exceed the joint velocity limits after it;
//! Mamunuzzaman and Mareczek's (2023) virtual control produces null (internal) motion at the planar 3R's Type-1
//! singularity θ2 = π and lowers the alignment potential, and escapes at the Type-2 θ2 = 0.

mod common;

use common::plant::Plant;
use common::stand_in;
use common::*;
use nalgebra::{DVector, Rotation3, Vector3};
use singular_control::{
    goal::{Goal, Hold, Line, MinJerk, OrientationProfile, Reference},
    solution::Status,
    spec::ControllerSpec,
    stack::world_from_tip_at,
    task::TaskSelection,
    velocity::dls_selective::DlsSelectiveParams,
    velocity::virtual_control::VirtualControlParams,
};

const VELOCITY_KINDS: [&str; 8] = [
    "pinv",
    "dls",
    "dls_variable",
    "sr_inverse",
    "dls_selective",
    "svf",
    "sc_adjoint",
    "virtual_control",
];

#[test]
fn every_velocity_kind_tracks_a_regular_line() {
    let model = ntu_ideal();
    let q0 = qdeg(&[10.0, 60.0, -20.0, -70.0, 20.0, 10.0]);
    for kind in VELOCITY_KINDS {
        let ctrl = ControllerSpec::default_for(kind)
            .unwrap()
            .build(&model)
            .unwrap();
        let start = world_from_tip_at(&model, &q0);
        let to = start.translation.vector + Vector3::new(0.05, -0.04, 0.03);
        let goal = Goal::Line(Line {
            from: start.translation.vector,
            to,
            timing: MinJerk {
                start: 0.0,
                duration: 1.0,
            },
            orientation: OrientationProfile::Fixed(start.rotation.to_rotation_matrix()),
        });
        let log = Plant::new(&model, ctrl, goal).run(&q0, &DVector::zeros(6), 1.2);
        println!("{kind:16} rms {:.2e}", log.rms());
        assert!(
            !log.nonfinite && log.rms() < 2e-3,
            "{kind}: rms {}",
            log.rms()
        );
        assert!(
            log.ticks
                .iter()
                .all(|k| k.status.mode() == Status::Tracking),
            "{kind}"
        );
    }
}

#[test]
fn damped_and_filtered_commands_stay_bounded_at_the_boundary() {
    let model = ntu_ideal();
    let sc = stand_in::boundary(&model, 0.05).unwrap();
    for kind in VELOCITY_KINDS {
        let ctrl = ControllerSpec::default_for(kind)
            .unwrap()
            .build(&model)
            .unwrap();
        let log =
            Plant::new(&model, ctrl, sc.goal.clone()).run(&sc.q0, &DVector::zeros(6), sc.duration);
        assert!(!log.nonfinite, "{kind}");
        // after the limits: never above the joint velocity limits (3 rad/s)
        assert!(
            log.max_limit_ratio() <= 1.0 + 1e-12,
            "{kind}: {}",
            log.max_limit_ratio()
        );
        // before the limits: ‖q̇_core‖ = ‖q̇‖ / saturation scale
        let raw = log
            .ticks
            .iter()
            .map(|k| k.limit_ratio / k.diagnostics.saturation_scale)
            .fold(0.0, f64::max);
        let min_sigma = log
            .ticks
            .iter()
            .map(|k| k.sigma_min_scaled)
            .fold(f64::INFINITY, f64::min);
        println!(
            "{kind:16} rms {:.4} max|q̇_i|/limit before scaling {raw:10.2}  min σ̃ {min_sigma:.1e}",
            log.rms()
        );
        // the guarantees: ‖q̇‖ ≤ ‖ẋ̃‖/(2λ) (DLS), ≤ ‖ẋ̃‖/σ0 (SVF), with
        // ‖ẋ̃‖ ≤ (‖ẋ_d‖ + K‖e‖)/L (+ the orientation part, small here)
        let e_max = log.max_position_error()
            + log
                .ticks
                .iter()
                .map(|k| k.orientation_error)
                .fold(0.0, f64::max);
        let xs = (0.47 + 20.0 * e_max) / 0.55 + 1e-9;
        let bound = match kind {
            "dls" => xs / (2.0 * 0.05),
            "svf" => xs / 0.005,
            "dls_variable" | "sr_inverse" => xs / 0.05 * 1.5,
            _ => f64::INFINITY,
        } / 3.0;
        assert!(raw <= bound, "{kind}: core q̇ {raw} above its bound {bound}");
    }
    // damping only the smallest mode is not enough at the ideal arm's double-root boundary
    // (s4², rank 4): damping every small mode is
    let spec = ControllerSpec::DlsSelective(DlsSelectiveParams {
        all_small_modes: true,
        ..Default::default()
    });
    let ctrl = spec.build(&model).unwrap();
    let log =
        Plant::new(&model, ctrl, sc.goal.clone()).run(&sc.q0, &DVector::zeros(6), sc.duration);
    let raw = log
        .ticks
        .iter()
        .map(|k| k.limit_ratio / k.diagnostics.saturation_scale)
        .fold(0.0, f64::max);
    println!(
        "dls_selective (all small modes) rms {:.4} max before scaling {raw:.2}",
        log.rms()
    );
    assert!(raw < 60.0 && !log.nonfinite);
}

/// The scaled singular direction of the planar 3R at θ, as a raw task velocity (x, y, α) of
/// norm 0.1.
fn singular_command(theta: [f64; 3]) -> Vector3<f64> {
    let model = planar_3r();
    let task = TaskSelection::Planar.task_space();
    let mut kin = singular_kinematics::KinematicsData::new(&model);
    singular_kinematics::update_kinematics(&model, &mut kin, &qv(&theta), &DVector::zeros(3));
    let params = singular_analysis::AnalysisParams::for_model(&model);
    let mut data = singular_analysis::SingularityData::new(&model, task);
    singular_analysis::analyze(&model, &kin, &params, &mut data);
    let u = data.report.scaled.u.column(2);
    let l = params.length();
    Vector3::new(u[0] * l, u[1] * l, u[2]).normalize() * 0.1
}

fn planar_3r_at(
    theta: [f64; 3],
    v: Vector3<f64>,
    steps: usize,
) -> (Vec<f64>, Vec<f64>, Vec<Status>, Vec<DVector<f64>>) {
    let model = planar_3r();
    let spec = ControllerSpec::VirtualControl(VirtualControlParams {
        task: TaskSelection::Planar,
        gain: 0.0,
        epsilon: 0.05,
        null_gain: 2.0,
        ..Default::default()
    });
    let ctrl = spec.build(&model).unwrap();
    // planar task rows (v_x, v_y, ω_z): the third component of v is the angular rate
    let goal = Goal::Hold(Hold {
        reference: Reference {
            velocity: Vector3::new(v.x, v.y, 0.0),
            angular_velocity: Vector3::new(0.0, 0.0, v.z),
            ..Reference::at_rest(Vector3::zeros(), Rotation3::identity())
        },
    });
    let mut lp = Plant::with_stops(&model, ctrl, goal, false);
    lp.set_state(&qv(&theta), &DVector::zeros(lp.q.len()));
    let (mut pot, mut sig, mut st, mut qs) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for k in 0..steps {
        qs.push(lp.q.clone());
        st.push(lp.tick(k as f64 * 1e-3));
        pot.push(lp.stack.solution().diagnostics.potential);
        sig.push(lp.stack.analysis().report.sigma_min_scaled);
    }
    (pot, sig, st, qs)
}

#[test]
fn virtual_control_internal_motion_at_type1_and_escape_at_type2() {
    // Type-1, θ2 = π: a command along the singular direction n = (−c1, −s1, ·) is realised by
    // null motion: joints 1 and 3 counter-rotate, σ stays ≈ 0, the potential falls
    let t1 = 0.3f64;
    let th = [t1, std::f64::consts::PI, 0.5];
    let (pot, sig, st, qs) = planar_3r_at(th, singular_command(th), 600);
    assert_eq!(st[0], Status::SelfMotion);
    let dq = &qs[1] - &qs[0];
    println!(
        "θ2 = π: first null step {:?}, V {:.4} → {:.4}, σ̃_min ≤ {:.2e}",
        dq.as_slice(),
        pot[0],
        pot[pot.len() - 1],
        sig.iter().take(100).fold(0.0f64, |a, b| a.max(*b))
    );
    assert!(
        (dq[0] + dq[2]).abs() < 1e-6 * dq[0].abs() && dq[1].abs() < 1e-6 * dq[0].abs(),
        "null vector (1, 0, −1)"
    );
    assert!(
        pot[pot.len() - 1] < 0.75 * pot[0] && pot.windows(2).all(|w| w[1] <= w[0] + 1e-9),
        "the null motion turns the singular direction away"
    );
    // Type-2, θ2 = 0: the null motion (1, −2, 1) leaves the singular set; there is no
    // self-motion, and the free component is driven only toward the side the fold opens to
    let th = [t1, 0.0, 0.5];
    let mut escaped = 0;
    for sign in [1.0, -1.0] {
        let (_, sig, st, qs) = planar_3r_at(th, singular_command(th) * sign, 200);
        let dq = &qs[1] - &qs[0];
        println!(
            "θ2 = 0, command × {sign}: first step {:?}, σ̃_min {:.2e} → {:.2e}",
            dq.as_slice(),
            sig[0],
            sig[sig.len() - 1]
        );
        assert!(
            st.iter().all(|s| *s != Status::SelfMotion),
            "no self-motion at Type-2"
        );
        assert_eq!(st[0], Status::NearSingular);
        if dq.norm() > 1e-12 {
            assert!(
                (dq[1] / dq[0] + 2.0).abs() < 1e-6 && (dq[2] / dq[0] - 1.0).abs() < 1e-6,
                "null vector (1, −2, 1)"
            );
            assert!(
                sig[sig.len() - 1] > 10.0 * sig[0].max(1e-6),
                "Type-2: null motion escapes"
            );
            escaped += 1;
        } else {
            assert!(sig[sig.len() - 1] < 1e-6, "held at the border");
        }
    }
    assert_eq!(escaped, 1, "escape on exactly one side of the fold");
}
