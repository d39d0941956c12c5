//! The smallest embedding of a project controller in a rapier scene that already exists: insert
//! the arm, build the control stack from a controller spec and a goal, call one function per
//! physics step. The glue is the block between the two `glue` comments of [`run`].
//!
//! ```sh
//! cargo run -p singular-sim --features controllers --example embed_minimal
//! # the same file on rapier's f32 build (`rapier3d`), as in a bevy_rapier3d app:
//! cargo run -p singular-sim --no-default-features --features f32,controllers --example embed_minimal
//! ```
//!
//! The glue is the same for both precisions: the scene's numbers are the engine's `Real`, the
//! model and the controller's are f64, and `singular_sim` converts at the boundary.
//!
//! The controller is the type-II paper's type-II OSC (`osc_type2`); the goal is a 10 cm minimum-jerk
//! line from the arm's start pose across the shoulder singular set s2 = 0 (the path of
//! `embed_in_scene.rs` without the box to push). `tests/tests/embed_minimal.rs` includes this
//! file with `#[path]` and checks that the arm tracks the line.

#![allow(dead_code)]

use nalgebra::DVector;
use singular_control::{goal::GoalSpec, spec::ControllerSpec, stack::ControlStack};
use singular_model::{ModelOptions, UrdfSource};
use singular_sim::rapier::prelude::{ColliderBuilder, PhysicsWorld, RigidBodyBuilder, Vector};
use std::path::Path;

/// The arm's URDF, relative to the workspace root.
pub const URDF: &str = "robots/ntu_arm/ntu_arm.urdf";
/// The controller, as a scenario TOML gives it.
pub const CONTROLLER: &str = r#"kind = "osc_type2""#;
/// The goal: from the start pose (no `from`) to 10 cm further along −x of D-H frame 0, in 1.5 s.
pub const GOAL: &str = r#"
kind = "line"
frame = "base"
to = [-0.40, 0.0, 0.3]
duration = 1.5
"#;
/// The start state (rad): q2 > 0 before the crossing, elbow bent.
pub const Q0_DEG: [f64; 6] = [0.0, 9.6, 0.0, -100.0, 0.0, 0.0];

/// The user's scene, before any arm: a floor and a loose box, rapier's default settings but a
/// 1 ms step (the controllers are tuned for a 1 kHz loop).
pub fn users_scene() -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.integration_parameters.dt = 1e-3;
    world.insert(
        RigidBodyBuilder::fixed().translation(Vector::new(0.0, 0.0, -0.55)),
        ColliderBuilder::cuboid(2.0, 2.0, 0.05),
    );
    world.insert(
        RigidBodyBuilder::dynamic().translation(Vector::new(1.0, -1.0, -0.45)),
        ColliderBuilder::cuboid(0.05, 0.05, 0.05),
    );
    world
}

/// What [`run`] measured: the largest and the final tool position error (m) against the goal.
#[derive(Debug, Clone, Copy)]
pub struct Tracking {
    /// Largest ‖p_d − p‖ over the run (m).
    pub max_error: f64,
    /// ‖p_d − p‖ at the last tick (m).
    pub final_error: f64,
    /// Lowest and highest q2 seen (rad).
    pub q2_range: (f64, f64),
    /// Ticks run.
    pub steps: usize,
}

/// Runs the scene for `seconds` with the arm of `urdf` and measures the tracking.
pub fn run(urdf: &Path, seconds: f64) -> Result<Tracking, Box<dyn std::error::Error>> {
    let mut world = users_scene();
    let src = UrdfSource::from_file(urdf)?;
    let model = src.compile(&ModelOptions::default())?;
    let q0 = DVector::from_iterator(6, Q0_DEG.iter().map(|d| d.to_radians()));
    let (spec, goal): (ControllerSpec, GoalSpec) =
        (toml::from_str(CONTROLLER)?, toml::from_str(GOAL)?);
    let mut m = Tracking {
        max_error: 0.0,
        final_error: 0.0,
        q2_range: (f64::MAX, f64::MIN),
        steps: 0,
    };

    // --- glue: begin ---
    let mut arm = singular_sim::insert_arm(&mut world, &src.robot, &model, &q0)?;
    let dt = singular_sim::world_dt(&world);
    let mut stack = ControlStack::from_specs(&model, &spec, &goal, &q0, dt)?;
    for k in 0..(seconds / dt).round() as usize {
        singular_sim::step_world(&mut world, &mut arm, k as f64 * dt, &mut stack)?;
        measure(&mut m, &stack, k as f64 * dt);
    }
    // --- glue: end ---
    Ok(m)
}

/// Not glue: what the test checks (the stack's error of the tick at `t` against its goal).
fn measure(m: &mut Tracking, stack: &ControlStack, t: f64) {
    use singular_control::goal::Trajectory;
    let e = stack.pose_error(&stack.goal().sample(t)).0.norm();
    let q2 = stack.kinematics().q[1];
    m.max_error = m.max_error.max(e);
    m.final_error = e;
    m.q2_range = (m.q2_range.0.min(q2), m.q2_range.1.max(q2));
    m.steps += 1;
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let m = run(&root.join(URDF), 2.0)?;
    println!(
        "{} ticks: tool position error max {:.2} mm, final {:.2} mm; q2 from {:+.2}° to {:+.2}°",
        m.steps,
        m.max_error * 1e3,
        m.final_error * 1e3,
        m.q2_range.0.to_degrees(),
        m.q2_range.1.to_degrees()
    );
    Ok(())
}
