//! Pins the singularity-consistent adjoint method (theory §10, §12 case 11): the adjugate
//! numbers of the planar 2R, `J q̇ ∥ commanded direction` to 1e-9 at every step including the
//! singular one, the passage through θ2 = 0 (natural motion with the EE folding back), and the
//! three motion patterns (self-motion, escape/through, boundary motion) where §10 says.

mod common;

use common::plant::Plant;
use common::*;
use nalgebra::{DMatrix, DVector, Rotation3, Vector3};
use singular_analysis::{adjugate_from_svd, analyze, AnalysisParams, SingularityData};
use singular_control::{
    goal::{Circle, MinJerk, Reference, Trajectory},
    solution::Status,
    spec::ControllerSpec,
    task::{TaskMap, TaskSelection},
    velocity::sc_adjoint::{
        solve as sc_adjoint_solve, ScAdjointParams, ScBranch, ScInput, ScOutput, ScState,
    },
};

/// A constant-velocity reference (the SC method follows a direction, not a pose).
struct Direction {
    v: Vector3<f64>,
    w: Vector3<f64>,
}

impl Trajectory for Direction {
    fn sample(&self, t: f64) -> Reference {
        Reference {
            position: self.v * t,
            rotation: Rotation3::new(self.w * t),
            velocity: self.v,
            angular_velocity: self.w,
            acceleration: Vector3::zeros(),
            angular_acceleration: Vector3::zeros(),
        }
    }
    fn end_time(&self) -> f64 {
        f64::INFINITY
    }
}

fn planar_2r_params() -> ScAdjointParams {
    ScAdjointParams {
        task: TaskSelection::PlanarPosition,
        gain: 0.0,
        vicinity: 0.05,
        // the exact law: these pin the direction to round-off near the singular set too
        fade_residue: false,
        ..Default::default()
    }
}

#[test]
fn planar_2r_adjugate_numbers_of_case_11() {
    let model = singular_model::sample::planar_2r();
    let task = TaskSelection::PlanarPosition.task_space();
    let mut kin = singular_kinematics::KinematicsData::new(&model);
    let mut data = SingularityData::new(&model, task);
    let params = AnalysisParams::for_model(&model);
    let mut adj = DMatrix::zeros(2, 2);
    singular_kinematics::update_kinematics(&model, &mut kin, &qv(&[0.0, 0.1]), &qv(&[0.0, 0.0]));
    analyze(&model, &kin, &params, &mut data);
    assert!((data.report.det.unwrap() - 0.0998334).abs() < 1e-7);
    adjugate_from_svd(&data.report.raw, &mut adj);
    let expect = [[0.995004, 0.099833], [-1.995004, -0.099833]];
    for i in 0..2 {
        for j in 0..2 {
            assert!(
                (adj[(i, j)] - expect[i][j]).abs() < 1e-6,
                "adj[{i}{j}] = {}",
                adj[(i, j)]
            );
        }
    }
    let j = &data.task_jacobian;
    let u = DVector::from_vec(vec![0.6, -0.8]);
    assert!((j * &adj * &u - &u * data.report.det.unwrap()).norm() < 1e-14);
    // at the stretched pose: adj J = [[1, 0], [−2, 0]]
    singular_kinematics::update_kinematics(&model, &mut kin, &qv(&[0.0, 0.0]), &qv(&[0.0, 0.0]));
    analyze(&model, &kin, &params, &mut data);
    adjugate_from_svd(&data.report.raw, &mut adj);
    let expect = [[1.0, 0.0], [-2.0, 0.0]];
    for i in 0..2 {
        for j in 0..2 {
            assert!((adj[(i, j)] - expect[i][j]).abs() < 1e-12);
        }
    }
}

