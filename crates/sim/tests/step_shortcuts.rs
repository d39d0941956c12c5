//! Pins: the patched rapier's two step shortcuts change no result. The closed-form cylinder box
//! agrees with parry's support-map box to rounding (and other shapes keep parry's box), and the
//! skipped step-start forward kinematics gives bit-identical steps to running it, including
//! after the joint coordinates, the root pose or a link's centre of mass were edited between
//! steps without a forward-kinematics call, and on a free-floating chain with a prismatic joint
//! in a plain rapier world.

mod common;

use common::{ntu_over_table, Lcg};
use nalgebra::DVector;
use singular_sim::rapier::geometry::BoundingVolume;
use singular_sim::rapier::prelude::{ColliderBuilder, MassProperties, Pose, Rotation, Vector};
use singular_sim::{Environment, RapierEnv, RapierOptions};

#[test]
fn the_closed_form_cylinder_box_is_parrys_box_to_rounding() {
    let mut rng = Lcg(15);
    let mut worst = 0.0f64;
    for _ in 0..2000 {
        let (h, r) = (rng.range(0.001, 2.0), rng.range(0.001, 2.0));
        let axis = Vector::new(
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
            rng.range(-1.0, 1.0),
        );
        let angle = rng.range(-4.0, 4.0);
        let t = Vector::new(
            rng.range(-3.0, 3.0),
            rng.range(-3.0, 3.0),
            rng.range(-3.0, 3.0),
        );
        let pose = Pose::from_parts(t, Rotation::from_scaled_axis(axis * angle));
        let co = ColliderBuilder::cylinder(h, r)
            .position(pose)
            .contact_skin(rng.range(0.0, 0.01))
            .build();
        let prediction = rng.range(0.0, 0.01);
        let ours = co.compute_collision_aabb(prediction);
        let parry = co
            .shape()
            .compute_aabb(co.position())
            .loosened(co.contact_skin() + prediction);
        for (a, b) in [(ours.mins, parry.mins), (ours.maxs, parry.maxs)] {
            worst = worst.max((a - b).abs().max_element() / (h + r + t.abs().max_element()));
        }
    }
    // Axis-aligned cylinders, where the square root's argument (a_e² + a_f²) is exactly 0 on the
    // cylinder's own axis.
    for rot in [
        Rotation::IDENTITY,
        Rotation::from_rotation_x(std::f64::consts::FRAC_PI_2),
        Rotation::from_rotation_z(std::f64::consts::FRAC_PI_2),
    ] {
        let co = ColliderBuilder::cylinder(0.3, 0.1)
            .position(Pose::from_parts(Vector::ZERO, rot))
            .build();
        let ours = co.compute_collision_aabb(0.0);
        let parry = co
            .shape()
            .compute_aabb(co.position())
            .loosened(co.contact_skin());
        worst = worst
            .max((ours.mins - parry.mins).abs().max_element() / 0.4)
            .max((ours.maxs - parry.maxs).abs().max_element() / 0.4);
    }
    println!("closed-form cylinder box vs parry: largest difference {worst:.2e} of the scale (h + r + |t|)");
    assert!(
        worst <= 1e-14,
        "cylinder boxes differ by {worst:e} of their scale"
    );

    // A shape other than a cylinder keeps parry's own box, bit for bit.
    let co = ColliderBuilder::cuboid(0.2, 0.3, 0.4)
        .position(Pose::from_parts(
            Vector::new(0.1, 0.2, 0.3),
            Rotation::from_scaled_axis(Vector::new(0.3, -0.2, 0.5)),
        ))
        .build();
    let ours = co.compute_collision_aabb(0.004);
    let parry = co
        .shape()
        .compute_aabb(co.position())
        .loosened(co.contact_skin() + 0.004);
    assert_eq!((ours.mins, ours.maxs), (parry.mins, parry.maxs));
}

