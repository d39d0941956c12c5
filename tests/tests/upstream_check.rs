//! Pins (behind `--features rapier-upstream-check`, the README's second test command, run by
//! CI): the patched rapier's multibody mass
//! matrices (`vendor/rapier3d-f64`, `update_mass_matrix`) equal upstream rapier 0.36.1's,
//! computed on a clone of the same multibody at every substep, to 1e-14 of the largest entry:
//! on all four test robots released from random raised poses (the wrist whips at tens of
//! rad/s) and with the NTU arm falling onto a table and resting on it.
//!
//! `cargo test --release -p singular-tests --features rapier-upstream-check --test upstream_check -- --nocapture`
#![cfg(feature = "rapier-upstream-check")]

#[path = "../../crates/sim/tests/common/mod.rs"]
mod common;

use common::{load, ntu_over_table, Lcg, ROBOTS};
use nalgebra::DVector;
use singular_sim::rapier::dynamics::upstream_check;
use singular_sim::{Environment, RapierEnv, RapierOptions};

#[test]
fn patched_mass_matrices_match_upstream() {
    let mut rng = Lcg(404);
    for rel in ROBOTS {
        let (src, model) = load(rel);
        for _ in 0..3 {
            let mut env = RapierEnv::new(&src.robot, &model, &RapierOptions::default()).unwrap();
            let q = rng.q(&model);
            env.set_state(&q, &DVector::zeros(model.dof())).unwrap();
            for _ in 0..1000 {
                env.step().unwrap();
            }
        }
    }
    // contact: the NTU arm falls onto a table and rests there
    let (mut env, _) = ntu_over_table(&RapierOptions::default());
    for _ in 0..2000 {
        env.step().unwrap();
    }
    let s = upstream_check::stats();
    println!(
        "{} mass-matrix updates compared: max |patched − upstream| {:.2e} of the largest entry; velocity-dependent part up to {:.2e} of it",
        s.calls, s.max_rel_diff, s.max_velocity_share
    );
    // one update per substep (4 per step) of every step above
    let steps = ROBOTS.len() * 3 * 1000 + 2000;
    assert!(
        s.calls >= 4 * steps as u64,
        "only {} updates compared",
        s.calls
    );
    // the comparison saw the velocity-dependent terms, not only M
    assert!(s.max_velocity_share > 1e-4, "{s:?}");
    assert!(s.max_rel_diff <= 1e-14, "{s:?}");
}
