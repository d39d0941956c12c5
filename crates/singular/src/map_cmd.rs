//! `singular map`: a singularity map over a 2-D slice of joint space.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::{Args, ValueEnum};
use singular_runner::{write_map, MapMeasure, MapRequest};

use crate::analyze::parse_vector;

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Measure {
    Sigma,
    Manipulability,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Task {
    Full,
    Planar,
}

/// Arguments of `singular map`.
#[derive(Args, Debug)]
pub struct MapArgs {
    /// URDF file.
    #[arg(long)]
    robot: PathBuf,
    /// Tip link.
    #[arg(long)]
    tip: Option<String>,
    #[command(flatten)]
    flags: crate::robot_args::RobotFlags,
    /// Joint on the x axis (1-based).
    #[arg(long, default_value_t = 2)]
    x_joint: usize,
    /// Joint on the y axis (1-based).
    #[arg(long, default_value_t = 4)]
    y_joint: usize,
    /// Values of the other joints (comma separated, rad; default zeros).
    #[arg(long, allow_hyphen_values = true)]
    q: Option<String>,
    /// Cells per axis.
    #[arg(long, default_value_t = 200)]
    resolution: usize,
    /// What to colour.
    #[arg(long, value_enum, default_value_t = Measure::Sigma)]
    measure: Measure,
    /// Task rows.
    #[arg(long, value_enum, default_value_t = Task::Full)]
    task: Task,
    /// Output PNG (an SVG is written next to it).
    #[arg(long, default_value = "map.png")]
    out: PathBuf,
    /// Print the cell counts as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs the subcommand.
pub fn run(args: &MapArgs) -> Result<ExitCode> {
    let model = args.flags.load(&args.robot, args.tip.clone())?;
    let n = model.dof();
    let base_q = match &args.q {
        Some(t) => parse_vector("q", t, n)?,
        None => nalgebra::DVector::zeros(n),
    };
    let req = MapRequest {
        x_joint: args.x_joint.wrapping_sub(1),
        y_joint: args.y_joint.wrapping_sub(1),
        base_q,
        resolution: args.resolution,
        measure: match args.measure {
            Measure::Sigma => MapMeasure::SigmaMin,
            Measure::Manipulability => MapMeasure::Manipulability,
        },
        task: match args.task {
            Task::Full => singular_analysis::TaskSpace::full(),
            Task::Planar => singular_analysis::TaskSpace::planar(),
        },
    };
    let (path, stats) = write_map(&model, &req, &args.out)?;
    if args.json {
        println!("{}", serde_json::json!({"out": path, "stats": stats}));
    } else {
        println!("wrote {} (and .svg): {} cells near or on a singular set; by factor [shoulder, wrist, elbow_boundary, elbow_internal, generic] = {:?}", path.display(), stats.near_or_singular, stats.by_factor);
    }
    Ok(ExitCode::SUCCESS)
}
