//! Embeds the NTU arm in a user's own rapier scene — a table with a few loose boxes — and
//! drives it with a task-space PD + gravity-compensation controller (written here with the
//! `kinematics` crate) that moves the tool along a straight line and pushes a box.
//!
//! ```sh
//! cargo run -p sim --example embed_in_scene
//! ```
//!
//! The scene belongs to the user: `sim` only inserts the arm (`ArmHandles::insert`) and runs
//! one control tick per physics step (`ArmHandles::step`: read state → controller →
//! actuators); the physics step is the user's own `PhysicsWorld::step`. The controller is any
//! `sim::ArmController`; swap `LinePd` for the project's type-II controller by wrapping it
//! in the same three-line impl.

use std::time::Instant;

use kinematics::{coriolis_and_gravity, update_kinematics, DynamicsData, KinematicsData};
use nalgebra::{DVector, Isometry3, UnitQuaternion, Vector3, Vector6};
use robot_model::{ModelOptions, RobotModel, UrdfSource};
use sim::rapier::prelude::{
    ColliderBuilder, PhysicsWorld, RigidBodyBuilder, RigidBodyHandle, Vector,
};
use sim::{ArmController, ArmHandles, ArmOptions, Command, ContactBody, FlushDenormals};

/// Tool moves from `start` along `direction` at `speed` for `duration`, orientation held.
struct Line {
    start: Isometry3<f64>,
    direction: Vector3<f64>,
    speed: f64,
    duration: f64,
}

impl Line {
    /// Desired (position, linear velocity) at time t.
    fn at(&self, t: f64) -> (Vector3<f64>, Vector3<f64>) {
        let s = t.clamp(0.0, self.duration);
        let v = if t < self.duration { self.speed } else { 0.0 };
        (
            self.start.translation.vector + self.direction * (self.speed * s),
            self.direction * v,
        )
    }
}

/// τ = Jᵀ [Kp_p e_p + Kd_p ė_p ; Kp_o e_o − Kd_o ω] + g(q) − D q̇  (tool frame, world axes).
struct LinePd {
    model: RobotModel,
    kin: KinematicsData,
    dy: DynamicsData,
    line: Line,
    tau: DVector<f64>,
    /// Last position error norm (m) and orientation error (rad), for reporting.
    err: (f64, f64),
}

impl LinePd {
    const KP_POS: f64 = 1500.0; // N/m
    const KD_POS: f64 = 60.0; // N·s/m
    const KP_ROT: f64 = 30.0; // N·m/rad
    const KD_ROT: f64 = 1.0; // N·m·s/rad
    const JOINT_DAMPING: f64 = 0.3; // N·m·s/rad
}

