//! Prints the RMS/max position error table of every controller on the stand-in scenarios of
//! theory §6.5 (NTU arm, ideal variant, the control stack on `singular_sim::IdealEnv` at 1 kHz with joint stops).
//!
//! `cargo run --release -p singular-tests --example stand_in_table [-- trace KIND SCENARIO]`

#[path = "../tests/common/mod.rs"]
mod common;

use common::plant::Plant;
use common::stand_in::{self, Scenario};
use nalgebra::DVector;
use singular_control::spec::ControllerSpec;
use singular_model::{ModelOptions, RobotModel};

fn main() {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../robots/ntu_arm/ntu_arm_ideal.urdf");
    let model = RobotModel::from_file(path, &ModelOptions::default()).expect("NTU arm");
    let scenarios: Vec<Scenario> = vec![
        stand_in::boundary(&model, 0.05).unwrap(),
        stand_in::internal_y(&model).unwrap(),
        stand_in::internal_aligned(&model).unwrap(),
        stand_in::internal_x(&model).unwrap(),
    ];
    let args: Vec<String> = std::env::args().collect();
    let trace = args.get(1).map(|s| s == "trace").unwrap_or(false);
    println!(
        "{:4} {:16} {:>10} {:>10}  modes",
        "scen", "controller", "RMS [m]", "max [m]"
    );
    for (si, sc) in scenarios.iter().enumerate() {
        for kind in ControllerSpec::KINDS {
            if trace
                && (args.get(2).map(String::as_str) != Some(kind)
                    || args.get(3).and_then(|s| s.parse::<usize>().ok()) != Some(si))
            {
                continue;
            }
            let spec = ControllerSpec::default_for(kind).unwrap();
            let ctrl = spec.build(&model).unwrap();
            let log = Plant::new(&model, ctrl, sc.goal.clone()).run(
                &sc.q0,
                &DVector::zeros(6),
                sc.duration,
            );
            let modes: Vec<String> = log
                .transitions
                .iter()
                .map(|(t, tr)| format!("{t:.3}:{}", tr.to.name()))
                .collect();
            println!(
                "{:4} {kind:16} {:10.6} {:10.6}  {}",
                sc.name,
                log.rms(),
                log.max_position_error(),
                modes.join(" ")
            );
            if trace {
                for k in log.ticks.iter().step_by(10) {
                    let q: Vec<String> =
                        k.q.iter()
                            .map(|x| format!("{:7.2}", x.to_degrees()))
                            .collect();
                    println!(
                        "{:.3} {:18} e {:.5} σ̃ {:.4} ind {:.4} q [{}]",
                        k.t,
                        k.status.name(),
                        k.position_error,
                        k.sigma_min_scaled,
                        k.boundary_indicator,
                        q.join(" ")
                    );
                }
            }
        }
    }
}