/// The SC core at one configuration of the planar 2R for a world command `u`.
fn core_at(theta: [f64; 2], u: [f64; 2], cancel: bool) -> (DVector<f64>, ScOutput, DMatrix<f64>) {
    let model = singular_model::sample::planar_2r();
    let task = TaskSelection::PlanarPosition.task_space();
    let mut kin = singular_kinematics::KinematicsData::new(&model);
    let mut data = SingularityData::new(&model, task);
    let params = AnalysisParams::for_model(&model);
    singular_kinematics::update_kinematics(&model, &mut kin, &qv(&theta), &qv(&[0.0, 0.0]));
    analyze(&model, &kin, &params, &mut data);
    let l = params.length();
    let x = DVector::from_vec(vec![u[0] / l, u[1] / l]);
    let p = ScAdjointParams {
        cancel,
        ..planar_2r_params()
    };
    let d = [l / (p.v_max * l), l / (p.v_max * l)];
    let mut st = ScState::default();
    let mut qd = DVector::zeros(2);
    let out = sc_adjoint_solve(
        &ScInput {
            svd: &data.report.scaled,
            xdot_scaled: &x,
            hat_from_scaled: &d,
            factors: None,
            qd_max: 3.0,
            det_scaled: None,
        },
        &p,
        &mut st,
        &mut qd,
    );
    (qd, out, data.task_jacobian.clone())
}

#[test]
fn three_motion_patterns_at_the_stretched_2r() {
    // self-motion: radial command at θ = (0, 0): q̇ ∝ (1, −2), ẋ = 0
    let (qd, out, j) = core_at([0.0, 0.0], [1.0, 0.0], true);
    assert_eq!(out.branch, ScBranch::Natural);
    assert!((qd[1] / qd[0] + 2.0).abs() < 1e-9, "q̇ = {qd:?}");
    assert!((&j * &qd).norm() < 1e-12);
    assert!(out.speed_ratio < 1e-9);
    // escape/through: tangential command, common zero cancelled: finite q̇, ẋ ∥ (0, 1)
    let (qd, out, j) = core_at([0.0, 0.0], [0.0, 1.0], true);
    assert_eq!(out.branch, ScBranch::Cancelled);
    let xd = &j * &qd;
    assert!(
        qd.norm() > 0.1 && xd[0].abs() < 1e-12 && xd[1] > 0.0,
        "q̇ {qd:?} ẋ {xd:?}"
    );
    // ∇φ·w ≠ 0 (φ = s2): θ2 changes
    assert!(qd[1].abs() > 0.1);
    // without cancellation the same command gives adj(J) u = 0: no motion
    let (qd, _, _) = core_at([0.0, 0.0], [0.0, 1.0], false);
    assert!(qd.norm() < 1e-12);
    // near the boundary the cancelled direction is (1, −1) as §12 case 11 says
    let (qd, out, _) = core_at([0.0, 1e-4], [0.0, 1.0], true);
    assert_eq!(out.branch, ScBranch::Cancelled);
    assert!((qd[1] / qd[0] + 1.0).abs() < 1e-3, "q̇ = {qd:?}");
    // boundary motion: the arm-relative tangent keeps the arm stretched: q̇ ∝ (1, 0)
    let (th, e) = (0.3f64, 1e-6f64);
    let p = Vector3::new(th.cos() + (th + e).cos(), th.sin() + (th + e).sin(), 0.0).normalize();
    let (qd, out, j) = core_at([th, e], [-p.y, p.x], true);
    assert_eq!(out.branch, ScBranch::Cancelled);
    assert!(qd[1].abs() < 1e-5 * qd[0].abs(), "q̇ = {qd:?}");
    let xd = &j * &qd;
    assert!((xd[0] * p.x + xd[1] * p.y).abs() < 1e-9 * xd.norm());
}

