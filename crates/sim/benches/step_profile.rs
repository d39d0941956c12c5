//! Where one rapier step of the NTU arm goes, outside rapier's pipeline (our torque pairs and
//! limit rows, `PhysicsPipeline::step`, state read-back, contact collection) and the pair
//! counts rapier works through, in two states: a gravity-compensated hover (free) and the arm
//! resting on a table (contact). The stages inside `PhysicsPipeline::step` are split by
//! sampling it with `perf` (bench/RESULTS.md, "The rapier step: profile and cuts").
//!
//! `cargo bench -p singular-sim --bench step_profile [-- seconds]`; `SINGULAR_PROFILE_STATE=free|contact`
//! runs one state only (for `perf record`).

mod common;

use std::hint::black_box;
use std::time::{Duration, Instant};

use common::{ntu, rest_on_table, Q0};
use nalgebra::DVector;
use singular_kinematics::{coriolis_and_gravity, forward_kinematics, DynamicsData, KinematicsData};
use singular_model::{RobotModel, UrdfSource};
use singular_sim::rapier::geometry::InteractionGroups;
use singular_sim::{Contact, Environment, RapierEnv, RapierOptions};

/// The arm at `Q0`: held there by g(q0) (free), or fallen onto a table (contact).
fn env(src: &UrdfSource, model: &RobotModel, contact: bool, options: &RapierOptions) -> RapierEnv {
    let mut env = RapierEnv::new(&src.robot, model, options).expect("env");
    let q0 = DVector::from_row_slice(&Q0);
    env.set_state(&q0, &DVector::zeros(6)).expect("state");
    if contact {
        rest_on_table(&mut env);
    } else {
        let mut kin = KinematicsData::new(model);
        let mut dy = DynamicsData::new(model);
        forward_kinematics(model, &mut kin, &q0);
        coriolis_and_gravity(model, &kin, &mut dy, &DVector::zeros(6));
        env.apply_torques(dy.gravity.as_slice()).expect("torques");
    }
    env
}

/// Per-step times (µs) of the parts, each the smallest mean over 20-step batches: on a shared
/// machine a batch that was preempted is slower, never faster.
#[derive(Clone, Copy)]
struct Parts {
    refresh: f64,
    pipeline: f64,
    read_back: f64,
    contacts: f64,
    whole: f64,
}

const BATCH: u32 = 20;

/// The parts of `RapierEnv::step`, taken apart with the public API in the same order.
fn profile(env: &mut RapierEnv, seconds: f64, restart: Option<&DVector<f64>>) -> Parts {
    let mut best = [f64::INFINITY; 5];
    let (mut q, mut qd) = (DVector::zeros(6), DVector::zeros(6));
    let mut contacts: Vec<Contact> = Vec::with_capacity(64);
    let zero = DVector::zeros(6);
    let arm = env.arm().clone();
    let end = Instant::now() + Duration::from_secs_f64(seconds);
    let mut whole_turn = false;
    while Instant::now() < end {
        let mut sum = [Duration::ZERO; 4];
        if whole_turn {
            // the whole `Environment::step`, same state
            let t = Instant::now();
            for _ in 0..BATCH {
                black_box(env.step().expect("step"));
            }
            best[4] = best[4].min(t.elapsed().as_secs_f64() * 1e6 / f64::from(BATCH));
        } else {
            for _ in 0..BATCH {
                let t1 = Instant::now();
                env.prepare_step().expect("prepare");
                let t2 = Instant::now();
                let w = env.world_mut();
                w.step();
                let t3 = Instant::now();
                arm.read_state(&w.multibody_joints, &mut q, &mut qd)
                    .expect("read");
                black_box(q.iter().chain(qd.iter()).all(|x| x.is_finite()));
                let t4 = Instant::now();
                let dt = w.integration_parameters.dt;
                arm.contacts(&w.narrow_phase, &w.colliders, dt, &mut contacts);
                let t5 = Instant::now();
                sum[0] += t2 - t1;
                sum[1] += t3 - t2;
                sum[2] += t4 - t3;
                sum[3] += t5 - t4;
            }
            for (b, s) in best.iter_mut().zip(sum) {
                *b = b.min(s.as_secs_f64() * 1e6 / f64::from(BATCH));
            }
        }
        whole_turn = !whole_turn;
        if let Some(q0) = restart {
            env.set_state(q0, &zero).expect("restart");
        }
    }
    Parts {
        refresh: best[0],
        pipeline: best[1],
        read_back: best[2],
        contacts: best[3],
        whole: best[4],
    }
}

/// (contact pairs in the narrow phase, pairs between two arm links, pairs with contacts).
fn pairs(env: &RapierEnv) -> (usize, usize, usize) {
    let w = env.world();
    let arm = env.arm();
    let (mut all, mut arm_arm, mut touching) = (0, 0, 0);
    for pair in w.narrow_phase.contact_pairs() {
        all += 1;
        if arm.collider_link(pair.collider1).is_some()
            && arm.collider_link(pair.collider2).is_some()
        {
            arm_arm += 1;
        }
        if pair.has_any_active_contact() {
            touching += 1;
        }
    }
    (all, arm_arm, touching)
}

/// The configurations compared: rapier's defaults for what we cut (CCD on, arm-arm pairs, a
/// limit row per joint and substep), what ships, and what ships without joint limits at all.
const CONFIGS: [&str; 3] = ["before", "shipped", "no_limits"];

fn configured(src: &UrdfSource, model: &RobotModel, contact: bool, config: &str) -> RapierEnv {
    let mut options = RapierOptions {
        ccd: config == "before",
        skip_idle_limit_rows: config != "before",
        ..Default::default()
    };
    options.arm.joint_limits = config != "no_limits";
    let mut e = env(src, model, contact, &options);
    if config == "before" {
        let arm = e.arm().clone();
        let w = e.world_mut();
        for (h, _) in arm.colliders() {
            if let Some(co) = w.colliders.get_mut(*h) {
                co.set_collision_groups(InteractionGroups::all());
            }
        }
        // let the broad phase find the pairs again
        for _ in 0..10 {
            e.step().expect("step");
        }
    }
    e
}

fn main() {
    let seconds: f64 = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(2.0);
    let only = std::env::var("SINGULAR_PROFILE_STATE").ok();
    let only_config = std::env::var("SINGULAR_PROFILE_CONFIG").ok();
    let (src, model) = ntu();
    println!(
        "{:8} {:10} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}  pairs (all / arm-arm / touching)",
        "state", "config", "pre µs", "step µs", "read µs", "contacts", "sum µs", "env.step"
    );
    for (name, contact) in [("free", false), ("contact", true)] {
        if only.as_deref().is_some_and(|o| o != name) {
            continue;
        }
        for config in CONFIGS {
            if only_config.as_deref().is_some_and(|o| o != config) {
                continue;
            }
            let mut e = configured(&src, &model, contact, config);
            let q0 = DVector::from_row_slice(&Q0);
            let p = profile(&mut e, seconds, (!contact).then_some(&q0));
            let (all, arm_arm, touching) = pairs(&e);
            let sum = p.refresh + p.pipeline + p.read_back + p.contacts;
            println!(
                "{name:8} {config:10} {:9.2} {:9.2} {:9.2} {:9.2} {:9.2} {:9.2}  {all} / {arm_arm} / {touching}",
                p.refresh, p.pipeline, p.read_back, p.contacts, sum, p.whole,
            );
        }
    }
}
