//! Embeds the NTU arm in a user's own rapier scene — a table with a few loose boxes — and
//! drives it with the project's type-II operational-space controller (`osc_type2`, the type-II paper (IJARS 2019))
//! along a straight line through the shoulder singular set s2 = 0 while the hand pushes a loose
//! box along the table.
//!
//! ```sh
//! cargo run -p singular-sim --example embed_in_scene
//! ```
//!
//! The scene belongs to the user: `sim` only inserts the arm (`ArmHandles::insert`) and runs
//! one control tick per physics step (`singular_sim::step_world`: read state → controller → actuators →
//! the user's own `PhysicsWorld::step`). The controller is a `singular_control::stack::ControlStack`, the
//! same tick `singular_runner::run_one` runs (kinematics → singularity analysis → controller step).
//!
//! The path is theory §6.5 scenario I′ run backwards: in D-H frame 0 (URDF link `base`) the
//! tool tip goes from (−0.30, 0, 0.3) to (−0.40, 0, 0.3) in 1.5 s (minimum jerk) at the fixed
//! orientation R* = [[−1,0,0],[0,0,1],[0,1,0]], on the q1 = q3 = 0 branch; q2 passes through 0
//! at x0 = −0.35. In the world (z up) that is a horizontal line along −x at height 0, 0.3 m to
//! the side (+y) of the base, the flat hand pointing along −x: the hand's tip face pushes a 7 cm
//! box that sits on a table 4.5 cm below the arm's plane.
//!
//! The scene logic is [`run_scene`], so a test can call it (`tests/tests/embed_in_scene.rs`
//! includes this file with `#[path]`).

#![allow(dead_code)]

use std::path::Path;
use std::time::Instant;

use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion, Vector3};
use singular_control::{
    goal::{GoalSpec, Trajectory},
    solution::ModeTracker,
    spec::ControllerSpec,
    stack::ControlStack,
};
use singular_kinematics::{update_kinematics, KinematicsData};
use singular_model::{ModelOptions, UrdfSource};
use singular_sim::rapier::prelude::{
    ColliderBuilder, PhysicsWorld, RigidBodyBuilder, RigidBodyHandle, Vector,
};
use singular_sim::ContactBody;

/// The controller, as a scenario TOML would give it.
pub const CONTROLLER_TOML: &str = r#"kind = "osc_type2""#;

/// The goal: scenario I′ backwards (tip leads, pushes the box), positions in D-H frame 0.
pub const GOAL_TOML: &str = r#"
kind = "line"
frame = "base"
from = [-0.30, 0.0, 0.3]
to = [-0.40, 0.0, 0.3]
duration = 1.5
orientation = { matrix = [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]] }
"#;

/// IK seed for the start of the line (q1 = q3 = 0 branch, q2 > 0 before the crossing), deg.
const Q_SEED_DEG: [f64; 6] = [0.0, 9.6, 0.0, -100.0, 0.0, 0.0];

/// What one run of the scene gives.
#[derive(Debug, Clone)]
pub struct SceneReport {
    /// Physics/control steps (1 kHz).
    pub steps: usize,
    /// RMS of the tool position error over the run (m).
    pub rms_error: f64,
    /// Max tool position error (m).
    pub max_error: f64,
    /// Max tool orientation error (rad).
    pub max_orientation_error: f64,
    /// Mode changes `(t, from, to)` of the controller, the first mode with `from = "start"`.
    pub modes: Vec<(f64, &'static str, &'static str)>,
    /// Steps in which the controller reported a saturated command.
    pub saturated_steps: usize,
    /// Torques clamped by the actuators (sum over steps).
    pub clamped: usize,
    /// Displacement of the pushed box along the push direction (world −x), m.
    pub box_pushed_x: f64,
    /// Total displacement of the pushed box (m).
    pub box_moved: f64,
    /// Largest displacement of the two other boxes (m): they should stay put.
    pub others_moved: f64,
    /// Steps in which the hand (link6) pushed on the box (normal impulse > 0).
    pub hand_box_contact_steps: usize,
    /// Largest normal force of the hand on the box (N).
    pub max_push_force: f64,
    /// Lowest q2 and highest q2 seen (rad): q2 must cross 0.
    pub q2_range: (f64, f64),
    /// Any non-finite state or command seen.
    pub non_finite: bool,
    /// Wall time of the loop (s).
    pub wall_s: f64,
}

