//! Pins that scenario parsing and validation never panic and always answer with one line naming
//! the file, under random mutations of every shipped scenario (a stable-toolchain fuzzer on
//! proptest), and that whatever they accept is within the documented limits (duration, steps,
//! obstacles).
//!
//! CI runs 1,500 cases; the long campaign prints one line with its count and outcome:
//!
//! ```sh
//! SINGULAR_FUZZ_CASES=1000000 cargo test --release -p singular-tests --test fuzz_scenario -- --nocapture
//! ```
//!
//! (`SINGULAR_FUZZ_SECONDS=<s>` stops at a wall-clock budget and reports the count run.) A
//! watchdog treats a case that runs for more than 60 s as a failure: it prints the count, the
//! seed file and the mutated text, and exits 1 (the first 10^6 campaign hung in nalgebra's
//! `Rotation3::from_matrix`; `tests/bad_inputs/fuzz_rotation_hang.toml`). Progress goes to
//! stderr every 100,000 cases.

use std::cell::Cell;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use singular_runner::{Scenario, MAX_DURATION_S, MAX_OBSTACLES, MAX_STEPS};
use singular_tests::{fuzz_cases, fuzz_deadline, workspace_root};

fn mutate(text: &str, at: usize, len: usize, token: &str, mode: u8) -> String {
    let n = text.len();
    let mut a = at % (n + 1);
    while !text.is_char_boundary(a) {
        a -= 1;
    }
    let mut b = (a + len).min(n);
    while !text.is_char_boundary(b) {
        b -= 1;
    }
    match mode % 4 {
        0 => format!("{}{}", &text[..a], &text[b..]),
        1 => format!("{}{}{}", &text[..a], token, &text[a..]),
        2 => format!("{}{}{}", &text[..a], token, &text[b..]),
        // replace the number at or after `a` (keeps the TOML valid more often)
        _ => match text[a..].find(|c: char| c.is_ascii_digit()) {
            Some(off) => {
                let s = a + off;
                let e = text[s..]
                    .find(|c: char| !(c.is_ascii_digit() || ".e-+_".contains(c)))
                    .map_or(n, |e| s + e);
                format!("{}{}{}", &text[..s], token, &text[e..])
            }
            None => text.to_string(),
        },
    }
}

fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("-1".to_string()),
        Just("0".to_string()),
        Just("1e300".to_string()),
        Just("1e9".to_string()),
        Just("1e-9".to_string()),
        Just("5e-324".to_string()),
        Just("3600.000001".to_string()),
        Just("9999999999999999999999".to_string()),
        Just("[".to_string()),
        Just("\"".to_string()),
        Just("kind = \"magic\"\n".to_string()),
        Just("\n[sim]\n".to_string()),
        Just("\n[[obstacles]]\nshape = { kind = \"sphere\", radius = 0.1 }\n".to_string()),
        Just("\nrate_hz = 1e12\n".to_string()),
        Just("urdf = \"../tests/bad_inputs/cycle.urdf\"\n".to_string()),
        Just("task = \"planar\"\n".to_string()),
        Just("engine = \"rapier\"\n".to_string()),
        "[a-z_=\\[\\]\" .0-9]{0,10}".prop_map(|s| s),
    ]
}

#[test]
fn mutated_scenarios_never_panic() {
    let dir = workspace_root().join("scenarios");
    let mut seeds: Vec<(PathBuf, String)> = std::fs::read_dir(&dir)
        .expect("scenarios/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| {
            let t = std::fs::read_to_string(&p).expect("scenario");
            (p, t)
        })
        .collect();
    seeds.sort();
    assert!(seeds.len() >= 8, "only {} seed scenarios", seeds.len());
    let n = fuzz_cases(1500);
    let mut runner = TestRunner::new(Config {
        cases: n as u32,
        failure_persistence: None,
        ..Config::default()
    });
    let accepted = Cell::new(0u64);
    let ran = Cell::new(0u64);
    let started = Instant::now();
    let deadline = fuzz_deadline();
    let strategy = (
        0..seeds.len(),
        proptest::collection::vec((any::<usize>(), 0usize..40, token(), any::<u8>()), 1..4),
    );
    // the case in flight, for the watchdog: (number, seed file, text)
    let current = Arc::new(Mutex::new((0u64, PathBuf::new(), String::new())));
    let counter = Arc::new(AtomicU64::new(0));
    {
        let (current, counter) = (Arc::clone(&current), Arc::clone(&counter));
        std::thread::spawn(move || {
            let (mut last, mut since) = (u64::MAX, Instant::now());
            loop {
                std::thread::sleep(Duration::from_secs(1));
                let now = counter.load(Ordering::Relaxed);
                if now != last {
                    (last, since) = (now, Instant::now());
                } else if since.elapsed() > Duration::from_secs(60) {
                    let (k, path, text) = current.lock().map(|c| c.clone()).unwrap_or_default();
                    let _ = writeln!(
                        std::io::stderr(),
                        "fuzz_scenario: FAILED: case {k} (from {}) has run for 60 s: {text:?}",
                        path.display()
                    );
                    std::process::exit(1);
                }
            }
        });
    }
    let result = runner.run(&strategy, |(seed, edits)| {
        if deadline.is_some_and(|d| Instant::now() > d) {
            return Ok(()); // over the wall-clock budget: the count below says how many ran
        }
        ran.set(ran.get() + 1);
        let (path, original) = &seeds[seed];
        let mut text = original.clone();
        for (at, len, token, mode) in &edits {
            text = mutate(&text, *at, *len, token, *mode);
        }
        if let Ok(mut c) = current.lock() {
            c.0 = ran.get();
            c.1.clone_from(path);
            c.2.clone_from(&text);
        }
        counter.store(ran.get(), Ordering::Relaxed);
        if ran.get().is_multiple_of(100_000) {
            let _ = writeln!(
                std::io::stderr(),
                "fuzz_scenario: {} cases, {} accepted, {:.0} s",
                ran.get(),
                accepted.get(),
                started.elapsed().as_secs_f64()
            );
        }
        let result = std::panic::catch_unwind(|| {
            Scenario::from_str(&text, Path::new(path))
                .and_then(|s| singular_runner::check_buildable(&s).map(|_| s))
        });
        prop_assert!(result.is_ok(), "panicked");
        match result {
            Ok(Err(e)) => {
                let msg = e.to_string();
                prop_assert!(!msg.contains('\n'), "multi-line: {msg}");
                prop_assert!(
                    msg.contains(".toml") || msg.contains(".urdf"),
                    "does not name the file: {msg}"
                );
            }
            Ok(Ok(s)) => {
                accepted.set(accepted.get() + 1);
                prop_assert!(s.sim.duration <= MAX_DURATION_S);
                prop_assert!(s.steps() <= MAX_STEPS, "accepted {} steps", s.steps());
                prop_assert!(s.obstacles.len() <= MAX_OBSTACLES);
                prop_assert!(s.sim.dt.is_finite() && s.sim.dt > 0.0);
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
        "fuzz_scenario: {} of {n} mutated scenarios from {} seeds, {} accepted, {outcome}, {:.1} s",
        ran.get(),
        seeds.len(),
        accepted.get(),
        started.elapsed().as_secs_f64()
    );
    assert!(result.is_ok(), "{outcome}");
}
