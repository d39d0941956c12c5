//! `singular validate <file>`: checks a URDF or a scenario and prints what is wrong, or OK.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Result;
use clap::Args;

/// Arguments of `singular validate`.
#[derive(Args, Debug)]
pub struct ValidateArgs {
    /// A `.urdf` or a scenario `.toml`.
    pub file: PathBuf,
    /// Tip link for a URDF (default: the end of the single chain).
    #[arg(long)]
    pub tip: Option<String>,
    #[command(flatten)]
    pub flags: crate::robot_args::RobotFlags,
}

/// Runs the subcommand: OK (exit 0) or the one-line error (exit 1).
pub fn run(args: &ValidateArgs) -> Result<ExitCode> {
    let ext = args.file.extension().and_then(|e| e.to_str()).unwrap_or("");
    match ext {
        "toml" => {
            let mut scenario = singular_runner::Scenario::from_file(&args.file)?;
            args.flags.apply(&mut scenario)?;
            // the robot and every controller must build, too
            singular_runner::check_buildable(&scenario)?;
            println!(
                "OK: scenario {} ({} controllers: {})",
                scenario.name,
                scenario.controllers.len(),
                scenario.labels().join(", ")
            );
        }
        _ => {
            let (mut src, model) = args.flags.load_source(&args.file, args.tip.clone())?;
            let meshes = args.flags.check_meshes(&mut src)?;
            println!(
                "OK: robot {} with {} joints ({}), tip {}, {} links welded off the chain, {meshes} collision meshes",
                model.name(),
                model.dof(),
                model.joint_names().collect::<Vec<_>>().join(", "),
                model.link(model.tip()).name,
                model.welded_links().len()
            );
            for note in model.notes() {
                println!("note: {note}");
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