/// An edit made between two steps, through rapier's API and without a forward-kinematics call.
#[derive(Clone, Copy, Debug)]
enum Edit {
    None,
    /// `Multibody::apply_displacements` on every joint.
    Displace,
    /// `RigidBody::set_position` of the arm's fixed root.
    MoveRoot,
    /// A link's centre of mass moved by additional mass properties.
    MoveCom,
}

fn edit(env: &mut RapierEnv, what: Edit, k: usize) {
    let root = env.arm().root_body();
    let link = env.arm().bodies()[3];
    let h = env.arm().joint_handles().next().unwrap();
    let world = env.world_mut();
    match what {
        Edit::None => {}
        Edit::Displace => {
            let (mb, _) = world.multibody_joints.get_mut(h).unwrap();
            let disp = vec![1e-3 * (k as f64 + 1.0); mb.ndofs()];
            mb.apply_displacements(&disp);
        }
        Edit::MoveRoot => {
            let rb = world.bodies.get_mut(root).unwrap();
            let p = Pose::from_parts(
                Vector::new(0.0, 0.0, 1e-3 * k as f64),
                Rotation::from_rotation_z(0.01 * k as f64),
            );
            rb.set_position(p, true);
        }
        Edit::MoveCom => {
            let rb = world.bodies.get_mut(link).unwrap();
            let props = MassProperties::new(
                Vector::new(0.01 * k as f64, 0.0, 0.0),
                0.1,
                Vector::splat(1e-4),
            );
            rb.set_additional_mass_properties(props, true);
        }
    }
}

/// One step of the arm's world: our actuation (`prepare_step`), then rapier's pipeline. With
/// `force`, rapier's step-start forward kinematics runs unconditionally first, as upstream runs
/// it (the patched pipeline then finds nothing changed and skips its own).
fn step(env: &mut RapierEnv, tau: &[f64], force: bool) {
    env.apply_torques(tau).unwrap();
    env.prepare_step().unwrap();
    let h = env.arm().joint_handles().next().unwrap();
    let world = env.world_mut();
    if force {
        let (mb, _) = world.multibody_joints.get_mut(h).unwrap();
        mb.forward_kinematics(&world.bodies, true);
        mb.update_rigid_bodies(&mut world.bodies, true);
    }
    world.step();
}

fn bits(env: &RapierEnv) -> Vec<u64> {
    let w = env.world();
    let (mut q, mut qd) = (DVector::zeros(6), DVector::zeros(6));
    env.arm()
        .read_state(&w.multibody_joints, &mut q, &mut qd)
        .unwrap();
    let mut out: Vec<u64> = q.iter().chain(qd.iter()).map(|v| v.to_bits()).collect();
    for h in env.arm().bodies() {
        let p = w.bodies[*h].position();
        out.extend(p.translation.to_array().map(f64::to_bits));
        out.extend(p.rotation.to_array().map(f64::to_bits));
    }
    out
}

#[test]
fn skipping_the_step_start_forward_kinematics_changes_no_bit() {
    let options = RapierOptions::default();
    for what in [Edit::None, Edit::Displace, Edit::MoveRoot, Edit::MoveCom] {
        // The arm falls onto a table: free motion, then contacts. Torques vary each step.
        let (mut skipped, _) = ntu_over_table(&options);
        let (mut forced, _) = ntu_over_table(&options);
        let mut rng = Lcg(7);
        for k in 0..600 {
            let tau: Vec<f64> = (0..6).map(|_| rng.range(-2.0, 2.0)).collect();
            if k % 50 == 25 {
                edit(&mut skipped, what, k / 50);
                edit(&mut forced, what, k / 50);
            }
            step(&mut skipped, &tau, false);
            step(&mut forced, &tau, true);
            assert_eq!(
                bits(&skipped),
                bits(&forced),
                "{what:?}: step {k} differs from a step with rapier's own forward kinematics"
            );
        }
        // The edits did move the arm: a skip that missed them would not pass.
        let (mut untouched, _) = ntu_over_table(&options);
        let mut rng = Lcg(7);
        for _ in 0..600 {
            let tau: Vec<f64> = (0..6).map(|_| rng.range(-2.0, 2.0)).collect();
            step(&mut untouched, &tau, false);
        }
        let moved = bits(&untouched) != bits(&skipped);
        assert_eq!(
            moved,
            !matches!(what, Edit::None),
            "{what:?}: the edit had no effect"
        );
    }
}

