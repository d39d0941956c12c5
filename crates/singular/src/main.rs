//! `singular`: the command line. The only crate that uses `anyhow` (with its library,
//! `singular_cli`, which the Python package shares).

use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

use clap::{Parser, Subcommand};
use singular_cli::{
    analyze, bench_cmd, map_cmd, one_line, scenario_cmds, suite_cmd, validate, view_cmd,
};

/// Work in and through kinematic singularities: analysis, control, simulation, recording.
#[derive(Parser, Debug)]
#[command(name = "singular", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Kinematics, dynamics and singularity analysis of one state of a URDF arm.
    Analyze(analyze::AnalyzeArgs),
    /// Run one scenario under one controller, write the MCAP, print a summary.
    Run(scenario_cmds::RunArgs),
    /// Run a scenario under several controllers in parallel, print one table, write plots.
    Compare(scenario_cmds::CompareArgs),
    /// Draw a singularity map over a 2-D slice of joint space.
    Map(map_cmd::MapArgs),
    /// Check a URDF or a scenario file and print what is wrong, or OK.
    Validate(validate::ValidateArgs),
    /// Quick per-stage benchmark on this machine.
    Bench(bench_cmd::BenchArgs),
    /// Generate and run a randomized singularity benchmark (or one shard of it); `suite merge`.
    Suite(suite_cmd::SuiteArgs),
    /// Open a recording in Rerun: sim-time timeline, the shipped blueprint, contact arrows.
    View(view_cmd::ViewArgs),
}

/// Set by SIGINT/SIGTERM; runs stop at the next step and finish their recordings.
static INTERRUPTED: AtomicBool = AtomicBool::new(false);

fn main() -> ExitCode {
    // A usage error exits 1 with clap's message, as bad input does (2 means a failed
    // expectation); `--help` and `--version` print to stdout and exit 0.
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return ExitCode::from(if e.use_stderr() { 1 } else { 0 });
        }
    };
    if matches!(
        cli.command,
        Command::Run(_) | Command::Compare(_) | Command::Suite(_)
    ) {
        let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::SeqCst));
    }
    let result = match &cli.command {
        Command::Analyze(a) => analyze::run(a),
        Command::Run(a) => scenario_cmds::run(a, &INTERRUPTED),
        Command::Compare(a) => scenario_cmds::compare_cmd(a, &INTERRUPTED),
        Command::Map(a) => map_cmd::run(a),
        Command::Validate(a) => validate::run(a),
        Command::Bench(a) => bench_cmd::run(a),
        Command::Suite(a) => suite_cmd::run(a, &INTERRUPTED),
        Command::View(a) => view_cmd::run(a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", one_line(&e));
            ExitCode::from(1)
        }
    }
}
