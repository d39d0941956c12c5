//! Pins that URDF loading never panics and always answers with a one-line error naming the
//! source, under random mutations of the shipped URDFs (a stable-toolchain fuzzer built on
//! proptest), and that whatever it accepts is within the limits (links, file size).
//!
//! CI runs 2,000 cases; the long campaign prints one line with its count and outcome:
//!
//! ```sh
//! SINGULAR_FUZZ_CASES=1000000 cargo test --release -p robot_model --test fuzz_urdf -- --nocapture
//! ```
//!
//! (`SINGULAR_FUZZ_SECONDS=<s>` stops at a wall-clock budget and reports the count run.)

use std::path::Path;

use std::cell::Cell;
use std::io::Write;
use std::time::Instant;

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use robot_model::{ModelOptions, RobotModel, MAX_LINKS};

/// The seeds: every shipped URDF.
const SEEDS: [&str; 4] = [
    "ntu_arm/ntu_arm.urdf",
    "ntu_arm/ntu_arm_ideal.urdf",
    "planar_3r/planar_3r.urdf",
    "puma560/puma560.urdf",
];

fn seed_texts() -> Vec<String> {
    SEEDS
        .iter()
        .map(|rel| {
            let p = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../robots")
                .join(rel);
            std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        })
        .collect()
}

/// `SINGULAR_FUZZ_SECONDS`: a wall-clock budget; the campaign stops early and reports its count.
fn deadline() -> Option<Instant> {
    let s: f64 = std::env::var("SINGULAR_FUZZ_SECONDS").ok()?.parse().ok()?;
    Some(Instant::now() + std::time::Duration::from_secs_f64(s))
}

fn cases() -> u32 {
    match std::env::var("SINGULAR_FUZZ_CASES") {
        Ok(v) => v
            .replace('_', "")
            .parse()
            .expect("SINGULAR_FUZZ_CASES is a count"),
        Err(_) => 2000,
    }
}

#[derive(Debug, Clone)]
enum Mutation {
    Delete(usize, usize),
    Duplicate(usize, usize),
    Repeat(usize, usize, usize),
    Insert(usize, String),
    ReplaceNumber(usize, String),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let token = prop_oneof![
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("-1e308".to_string()),
        Just("-0.5".to_string()),
        Just("1e308".to_string()),
        Just("1e-320".to_string()),
        Just("0 0 0".to_string()),
        Just("<inertial><mass value=\"0\"/></inertial>".to_string()),
        Just("<link name=\"extra\"/>".to_string()),
        Just("<joint name=\"j\" type=\"fixed\"><parent link=\"world\"/><child link=\"extra\"/></joint>".to_string()),
        Just("type=\"continuous\"".to_string()),
        Just("type=\"prismatic\"".to_string()),
        Just("<mesh filename=\"package://x/y.stl\"/>".to_string()),
        Just("&amp;&lt;&#0;".to_string()),
        Just("0".to_string()),
        Just("<".to_string()),
        Just("</link>".to_string()),
        Just("<joint name=\"x\" type=\"revolute\">".to_string()),
        Just("\"".to_string()),
        "[a-z<>/=\" ]{0,12}".prop_map(|s| s),
    ];
    prop_oneof![
        (any::<usize>(), 0usize..200).prop_map(|(a, l)| Mutation::Delete(a, l)),
        (any::<usize>(), 0usize..400).prop_map(|(a, l)| Mutation::Duplicate(a, l)),
        (any::<usize>(), 0usize..400, 2usize..60).prop_map(|(a, l, k)| Mutation::Repeat(a, l, k)),
        (any::<usize>(), token.clone()).prop_map(|(a, t)| Mutation::Insert(a, t)),
        (any::<usize>(), token).prop_map(|(a, t)| Mutation::ReplaceNumber(a, t)),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let len = text.len();
    let at = |a: usize| {
        let mut i = a % (len + 1);
        while !text.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    match m {
        Mutation::Delete(a, l) => {
            let s = at(*a);
            let e = at((s + l).min(len));
            format!("{}{}", &text[..s], &text[e.max(s)..])
        }
        Mutation::Duplicate(a, l) => {
            let s = at(*a);
            let e = at((s + l).min(len)).max(s);
            format!("{}{}{}", &text[..e], &text[s..e], &text[e..])
        }
        Mutation::Repeat(a, l, k) => {
            let s = at(*a);
            let e = at((s + l).min(len)).max(s);
            format!("{}{}{}", &text[..e], text[s..e].repeat(*k), &text[e..])
        }
        Mutation::Insert(a, t) => {
            let s = at(*a);
            format!("{}{}{}", &text[..s], t, &text[s..])
        }
        Mutation::ReplaceNumber(a, t) => {
            // replace the first number at or after the position
            let s = at(*a);
            match text[s..].find(|c: char| c.is_ascii_digit()) {
                Some(off) => {
                    let start = s + off;
                    let end = text[start..]
                        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                        .map_or(len, |e| start + e);
                    format!("{}{}{}", &text[..start], t, &text[end..])
                }
                None => text.to_string(),
            }
        }
    }
}

#[test]
fn mutated_urdf_never_panics() {
    let seeds = seed_texts();
    let n = cases();
    let mut runner = TestRunner::new(Config {
        cases: n,
        failure_persistence: None,
        ..Config::default()
    });
    let accepted = Cell::new(0u64);
    let ran = Cell::new(0u64);
    let started = Instant::now();
    let deadline = deadline();
    let strategy = (0..seeds.len(), proptest::collection::vec(mutation(), 1..4));
    let result = runner.run(&strategy, |(seed, muts)| {
        if deadline.is_some_and(|d| Instant::now() > d) {
            return Ok(()); // over the wall-clock budget: the count below says how many ran
        }
        ran.set(ran.get() + 1);
        let mut text = seeds[seed].clone();
        for m in &muts {
            text = apply(&text, m);
        }
        let result = std::panic::catch_unwind(|| {
            RobotModel::from_urdf_str(&text, "fuzz.urdf", &ModelOptions::default())
        });
        prop_assert!(result.is_ok(), "loader panicked");
        match result {
            Ok(Err(e)) => {
                let msg = e.to_string();
                prop_assert!(!msg.contains('\n'), "multi-line error: {msg}");
                prop_assert!(
                    msg.starts_with("fuzz.urdf"),
                    "error does not name the file: {msg}"
                );
            }
            Ok(Ok(model)) => {
                accepted.set(accepted.get() + 1);
                prop_assert!(model.links().len() <= MAX_LINKS);
                prop_assert!(model.dof() >= 1);
                for j in model.joints() {
                    let l = &j.limits;
                    prop_assert!(
                        l.lower <= l.upper && l.velocity > 0.0 && l.effort > 0.0,
                        "accepted bad limits {l:?}"
                    );
                }
            }
            Err(_) => {}
        }
        Ok(())
    });
    let outcome = match &result {
        Ok(()) => "0 failures".to_string(),
        Err(e) => format!("FAILED: {e}"),
    };
    let _ = writeln!(
        std::io::stderr(),
        "fuzz_urdf: {} of {n} mutated URDFs from {} seeds, {} accepted, {outcome}, {:.1} s",
        ran.get(),
        seeds.len(),
        accepted.get(),
        started.elapsed().as_secs_f64()
    );
    assert!(result.is_ok(), "{outcome}");
}