/// A free-floating chain in a plain rapier world (no `RapierEnv`): a dynamic root box, a
/// revolute and a prismatic link, thrown spinning onto a floor. Returns the world and the
/// multibody joint handle of the last link.
fn floating_chain() -> (
    singular_sim::rapier::prelude::PhysicsWorld,
    singular_sim::rapier::prelude::MultibodyJointHandle,
    Vec<singular_sim::rapier::prelude::RigidBodyHandle>,
) {
    use singular_sim::rapier::prelude::{
        PhysicsWorld, PrismaticJointBuilder, RevoluteJointBuilder, RigidBodyBuilder,
    };
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -9.81);
    world.integration_parameters.dt = 1e-3;
    world.insert(
        RigidBodyBuilder::fixed().translation(Vector::new(0.0, 0.0, -0.5)),
        ColliderBuilder::cuboid(3.0, 3.0, 0.05),
    );
    let (root, _) = world.insert(
        RigidBodyBuilder::dynamic()
            .translation(Vector::new(0.0, 0.0, 0.2))
            .angvel(Vector::new(0.5, -1.5, 2.0))
            .linvel(Vector::new(0.3, 0.0, 0.0)),
        ColliderBuilder::cuboid(0.1, 0.05, 0.05),
    );
    let (link1, _) = world.insert(
        RigidBodyBuilder::dynamic().translation(Vector::new(0.2, 0.0, 0.2)),
        ColliderBuilder::cylinder(0.08, 0.02),
    );
    let (link2, _) = world.insert(
        RigidBodyBuilder::dynamic().translation(Vector::new(0.4, 0.0, 0.2)),
        ColliderBuilder::ball(0.03),
    );
    let revolute = RevoluteJointBuilder::new(Vector::Y)
        .local_anchor1(Vector::new(0.1, 0.0, 0.0))
        .local_anchor2(Vector::new(-0.1, 0.0, 0.0));
    let prismatic = PrismaticJointBuilder::new(Vector::X)
        .local_anchor1(Vector::new(0.1, 0.0, 0.0))
        .local_anchor2(Vector::new(-0.1, 0.0, 0.0))
        .limits([-0.05, 0.05]);
    world
        .multibody_joints
        .insert(root, link1, revolute, true)
        .unwrap();
    let last = world
        .multibody_joints
        .insert(link1, link2, prismatic, true)
        .unwrap();
    (world, last, vec![root, link1, link2])
}

#[test]
fn a_floating_chain_with_a_prismatic_joint_steps_bit_identically() {
    let (mut skipped, _, bodies) = floating_chain();
    let (mut forced, h, _) = floating_chain();
    for k in 0..800 {
        {
            let (mb, _) = forced.multibody_joints.get_mut(h).unwrap();
            mb.forward_kinematics(&forced.bodies, true);
            mb.update_rigid_bodies(&mut forced.bodies, true);
        }
        skipped.step();
        forced.step();
        for b in &bodies {
            let (p, q) = (skipped.bodies[*b].position(), forced.bodies[*b].position());
            let bits = |p: &Pose| {
                let mut v = p.translation.to_array().map(f64::to_bits).to_vec();
                v.extend(p.rotation.to_array().map(f64::to_bits));
                v
            };
            assert_eq!(bits(p), bits(q), "step {k}: a body pose differs");
            assert_eq!(
                skipped.bodies[*b].angvel().to_array().map(f64::to_bits),
                forced.bodies[*b].angvel().to_array().map(f64::to_bits),
                "step {k}: a body velocity differs"
            );
        }
    }
    // it did fall, spin and land
    let z = skipped.bodies[bodies[0]].position().translation.z;
    assert!(z < 0.0, "the chain did not fall: z = {z}");
}
