//! `singular`: the command line. The only crate that uses `anyhow`.

mod analyze;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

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
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Analyze(args) => analyze::run(&args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            // one line: the chain of contexts joined
            let msg = format!("{e:#}").replace('\n', " ");
            eprintln!("error: {msg}");
            ExitCode::from(1)
        }
    }
}
