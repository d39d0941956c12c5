//! [`RapierEnv`]: the arm in a rapier world of its own, with obstacles and loose objects.

use std::collections::HashMap;

use crate::rapier::dynamics::{RigidBodyBuilder, RigidBodyHandle};
use crate::rapier::geometry::{ColliderBuilder, ColliderHandle};
use crate::rapier::pipeline::PhysicsWorld;
use nalgebra::{DMatrix, DVector, Isometry3, Vector3};
use singular_model::{urdf_rs, RobotModel};

use crate::contacts::collect_contacts;
use crate::convert::{pose_from_na, pose_to_na, real, vector_from_na, vector_to_na, wide};
use crate::environment::{check_state, fit};
use crate::limit_rows::LimitRows;
use crate::pair_filter::filter_arm_self_pairs;
use crate::shapes::check_friction;
use crate::{
    Actuation, ArmHandles, ArmOptions, Contact, ContactBody, DynamicObject, Environment,
    FlushDenormals, ObjectId, Obstacle, ObstacleId, Shape, SimError, StepReport,
};

/// Settings of the rapier engine. `Default` is what the runner uses; each field says why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RapierOptions {
    /// Time step (s). Default 1 ms: a 1 kHz control loop, one physics step per tick.
    pub dt: f64,
    /// Solver substeps per step (rapier's `num_solver_iterations`; the TGS-soft solver
    /// integrates the multibody once per substep with h = dt / substeps, so for contact-free
    /// motion 4 substeps at 1 ms behave as 1 substep at 0.25 ms). Default 4
    /// (rapier's default), chosen on the NTU arm (README, "Engine settings"):
    /// - contact-free dynamics are first order in h: tracking a 0.5 Hz joint trajectory, the gap
    ///   to the RK4 reference is 9.5e-5 rad after 2 s at 4 substeps, 4.7e-5 at 8;
    /// - the integrator is numerically dissipative, growing with h and joint speed: a free
    ///   swing inside the velocity limits (≤ 3 rad/s) keeps its energy to 0.13 % over 10 s at 4
    ///   substeps; a faster one (wrist at 12–20 rad/s) to 1.3 %, 0.75 %, 0.25 % at 2, 4, 8;
    /// - contacts are not the limit: a resting box's normal force equals its weight to 1e-6 at
    ///   any substep count, and the arm's impact penetration is 0.3 mm at 1, 0.17 mm at 4;
    /// - cost is linear: ~13, 20–27, 35–37, 63–80 µs per step at 1, 2, 4, 8 substeps (contact
    ///   free), i.e. ≤ 4 % of a core at 1 kHz for 4.
    pub substeps: usize,
    /// Projected Gauss–Seidel sweeps per substep (rapier's `num_internal_pgs_iterations`).
    /// Default 1 (rapier's). It matters for velocity commands: rapier does not warm-start
    /// multibody motor impulses, so a motor that must carry a static load (the base joint
    /// holding the arm against gravity) rebuilds it every substep, and one sweep leaves a
    /// steady velocity error (NTU arm, base joint: 4e-3 rad/s with 1 sweep, 1e-3 with 4,
    /// 3e-4 with 8). More sweeps cost proportionally more in every constraint, contacts
    /// included; torque commands and contact-free dynamics do not depend on it.
    pub pgs_iterations: usize,
    /// How the arm is built (limits, friction, velocity servo gain, root pose).
    pub arm: ArmOptions,
    /// Set FTZ/DAZ on the calling thread during each step (restored afterwards). Default `true`:
    /// a gravity-compensated, hovering arm otherwise runs ~2.4× slower on subnormal floats.
    pub flush_denormals: bool,
    /// Continuous collision detection (rapier's `max_ccd_substeps` 1 when on, 0 when off).
    /// Default `false`: the arm moves at most a few mm per 1 ms step (velocity limits ≤ 3 rad/s
    /// on links < 1 m), far below its link radii, so nothing can tunnel; with CCD on rapier
    /// still walks every body after each solve to decide that. Turn it on for fast, thin loose
    /// objects.
    pub ccd: bool,
    /// Build a joint-limit row only for joints within reach of their limit in the coming step
    /// (see the `limit_rows` module docs: exact up to a 25 rad/s jump of joint speed within one
    /// step). Default `true`; `false` gives rapier's own behaviour (a row per limited joint and
    /// substep), 9–11 % slower on the NTU arm.
    pub skip_idle_limit_rows: bool,
}

