//! Pins the operational-space identities of theory §12 case 8 through the OSC core: the
//! reference dynamics values, `J J̄ = I`, `J M⁻¹ Nᵀ = 0`, and the collapsed projector at the
//! shoulder singularity (rank 1, null motion on joints 1 and 3); plus gravity compensation in
//! joint space under a collapsed task (no sag while holding at the singular pose).

mod common;

use common::plant::Plant;
use common::*;
use nalgebra::{DMatrix, DVector, Vector6};
use singular_analysis::{analyze, AnalysisParams, SingularityData, TaskSpace};
use singular_control::{
    goal::{Goal, GoalSpec, HoldSpec, Line, MinJerk, OrientationProfile},
    solution::Status,
    spec::ControllerSpec,
    stack::world_from_tip_at,
    torque::osc::{solve as osc_solve, LambdaInverse, OscWorkspace},
};
use singular_kinematics::{
    cholesky_factor, coriolis_and_gravity, mass_matrix, update_kinematics, DynamicsData,
    KinematicsData,
};

struct State {
    kin: KinematicsData,
    dy: DynamicsData,
    data: SingularityData,
}

fn state(q: &DVector<f64>) -> State {
    let model = ntu_ideal();
    let mut kin = KinematicsData::new(&model);
    update_kinematics(&model, &mut kin, q, &DVector::zeros(6));
    let mut dy = DynamicsData::new(&model);
    mass_matrix(&model, &kin, &mut dy);
    coriolis_and_gravity(&model, &kin, &mut dy, &DVector::zeros(6));
    cholesky_factor(&mut dy).unwrap();
    let mut data = SingularityData::new(&model, TaskSpace::full());
    analyze(&model, &kin, &AnalysisParams::for_model(&model), &mut data);
    State { kin, dy, data }
}

/// `J̄ = M⁻¹ Jᵀ Λ` (n × rows) of the last `osc_solve`, from the workspace's outputs.
fn dynamically_consistent_inverse(ws: &OscWorkspace, out: &mut DMatrix<f64>) {
    let (n, k) = (ws.minv_jt.nrows(), ws.rows);
    assert!(out.nrows() == n && out.ncols() >= k);
    for r in 0..n {
        for c in 0..k {
            out[(r, c)] = (0..k).map(|p| ws.minv_jt[(r, p)] * ws.lambda[(p, c)]).sum();
        }
    }
}

/// The textbook operational terms of the last `osc_solve`: `μ = J̄ᵀ b − Λ J̇q̇` and
/// `p = J̄ᵀ g` (leading `rows` entries), with `J̄ᵀ x = Λ (M⁻¹Jᵀ)ᵀ x`.
fn operational_terms(
    ws: &OscWorkspace,
    b: &DVector<f64>,
    g: &DVector<f64>,
    jdqd: &Vector6<f64>,
) -> (Vector6<f64>, Vector6<f64>) {
    let (n, k) = (ws.minv_jt.nrows(), ws.rows);
    assert!(b.len() == n && g.len() == n);
    let (mut jb, mut jg) = (Vector6::<f64>::zeros(), Vector6::<f64>::zeros());
    for r in 0..k {
        for c in 0..n {
            jb[r] += ws.minv_jt[(c, r)] * b[c];
            jg[r] += ws.minv_jt[(c, r)] * g[c];
        }
        jb[r] -= jdqd[r];
    }
    let (mut mu, mut p) = (Vector6::<f64>::zeros(), Vector6::<f64>::zeros());
    for r in 0..k {
        for c in 0..k {
            mu[r] += ws.lambda[(r, c)] * jb[c];
            p[r] += ws.lambda[(r, c)] * jg[c];
        }
    }
    (mu, p)
}

fn minv(dy: &DynamicsData) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(6, 6);
    for c in 0..6 {
        let mut e = DVector::zeros(6);
        e[c] = 1.0;
        singular_kinematics::cholesky_solve_in_place(&dy.chol, &mut e);
        out.set_column(c, &e);
    }
    out
}

