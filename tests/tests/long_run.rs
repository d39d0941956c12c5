//! Long-run stability in contact, on every engine feature: an arm on rapier at 1 kHz, gravity
//! on, presses its hand into a table under `osc_type2` and holds it there. Three arms:
//! - the NTU arm (offset variant, primitive collision shapes): the start of
//!   `scenarios/contact_wipe_table.toml` (press the tool point 3 mm below the table top in
//!   0.3 s, then hold). At that orientation the lower edge of the hand's plate (link6) sits
//!   ~14 mm below the tool point, so the plate edge touches first: the tool holds ~20 mm above
//!   its goal and the controller presses with a steady ~5 N (two contact points);
//! - the UR5 of example-robot-data with its collision meshes, once as convex hulls and once as
//!   triangle meshes: the start of `scenarios/published/ur5_press_table.toml` (the tool flange,
//!   the wrist_3 mesh, pressed 3 mm into the table and held);
//! - the Panda of example-robot-data (7 DoF, redundant; its hand welded off the chain with
//!   the fingers locked, all collision meshes): the hand's lowest point pressed 3 mm into a
//!   table and held.
//!
//! Checked every step after a 1 s settle: no NaN in q, q̇ or τ; |q̇| within the URDF velocity
//! limits; kinetic energy ½ q̇ᵀ M(q) q̇ < 1 mJ (no energy blow-up); the hand touches the table
//! in every step with a summed normal force in [0.5, 20] N (NTU) or (0, 200] N (published
//! arms) and no other link touches anything; the tool does not creep (< 1 mm from where it
//! settled). The published arms print a loud `SKIPPED` line when pip cannot install
//! example-robot-data (a failure under `SINGULAR_REQUIRE_PY=1`).
//!
//! CI runs 60 s simulated of the NTU arm and 5 s of each published arm. The full 10 minutes
//! of each at 1 kHz (figures in bench/RESULTS.md, "Robustness"):
//!
//! ```sh
//! SINGULAR_LONG_RUN=1 cargo test --release -p singular-tests --test long_run -- --nocapture --test-threads 1
//! ```
//!
//! (`SINGULAR_LONG_RUN_S=<seconds>` picks any other length.) A tick is the library's
//! `singular_control::stack::ControlStack::tick`, as in `singular_runner::run_one`: read_state → tick (kinematics,
//! analysis, controller step) → apply → step.

use std::time::Instant;

use nalgebra::DVector;
use singular_control::goal::Trajectory;
use singular_kinematics::{mass_matrix, DynamicsData};
use singular_runner::{build_stack, prepare, MeshCollisionSpec, Scenario, ShapeSpec};
use singular_sim::{ContactBody, Environment, RapierEnv, RapierOptions};
use singular_tests::{example_robot_data_share, python_with, workspace_root};

const SCENARIO: &str = r#"
version = 1
name = "long_run_press"
description = "press the hand 3 mm into a table and hold (long-run stability)"
[robot]
urdf = "../robots/ntu_arm/ntu_arm.urdf"
[sim]
engine = "rapier"
dt = 0.001
duration = 600.0
initial_q_deg = [90.0, 90.0, 90.0, -57.2958, 0.0, 28.6479]
start_on_goal = true
[goal]
kind = "waypoints"
from_start = false
points = [[0.241, 0.0, -0.531], [0.241, 0.0, -0.534]]
durations = [0.3]
[[obstacles]]
name = "table"
shape = { kind = "box", half_extents = [0.2, 0.3, 0.02] }
position = [0.35, 0.0, -0.551]
friction = 0.5
[controllers.osc_type2]
kind = "osc_type2"
"#;

/// Simulated seconds: `ci` in CI, 600 with SINGULAR_LONG_RUN=1, or SINGULAR_LONG_RUN_S.
fn duration(ci: f64) -> f64 {
    if let Some(s) = std::env::var("SINGULAR_LONG_RUN_S")
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
    {
        return s;
    }
    if std::env::var("SINGULAR_LONG_RUN").is_ok_and(|v| v == "1") {
        600.0
    } else {
        ci
    }
}

/// The links whose contacts with the table count as the hand's, and the band of its summed
/// normal force (N).
struct Hand {
    links: &'static [&'static str],
    force_band: (f64, f64),
}