impl Default for RapierOptions {
    fn default() -> Self {
        RapierOptions {
            dt: 1e-3,
            substeps: 4,
            pgs_iterations: 1,
            arm: ArmOptions::default(),
            flush_denormals: true,
            ccd: false,
            skip_idle_limit_rows: true,
        }
    }
}

/// The arm as an f64 rapier multibody in a world of its own (Z up, gravity from the model).
///
/// Engine settings: gravity = the model's (−z), `contact_recycling` and `contact_clustering`
/// off (exact contact geometry and impulses on the reported points), CCD off unless
/// [`RapierOptions::ccd`], no pairs between two arm links ([`filter_arm_self_pairs`]), sleeping
/// off, fixed root,
/// zero armature, joint damping only from URDF `<dynamics>`. See [`ArmHandles::insert`] for how
/// the arm is built and the crate README for the reasons.
pub struct RapierEnv {
    world: PhysicsWorld,
    arm: ArmHandles,
    limit_rows: Option<LimitRows>,
    n_links: usize,
    time: f64,
    flush_denormals: bool,
    obstacles: Vec<ColliderHandle>,
    objects: Vec<RigidBodyHandle>,
    others: HashMap<ColliderHandle, ContactBody>,
    contacts: Vec<Contact>,
    actuation: Actuation,
    q_good: DVector<f64>,
    qd_good: DVector<f64>,
    q_tmp: DVector<f64>,
    qd_tmp: DVector<f64>,
}

impl RapierEnv {
    /// Builds the world and inserts the arm of `model` (parsed from `robot`) at q = 0, q̇ = 0.
    pub fn new(
        robot: &urdf_rs::Robot,
        model: &RobotModel,
        options: &RapierOptions,
    ) -> Result<Self, SimError> {
        if !(options.dt.is_finite() && options.dt > 0.0) {
            return Err(SimError::InvalidOption {
                name: "dt",
                message: format!("must be finite and > 0 (got {})", options.dt),
            });
        }
        if options.pgs_iterations == 0 {
            return Err(SimError::InvalidOption {
                name: "pgs_iterations",
                message: "must be ≥ 1".into(),
            });
        }
        if options.substeps == 0 {
            return Err(SimError::InvalidOption {
                name: "substeps",
                message: "must be ≥ 1".into(),
            });
        }
        let mut world = PhysicsWorld::new();
        // the model's gravity is given in its root frame
        world.gravity = vector_from_na(&(options.arm.world_from_root.rotation * model.gravity()));
        let p = &mut world.integration_parameters;
        p.dt = real(options.dt);
        p.num_solver_iterations = options.substeps;
        p.num_internal_pgs_iterations = options.pgs_iterations;
        p.contact_recycling = false;
        p.contact_clustering = false;
        p.max_ccd_substeps = usize::from(options.ccd);
        let arm = ArmHandles::insert(
            robot,
            model,
            &mut world.bodies,
            &mut world.colliders,
            &mut world.multibody_joints,
            &options.arm,
        )?;
        filter_arm_self_pairs(&arm, &mut world.colliders);
        let limit_rows = if options.skip_idle_limit_rows {
            Some(LimitRows::new(&arm, &mut world.multibody_joints)?)
        } else {
            None
        };
        let n = model.dof();
        let mut env = RapierEnv {
            world,
            arm,
            limit_rows,
            n_links: model.links().len(),
            time: 0.0,
            flush_denormals: options.flush_denormals,
            obstacles: Vec::new(),
            objects: Vec::new(),
            others: HashMap::new(),
            contacts: Vec::new(),
            actuation: Actuation::default(),
            q_good: DVector::zeros(n),
            qd_good: DVector::zeros(n),
            q_tmp: DVector::zeros(n),
            qd_tmp: DVector::zeros(n),
        };
        env.arm.read_state(
            &env.world.multibody_joints,
            &mut env.q_good,
            &mut env.qd_good,
        )?;
        Ok(env)
    }

