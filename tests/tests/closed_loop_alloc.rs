//! Pins zero allocations per step in the real closed loop after warm-up: `singular_runner::run_one`
//! itself (stack tick, engine, summary, trace, contacts, recording), counted by a global
//! allocator between the run's progress callbacks, for the controllers of two shipped
//! scenarios on the ideal and the rapier engine, recording off and on.
//!
//! Asserted: zero on the ideal engine with recording off (everything the project's loop owns:
//! tick, observers, the RK4 engine). On the rapier engine, asserted that nothing allocates on
//! every step (fewer than one allocation per two steps): the patched rapier
//! (`vendor/rapier3d-f64`) refactorises its multibody LU in place and reuses the energy
//! guard's vectors, the solver's velocity buffers, its stage-sync cursors and the
//! modified-bodies list, where rapier 0.36.1 allocated 22–25 times per step. What remains
//! is occasional and third-party: parry's BVH updates, rapier's island bookkeeping and
//! contact manifolds (measured 0.00–0.01 per step in free motion, 0.12–0.26 wiping a table),
//! and the MCAP writer behind `McapRecorder::record` (about 0.08 per step at 250 Hz, on its
//! writer thread). `SINGULAR_STRICT_ALLOC=1` asserts zero for every run. The dev profile
//! builds rapier without its `debug_assertions` (root `Cargo.toml`): its debug-only
//! consistency checks allocate every step, so `cargo test` counts what a release build does.

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

use singular_runner::{run_one, Engine, RunOptions, Scenario};
use singular_tests::{target_dir, workspace_root};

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

/// The allocation count at each percent of the run (index = percent done).
static AT_PERCENT: [AtomicU64; 101] = [const { AtomicU64::new(u64::MAX) }; 101];

fn progress(fraction: f64) {
    let pct = (fraction * 100.0).round() as usize;
    AT_PERCENT[pct.min(100)].store(ALLOCS.load(Ordering::Relaxed), Ordering::Relaxed);
}

/// Runs `label` and returns the allocations counted from 10 % to 100 % of the steps, with the
/// percent windows in which they happened.
fn allocations_after_warm_up(s: &Scenario, label: &str, out: Option<&Path>) -> (u64, Vec<usize>) {
    for a in &AT_PERCENT {
        a.store(u64::MAX, Ordering::Relaxed);
    }
    let opts = RunOptions {
        out: out.map(Path::to_path_buf),
        progress: Some(&progress),
        ..Default::default()
    };
    let r = run_one(s, label, &opts).expect("the run completes");
    assert_eq!(r.summary.nan_count, 0, "{label}: NaN in the run");
    let counts: Vec<u64> = AT_PERCENT
        .iter()
        .map(|a| a.load(Ordering::Relaxed))
        .collect();
    assert!(
        counts[10..].iter().all(|c| *c != u64::MAX),
        "{label}: a progress call is missing"
    );
    let windows: Vec<usize> = (11..=100).filter(|&p| counts[p] != counts[p - 1]).collect();
    (counts[100] - counts[10], windows)
}

#[test]
fn run_one_allocates_nothing_per_step_after_warm_up() {
    let dir = target_dir().join("closed_loop_alloc");
    std::fs::create_dir_all(&dir).unwrap();
    let strict = std::env::var("SINGULAR_STRICT_ALLOC").is_ok_and(|v| v == "1");
    let mut failures = Vec::new();
    let mut runs = 0;
    for (file, engines) in [
        (
            "scenarios/type2_internal.toml",
            &[Engine::Ideal, Engine::Rapier][..],
        ),
        ("scenarios/contact_wipe_table.toml", &[Engine::Rapier][..]),
    ] {
        let base = Scenario::from_file(&workspace_root().join(file)).unwrap();
        for &engine in engines {
            let mut s = base.clone();
            s.sim.engine = engine;
            s.sim.duration = s.sim.duration.min(2.0);
            for label in s.labels() {
                for record in [false, true] {
                    let out = dir.join(format!("{label}.mcap"));
                    let (n, windows) =
                        allocations_after_warm_up(&s, &label, record.then_some(out.as_path()));
                    runs += 1;
                    // the counted window is 10 % .. 100 % of the steps
                    let per_step = n as f64 / (0.9 * s.steps() as f64);
                    println!(
                        "{file} {engine:?} {label} recording {record}: {n} allocations after warm-up ({per_step:.2} per step)"
                    );
                    let owned = engine == Engine::Ideal && !record;
                    let recurring = engine == Engine::Rapier && per_step >= 0.5;
                    if (n != 0 && (owned || strict)) || recurring {
                        failures.push(format!(
                            "{file} {engine:?} {label} recording {record}: {n} allocations in percent windows {windows:?}"
                        ));
                    }
                }
            }
        }
    }
    assert!(runs >= 8, "only {runs} runs");
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