/// Runs the SC controller with a constant direction command through the ideal velocity loop and
/// checks `J q̇ ∥ ẋ_r` at every step. Returns (θ2 history, statuses, EE velocity along u).
fn run_direction(
    model: &singular_model::RobotModel,
    p: ScAdjointParams,
    q0: &[f64],
    v: Vector3<f64>,
    w: Vector3<f64>,
    steps: usize,
) -> (Vec<DVector<f64>>, Vec<Status>, Vec<f64>, f64) {
    let spec = ControllerSpec::ScAdjoint(p);
    let ctrl = spec.build(model).unwrap();
    let map = TaskMap::new(ctrl.task());
    let goal = Direction { v, w };
    let mut lp = Plant::with_stops(model, ctrl, goal, false);
    lp.set_state(&qv(q0), &DVector::zeros(lp.q.len()));
    let mut qs = Vec::new();
    let mut st = Vec::new();
    let mut along = Vec::new();
    let mut worst = 0.0f64;
    let mut xr = DVector::zeros(map.dim());
    let twist = nalgebra::Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z);
    map.select(&twist, None, &mut xr);
    let u = xr.normalize();
    for k in 0..steps {
        qs.push(lp.q.clone());
        let s = lp.tick(k as f64 * 1e-3);
        st.push(s);
        let qd = &lp.stack.solution().command;
        let jq = &lp.stack.analysis().task_jacobian * qd;
        let par = u.dot(&jq);
        let perp = (&jq - &u * par).norm();
        worst = worst.max(perp);
        along.push(par);
    }
    (qs, st, along, worst)
}

#[test]
fn planar_2r_radial_command_passes_theta2_zero_and_folds_back() {
    let model = singular_model::sample::planar_2r();
    // radially outward from θ = (0, 0.1): natural motion, self-motion at θ2 = 0, EE returns
    let (qs, st, along, worst) = run_direction(
        &model,
        planar_2r_params(),
        &[0.0, 0.1],
        Vector3::new(0.2, 0.0, 0.0),
        Vector3::zeros(),
        400,
    );
    println!("2R radial: max perpendicular |J q̇ − (u·J q̇) u| = {worst:.2e}");
    assert!(worst < 1e-9, "J q̇ left the commanded direction by {worst}");
    let first_neg = qs
        .iter()
        .position(|q| q[1] < 0.0)
        .expect("θ2 must pass through 0");
    assert!(first_neg > 0);
    assert!(
        st.contains(&Status::SelfMotion),
        "self-motion at the crossing"
    );
    // EE moved outward before, inward after (fold-back), joints never stopped
    assert!(along[first_neg / 2] > 0.0);
    assert!(along[(first_neg + 30).min(along.len() - 1)] < 0.0);
    // the fold-back is the reflect pattern, reported as such
    assert!(st.contains(&Status::Reflect), "reflect after the crossing");
}

#[test]
fn planar_2r_tangential_command_escapes_through_theta2_zero() {
    let model = singular_model::sample::planar_2r();
    let (qs, st, along, worst) = run_direction(
        &model,
        planar_2r_params(),
        &[0.0, 0.04],
        Vector3::new(0.0, 0.2, 0.0),
        Vector3::zeros(),
        300,
    );
    println!("2R tangential: max perpendicular = {worst:.2e}");
    assert!(worst < 1e-9);
    assert!(qs.iter().any(|q| q[1] < 0.0), "θ2 must cross 0");
    assert!(
        st.contains(&Status::EscapeThrough),
        "statuses {:?}",
        st.iter()
            .map(|s| s.name())
            .collect::<std::collections::BTreeSet<_>>()
    );
    // the EE keeps moving forward along u through the crossing (no reversal)
    let crossing = qs.iter().position(|q| q[1] < 0.0).unwrap();
    assert!(
        along[crossing.saturating_sub(1)] > 0.0 && along[(crossing + 5).min(along.len() - 1)] > 0.0
    );
}