#[test]
fn reference_values_and_dynamically_consistent_inverse_at_the_generic_pose() {
    let s = state(&qv(&[0.3, 0.7, -0.4, -1.2, 0.5, 0.2]));
    let g = [-4.39181, -2.72590, 2.31786, -0.29774, -0.03090, -0.10052];
    let dm = [0.08300, 0.35595, 0.05142, 0.05801, 0.00095, 0.00150];
    for i in 0..6 {
        assert!(
            (s.dy.gravity[i] - g[i]).abs() < 1e-5,
            "g[{i}] = {}",
            s.dy.gravity[i]
        );
        assert!(
            (s.dy.mass_matrix[(i, i)] - dm[i]).abs() < 1e-5,
            "M[{i}{i}] = {}",
            s.dy.mass_matrix[(i, i)]
        );
    }
    let j = DMatrix::from_iterator(6, 6, s.kin.jacobian.iter().copied());
    let mut ws = OscWorkspace::new(6);
    let mut tau = DVector::zeros(6);
    let bias = &s.dy.coriolis + &s.dy.gravity;
    osc_solve(
        &j,
        6,
        &s.dy.chol,
        &bias,
        &Vector6::zeros(),
        LambdaInverse::Pseudo { rel_tol: 1e-12 },
        None,
        &mut ws,
        &mut tau,
    );
    // Λ11 (frame 0 x = world x)
    assert!(
        (ws.lambda[(0, 0)] - 1.62346).abs() < 1e-4,
        "Λ11 = {}",
        ws.lambda[(0, 0)]
    );
    let mut jbar = DMatrix::zeros(6, 6);
    dynamically_consistent_inverse(&ws, &mut jbar);
    assert!((&j * &jbar - DMatrix::identity(6, 6)).amax() < 1e-10);
    let nt = DMatrix::identity(6, 6) - j.transpose() * jbar.transpose();
    assert!((&j * minv(&s.dy) * &nt).amax() < 1e-10);
    // τ at zero task acceleration is b + g (J invertible: Nᵀ = 0)
    assert!((tau - bias).amax() < 1e-12);
}

#[test]
fn collapsed_projector_at_the_shoulder_singularity_moves_joints_1_and_3() {
    let s = state(&qdeg(&[
        0.2f64.to_degrees(),
        0.0,
        0.1f64.to_degrees(),
        -90.0,
        0.3f64.to_degrees(),
        0.1f64.to_degrees(),
    ]));
    let rep = &s.data.report;
    assert!(rep.sigma_min_scaled < 1e-9 && rep.rank == 5);
    // J_c = U_cᵀ J̃ with the five non-singular columns
    let jt = &s.data.scaled_jacobian;
    let uc = rep.scaled.u.columns(0, 5).into_owned();
    let mut jc = DMatrix::zeros(6, 6);
    jc.rows_mut(0, 5).copy_from(&(uc.transpose() * jt));
    let mut ws = OscWorkspace::new(6);
    let mut tau = DVector::zeros(6);
    let bias = DVector::zeros(6);
    osc_solve(
        &jc,
        5,
        &s.dy.chol,
        &bias,
        &Vector6::zeros(),
        LambdaInverse::Cholesky,
        None,
        &mut ws,
        &mut tau,
    );
    let mut jbar = DMatrix::zeros(6, 6);
    dynamically_consistent_inverse(&ws, &mut jbar);
    let jc5 = jc.rows(0, 5).into_owned();
    let jbar5 = jbar.columns(0, 5).into_owned();
    assert!((&jc5 * &jbar5 - DMatrix::identity(5, 5)).amax() < 1e-9);
    let nt = DMatrix::identity(6, 6) - jc5.transpose() * jbar5.transpose();
    let sv = nt.clone().svd(false, false).singular_values;
    let rank = sv.iter().filter(|x| **x > 1e-8).count();
    assert_eq!(rank, 1, "rank(Nᵀ) = {rank}, σ = {sv:?}");
    let mut e1 = DVector::zeros(6);
    e1[0] = 1.0;
    let acc = minv(&s.dy) * &nt * e1;
    println!("M⁻¹ Nᵀ e1 = {:?}", acc.as_slice());
    assert!((acc[0] + acc[2]).abs() < 1e-6 * acc[0].abs() && acc[0].abs() > 1.0);
    for i in [1, 3, 4, 5] {
        assert!(acc[i].abs() < 1e-6 * acc[0].abs());
    }
    // the OSC null torque through the core: τ_0 = e1 projected is pure null motion
    let mut tau0 = DVector::zeros(6);
    tau0[0] = 1.0;
    let info = osc_solve(
        &jc,
        5,
        &s.dy.chol,
        &bias,
        &Vector6::zeros(),
        LambdaInverse::Cholesky,
        Some(&tau0),
        &mut ws,
        &mut tau,
    );
    assert!(info.null_torque_norm > 0.0);
    let qdd = minv(&s.dy) * &tau;
    assert!(
        (&jc5 * &qdd).amax() < 1e-9,
        "the null torque produces no collapsed-task acceleration"
    );
}