    /// Adds a static obstacle (a parentless, fixed collider).
    pub fn add_obstacle(&mut self, obstacle: &Obstacle) -> Result<ObstacleId, SimError> {
        let (shape, fix) = obstacle.shape.to_rapier("obstacle")?;
        let friction = check_friction("obstacle", obstacle.friction)?;
        let co = ColliderBuilder::new(shape)
            .position(pose_from_na(&obstacle.pose) * fix)
            .friction(real(friction))
            .build();
        let h = self.world.colliders.insert(co);
        let id = ObstacleId(self.obstacles.len());
        self.obstacles.push(h);
        self.others.insert(h, ContactBody::Obstacle(id));
        Ok(id)
    }

    /// Adds a loose rigid object (uniform density giving `mass`; never sleeps).
    pub fn add_dynamic_object(&mut self, object: &DynamicObject) -> Result<ObjectId, SimError> {
        if matches!(object.shape, Shape::HalfSpace { .. }) {
            return Err(SimError::InvalidObject {
                what: "dynamic object",
                message: "a half-space cannot be dynamic".into(),
            });
        }
        if !(object.mass.is_finite() && object.mass > 0.0) {
            return Err(SimError::InvalidObject {
                what: "dynamic object",
                message: format!("mass must be finite and > 0 (got {})", object.mass),
            });
        }
        let (shape, fix) = object.shape.to_rapier("dynamic object")?;
        let friction = check_friction("dynamic object", object.friction)?;
        let body = self.world.bodies.insert(
            RigidBodyBuilder::dynamic()
                .pose(pose_from_na(&object.pose))
                .can_sleep(false),
        );
        let co = ColliderBuilder::new(shape)
            .position(fix)
            .mass(real(object.mass))
            .friction(real(friction))
            .build();
        let h = self
            .world
            .colliders
            .insert_with_parent(co, body, &mut self.world.bodies);
        let id = ObjectId(self.objects.len());
        self.objects.push(body);
        self.others.insert(h, ContactBody::Object(id));
        Ok(id)
    }

    /// World pose of a loose object.
    pub fn object_pose(&self, id: ObjectId) -> Option<Isometry3<f64>> {
        let h = self.objects.get(id.0)?;
        self.world
            .bodies
            .get(*h)
            .map(|rb| pose_to_na(rb.position()))
    }

    /// Linear and angular velocity of a loose object (world frame; linear at its centre of
    /// mass).
    pub fn object_velocity(&self, id: ObjectId) -> Option<(Vector3<f64>, Vector3<f64>)> {
        let h = self.objects.get(id.0)?;
        self.world
            .bodies
            .get(*h)
            .map(|rb| (vector_to_na(rb.linvel()), vector_to_na(rb.angvel())))
    }

    /// The arm's handles (collider ↔ link map, bodies, ...).
    pub fn arm(&self) -> &ArmHandles {
        &self.arm
    }

    /// Escape hatch: the whole rapier world (read only).
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// Escape hatch: the whole rapier world. Changing the arm's bodies or joints through it
    /// voids every guarantee of this type.
    pub fn world_mut(&mut self) -> &mut PhysicsWorld {
        &mut self.world
    }

    /// The joint-space mass matrix seen through rapier, model order (see
    /// [`ArmHandles::mass_matrix`]). Allocates; for tests and diagnostics.
    pub fn mass_matrix(&mut self, out: &mut DMatrix<f64>) -> Result<(), SimError> {
        self.arm
            .mass_matrix(&self.world.bodies, &mut self.world.multibody_joints, out)
    }

    /// `(held command, state) => rapier's inputs`: what [`Environment::step`] does before
    /// rapier's pipeline: rebuild the torque pairs about the current joint axes and switch the
    /// joint-limit rows on for the joints within reach of a limit. Public for profiling
    /// (`cargo bench -p singular-sim --bench step_profile`); [`Environment::step`] calls it.
    pub fn prepare_step(&mut self) -> Result<(), SimError> {
        self.arm
            .refresh(&mut self.world.bodies, &self.world.multibody_joints)?;
        if let Some(rows) = &mut self.limit_rows {
            rows.update(
                &self.arm,
                &mut self.world.multibody_joints,
                self.q_good.as_slice(),
                self.qd_good.as_slice(),
                wide(self.world.integration_parameters.dt),
            )?;
        }
        Ok(())
    }

    /// Puts the arm back to the last finite state after a failed step.
    fn restore(&mut self) {
        for h in self.arm.bodies() {
            if let Some(rb) = self.world.bodies.get_mut(*h) {
                if !rb.is_enabled() {
                    rb.set_enabled(true);
                }
            }
        }
        let _ = self.arm.set_state(
            &mut self.world.bodies,
            &mut self.world.multibody_joints,
            &self.q_good,
            &self.qd_good,
        );
    }
}