#[test]
fn planar_3r_passes_theta2_zero_with_exact_direction() {
    let model = planar_3r();
    let p = ScAdjointParams {
        task: TaskSelection::Planar,
        gain: 0.0,
        vicinity: 0.05,
        ..Default::default()
    };
    // outward radial command from a near-stretched pose
    let q0 = [0.3, 0.08, 0.05];
    let phi: f64 = 0.3 + 0.04; // roughly the arm direction
    let (qs, st, _along, worst) = run_direction(
        &model,
        p,
        &q0,
        Vector3::new(0.2 * phi.cos(), 0.2 * phi.sin(), 0.0),
        Vector3::new(0.0, 0.0, 0.0),
        600,
    );
    println!(
        "3R: max perpendicular = {worst:.2e}, statuses {:?}",
        st.iter()
            .map(|s| s.name())
            .collect::<std::collections::BTreeSet<_>>()
    );
    assert!(worst < 1e-9);
    assert!(
        qs.iter().any(|q| q[1] < 0.0) && qs.iter().any(|q| q[1] > 0.0),
        "θ2 must pass through 0"
    );
    assert!(st.iter().any(|s| matches!(
        s,
        Status::SelfMotion | Status::NearSingular | Status::EscapeThrough
    )));
}

#[test]
fn sc_on_the_ntu_arm_keeps_the_direction_at_the_shoulder_singularity() {
    let model = ntu_ideal();
    // through the shoulder singularity along x0 (u_s ⟂ motion): cancelled through-motion
    let ctrl = ControllerSpec::ScAdjoint(ScAdjointParams {
        gain: 0.0,
        ..Default::default()
    })
    .build(&model)
    .unwrap();
    let v = singular_control::frames::FixedFrame::resolve(&model, Some("base"))
        .unwrap()
        .vector(&Vector3::new(0.05, 0.0, 0.0));
    let goal = Direction {
        v,
        w: Vector3::zeros(),
    };
    let mut lp = Plant::with_stops(&model, ctrl, goal, false);
    lp.set_state(
        &qdeg(&[0.0, -3.0, 0.0, -87.0, 0.0, -0.3]),
        &DVector::zeros(lp.q.len()),
    );
    let mut worst = 0.0f64;
    let mut seen = std::collections::BTreeSet::new();
    let mut crossed = false;
    for k in 0..1500 {
        let s = lp.tick(k as f64 * 1e-3);
        seen.insert(s.name());
        let jq = &lp.stack.kinematics().jacobian * &lp.stack.solution().command;
        let vv = nalgebra::Vector6::new(v.x, v.y, v.z, 0.0, 0.0, 0.0).normalize();
        worst = worst.max((jq - vv * vv.dot(&jq)).norm());
        crossed |= lp.q[1] > 0.0;
    }
    println!("NTU shoulder: max perpendicular {worst:.2e}, statuses {seen:?}");
    assert!(worst < 1e-9);
    assert!(crossed, "q2 must pass through 0");
}

#[test]
fn planar_2r_boundary_motion_along_the_workspace_circle() {
    // the EE commanded along the boundary circle (radius 2) from the stretched pose
    let model = singular_model::sample::planar_2r();
    let p = ScAdjointParams {
        gain: 10.0,
        ..planar_2r_params()
    };
    let ctrl = ControllerSpec::ScAdjoint(p).build(&model).unwrap();
    let goal = Circle::new(
        Vector3::zeros(),
        2.0,
        nalgebra::Unit::new_normalize(Vector3::z()),
        Vector3::x(),
        0.0,
        0.1,
        MinJerk {
            start: 0.0,
            duration: 1.0,
        },
        Rotation3::identity(),
    );
    let mut lp = Plant::with_stops(&model, ctrl, goal, false);
    lp.set_state(&qv(&[0.0, 1e-7]), &DVector::zeros(lp.q.len()));
    let mut boundary = 0;
    let mut max_t2 = 0.0f64;
    for k in 1..900 {
        let s = lp.tick(k as f64 * 1e-3);
        if s == Status::BoundaryMotion {
            boundary += 1;
        }
        max_t2 = max_t2.max(lp.q[1].abs());
    }
    println!(
        "boundary motion ticks {boundary}, max |θ2| {max_t2:.2e}, θ1 = {:.3}",
        lp.q[0]
    );
    assert!(boundary > 500, "boundary motion must be reported");
    assert!(max_t2 < 0.02, "the arm stays (nearly) stretched: {max_t2}");
    assert!(lp.q[0] > 0.3, "the EE moved along the boundary");
}