#[test]
fn press_on_table_stays_stable_at_1khz() {
    let path = workspace_root().join("scenarios/long_run_press.toml"); // anchors the relative urdf
    let s = Scenario::from_str(SCENARIO, &path).expect("scenario");
    let hand = Hand {
        links: &["link6"],
        force_band: (0.5, 20.0),
    };
    soak("ntu_arm", &s, &hand, duration(60.0));
}

fn published_share(what: &str) -> Option<std::path::PathBuf> {
    let py = python_with(&[], what)?;
    example_robot_data_share(&py, what)
}

/// The UR5 pressing the table with its tool flange, collision meshes as `mesh_collision`.
fn ur5_press(mesh_collision: &str) {
    let what = "long_run (UR5)";
    let Some(share) = published_share(what) else {
        return;
    };
    let text =
        std::fs::read_to_string(workspace_root().join("scenarios/published/ur5_press_table.toml"))
            .expect("ur5_press_table.toml");
    // the press and the hold only: the first two waypoints
    let edited = text
        .replace(
            "points = [[0.55, 0.10915, 0.2], [0.55, 0.10915, 0.197], [0.9, 0.10915, 0.197], [0.55, 0.10915, 0.197]]",
            "points = [[0.55, 0.10915, 0.2], [0.55, 0.10915, 0.197]]",
        )
        .replace("durations = [0.3, 1.2, 1.2]", "durations = [0.3]")
        .replace(
            "tip = \"tool0\"",
            &format!("tip = \"tool0\"\nmesh_collision = \"{mesh_collision}\"\npackage_path = [{:?}]", share.display().to_string()),
        );
    assert!(
        edited.contains("durations = [0.3]\n") && edited.contains("mesh_collision"),
        "the press-and-hold edit of ur5_press_table.toml did not apply"
    );
    let s = Scenario::from_str(
        &edited,
        &workspace_root().join("scenarios/published/ur5_press_table.toml"),
    )
    .expect("scenario");
    let hand = Hand {
        links: &["wrist_3_link", "ee_link", "tool0"],
        force_band: (1e-9, 200.0),
    };
    soak(&format!("ur5 ({mesh_collision})"), &s, &hand, duration(5.0));
}

#[test]
fn ur5_press_with_convex_hull_meshes_stays_stable() {
    ur5_press("convex_hull");
}

#[test]
fn ur5_press_with_triangle_meshes_stays_stable() {
    ur5_press("trimesh");
}

/// The Panda's hand: the welded hand and fingers report their contacts on the chain body they
/// are welded to.
const PANDA_HAND: &[&str] = &["panda_link7", "panda_link8"];

#[test]
fn panda_press_with_its_welded_hand_stays_stable() {
    let what = "long_run (Panda)";
    let Some(share) = published_share(what) else {
        return;
    };
    let urdf = share.join("example-robot-data/robots/panda_description/urdf/panda.urdf");
    // hand pointing down; first the arm alone, to find the tip pose and the hand's lowest point
    let head = format!(
        "version = 1\nname = \"long_run_panda\"\n[robot]\nurdf = {:?}\ntip = \"panda_link8\"\npackage_path = [{:?}]\nlock = {{ panda_finger_joint1 = 0.02, panda_finger_joint2 = 0.02 }}\n[sim]\nengine = \"rapier\"\ndt = 0.001\nduration = 600.0\ninitial_q = [0.0, 0.3, 0.0, -2.0, 0.0, 2.3, 0.785]\n",
        urdf.display().to_string(),
        share.display().to_string()
    );
    let probe = Scenario::from_str(
        &format!("{head}[goal]\nkind = \"hold\"\n[controllers.osc_type2]\nkind = \"osc_type2\"\n"),
        &workspace_root().join("scenarios/long_run_panda.toml"),
    )
    .expect("probe scenario");
    let p = prepare(&probe).expect("prepare");
    let mut env = RapierEnv::new(&p.urdf.robot, &p.model, &RapierOptions::default()).expect("env");
    env.set_state(&p.q0, &DVector::zeros(p.model.dof()))
        .expect("state");
    // one unpowered millisecond, so the colliders sit at their bodies' poses (~5 µm of fall)
    env.apply_torques(&vec![0.0; p.model.dof()])
        .expect("torques");
    env.step().expect("step");
    let world = env.world();
    let hand_links: Vec<_> = PANDA_HAND
        .iter()
        .filter_map(|l| p.model.link_id(l))
        .collect();
    let lowest = env
        .arm()
        .colliders()
        .iter()
        .filter(|(_, link)| hand_links.contains(link))
        .map(|(h, _)| world.colliders[*h].compute_aabb().mins.z)
        .fold(f64::INFINITY, f64::min);
    let mut kin = singular_kinematics::KinematicsData::new(&p.model);
    singular_kinematics::update_kinematics(
        &p.model,
        &mut kin,
        &p.q0,
        &DVector::zeros(p.model.dof()),
    );
    let tip = kin.world_from_tip.translation.vector;
    // the table top just under the lowest point; the tip pressed 3 mm down and held
    let text = format!(
        "{head}start_on_goal = true\n[goal]\nkind = \"waypoints\"\nfrom_start = false\npoints = [[{x}, {y}, {z0}], [{x}, {y}, {z1}]]\ndurations = [0.3]\n[[obstacles]]\nname = \"table\"\nshape = {{ kind = \"box\", half_extents = [0.2, 0.2, 0.02] }}\nposition = [{x}, {y}, {top}]\nfriction = 0.5\n[controllers.osc_type2]\nkind = \"osc_type2\"\n",
        x = tip.x,
        y = tip.y,
        z0 = tip.z,
        z1 = tip.z - 0.003,
        top = lowest - 0.0005 - 0.02,
    );
    let s = Scenario::from_str(
        &text,
        &workspace_root().join("scenarios/long_run_panda.toml"),
    )
    .expect("scenario");
    let hand = Hand {
        links: PANDA_HAND,
        force_band: (1e-9, 200.0),
    };
    soak("panda", &s, &hand, duration(5.0));
}