impl Environment for RapierEnv {
    fn dof(&self) -> usize {
        self.arm.dof()
    }

    fn read_state(&self, q: &mut DVector<f64>, qd: &mut DVector<f64>) {
        let n = self.arm.dof();
        fit(q, n);
        fit(qd, n);
        if self
            .arm
            .read_state(&self.world.multibody_joints, q, qd)
            .is_err()
        {
            // the arm's handles always resolve in our own world; keep the last good state
            q.copy_from(&self.q_good);
            qd.copy_from(&self.qd_good);
        }
    }

    fn set_state(&mut self, q: &DVector<f64>, qd: &DVector<f64>) -> Result<(), SimError> {
        let n = self.arm.dof();
        check_state("q", q, n)?;
        check_state("qd", qd, n)?;
        self.arm.set_state(
            &mut self.world.bodies,
            &mut self.world.multibody_joints,
            q,
            qd,
        )?;
        self.q_good.copy_from(q);
        self.qd_good.copy_from(qd);
        // contacts are refreshed by the next step
        self.contacts.clear();
        Ok(())
    }

    fn apply_torques(&mut self, tau: &[f64]) -> Result<Actuation, SimError> {
        let a = self.arm.apply_torques(
            &mut self.world.bodies,
            &mut self.world.multibody_joints,
            tau,
        )?;
        self.actuation = a;
        Ok(a)
    }

    fn apply_velocities(&mut self, qd_cmd: &[f64]) -> Result<Actuation, SimError> {
        let a = self.arm.apply_velocities(
            &mut self.world.bodies,
            &mut self.world.multibody_joints,
            qd_cmd,
        )?;
        self.actuation = a;
        Ok(a)
    }

    /// `(held command) => (q, q̇, contacts)` after `dt`: [`RapierEnv::prepare_step`] (torque
    /// pairs about the current axes, limit rows), one `PhysicsPipeline::step`, a health check,
    /// then the contact list.
    fn step(&mut self) -> Result<StepReport, SimError> {
        let _ftz = self.flush_denormals.then(FlushDenormals::new);
        let t0 = self.time;
        self.prepare_step()?;
        self.world.step();

        // health: rapier quarantines non-finite bodies; we also check the joint state
        let arm_quarantined = self
            .world
            .quarantine()
            .bodies()
            .iter()
            .any(|h| self.arm.bodies().contains(h));
        let read = self.arm.read_state(
            &self.world.multibody_joints,
            &mut self.q_tmp,
            &mut self.qd_tmp,
        );
        let bad_joint = self
            .q_tmp
            .iter()
            .zip(self.qd_tmp.iter())
            .position(|(q, v)| !q.is_finite() || !v.is_finite());
        if arm_quarantined || read.is_err() || bad_joint.is_some() {
            self.restore();
            self.contacts.clear();
            return Err(SimError::NonFiniteState {
                time: t0,
                joint: bad_joint.unwrap_or(usize::MAX),
            });
        }
        self.q_good.copy_from(&self.q_tmp);
        self.qd_good.copy_from(&self.qd_tmp);
        self.time = t0 + wide(self.world.integration_parameters.dt);

        let arm = &self.arm;
        let others = &self.others;
        collect_contacts(
            &self.world.narrow_phase,
            &self.world.colliders,
            wide(self.world.integration_parameters.dt),
            |h| {
                arm.collider_link(h)
                    .map(ContactBody::Link)
                    .or_else(|| others.get(&h).copied())
            },
            &mut self.contacts,
        );
        let max_depth = self.contacts.iter().fold(0.0_f64, |d, c| d.max(c.depth));
        Ok(StepReport {
            time: self.time,
            actuation: self.actuation,
            contacts: self.contacts.len(),
            max_depth,
        })
    }

    fn time(&self) -> f64 {
        self.time
    }

    fn dt(&self) -> f64 {
        wide(self.world.integration_parameters.dt)
    }

    fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    fn world_from_links(&self, out: &mut [Isometry3<f64>]) {
        let n = self.n_links.min(out.len());
        self.arm.world_from_links(&self.world.bodies, &mut out[..n]);
    }

    fn applied_torques(&self) -> Option<&[f64]> {
        self.arm.applied_torques()
    }
}