#[test]
fn collapsed_task_holds_the_singular_pose_without_sagging() {
    let model = ntu_ideal();
    let q0 = qdeg(&[
        0.2f64.to_degrees(),
        0.0,
        0.1f64.to_degrees(),
        -90.0,
        0.3f64.to_degrees(),
        0.1f64.to_degrees(),
    ]);
    let ctrl = ControllerSpec::OscType2(Default::default())
        .build(&model)
        .unwrap();
    let start = world_from_tip_at(&model, &q0);
    let goal = GoalSpec::Hold(HoldSpec {
        position: None,
        orientation: None,
        frame: None,
    })
    .build(&model, &start)
    .unwrap();
    let log = Plant::new(&model, ctrl, goal).run(&q0, &DVector::zeros(6), 1.0);
    assert!(log
        .ticks
        .iter()
        .all(|k| k.status == Status::InternalCollapsed));
    println!(
        "hold at the shoulder singularity: max error {:.2e} m",
        log.max_position_error()
    );
    assert!(log.max_position_error() < 1e-6);
}

#[test]
fn osc_tracks_a_regular_line() {
    let model = ntu_ideal();
    let q0 = qdeg(&[10.0, 60.0, -20.0, -70.0, 20.0, 10.0]);
    for kind in ["osc", "osc_dls", "osc_svf", "osc_type2"] {
        let ctrl = ControllerSpec::default_for(kind)
            .unwrap()
            .build(&model)
            .unwrap();
        let start = world_from_tip_at(&model, &q0);
        let to = start.translation.vector + nalgebra::Vector3::new(0.05, -0.04, 0.03);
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
        println!("{kind}: rms {:.2e}", log.rms());
        assert!(
            log.rms() < 1e-4 && !log.nonfinite,
            "{kind}: rms {}",
            log.rms()
        );
        assert!(log.ticks.iter().all(|k| k.status == Status::Tracking));
    }
}

#[test]
fn textbook_form_with_mu_and_p_equals_the_joint_space_form() {
    // τ = Jᵀ(Λ F* + μ + p) (μ = J̄ᵀb − ΛJ̇q̇, p = J̄ᵀg) equals Jᵀ Λ (F* − J̇q̇) + b + g
    let model = ntu_ideal();
    let q = qv(&[0.3, 0.7, -0.4, -1.2, 0.5, 0.2]);
    let qd = qv(&[0.4, -0.3, 0.2, 0.5, -0.6, 0.1]);
    let mut kin = KinematicsData::new(&model);
    update_kinematics(&model, &mut kin, &q, &qd);
    let mut dy = DynamicsData::new(&model);
    mass_matrix(&model, &kin, &mut dy);
    coriolis_and_gravity(&model, &kin, &mut dy, &qd);
    cholesky_factor(&mut dy).unwrap();
    let j = DMatrix::from_iterator(6, 6, kin.jacobian.iter().copied());
    let fstar = Vector6::new(0.3, -1.0, 2.0, 0.5, 0.1, -0.4);
    let a = fstar - kin.bias_acceleration;
    let bias = &dy.coriolis + &dy.gravity;
    let mut ws = OscWorkspace::new(6);
    let mut tau = DVector::zeros(6);
    osc_solve(
        &j,
        6,
        &dy.chol,
        &bias,
        &a,
        LambdaInverse::Cholesky,
        None,
        &mut ws,
        &mut tau,
    );
    let (mu, p) = operational_terms(&ws, &dy.coriolis, &dy.gravity, &kin.bias_acceleration);
    let f = ws.lambda * fstar + mu + p;
    let tau_textbook = j.transpose() * DVector::from_column_slice(f.as_slice());
    assert!((tau_textbook - tau).amax() < 1e-9);
}
