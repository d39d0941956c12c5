//! Throughput of experiments: every (shipped scenario, controller) run through `run_one`, on a
//! rayon pool of 1 and of 2 threads, recording off and on (MCAP into a temporary directory).
//! Prints runs/s, simulated seconds per wall second, and the set-up time per run (a run of the
//! same scenario cut to one step: parsing, model, rapier world, controller, buffers) against
//! the cost of a 2 s scenario.
//!
//! `cargo bench -p singular-runner --bench throughput [-- repeats]` (default 1 pass over the jobs).

use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;
use singular_runner::{build_stack, prepare, run_one, RunOptions, Scenario};

struct Job {
    scenario: Scenario,
    label: String,
}

fn jobs(dir: &Path) -> Vec<Job> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("scenarios/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    let mut out = Vec::new();
    for f in files {
        let s = Scenario::from_file(&f).expect("scenario");
        for label in s.labels() {
            out.push(Job {
                scenario: s.clone(),
                label,
            });
        }
    }
    out
}

/// Runs every job on a pool of `threads`; returns (wall s, simulated s, steps).
fn pass(jobs: &[Job], threads: usize, record: Option<&Path>) -> (f64, f64, u64) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    let t = Instant::now();
    let done: Vec<(f64, u64)> = pool.install(|| {
        jobs.par_iter()
            .enumerate()
            .map(|(i, j)| {
                let opts = RunOptions {
                    out: record.map(|d| d.join(format!("run_{i}.mcap"))),
                    keep_trace: false,
                    ..Default::default()
                };
                let out = run_one(&j.scenario, &j.label, &opts).expect("run");
                (j.scenario.sim.duration, out.summary.steps)
            })
            .collect()
    });
    let wall = t.elapsed().as_secs_f64();
    let sim: f64 = done.iter().map(|d| d.0).sum();
    let steps = done.iter().map(|d| d.1).sum();
    (wall, sim, steps)
}

fn main() {
    let repeats: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(1);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let jobs = jobs(&root.join("scenarios"));
    let tmp = std::env::temp_dir().join(format!("singular_throughput_{}", std::process::id()));
    std::fs::create_dir_all(&tmp).expect("tmp dir");
    let sim_total: f64 = jobs.iter().map(|j| j.scenario.sim.duration).sum();
    println!(
        "{} runs ({} scenarios × their controllers), {:.1} s simulated per pass",
        jobs.len(),
        jobs.iter()
            .map(|j| j.scenario.name.as_str())
            .collect::<std::collections::BTreeSet<_>>()
            .len(),
        sim_total
    );

    // set-up: the same runs cut to one step
    let one_step: Vec<Job> = jobs
        .iter()
        .map(|j| {
            let mut s = j.scenario.clone();
            s.sim.duration = s.sim.dt;
            Job {
                scenario: s,
                label: j.label.clone(),
            }
        })
        .collect();
    // Where the set-up goes, each job timed in one sequential loop (the fastest of 3 rounds):
    // the whole one-step run, and separately `prepare` (URDF parse, model compile, the start IK)
    // and the control stack (controller, analysis buffers, reach model); the rest is the
    // engine, the recorder and the one step.
    let (mut setup, mut t_prepare, mut t_stack) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut slowest: Vec<(f64, String)> = Vec::new();
    for _ in 0..3 {
        let (mut tr, mut tp, mut ts) = (0.0, 0.0, 0.0);
        slowest.clear();
        for j in &one_step {
            let t = Instant::now();
            let p = prepare(&j.scenario).expect("prepare");
            let dt = t.elapsed().as_secs_f64();
            tp += dt;
            slowest.push((dt, j.scenario.name.clone()));
            let spec = &j.scenario.controllers[&j.label];
            let t = Instant::now();
            let stack = build_stack(&j.scenario, &p, &j.label, spec, &p.q0).expect("stack");
            ts += t.elapsed().as_secs_f64();
            std::hint::black_box(stack);
            let opts = RunOptions {
                keep_trace: false,
                ..Default::default()
            };
            let t = Instant::now();
            std::hint::black_box(run_one(&j.scenario, &j.label, &opts).expect("run"));
            tr += t.elapsed().as_secs_f64();
        }
        let k = jobs.len() as f64;
        setup = setup.min(tr / k);
        t_prepare = t_prepare.min(tp / k);
        t_stack = t_stack.min(ts / k);
    }

    println!(
        "{:>8} {:>10} {:>10} {:>12} {:>14}",
        "threads", "recording", "runs/s", "sim s / s", "steps/s"
    );
    let mut one_thread_run_s = 0.0;
    for threads in [1, 2] {
        for record in [false, true] {
            let mut best = f64::INFINITY;
            let mut steps = 0;
            for _ in 0..repeats {
                let (w, _, s) = pass(&jobs, threads, record.then_some(tmp.as_path()));
                best = best.min(w);
                steps = s;
            }
            if threads == 1 && !record {
                one_thread_run_s = best / jobs.len() as f64;
            }
            println!(
                "{threads:>8} {:>10} {:>10.2} {:>12.1} {:>14.0}",
                if record { "on" } else { "off" },
                jobs.len() as f64 / best,
                sim_total / best,
                steps as f64 / best
            );
        }
    }
    // the per-step cost of the runs, scaled to a 2 s scenario at 1 kHz
    let per_sim_s = (one_thread_run_s - setup) * jobs.len() as f64 / sim_total;
    let two_s = 2.0 * per_sim_s;
    println!(
        "set-up per run: {:.2} ms = {:.1} % of a 2 s scenario ({:.0} ms at this machine's mean cost per simulated second, recording off)",
        setup * 1e3,
        100.0 * setup / (setup + two_s),
        (setup + two_s) * 1e3
    );
    println!(
        "  of which prepare (parse, compile, start IK) {:.2} ms, control stack {:.2} ms, engine + recorder + one step {:.2} ms",
        t_prepare * 1e3,
        t_stack * 1e3,
        (setup - t_prepare - t_stack) * 1e3
    );
    slowest.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut seen = std::collections::BTreeSet::new();
    let top: Vec<String> = slowest
        .iter()
        .filter(|(_, name)| seen.insert(name.clone()))
        .take(3)
        .map(|(t, name)| format!("{name} {:.2} ms", t * 1e3))
        .collect();
    println!("  slowest prepare: {}", top.join(", "));
    let _ = std::fs::remove_dir_all(&tmp);
}
