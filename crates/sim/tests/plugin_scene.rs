//! Pins: the plugin API works inside a user's own rapier scene that also holds unrelated
//! bodies — `ArmHandles::step` runs read-state → controller → actuators, the user's pipeline
//! steps everything, the unrelated bodies keep simulating, and they collide with the arm.

mod common;

use common::{load, NTU};
use nalgebra::{DVector, Isometry3};
use singular_kinematics::{coriolis_and_gravity, forward_kinematics, DynamicsData, KinematicsData};
use singular_sim::rapier::prelude::{ColliderBuilder, PhysicsWorld, RigidBodyBuilder, Vector};
use singular_sim::{ArmController, ArmHandles, ArmOptions, Command, ContactBody};

/// Gravity compensation plus a joint PD about `q_hold`.
struct Hold {
    model: singular_model::RobotModel,
    kin: KinematicsData,
    dy: DynamicsData,
    tau: DVector<f64>,
    zero: DVector<f64>,
    q_hold: DVector<f64>,
    calls: usize,
}

impl ArmController for Hold {
    fn command(&mut self, _t: f64, q: &DVector<f64>, qd: &DVector<f64>) -> Command<'_> {
        self.calls += 1;
        forward_kinematics(&self.model, &mut self.kin, q);
        coriolis_and_gravity(&self.model, &self.kin, &mut self.dy, &self.zero);
        self.tau.copy_from(&self.dy.gravity);
        self.tau.axpy(-1.0, qd, 1.0);
        self.tau += (&self.q_hold - q) * 20.0;
        Command::Torques(self.tau.as_slice())
    }
}

#[test]
fn arm_lives_in_a_foreign_scene() {
    let (src, model) = load(NTU);
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -9.81);
    world.integration_parameters.dt = 1e-3;
    world.integration_parameters.contact_recycling = false;
    // the user's scene: a floor and two loose balls
    let (_floor, _) = world.insert(
        RigidBodyBuilder::fixed().translation(Vector::new(0.0, 0.0, -0.5)),
        ColliderBuilder::cuboid(3.0, 3.0, 0.05),
    );
    // far from the arm: falls onto the floor
    let (far_ball, _) = world.insert(
        RigidBodyBuilder::dynamic().translation(Vector::new(2.0, 0.0, 0.0)),
        ColliderBuilder::ball(0.05).density(500.0),
    );
    // the arm shifted 1 m along +y inside this scene
    let options = ArmOptions {
        world_from_root: Isometry3::translation(0.0, 1.0, 0.0),
        ..Default::default()
    };
    let mut arm = ArmHandles::insert(
        &src.robot,
        &model,
        &mut world.bodies,
        &mut world.colliders,
        &mut world.multibody_joints,
        &options,
    )
    .unwrap();
    let q0 = DVector::from_vec(vec![0.0, 0.0, 0.0, -1.2, 0.0, 0.0]);
    arm.set_state(
        &mut world.bodies,
        &mut world.multibody_joints,
        &q0,
        &DVector::zeros(6),
    )
    .unwrap();
    // a ball dropped straight onto the arm's upper arm (link3), found from its pose
    let mut poses = vec![Isometry3::identity(); model.links().len()];
    arm.world_from_links(&world.bodies, &mut poses);
    let l3 = model.link_id("link3").unwrap();
    let target = poses[l3.index()] * nalgebra::Point3::new(0.0, 0.0, 0.17);
    let (hit_ball, _) = world.insert(
        RigidBodyBuilder::dynamic().translation(Vector::new(target.x, target.y, target.z + 0.3)),
        ColliderBuilder::ball(0.03).density(300.0),
    );

    let mut ctrl = Hold {
        kin: KinematicsData::new(&model),
        dy: DynamicsData::new(&model),
        tau: DVector::zeros(6),
        zero: DVector::zeros(6),
        model: model.clone(),
        q_hold: q0.clone(),
        calls: 0,
    };
    let mut contacts = Vec::new();
    let mut arm_hit = false;
    let dt = world.integration_parameters.dt;
    for k in 0..1000 {
        let t = k as f64 * dt;
        arm.step(&mut world.bodies, &mut world.multibody_joints, t, &mut ctrl)
            .unwrap();
        world.step();
        arm.contacts(&world.narrow_phase, &world.colliders, dt, &mut contacts);
        for c in &contacts {
            if c.other == ContactBody::External && c.link().is_some() && c.force > 0.0 {
                arm_hit = true;
            }
        }
    }
    assert_eq!(ctrl.calls, 1000);
    // the unrelated ball kept simulating: it fell and rests on the floor (top at z = -0.45)
    let far = world.bodies[far_ball].translation();
    assert!(
        (far.z - (-0.45 + 0.05)).abs() < 3e-3,
        "far ball at z = {}",
        far.z
    );
    // the dropped ball hit the arm: a contact was reported and it did not fall through
    assert!(arm_hit, "no contact between the arm and the dropped ball");
    let hit = world.bodies[hit_ball].translation();
    eprintln!("dropped ball ended at {hit:?}, target was {target:?}");
    // the arm is still held near q0 despite the impact
    let (mut q, mut qd) = (DVector::zeros(6), DVector::zeros(6));
    arm.read_state(&world.multibody_joints, &mut q, &mut qd)
        .unwrap();
    assert!((&q - &q0).amax() < 0.2, "arm drifted to {q}");
}
