//! `singular view FILE.mcap`: opens a recording in Rerun the way it is meant to be seen.
//!
//! 1. `rerun mcap convert --timeline-type duration --application-id singular` gives `FILE.rrd`
//!    with simulation time as a duration (not a 1970 wall-clock date);
//! 2. the shipped extras script (`singular_record::viewers::RERUN_EXTRAS_PY`, run by the Python that
//!    came with `rerun`) writes `FILE.view.rrd` with the contact arrows, the desired-frame triad,
//!    the paths and the clean series the blueprint plots;
//! 3. the shipped blueprint (`singular.rbl`) is written next to them;
//! 4. the viewer starts on the three files, or, with `--print` or when no `rerun` is installed,
//!    the commands are printed instead.
//!
//! It also writes `FILE.foxglove.json`, the Foxglove layout for this recording's arm (its joint
//! names and counts, from the recording's metadata), which needs no Rerun.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use anyhow::{bail, Context, Result};
use clap::Args;
use singular_record::viewers::{
    foxglove_layout, LayoutArm, RERUN_APPLICATION_ID, RERUN_BLUEPRINT, RERUN_EXTRAS_PY,
    RERUN_SDK_VERSION,
};

/// Arguments of `singular view`.
#[derive(Args, Debug)]
pub struct ViewArgs {
    /// The recording (`.mcap`) written by `singular run` or `compare --record`.
    pub file: PathBuf,
    /// The `rerun` executable (default: `$SINGULAR_RERUN`, then `rerun` on PATH).
    #[arg(long)]
    pub rerun: Option<PathBuf>,
    /// Python with `rerun-sdk` and the `mcap` readers (default: the one next to `rerun`).
    #[arg(long)]
    pub python: Option<PathBuf>,
    /// Directory for the `.rrd` files and the blueprint (default: next to the recording).
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
    /// Convert, then print the viewer command instead of starting it.
    #[arg(long)]
    pub print: bool,
    /// Open the web viewer instead of the native one.
    #[arg(long)]
    pub web: bool,
}

