//! `singular bench`: a quick per-stage benchmark on this machine (a few seconds).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Result};
use clap::Args;

use crate::robot_args::RobotFlags;

/// Arguments of `singular bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// URDF file or `package://` URI (default: the NTU-like arm).
    #[arg(long, default_value = "robots/ntu_arm/ntu_arm.urdf")]
    robot: PathBuf,
    /// Tool link, for a URDF whose tree branches (grippers, several arms).
    #[arg(long)]
    tip: Option<String>,
    #[command(flatten)]
    flags: RobotFlags,
    /// Seconds per stage, more than 0 and at most 10.
    #[arg(long, default_value_t = 0.15)]
    seconds: f64,
    /// Rounds, from 1 to 100: the whole bench runs this many times in a row and each stage
    /// keeps its smallest median, so that a machine whose speed drifts slows every stage in
    /// some round rather than one stage in all of them.
    #[arg(long, default_value_t = 1)]
    rounds: usize,
    /// Print JSON: `{"robot", "dof", "rounds", "stages": [{"stage", "median_ns", "iterations",
    /// "round_medians_ns"}], "skipped": [{"stage", "reason"}]}`.
    #[arg(long)]
    json: bool,
}

/// Runs the subcommand.
pub fn run(args: &BenchArgs) -> Result<ExitCode> {
    if !(args.seconds > 0.0 && args.seconds <= 10.0) {
        bail!(
            "--seconds: {} is not a time per stage in (0, 10] seconds",
            args.seconds
        );
    }
    if !(1..=100).contains(&args.rounds) {
        bail!(
            "--rounds: {} is not a number of rounds in 1..=100",
            args.rounds
        );
    }
    let (mut urdf, model) = args.flags.load_source(&args.robot, args.tip.clone())?;
    // the engine stages build the arm in rapier: resolve its collision meshes first, so that a
    // missing one is named here
    args.flags.check_meshes(&mut urdf)?;
    let bench = singular_runner::quick_bench_rounds(&urdf, &model, args.seconds, args.rounds)?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::json!({
                "robot": model.name(),
                "dof": model.dof(),
                "rounds": args.rounds,
                "stages": bench.stages,
                "skipped": bench.skipped,
            }))?
        );
    } else {
        println!("per-stage cost on this machine ({}, {} dof; median of batches, the smallest of {} round(s); `cargo bench` for criterion):", model.name(), model.dof(), args.rounds);
        for l in &bench.stages {
            println!("  {:<40} {:>10.1} ns", l.stage, l.median_ns);
        }
        for s in &bench.skipped {
            println!("  {:<40} not measured: {}", s.stage, s.reason);
        }
    }
    Ok(ExitCode::SUCCESS)
}
