//! Pins P8: after construction, a control tick (`ControlStack::tick`: kinematics update,
//! singularity analysis and the controller step) neither allocates nor panics, for every controller kind, over 1000
//! steps on the NTU arm whose state passes near and through the shoulder (q2 = 0), wrist
//! (q5 = 90°) and boundary (q4 = 0) singularities. Also the test plant's tick
//! (the stack on `singular_sim::IdealEnv`: RK4 with joint stops), also on the arm given URDF
//! joint friction (the engine's friction stage).
//!
//! A counting global allocator counts allocations made on the test thread while armed.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

use common::*;
use nalgebra::{DVector, Rotation3, Vector3};
use singular_control::{
    goal::{Circle, Goal, Line, MinJerk, OrientationProfile, Waypoints},
    solution::Status,
    spec::ControllerSpec,
    stack::ControlStack,
};
use singular_kinematics::KinematicsData;

struct Counting;

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static ALLOCS: Cell<usize> = const { Cell::new(0) };
}

/// Total count over all threads (for information only).
static TOTAL: AtomicUsize = AtomicUsize::new(0);

fn count() {
    if ARMED.with(|a| a.get()) {
        ALLOCS.with(|c| c.set(c.get() + 1));
        TOTAL.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn armed<R>(f: impl FnOnce() -> R) -> (R, usize) {
    let before = ALLOCS.with(|c| c.get());
    ARMED.with(|a| a.set(true));
    let r = f();
    ARMED.with(|a| a.set(false));
    (r, ALLOCS.with(|c| c.get()) - before)
}

/// A joint path crossing q2 = 0, q5 = 90° and reaching q4 = 0 (straight), with its velocity.
fn path(k: usize, n: usize) -> (DVector<f64>, DVector<f64>) {
    let a = [0.3, -0.25, 0.1, -0.6, 1.3, 0.2];
    let b = [-0.2, 0.25, -0.1, 0.0, 1.85, -0.1];
    let tau = k as f64 / (n - 1) as f64;
    let q = DVector::from_iterator(6, (0..6).map(|i| a[i] + (b[i] - a[i]) * tau));
    let qd = DVector::from_iterator(6, (0..6).map(|i| (b[i] - a[i]) / (n as f64 * 1e-3)));
    (q, qd)
}

#[test]
fn no_allocation_in_kinematics_analysis_and_every_controller_step() {
    let model = ntu_ideal();
    let mut kin = KinematicsData::new(&model);
    let (q0, _) = path(0, 1000);
    singular_kinematics::forward_kinematics(&model, &mut kin, &q0);
    let start = kin.world_from_tip;
    let p = start.translation.vector;
    let r = start.rotation.to_rotation_matrix();
    let goals = [
        Goal::Waypoints(Waypoints::new(
            &[
                p,
                p + Vector3::new(0.3, 0.1, -0.2),
                p + Vector3::new(-0.1, 0.2, 0.1),
            ],
            &[0.4, 0.4],
            0.05,
            true,
            0.0,
            r,
        )),
        Goal::Circle(Circle::new(
            p,
            0.1,
            nalgebra::Unit::new_normalize(Vector3::new(0.0, 1.0, 1.0)),
            Vector3::x(),
            0.0,
            1.0,
            MinJerk {
                start: 0.0,
                duration: 1.0,
            },
            Rotation3::identity(),
        )),
        Goal::Line(Line {
            from: p,
            to: p + Vector3::new(0.5, 0.0, 0.0),
            timing: MinJerk {
                start: 0.0,
                duration: 0.5,
            },
            orientation: OrientationProfile::slerp(r, Rotation3::identity()),
        }),
    ];
    let mut statuses = std::collections::BTreeSet::new();
    for kind in ControllerSpec::KINDS {
        let spec = ControllerSpec::default_for(kind).unwrap();
        for goal in &goals {
            let ctrl = spec.build(&model).unwrap();
            let mut stack = ControlStack::new(&model, ctrl, goal.clone(), 1e-3).unwrap();
            let states: Vec<_> = (0..1000).map(|k| path(k, 1000)).collect();
            let mut seen = [false; Status::ALL.len()];
            let ((), n) = armed(|| {
                for (k, (q, qd)) in states.iter().enumerate() {
                    let sol = stack.tick(k as f64 * 1e-3, q, qd);
                    seen[sol.status.code() as usize] = true;
                    assert!(sol.command.iter().all(|x| x.is_finite()));
                }
            });
            assert_eq!(n, 0, "{kind}: {n} allocations in 1000 steps");
            for s in Status::ALL {
                if seen[s.code() as usize] {
                    statuses.insert((kind, s.name()));
                }
            }
        }
    }
    println!("statuses seen: {statuses:?}");
    for kind in ["osc_type2"] {
        for s in ["boundary_fold_back", "internal_collapsed"] {
            assert!(statuses.contains(&(kind, s)), "{kind} never reported {s}");
        }
    }
}

/// 1000 ticks of the test plant on `model` for each of `kinds` allocate nothing.
fn plant_allocates_nothing(model: &singular_model::RobotModel, kinds: &[&str], what: &str) {
    let sc = stand_in::boundary(model, 0.05).unwrap();
    for kind in kinds {
        let ctrl = ControllerSpec::default_for(kind)
            .unwrap()
            .build(model)
            .unwrap();
        let mut lp = plant::Plant::new(model, ctrl, sc.goal.clone());
        lp.set_state(&sc.q0, &DVector::zeros(6));
        let ((), n) = armed(|| {
            for k in 0..1000 {
                lp.tick(k as f64 * 1e-3);
            }
        });
        assert_eq!(n, 0, "{kind}: the ideal plant{what} allocated {n} times");
    }
}

#[test]
fn no_allocation_in_the_ideal_plant_tick() {
    plant_allocates_nothing(&ntu_ideal(), &["osc_type2", "dls"], "");
}

#[test]
fn no_allocation_in_the_ideal_plant_tick_with_friction() {
    // the engine's friction stage
    plant_allocates_nothing(
        &common::ntu_with_friction(),
        &["osc_type2", "osc_svf", "osc_dls", "osc"],
        " with friction",
    );
}
