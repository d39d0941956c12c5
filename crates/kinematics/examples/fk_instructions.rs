//! A fixed number of FK + tip Jacobian calls on the NTU arm (`forward_kinematics` then
//! `tip_jacobian`, the `fk_jacobian` stage of `singular bench`), for counting instructions with
//! callgrind: the machine's timings are too noisy for small differences, instruction counts are
//! exact and repeatable. Prints the sum of every Jacobian entry over the calls, so two builds can
//! be checked for identical results as well.
//!
//! ```sh
//! cargo build --release -p singular-kinematics --example fk_instructions
//! for n in 10000 30000; do valgrind --tool=callgrind --callgrind-out-file=/tmp/cg.$n \
//!   target/release/examples/fk_instructions $n; done
//! # instructions per call = (total at 30000 − total at 10000) / 20000
//! ```
//!
//! The file uses only public API that predates it, so it can be copied into an older checkout to
//! count the same loop there.

use std::hint::black_box;
use std::path::Path;

use nalgebra::DVector;
use singular_kinematics::{forward_kinematics, tip_jacobian, KinematicsData};
use singular_model::{ModelOptions, RobotModel};

fn main() {
    let Some(n) = std::env::args()
        .nth(1)
        .and_then(|s| s.parse::<usize>().ok())
    else {
        eprintln!("usage: fk_instructions N");
        std::process::exit(2)
    };
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let model = RobotModel::from_file(
        root.join("robots/ntu_arm/ntu_arm.urdf"),
        &ModelOptions::default(),
    )
    .expect("model");
    let mut kin = KinematicsData::new(&model);
    // the quick bench's q, nudged every call as bench/peers_cpp.cpp nudges Pinocchio's
    let dof = model.dof();
    let q0 = DVector::from_iterator(dof, (0..dof).map(|i| -(0.3 + 0.1 * i as f64)));
    let mut q = q0.clone();
    let mut sum = 0.0;
    for k in 0..n {
        q[0] = q0[0] + 1e-9 * (k % 1000) as f64;
        forward_kinematics(&model, &mut kin, black_box(&q));
        tip_jacobian(&model, &mut kin);
        sum += black_box(&kin.jacobian).sum();
    }
    println!("{n} calls, sum of J entries {sum:.17e}");
}
