//! `singular bench`: a quick per-stage benchmark on this machine (a few seconds).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;
use robot_model::{ModelOptions, UrdfSource};

/// Arguments of `singular bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// URDF file (default: the NTU-like arm).
    #[arg(long, default_value = "robots/ntu_arm/ntu_arm.urdf")]
    robot: PathBuf,
    /// Seconds per stage.
    #[arg(long, default_value_t = 0.15)]
    seconds: f64,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Runs the subcommand.
pub fn run(args: &BenchArgs) -> Result<ExitCode> {
    let urdf = UrdfSource::from_file(&args.robot)?;
    let model = urdf.compile(&ModelOptions::default())?;
    let lines = runner::quick_bench(&urdf, &model, args.seconds.clamp(0.01, 10.0))?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(
                &serde_json::json!({"robot": model.name(), "stages": lines})
            )?
        );
    } else {
        println!("per-stage cost on this machine ({}, {} dof; median of batches; `cargo bench` for criterion):", model.name(), model.dof());
        for l in &lines {
            println!("  {:<40} {:>10.1} ns", l.stage, l.median_ns);
        }
    }
    Ok(ExitCode::SUCCESS)
}
