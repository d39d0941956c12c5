//! The arm in the caller's own [`PhysicsWorld`]: insert it together with the world settings it
//! needs ([`insert_arm`]), and run one physics step with one control tick ([`step_world`]).
//!
//! The settings, and why:
//! - **gravity** = the model's (the root frame's −z, rotated by `world_from_root`): the
//!   controllers compensate the model's gravity, so the scene must pull the same way;
//! - **`contact_recycling = false`**: rapier's recycled contact pairs keep stale geometry (the
//!   reported depth can be centimetres off), and the arm's contact reports and recordings use it;
//! - **`contact_clustering = false`**: impulses stay on the reported contact points;
//! - **FTZ/DAZ during the step** ([`crate::FlushDenormals`]): a gravity-compensated arm
//!   produces subnormal floats in the solver, ~2.4× slower on x86_64 without it.
//!
//! [`insert_arm`] applies the first three; [`step_world`] sets FTZ/DAZ for its duration and
//! refuses (a clear [`SimError::InvalidOption`]) a world whose recycling was switched back on.
//! [`check_world`] checks all three without changing anything.

use crate::rapier::pipeline::PhysicsWorld;
use nalgebra::DVector;
use singular_model::urdf_rs;
use singular_model::RobotModel;

use crate::convert::{vector_from_na, vector_to_na};
use crate::plugin::ArmController;
use crate::{Actuation, ArmHandles, ArmOptions, FlushDenormals, SimError};

/// Inserts the arm of `model` (parsed from `robot`) into `world` at joint positions `q0` (at
/// rest), built with the default [`ArmOptions`], and applies the world settings it needs
/// (gravity from the model, contact recycling and clustering off; see the module doc).
pub fn insert_arm(
    world: &mut PhysicsWorld,
    robot: &urdf_rs::Robot,
    model: &RobotModel,
    q0: &DVector<f64>,
) -> Result<ArmHandles, SimError> {
    insert_arm_with(world, robot, model, q0, &ArmOptions::default())
}

/// [`insert_arm`] with explicit [`ArmOptions`] (root pose, limits, friction, servo gain).
pub fn insert_arm_with(
    world: &mut PhysicsWorld,
    robot: &urdf_rs::Robot,
    model: &RobotModel,
    q0: &DVector<f64>,
    options: &ArmOptions,
) -> Result<ArmHandles, SimError> {
    let mut arm = ArmHandles::insert(
        robot,
        model,
        &mut world.bodies,
        &mut world.colliders,
        &mut world.multibody_joints,
        options,
    )?;
    arm.set_state(
        &mut world.bodies,
        &mut world.multibody_joints,
        q0,
        &DVector::zeros(model.dof()),
    )?;
    configure_world(world, model, options);
    Ok(arm)
}

/// Sets the world settings the arm needs (see the module doc): gravity = the model's,
/// expressed in the world through `options.world_from_root`; contact recycling and clustering
/// off.
pub fn configure_world(world: &mut PhysicsWorld, model: &RobotModel, options: &ArmOptions) {
    world.gravity = vector_from_na(&world_gravity(model, options));
    let p = &mut world.integration_parameters;
    p.contact_recycling = false;
    p.contact_clustering = false;
}

/// Checks the settings of [`configure_world`] without changing them; the error names the
/// setting and the value it needs.
pub fn check_world(
    world: &PhysicsWorld,
    model: &RobotModel,
    options: &ArmOptions,
) -> Result<(), SimError> {
    check_recycling(world)?;
    if world.integration_parameters.contact_clustering {
        return Err(SimError::InvalidOption {
            name: "integration_parameters.contact_clustering",
            message: "must be false for the arm (singular_sim::configure_world sets it)".into(),
        });
    }
    let want = world_gravity(model, options);
    let g = world.gravity;
    let got = vector_to_na(g);
    if (got - want).norm() > 1e-9 * want.norm().max(1.0) {
        return Err(SimError::InvalidOption {
            name: "gravity",
            message: format!(
                "the scene has [{}, {}, {}], the arm's model needs [{}, {}, {}] (singular_sim::configure_world sets it)",
                got.x, got.y, got.z, want.x, want.y, want.z
            ),
        });
    }
    Ok(())
}

/// The model's gravity (root frame) in the world.
fn world_gravity(model: &RobotModel, options: &ArmOptions) -> nalgebra::Vector3<f64> {
    options.world_from_root.rotation * model.gravity()
}

fn check_recycling(world: &PhysicsWorld) -> Result<(), SimError> {
    if world.integration_parameters.contact_recycling {
        return Err(SimError::InvalidOption {
            name: "integration_parameters.contact_recycling",
            message: "must be false for the arm (singular_sim::configure_world sets it)".into(),
        });
    }
    Ok(())
}

/// `world => dt`: the world's step (s) in the controllers' f64, whichever precision the engine
/// is built with, for `ControlStack::from_specs` and the tick times.
pub fn world_dt(world: &PhysicsWorld) -> f64 {
    crate::convert::wide(world.integration_parameters.dt)
}

/// One control tick and one physics step of `world`, with FTZ/DAZ on for both:
/// `(t) => (read q, q̇ → controller → actuators → PhysicsWorld::step)`.
///
/// `t` is the time of this tick (s); call once per physics step. Refuses a world with contact
/// recycling on (see [`configure_world`]).
pub fn step_world<C: ArmController + ?Sized>(
    world: &mut PhysicsWorld,
    arm: &mut ArmHandles,
    t: f64,
    controller: &mut C,
) -> Result<Actuation, SimError> {
    check_recycling(world)?;
    let _ftz = FlushDenormals::new();
    let actuation = arm.step(
        &mut world.bodies,
        &mut world.multibody_joints,
        t,
        controller,
    )?;
    world.step();
    Ok(actuation)
}
