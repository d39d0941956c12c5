//! Pins zero allocations in the closed loop after warm-up: sense → kinematics → analysis →
//! control → actuate → step on the ideal engine, for every controller kind, with a counting
//! global allocator.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicU64, Ordering};

use controllers::{CommandKind, ControllerSpec, GoalSpec, StepContext, Trajectory};
use kinematics::{update_kinematics, KinematicsData};
use nalgebra::DVector;
use robot_model::{ModelOptions, RobotModel};
use sim::{Command, Environment, IdealEnv, IdealOptions};
use singular_tests::workspace_root;
use singularity::{analyze, AnalysisParams, SingularityData};

struct Counting;
static ALLOCS: AtomicU64 = AtomicU64::new(0);
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(p, l, n) }
    }
}
#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn closed_loop_allocates_nothing_after_warm_up() {
    let model = RobotModel::from_file(
        workspace_root().join("robots/ntu_arm/ntu_arm_ideal.urdf"),
        &ModelOptions::default(),
    )
    .unwrap();
    let n = model.dof();
    let params = AnalysisParams::for_model(&model);
    for kind in ControllerSpec::KINDS {
        let spec: ControllerSpec = toml::from_str(&format!("kind = \"{kind}\"")).unwrap();
        let mut ctrl = spec.build(&model).unwrap();
        let mut env = IdealEnv::new(&model, &IdealOptions { dt: 1e-3 }).unwrap();
        // start near the shoulder singularity and move through it
        let q0 = DVector::from_vec(vec![0.0, 0.08, 0.0, -1.5, 0.1, 0.0]);
        env.set_state(&q0, &DVector::zeros(n)).unwrap();
        let mut q = DVector::zeros(n);
        let mut qd = DVector::zeros(n);
        let mut kin = KinematicsData::new(&model);
        let mut sdata = SingularityData::new(&model, ctrl.task());
        env.read_state(&mut q, &mut qd);
        update_kinematics(&model, &mut kin, &q, &qd);
        let p = kin.world_from_tip.translation.vector;
        let goal_spec: GoalSpec = toml::from_str(&format!(
            "kind = \"line\"\nto = [{}, {}, {}]\nduration = 1.0",
            p.x,
            p.y + 0.05,
            p.z
        ))
        .unwrap();
        let goal = goal_spec.build(&model, &kin.world_from_tip).unwrap();
        let mut tick = |k: usize, env: &mut IdealEnv| {
            env.read_state(&mut q, &mut qd);
            update_kinematics(&model, &mut kin, &q, &qd);
            analyze(&model, &kin, &params, &mut sdata);
            let ctx = StepContext {
                model: &model,
                kin: &kin,
                analysis: &sdata,
                analysis_params: &params,
                goal: &goal,
                t: k as f64 * 1e-3,
                dt: 1e-3,
            };
            let sol = ctrl.step(&ctx);
            let cmd = match sol.kind {
                CommandKind::JointTorque => Command::Torques(sol.command.as_slice()),
                CommandKind::JointVelocity => Command::Velocities(sol.command.as_slice()),
            };
            let _ = env.apply(cmd);
            let _ = env.step();
            let _ = goal.sample(0.0);
        };
        for k in 0..50 {
            tick(k, &mut env);
        }
        let before = ALLOCS.load(Ordering::Relaxed);
        for k in 50..1050 {
            tick(k, &mut env);
        }
        let after = ALLOCS.load(Ordering::Relaxed);
        assert_eq!(
            after - before,
            0,
            "{kind}: {} allocations in 1000 closed-loop steps",
            after - before
        );
    }
}