/// The files `singular view` makes for one recording.
struct ViewFiles {
    rrd: PathBuf,
    extras: PathBuf,
    blueprint: PathBuf,
    script: PathBuf,
    layout: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: &ViewArgs) -> Result<ExitCode> {
    let file = &args.file;
    if !file.is_file() {
        bail!("{}: no such recording", file.display());
    }
    let stem = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "run".to_owned());
    let dir = match &args.out_dir {
        Some(d) => d.clone(),
        None => file.parent().map(Path::to_path_buf).unwrap_or_default(),
    };
    let files = ViewFiles {
        rrd: dir.join(format!("{stem}.rrd")),
        extras: dir.join(format!("{stem}.view.rrd")),
        blueprint: dir.join("singular.rbl"),
        script: dir.join("singular_extras.py"),
        layout: dir.join(format!("{stem}.foxglove.json")),
    };
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("{}: create directory", dir.display()))?;
    write_layout(file, &files.layout)?;
    let Some(rerun) = find_rerun(args.rerun.as_deref()) else {
        print_manual(file, &stem, &files);
        return Ok(ExitCode::SUCCESS);
    };
    let python = match &args.python {
        Some(p) => p.clone(),
        None => python_next_to(&rerun),
    };
    convert(&rerun, file, &stem, &files.rrd)?;
    write(&files.script, RERUN_EXTRAS_PY.as_bytes())?;
    let mut extras = Command::new(&python);
    extras
        .arg(&files.script)
        .arg(file)
        .arg(&files.extras)
        .args([RERUN_APPLICATION_ID, stem.as_str()]);
    run_checked(
        extras,
        file,
        &format!(
            "the extras script (it needs `pip install rerun-sdk=={RERUN_SDK_VERSION} mcap mcap-ros2-support mcap-protobuf-support`)"
        ),
    )?;
    write(&files.blueprint, RERUN_BLUEPRINT)?;
    let viewer = viewer_args(&files, args.web);
    if args.print {
        println!("{}", shell_line(&rerun, &viewer));
        return Ok(ExitCode::SUCCESS);
    }
    eprintln!("starting: {}", shell_line(&rerun, &viewer));
    let status = Command::new(&rerun)
        .args(&viewer)
        .status()
        .with_context(|| format!("{}: start the viewer", rerun.display()))?;
    Ok(if status.success() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The Foxglove layout of the recording's arm, or an error naming the recording.
fn write_layout(file: &Path, layout: &Path) -> Result<()> {
    let bytes = std::fs::read(file).with_context(|| format!("{}: read", file.display()))?;
    let arm = LayoutArm::from_recording(&bytes)
        .map_err(|e| anyhow::anyhow!("{}: {e}", file.display()))?
        .with_context(|| format!("{}: no `singular` metadata record", file.display()))?;
    write(layout, foxglove_layout(&arm).as_bytes())?;
    eprintln!("Foxglove layout for this recording: {}", layout.display());
    Ok(())
}

fn convert(rerun: &Path, file: &Path, recording_id: &str, rrd: &Path) -> Result<()> {
    let mut c = Command::new(rerun);
    c.args(["mcap", "convert", "--timeline-type", "duration"])
        .args(["--application-id", RERUN_APPLICATION_ID])
        .args(["--recording-id", recording_id])
        .arg(file)
        .arg("-o")
        .arg(rrd);
    run_checked(c, file, "`rerun mcap convert`")
}

/// Runs `c` to completion; an error names the recording, the step and the last stderr line.
fn run_checked(mut c: Command, file: &Path, what: &str) -> Result<()> {
    let o = c
        .output()
        .with_context(|| format!("{}: start {what}", file.display()))?;
    if !o.status.success() {
        bail!(
            "{}: {what} failed ({}): {}",
            file.display(),
            o.status,
            String::from_utf8_lossy(&o.stderr)
                .lines()
                .last()
                .unwrap_or("")
        );
    }
    Ok(())
}

fn viewer_args(files: &ViewFiles, web: bool) -> Vec<OsString> {
    let mut v: Vec<OsString> = Vec::new();
    if web {
        v.push("--web-viewer".into());
    }
    v.extend([
        files.rrd.clone().into_os_string(),
        files.extras.clone().into_os_string(),
        files.blueprint.clone().into_os_string(),
    ]);
    v
}

fn write(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).with_context(|| format!("{}: write", path.display()))
}

/// `--rerun`, `$SINGULAR_RERUN`, then `rerun` on PATH.
fn find_rerun(explicit: Option<&Path>) -> Option<PathBuf> {
    if let Some(p) = explicit {
        return Some(p.to_path_buf());
    }
    if let Some(p) = std::env::var_os("SINGULAR_RERUN").filter(|p| !p.is_empty()) {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("rerun"))
        .find(|p| p.is_file())
}

/// The pip `rerun` launcher sits in the same `bin/` as its Python.
fn python_next_to(rerun: &Path) -> PathBuf {
    let dir = rerun.parent().unwrap_or(Path::new(""));
    ["python3", "python"]
        .iter()
        .map(|n| dir.join(n))
        .find(|p| p.is_file())
        .unwrap_or_else(|| PathBuf::from("python3"))
}

fn shell_line(program: &Path, args: &[OsString]) -> String {
    let mut line = program.display().to_string();
    for a in args {
        line.push(' ');
        line.push_str(&a.to_string_lossy());
    }
    line
}

fn print_manual(file: &Path, stem: &str, files: &ViewFiles) {
    println!(
        "no `rerun` found (set --rerun or SINGULAR_RERUN, or `pip install rerun-sdk=={RERUN_SDK_VERSION} mcap mcap-ros2-support mcap-protobuf-support`); then run:"
    );
    println!(
        "  rerun mcap convert --timeline-type duration --application-id {RERUN_APPLICATION_ID} --recording-id {stem} {} -o {}",
        file.display(),
        files.rrd.display()
    );
    println!(
        "  python singular_extras.py {} {} {RERUN_APPLICATION_ID} {stem}   # from crates/record/rerun/",
        file.display(),
        files.extras.display()
    );
    println!(
        "  rerun {} {} crates/record/rerun/singular.rbl",
        files.rrd.display(),
        files.extras.display()
    );
}