impl ArmController for LinePd {
    fn command(&mut self, t: f64, q: &DVector<f64>, qd: &DVector<f64>) -> Command<'_> {
        update_kinematics(&self.model, &mut self.kin, q, qd);
        coriolis_and_gravity(&self.model, &self.kin, &mut self.dy, qd);
        let (p_des, v_des) = self.line.at(t);
        let pose = self.kin.world_from_tip;
        let e_p = p_des - pose.translation.vector;
        let r_err: UnitQuaternion<f64> = self.line.start.rotation * pose.rotation.inverse();
        let e_o = r_err.scaled_axis();
        let twist = self.kin.tip_twist;
        let v = Vector3::new(twist[0], twist[1], twist[2]);
        let w = Vector3::new(twist[3], twist[4], twist[5]);
        let f = Self::KP_POS * e_p + Self::KD_POS * (v_des - v);
        let m = Self::KP_ROT * e_o - Self::KD_ROT * w;
        let wrench = Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
        self.tau = self.kin.jacobian.transpose() * wrench;
        self.tau += &self.dy.gravity;
        self.tau.axpy(-Self::JOINT_DAMPING, qd, 1.0);
        self.err = (e_p.norm(), e_o.norm());
        Command::Torques(self.tau.as_slice())
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../robots/ntu_arm/ntu_arm.urdf"
    );
    let src = UrdfSource::from_file(path)?;
    let model = src.compile(&ModelOptions::default())?;

    // --- the user's scene -------------------------------------------------------------------
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -9.81);
    world.integration_parameters.dt = 1e-3;
    world.integration_parameters.contact_recycling = false;

    // the arm, at the world origin
    let mut arm = ArmHandles::insert(
        &src.robot,
        &model,
        &mut world.bodies,
        &mut world.colliders,
        &mut world.multibody_joints,
        &ArmOptions::default(),
    )?;
    // start with the elbow bent and the forearm tilted down, tool pointing along −x
    let q_start = DVector::from_vec(vec![-0.6, 0.0, 0.0, -1.4, 0.0, 0.0]);
    arm.set_state(
        &mut world.bodies,
        &mut world.multibody_joints,
        &q_start,
        &DVector::zeros(6),
    )?;
    let mut kin = KinematicsData::new(&model);
    update_kinematics(&model, &mut kin, &q_start, &DVector::zeros(6));
    let tool0 = kin.world_from_tip;
    let p0 = tool0.translation.vector;

    // a table whose top is 2 cm below the tool tip, under the tool's path
    let half_box = 0.02;
    let table_top = p0.z - half_box;
    let (_table, _) = world.insert(
        RigidBodyBuilder::fixed().translation(Vector::new(p0.x - 0.1, p0.y, table_top - 0.05)),
        ColliderBuilder::cuboid(0.2, 0.15, 0.05).friction(0.5),
    );
    // loose boxes: one on the line, 4 cm ahead of the tool; two more off to the side
    let mut boxes: Vec<RigidBodyHandle> = Vec::new();
    for (dx, dy) in [(-0.06 - half_box, 0.0), (-0.1, 0.1), (-0.2, -0.1)] {
        let (b, _) = world.insert(
            RigidBodyBuilder::dynamic()
                .translation(Vector::new(
                    p0.x + dx,
                    p0.y + dy,
                    table_top + half_box + 1e-3,
                ))
                .can_sleep(false),
            ColliderBuilder::cuboid(half_box, half_box, half_box)
                .mass(0.2)
                .friction(0.5),
        );
        boxes.push(b);
    }
    let pushed_start = world.bodies[boxes[0]].translation();

    // --- the controller: a straight line along −x, 0.05 m/s for 3 s ---------------------------
    let mut ctrl = LinePd {
        kin: KinematicsData::new(&model),
        dy: DynamicsData::new(&model),
        line: Line {
            start: tool0,
            direction: -Vector3::x(),
            speed: 0.05,
            duration: 3.0,
        },
        tau: DVector::zeros(6),
        err: (0.0, 0.0),
        model: model.clone(),
    };

    // --- the loop: control tick, then the user's physics step --------------------------------
    let dt = world.integration_parameters.dt;
    let steps = 4000;
    let mut contacts = Vec::new();
    let (mut max_err, mut sum_err) = (0.0_f64, 0.0_f64);
    let mut clamped = 0;
    let wall = Instant::now();
    for k in 0..steps {
        let t = k as f64 * dt;
        let _ftz = FlushDenormals::new();
        let a = arm.step(&mut world.bodies, &mut world.multibody_joints, t, &mut ctrl)?;
        clamped += a.clamped;
        world.step();
        max_err = max_err.max(ctrl.err.0);
        sum_err += ctrl.err.0;
        if (k + 1) % 500 == 0 {
            arm.contacts(&world.narrow_phase, &world.colliders, dt, &mut contacts);
            let touching: Vec<String> = contacts
                .iter()
                .filter(|c| c.other == ContactBody::External && c.force > 0.0)
                .filter_map(|c| c.link().map(|l| model.link(l).name.clone()))
                .collect::<std::collections::BTreeSet<_>>()
                .into_iter()
                .collect();
            let b = world.bodies[boxes[0]].translation();
            println!(
                "t = {:.1} s  tool error {:6.2} mm, {:5.2} mrad   pushed box moved {:6.1} mm   arm touching {:?}",
                t + dt,
                ctrl.err.0 * 1e3,
                ctrl.err.1 * 1e3,
                (b - pushed_start).length() * 1e3,
                touching
            );
        }
    }
    let b = world.bodies[boxes[0]].translation();
    let others: f64 = boxes[1..]
        .iter()
        .map(|h| world.bodies[*h].translation().z - (table_top + half_box))
        .fold(0.0, |m: f64, z| m.max(z.abs()));
    println!(
        "tracking error: mean {:.2} mm, max {:.2} mm; pushed box moved {:.1} mm along x; other boxes rest on the table (|Δz| ≤ {:.1} mm); {} clamped torques; {:.2} s wall for {:.1} s simulated",
        sum_err / steps as f64 * 1e3,
        max_err * 1e3,
        (pushed_start.x - b.x) * 1e3,
        others * 1e3,
        clamped,
        wall.elapsed().as_secs_f64(),
        steps as f64 * dt
    );
    Ok(())
}
