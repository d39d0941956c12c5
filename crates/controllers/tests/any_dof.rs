//! Pins that every controller kind builds with its default spec (or refuses in one line) and
//! ticks to a finite command without panicking on arms of 1 to 9 joints on the full 6-row task:
//! fewer joints than task rows, as many, and more.

use nalgebra::DVector;
use singular_control::{goal::GoalSpec, spec::ControllerSpec, stack::ControlStack};

/// The default spec of every kind, plus the type-II paper law.
fn specs() -> Vec<(String, ControllerSpec)> {
    let mut out: Vec<(String, ControllerSpec)> = ControllerSpec::KINDS
        .iter()
        .map(|k| {
            (
                k.to_string(),
                ControllerSpec::default_for(k).expect("a kind"),
            )
        })
        .collect();
    let paper: ControllerSpec =
        toml::from_str("kind = \"osc_type2\"\nvariant = \"paper\"").expect("paper spec");
    out.push(("osc_type2_paper".into(), paper));
    out
}

/// SplitMix64 in [-1, 1).
fn uniform(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

#[test]
fn every_kind_ticks_finite_commands_on_arms_of_any_dof() {
    let goal: GoalSpec =
        toml::from_str("kind = \"line\"\nto = [0.2, 0.1, 0.5]\nduration = 0.5").expect("goal");
    let mut seed = 17u64;
    let mut ticked = 0usize;
    for n in 1..=9 {
        let model = singular_model::sample::serial_chain(n);
        for (label, spec) in specs() {
            let q0 = DVector::zeros(n);
            let mut stack = match ControlStack::from_specs(&model, &spec, &goal, &q0, 1e-3) {
                Ok(s) => s,
                Err(e) => {
                    // refusing is allowed (the adjoint method needs a square task), in one line
                    let msg = e.to_string();
                    assert!(
                        !msg.is_empty() && !msg.contains('\n'),
                        "{label} n={n}: {msg}"
                    );
                    assert!(
                        label == "sc_adjoint" && n != 6,
                        "{label} n={n} refused: {msg}"
                    );
                    continue;
                }
            };
            for step in 0..200 {
                // every 4th state exactly at q = 0 (singular for most of these chains), the
                // others random, with random velocities
                let q = DVector::from_fn(n, |_, _| {
                    if step % 4 == 0 {
                        0.0
                    } else {
                        3.0 * uniform(&mut seed)
                    }
                });
                let qd = DVector::from_fn(n, |_, _| 2.0 * uniform(&mut seed));
                let sol = stack.tick(step as f64 * 1e-3, &q, &qd);
                assert!(
                    sol.command.iter().all(|c| c.is_finite()),
                    "{label} n={n} step {step}: {:?}",
                    sol.command
                );
                ticked += 1;
            }
        }
    }
    // every kind but the adjoint method built and ticked on every arm
    let kinds = specs().len();
    assert!(
        ticked >= (kinds - 1) * 9 * 200,
        "{ticked} ticks of {kinds} kinds"
    );
}
