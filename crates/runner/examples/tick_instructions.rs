//! A fixed number of control ticks with nothing else in the loop, for counting instructions
//! with callgrind (the machine's timings are too noisy for small differences; instruction
//! counts are exact and repeatable). Prints the sum of the first command entry and the count
//! of each status, so two builds can be checked for identical results as well.
//!
//! ```sh
//! cargo build --release -p singular-runner --example tick_instructions
//! for n in 1000 3000; do valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.$n \
//!   target/release/examples/tick_instructions $n osc_type2 trajectory; done
//! # instructions per tick = (total at 3000 − total at 1000) / 2000
//! ```
//!
//! `trajectory` ticks along the 1 kHz joint trajectory of `closed_loop/controller`
//! (`crates/runner/benches/closed_loop.rs`, NTU arm); `fixed` ticks at the fixed state of the
//! `ntu/* full step` benches (`crates/controllers/benches/controllers.rs`, ideal NTU arm). The
//! file uses only public API that predates it, so it can be copied into an older checkout to
//! count the same loop there.

use std::collections::BTreeMap;
use std::path::Path;

use nalgebra::DVector;
use singular_control::{goal::GoalSpec, spec::ControllerSpec, stack::ControlStack};
use singular_kinematics::{update_kinematics, KinematicsData};
use singular_model::{ModelOptions, RobotModel};

const USAGE: &str = "usage: tick_instructions N KIND trajectory|fixed";

/// Prints the usage and exits 2.
fn usage_exit() -> ! {
    eprintln!("{USAGE}");
    std::process::exit(2)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args
        .next()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| usage_exit());
    let kind = args.next().unwrap_or_else(|| usage_exit());
    let mode = args.next().unwrap_or_else(|| usage_exit());
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let (urdf, states) = match mode.as_str() {
        "trajectory" => {
            let q0 = DVector::from_vec(vec![0.3, 0.7, -0.4, -1.2, 0.5, 0.2]);
            let dir = DVector::from_vec(vec![0.8, -0.5, 0.9, 0.6, -1.0, 0.7]);
            let w = 2.0 * std::f64::consts::PI;
            let states: Vec<_> = (0..1000)
                .map(|k| {
                    let t = k as f64 * 1e-3;
                    (&q0 + &dir * (w * t).sin(), &dir * (w * (w * t).cos()))
                })
                .collect();
            ("robots/ntu_arm/ntu_arm.urdf", states)
        }
        "fixed" => {
            let q = DVector::from_vec(vec![0.3, 0.7, -0.4, -1.2, 0.5, 0.2]);
            let qd = DVector::from_vec(vec![0.1, -0.2, 0.3, 0.1, -0.1, 0.2]);
            ("robots/ntu_arm/ntu_arm_ideal.urdf", vec![(q, qd)])
        }
        _ => usage_exit(),
    };
    let model = RobotModel::from_file(root.join(urdf), &ModelOptions::default()).expect("model");
    let mut kin = KinematicsData::new(&model);
    update_kinematics(&model, &mut kin, &states[0].0, &states[0].1);
    // a world-frame line 5 cm along x from the tip position at the start, over 1 s
    let p = kin.world_from_tip.translation.vector;
    let goal: GoalSpec = toml::from_str(&format!(
        "kind = \"line\"\nto = [{}, {}, {}]\nduration = 1.0",
        p.x + 0.05,
        p.y,
        p.z
    ))
    .expect("goal");
    let goal = goal.build(&model, &kin.world_from_tip).expect("goal");
    let ctrl = ControllerSpec::default_for(&kind)
        .unwrap_or_else(|| {
            eprintln!("unknown controller kind `{kind}`");
            usage_exit()
        })
        .build(&model)
        .expect("build");
    let mut stack = ControlStack::new(&model, ctrl, goal, 1e-3).expect("stack");
    let (mut sum, mut statuses) = (0.0, BTreeMap::new());
    for k in 1..=n {
        let (q, qd) = &states[k % states.len()];
        let sol = stack.tick(k as f64 * 1e-3, q, qd);
        sum += sol.command[0];
        *statuses.entry(sol.status.name()).or_insert(0usize) += 1;
    }
    println!("{sum:.17e} {statuses:?}");
}