/// Runs `s`'s first obstacle as the table and its `osc_type2` for `duration` simulated seconds,
/// asserting the module doc's bounds every step after the settle.
fn soak(name: &str, s: &Scenario, hand_spec: &Hand, duration: f64) {
    let p = prepare(s).expect("prepare");
    let model = &p.model;
    let n = model.dof();
    let spec = &s.controllers["osc_type2"];
    let dt = s.sim.dt;
    let mut options = RapierOptions {
        dt,
        ..Default::default()
    };
    options.arm.mesh_collision = match s.robot.mesh_collision {
        MeshCollisionSpec::ConvexHull => singular_sim::MeshCollision::ConvexHull,
        MeshCollisionSpec::Trimesh => singular_sim::MeshCollision::TriMesh,
    };
    let mut env = RapierEnv::new(&p.urdf.robot, model, &options).expect("env");
    let o = &s.obstacles[0];
    let ShapeSpec::Box { half_extents: h } = o.shape.clone() else {
        panic!("box")
    };
    let table = env
        .add_obstacle(&singular_sim::Obstacle {
            shape: singular_sim::Shape::Box {
                half_extents: nalgebra::Vector3::new(h[0], h[1], h[2]),
            },
            pose: nalgebra::Isometry3::translation(o.position[0], o.position[1], o.position[2]),
            friction: o.friction,
        })
        .expect("table");
    env.set_state(&p.q0, &DVector::zeros(n)).expect("state");

    let (mut q, mut qd) = (DVector::zeros(n), DVector::zeros(n));
    let mut dy = DynamicsData::new(model);
    env.read_state(&mut q, &mut qd);
    let mut stack = build_stack(s, &p, "osc_type2", spec, &q).expect("stack");
    let hand: Vec<_> = hand_spec
        .links
        .iter()
        .filter_map(|l| model.link_id(l))
        .collect();
    assert!(
        !hand.is_empty(),
        "{name}: no hand link of {:?}",
        hand_spec.links
    );
    let v_limits: Vec<f64> = model.joints().iter().map(|j| j.limits.velocity).collect();

    // after touch-down (the press takes 0.3 s; allow 0.7 s to settle)
    let settle = 1.0;
    // bounds: a resting arm has (numerically) no kinetic energy; 1 mJ is the energy of the
    // ~4 kg arm moving at ~2 cm/s, far above the observed µJ level and far below a blow-up
    const KE_MAX: f64 = 1e-3;
    let force_band = hand_spec.force_band;
    // the tool must not creep: drift from where it settled
    const DRIFT_MAX: f64 = 1e-3;

    let steps = (duration / dt).round() as usize;
    let mut max_ke_after = 0.0_f64;
    let mut max_qd_ratio = 0.0_f64;
    let mut max_err_after = 0.0_f64;
    let mut max_drift = 0.0_f64;
    let mut settled_at: Option<nalgebra::Vector3<f64>> = None;
    let (mut f_min, mut f_max, mut f_sum, mut f_n) = (f64::INFINITY, 0.0_f64, 0.0_f64, 0usize);
    let mut lost_contact_steps = 0usize;
    let mut other_contact_steps = 0usize;
    let mut statuses = std::collections::BTreeSet::new();
    let started = Instant::now();
    for k in 0..steps {
        let t = k as f64 * dt;
        env.read_state(&mut q, &mut qd);
        assert!(
            q.iter().chain(qd.iter()).all(|x| x.is_finite()),
            "non-finite state at t = {t:.3} s"
        );
        for (j, v) in qd.iter().enumerate() {
            let r = v.abs() / v_limits[j];
            max_qd_ratio = max_qd_ratio.max(r);
            assert!(
                r <= 1.001,
                "joint {j} velocity {v:.3} rad/s beyond its limit at t = {t:.3} s"
            );
        }
        let sol = stack.tick(t, &q, &qd);
        assert!(
            sol.command.iter().all(|x| x.is_finite()),
            "non-finite command at t = {t:.3} s"
        );
        statuses.insert(sol.status.name());
        env.apply(singular_sim::solution_command(sol))
            .expect("apply");
        env.step().expect("step");
        let kin = stack.kinematics();

        if t >= settle {
            // kinetic energy ½ q̇ᵀ M q̇ at the measured state
            mass_matrix(model, kin, &mut dy);
            let ke = 0.5 * qd.dot(&(&dy.mass_matrix * &qd));
            assert!(
                ke.is_finite() && ke < KE_MAX,
                "kinetic energy {ke:.3e} J at t = {t:.3} s (bound {KE_MAX:.0e} J)"
            );
            max_ke_after = max_ke_after.max(ke);
            let p = kin.world_from_tip.translation.vector;
            let p_settled = *settled_at.get_or_insert(p);
            max_drift = max_drift.max((p - p_settled).norm());
            max_err_after = max_err_after.max((stack.goal().sample(t).position - p).norm());
            // the hand on the table
            let mut f_hand = 0.0;
            let mut other = false;
            for c in env.contacts() {
                match (c.link(), c.other) {
                    (Some(l), ContactBody::Obstacle(id)) if hand.contains(&l) && id == table => {
                        f_hand += c.force
                    }
                    (Some(_), _) => other = true,
                    _ => {}
                }
            }
            if f_hand <= 0.0 {
                lost_contact_steps += 1;
            } else {
                f_min = f_min.min(f_hand);
                f_max = f_max.max(f_hand);
                f_sum += f_hand;
                f_n += 1;
            }
            if other {
                other_contact_steps += 1;
            }
        }
        if (k + 1) % 60_000 == 0 {
            eprintln!(
                "{name}: t = {:6.1} s  KE max {:.2e} J  |qd|/limit max {:.2e}  tool error max {:.3} mm, drift {:.4} mm  hand force {:.2}..{:.2} N  lost {}  wall {:.1} s",
                t + dt,
                max_ke_after,
                max_qd_ratio,
                max_err_after * 1e3,
                max_drift * 1e3,
                f_min,
                f_max,
                lost_contact_steps,
                started.elapsed().as_secs_f64()
            );
        }
    }
    let wall = started.elapsed().as_secs_f64();
    let counted = steps.saturating_sub((settle / dt) as usize);
    eprintln!(
        "{name}: {duration} s simulated at 1 kHz in {wall:.1} s wall: KE max {max_ke_after:.3e} J, |q̇|/limit max {max_qd_ratio:.3}, \
         tool error max {:.3} mm and drift {:.4} mm after settling, hand force {f_min:.2}..{f_max:.2} N (mean {:.2} N), contact lost in {lost_contact_steps} of {counted} steps, \
         other links touching in {other_contact_steps} steps, statuses {statuses:?}",
        max_err_after * 1e3,
        max_drift * 1e3,
        f_sum / f_n.max(1) as f64,
    );
    assert_eq!(lost_contact_steps, 0, "{name}: the hand left the table");
    assert!(
        f_min >= force_band.0 && f_max <= force_band.1,
        "{name}: hand force {f_min:.2}..{f_max:.2} N outside {force_band:?}"
    );
    assert_eq!(
        other_contact_steps, 0,
        "{name}: another link touched something"
    );
    assert!(
        max_drift < DRIFT_MAX,
        "{name}: tool drifted {:.3} mm from where it settled",
        max_drift * 1e3
    );
}