/// Builds the scene, runs `duration` seconds at 1 kHz and reports. `verbose` prints a line
/// every 0.25 s.
pub fn run_scene(
    urdf: &Path,
    duration: f64,
    verbose: bool,
) -> Result<SceneReport, Box<dyn std::error::Error>> {
    let src = UrdfSource::from_file(urdf)?;
    let model = src.compile(&ModelOptions::default())?;
    let n = model.dof();

    // --- the start state: IK onto the line's first pose ----------------------------------------
    let goal_spec: GoalSpec = toml::from_str(GOAL_TOML)?;
    let seed = DVector::from_iterator(n, Q_SEED_DEG.iter().map(|d| d.to_radians()));
    let mut kin = KinematicsData::new(&model);
    update_kinematics(&model, &mut kin, &seed, &DVector::zeros(n));
    let goal = goal_spec.build(&model, &kin.world_from_tip)?;
    let r0 = goal.sample(0.0);
    let target = Isometry3::from_parts(
        Translation3::from(r0.position),
        UnitQuaternion::from_rotation_matrix(&r0.rotation),
    );
    let (q_start, residual) = singular_kinematics::solve_ik(&model, &target, &seed, [true; 6]);
    if !(residual < 1e-12) {
        return Err(
            format!("inverse kinematics onto the line's start: residual {residual:.1e}").into(),
        );
    }
    update_kinematics(&model, &mut kin, &q_start, &DVector::zeros(n));
    let tip0 = kin.world_from_tip.translation.vector; // world (−0.30, 0.3, 0)
    let travel = r0.position - goal.sample(goal.end_time()).position; // along +x, 0.1 m
    let dir = -travel.normalize(); // world −x

    // --- the user's scene --------------------------------------------------------------------
    let mut world = PhysicsWorld::new();
    world.integration_parameters.dt = 1e-3;
    let dt = singular_sim::world_dt(&world);

    // the arm, at the world origin, with the world settings it needs (gravity, contacts)
    let mut arm = singular_sim::insert_arm(&mut world, &src.robot, &model, &q_start)?;

    // a table whose top is 4.5 cm below the arm's plane (the elbow housing reaches −3.5 cm),
    // under the hand's path and beyond
    let table_top = tip0.z - 0.045;
    let table_centre = tip0 + dir * 0.1;
    let (_table, _) = world.insert(
        RigidBodyBuilder::fixed().translation(Vector::new(
            table_centre.x,
            table_centre.y,
            table_top - 0.02,
        )),
        ColliderBuilder::cuboid(0.25, 0.2, 0.02).friction(0.5),
    );
    // loose boxes: a 7 cm cube 2 cm ahead of the tool tip on the line, two smaller ones aside
    let h = 0.035;
    let ahead = tip0 + dir * (0.02 + h);
    let mut boxes: Vec<RigidBodyHandle> = Vec::new();
    for (centre, half, mass) in [
        (Vector3::new(ahead.x, ahead.y, table_top + h), h, 0.2),
        (
            Vector3::new(ahead.x - 0.05, ahead.y + 0.13, table_top + 0.02),
            0.02,
            0.1,
        ),
        (
            Vector3::new(ahead.x - 0.12, ahead.y - 0.12, table_top + 0.02),
            0.02,
            0.1,
        ),
    ] {
        let (b, _) = world.insert(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(centre.x, centre.y, centre.z + 1e-4))
                .can_sleep(false),
            ColliderBuilder::cuboid(half, half, half)
                .mass(mass)
                .friction(0.5),
        );
        boxes.push(b);
    }
    let start_pos: Vec<_> = boxes
        .iter()
        .map(|b| world.bodies[*b].translation())
        .collect();

    // --- the controller: osc_type2 from its TOML spec ------------------------------------------
    let spec: ControllerSpec = toml::from_str(CONTROLLER_TOML)?;
    let mut stack = ControlStack::from_specs(&model, &spec, &goal_spec, &q_start, dt)?;
    let mut modes = ModeTracker::default();
    let mut changes: Vec<(f64, &'static str, &'static str)> = Vec::new();
    let (mut saturated, mut non_finite_command) = (0, false);

    // --- the loop: control tick, then the user's physics step ----------------------------------
    let steps = (duration / dt).round() as usize;
    let hand = model.link_id("link6").ok_or("no link6")?;
    let mut contacts = Vec::new();
    let (mut max_err, mut sum_sq, mut max_rot) = (0.0_f64, 0.0_f64, 0.0_f64);
    let mut clamped = 0;
    let mut hand_box = 0;
    let mut max_push = 0.0_f64;
    let mut q = DVector::zeros(n);
    let mut qd = DVector::zeros(n);
    let mut q2_range = (f64::INFINITY, f64::NEG_INFINITY);
    let mut non_finite = false;
    let pushed_collider = world.bodies[boxes[0]].colliders()[0];
    let wall = Instant::now();
    for k in 0..steps {
        let t = k as f64 * dt;
        let a = singular_sim::step_world(&mut world, &mut arm, t, &mut stack)?;
        clamped += a.clamped;
        // what the tick did: modes, saturation, the tool error at the measured state
        let sol = stack.solution();
        if let Some(tr) = modes.update(sol.status) {
            changes.push((t, tr.from.map_or("start", |s| s.name()), tr.to.name()));
        }
        saturated += usize::from(sol.diagnostics.saturated);
        non_finite_command |= sol.command.iter().any(|x| !x.is_finite());
        let (e_p, e_o) = stack.pose_error(&stack.goal().sample(t));
        let err = (e_p.norm(), e_o.norm());
        max_err = max_err.max(err.0);
        max_rot = max_rot.max(err.1);
        sum_sq += err.0 * err.0;
        arm.read_state(&world.multibody_joints, &mut q, &mut qd)?;
        if q.iter().chain(qd.iter()).any(|x| !x.is_finite()) {
            non_finite = true;
            break;
        }
        q2_range = (q2_range.0.min(q[1]), q2_range.1.max(q[1]));
        // contacts of the hand with the pushed box (world-frame contact list of the arm)
        arm.contacts(&world.narrow_phase, &world.colliders, dt, &mut contacts);
        let mut push_force = 0.0;
        for pair in world.narrow_phase.contact_pairs() {
            let (c1, c2) = (pair.collider1, pair.collider2);
            let other = if c1 == pushed_collider {
                c2
            } else if c2 == pushed_collider {
                c1
            } else {
                continue;
            };
            if arm.collider_link(other) != Some(hand) {
                continue;
            }
            for m in pair.manifolds() {
                push_force += m.points.iter().map(|p| p.data.impulse / dt).sum::<f64>();
            }
        }
        if push_force > 0.0 {
            hand_box += 1;
            max_push = max_push.max(push_force);
        }
        if verbose && (k + 1) % 250 == 0 {
            let b = world.bodies[boxes[0]].translation();
            let arm_touching: Vec<String> = contacts
                .iter()
                .filter(|c| c.other == ContactBody::External && c.force > 0.0)
                .filter_map(|c| c.link().map(|l| model.link(l).name.clone()))
                .collect::<std::collections::BTreeSet<_>>()
                .into_iter()
                .collect();
            let last_mode = changes.last().map_or("?", |c| c.2);
            println!(
                "t = {:.2} s  q2 = {:+6.2}°  tool error {:6.2} mm, {:5.2} mrad  mode {:<18}  pushed box moved {:5.1} mm  arm touching {:?}",
                t + dt,
                q[1].to_degrees(),
                err.0 * 1e3,
                err.1 * 1e3,
                last_mode,
                (b - start_pos[0]).length() * 1e3,
                arm_touching
            );
        }
    }
    let wall_s = wall.elapsed().as_secs_f64();
    let moved = |i: usize| (world.bodies[boxes[i]].translation() - start_pos[i]).length();
    let b0 = world.bodies[boxes[0]].translation();
    Ok(SceneReport {
        steps,
        rms_error: (sum_sq / steps.max(1) as f64).sqrt(),
        max_error: max_err,
        max_orientation_error: max_rot,
        modes: changes,
        saturated_steps: saturated,
        clamped,
        box_pushed_x: dir.x * (b0.x - start_pos[0].x) + dir.y * (b0.y - start_pos[0].y),
        box_moved: moved(0),
        others_moved: moved(1).max(moved(2)),
        hand_box_contact_steps: hand_box,
        max_push_force: max_push,
        q2_range,
        non_finite: non_finite || non_finite_command,
        wall_s,
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/ntu_arm/ntu_arm.urdf"
    );
    let r = run_scene(Path::new(urdf), 2.0, true)?;
    println!();
    println!(
        "tool position error: RMS {:.2} mm, max {:.2} mm (orientation max {:.2} mrad)",
        r.rms_error * 1e3,
        r.max_error * 1e3,
        r.max_orientation_error * 1e3
    );
    println!(
        "q2 from {:+.2}° to {:+.2}° (the shoulder singular set s2 = 0 is crossed)",
        r.q2_range.0.to_degrees(),
        r.q2_range.1.to_degrees()
    );
    println!("controller modes:");
    for (t, from, to) in &r.modes {
        println!("  t = {t:.3} s  {from} -> {to}");
    }
    println!(
        "saturated steps {}, clamped torques {}; the hand pushed the box in {} of {} steps (max {:.2} N)",
        r.saturated_steps, r.clamped, r.hand_box_contact_steps, r.steps, r.max_push_force
    );
    println!(
        "pushed box moved {:.1} mm (along the push {:.1} mm); the other boxes moved ≤ {:.2} mm",
        r.box_moved * 1e3,
        r.box_pushed_x * 1e3,
        r.others_moved * 1e3
    );
    println!(
        "{:.2} s wall for {:.1} s simulated{}",
        r.wall_s,
        r.steps as f64 * 1e-3,
        if r.non_finite {
            "  NON-FINITE VALUES SEEN"
        } else {
            ""
        }
    );
    Ok(())
}
