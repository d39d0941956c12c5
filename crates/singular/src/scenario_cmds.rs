//! `singular run` and `singular compare`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;

use anyhow::{bail, Context, Result};
use clap::Args;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use serde_json::json;
use singular_runner::{
    check_expectations, compare, run_one, write_report, MeshEmbedding, ReportRun, RunOptions,
    RunOutput, Scenario,
};

/// Exit code when an expectation fails or a run produced NaN.
pub const EXIT_EXPECTATION: u8 = 2;
/// Exit code when a run was interrupted by SIGINT or SIGTERM (recordings are finished).
pub const EXIT_INTERRUPTED: u8 = 130;

/// Arguments of `singular run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Scenario TOML file.
    pub scenario: PathBuf,
    #[command(flatten)]
    pub flags: crate::robot_args::RobotFlags,
    /// MCAP output (default: the scenario's recording.path, else `out/<scenario>_<controller>.mcap`).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Do not write a recording.
    #[arg(long, conflicts_with = "out")]
    pub no_record: bool,
    /// Controller label (default: the scenario's first).
    #[arg(long)]
    pub controller: Option<String>,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Start even when the recording is estimated larger than the free space of its
    /// filesystem (the run then stops with an I/O error if the disk fills).
    #[arg(long)]
    pub ignore_free_space: bool,
    /// Meshes embedded in the recording: `none`, `visual` or `all` (visual and collision).
    #[arg(long, default_value = "visual", value_parser = parse_mesh_embedding)]
    pub mesh_embedding: MeshEmbedding,
    /// Serve the recording's channels over the Foxglove WebSocket protocol while the run goes,
    /// on ADDR (default 127.0.0.1:8765); the run is paced at real time unless `--pace` says
    /// otherwise.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:8765")]
    pub live: Option<String>,
    /// With `--live`: simulated seconds per wall-clock second (default 1, real time).
    #[arg(long, value_name = "F", value_parser = parse_pace, requires = "live")]
    pub pace: Option<f64>,
}

/// Arguments of `singular compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Scenario TOML file.
    pub scenario: PathBuf,
    #[command(flatten)]
    pub flags: crate::robot_args::RobotFlags,
    /// Controller labels, comma separated (default: all in the scenario).
    #[arg(long, value_delimiter = ',')]
    pub controllers: Option<Vec<String>>,
    /// Write PNG/SVG figures and report.md here.
    #[arg(long)]
    pub plots: Option<PathBuf>,
    /// Write one MCAP per controller into this directory.
    #[arg(long)]
    pub record: Option<PathBuf>,
    /// Meshes embedded in the recordings: `none`, `visual` or `all` (visual and collision).
    #[arg(long, default_value = "visual", value_parser = parse_mesh_embedding)]
    pub mesh_embedding: MeshEmbedding,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

fn parse_mesh_embedding(text: &str) -> Result<MeshEmbedding, String> {
    MeshEmbedding::parse(text).ok_or_else(|| format!("\"{text}\" is not one of none, visual, all"))
}

fn parse_pace(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(f) if f.is_finite() && f > 0.0 => Ok(f),
        _ => Err(format!("\"{text}\" is not a number > 0")),
    }
}

fn bar_style() -> ProgressStyle {
    ProgressStyle::with_template("{prefix:>16} [{bar:40}] {percent:>3}% {elapsed}")
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ")
}

fn table(scenario: &Scenario, runs: &[(String, &RunOutput)]) -> String {
    let mut s = format!(
        "scenario {} (engine {}, {:.3} s)\n{:<22} {:>10} {:>10} {:>10} {:>8} {:>9} {:>8} {:>9} {:>4} {:>6} {:>6}  {}\n",
        scenario.name,
        scenario.sim.engine.name(),
        scenario.sim.duration,
        "controller",
        "rms pos mm",
        "max pos mm",
        "rms ori",
        "min σ̃",
        "t sing s",
        "max q̇",
        "max τ",
        "NaN",
        "limits",
        "modes",
        "final status"
    );
    for (label, r) in runs {
        let m = &r.summary;
        s += &format!(
            "{:<22} {:>10.3} {:>10.3} {:>10.5} {:>8.4} {:>9.3} {:>8.3} {:>9.3} {:>4} {:>6} {:>6}  {}{}\n",
            label,
            m.rms_position_error * 1e3,
            m.max_position_error * 1e3,
            m.rms_orientation_error,
            m.min_sigma,
            m.time_in_singular_region,
            m.max_joint_velocity,
            m.max_torque,
            m.nan_count,
            m.limit_violations,
            m.mode_changes.len(),
            m.final_status,
            if m.interrupted { " (interrupted)" } else { "" }
        );
    }
    s
}

/// The `run --json` and `compare --json` object of `runs` of `scenario` with the failed
/// expectations `failures`.
pub fn json_report(
    scenario: &Scenario,
    runs: &[(String, &RunOutput)],
    failures: &[String],
) -> serde_json::Value {
    json!({
        "scenario": scenario.name,
        "scenario_file": scenario.source,
        "engine": scenario.sim.engine.name(),
        "duration": scenario.sim.duration,
        "dt": scenario.sim.dt,
        "controllers": runs.iter().map(|(label, r)| {
            let mut v = serde_json::to_value(&r.summary).unwrap_or_default();
            v["controller"] = json!(label);
            v["recording"] = json!(r.recording);
            v
        }).collect::<Vec<_>>(),
        "expectations": { "passed": failures.is_empty(), "failures": failures },
    })
}

fn finish(scenario: &Scenario, runs: &[(String, &RunOutput)], json: bool) -> Result<ExitCode> {
    let failures = check_expectations(scenario, runs);
    let interrupted = runs.iter().any(|(_, r)| r.summary.interrupted);
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json_report(scenario, runs, &failures))?
        );
    } else {
        print!("{}", table(scenario, runs));
        for (label, r) in runs {
            if let Some(p) = &r.recording {
                println!("recording of {label}: {}", p.display());
            }
        }
        if failures.is_empty() {
            println!("expectations: all hold");
        }
    }
    for f in &failures {
        eprintln!("expectation failed: {f}");
    }
    if interrupted {
        eprintln!("interrupted: recordings were finished");
        return Ok(ExitCode::from(EXIT_INTERRUPTED));
    }
    Ok(if failures.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_EXPECTATION)
    })
}

/// The controller label of a run: `controller`, else the scenario's first; an unknown label
/// is an error naming `flag` (`--controller`) and the scenario's labels.
pub fn run_label(scenario: &Scenario, controller: Option<&str>, flag: &str) -> Result<String> {
    let label = match controller {
        Some(l) => l.to_string(),
        None => scenario
            .labels()
            .into_iter()
            .next()
            .context("scenario has no controllers")?,
    };
    check_labels(scenario, std::slice::from_ref(&label), flag)?;
    Ok(label)
}

/// Fails on the first of `labels` that is not a controller of `scenario`, naming `flag`.
pub fn check_labels(scenario: &Scenario, labels: &[String], flag: &str) -> Result<()> {
    for l in labels {
        if !scenario.controllers.contains_key(l) {
            bail!(
                "{flag}: unknown controller \"{l}\" in {} (labels: {})",
                scenario.source.display(),
                scenario.labels().join(", ")
            );
        }
    }
    Ok(())
}

/// Runs controller `label` of `scenario`, recording to `out` (checked against the free space
/// first unless `ignore_free_space`), keeping the trace.
pub fn run_scenario(
    scenario: &Scenario,
    label: &str,
    out: Option<PathBuf>,
    ignore_free_space: bool,
    interrupt: Option<&AtomicBool>,
    progress: Option<&(dyn Fn(f64) + Sync)>,
) -> Result<RunOutput> {
    if let (Some(out), false) = (&out, ignore_free_space) {
        let p = singular_runner::prepare(scenario)?;
        singular_runner::check_recording_fits(scenario, &p.model, out, 1)?;
    }
    let opts = RunOptions {
        out,
        interrupt,
        progress,
        keep_trace: true,
        prepared: None,
        ..Default::default()
    };
    Ok(run_one(scenario, label, &opts)?)
}

/// `singular run --live ADDR`: the run, paced (real time by default), its recording also served
/// on `addr` while it goes.
#[cfg(feature = "live")]
fn run_live(
    scenario: &Scenario,
    label: &str,
    out: Option<PathBuf>,
    args: &RunArgs,
    addr: &str,
    interrupt: &AtomicBool,
    progress: &(dyn Fn(f64) + Sync),
) -> Result<RunOutput> {
    if let (Some(out), false) = (&out, args.ignore_free_space) {
        let p = singular_runner::prepare(scenario)?;
        singular_runner::check_recording_fits(scenario, &p.model, out, 1)?;
    }
    let server = crate::live::LiveServer::start(addr)?;
    let make = || server.tap();
    let opts = RunOptions {
        out,
        interrupt: Some(interrupt),
        progress: Some(progress),
        tap: Some(&make),
        pace: Some(args.pace.unwrap_or(1.0)),
        ..Default::default()
    };
    let result = run_one(scenario, label, &opts);
    server.stop();
    Ok(result?)
}

#[cfg(not(feature = "live"))]
fn run_live(
    _: &Scenario,
    _: &str,
    _: Option<PathBuf>,
    _: &RunArgs,
    _: &str,
    _: &AtomicBool,
    _: &(dyn Fn(f64) + Sync),
) -> Result<RunOutput> {
    bail!("--live: this `singular` was built without the `live` feature")
}

/// Runs `labels` of `scenario` in parallel (one MCAP each into `record`, checked against the
/// free space first), keeping the traces; the first failed run is the error.
pub fn compare_scenario(
    scenario: &Scenario,
    labels: &[String],
    record: Option<&Path>,
    interrupt: Option<&AtomicBool>,
    progress: Option<&(dyn Fn(&str, f64) + Sync)>,
) -> Result<Vec<(String, RunOutput)>> {
    scenario.check_compare(labels.len())?;
    if let Some(dir) = record {
        let p = singular_runner::prepare(scenario)?;
        singular_runner::check_recording_fits(
            scenario,
            &p.model,
            &dir.join("x.mcap"),
            labels.len(),
        )?;
    }
    let out = compare(scenario, labels, record, interrupt, progress);
    let mut ok: Vec<(String, RunOutput)> = Vec::new();
    for (label, r) in out.runs {
        ok.push((
            label.clone(),
            r.with_context(|| format!("controller {label}"))?,
        ));
    }
    Ok(ok)
}

/// Writes the figures and report.md of `runs` into `dir`; returns the files written.
pub fn write_plots(
    dir: &Path,
    scenario: &Scenario,
    runs: &[(String, RunOutput)],
) -> Result<Vec<PathBuf>> {
    // summaries carry the label as `controller`
    let runs: Vec<ReportRun<'_>> = runs
        .iter()
        .map(|(_, r)| ReportRun {
            summary: &r.summary,
            trace: &r.trace,
        })
        .collect();
    Ok(write_report(dir, &scenario.name, &runs)?)
}

/// `singular run`.
pub fn run(args: &RunArgs, interrupt: &AtomicBool) -> Result<ExitCode> {
    let mut scenario = Scenario::from_file(&args.scenario)?;
    args.flags.apply(&mut scenario)?;
    scenario.mesh_embedding = args.mesh_embedding;
    let label = run_label(&scenario, args.controller.as_deref(), "--controller")?;
    let out = if args.no_record {
        None
    } else {
        Some(match (&args.out, &scenario.recording) {
            (Some(o), _) => o.clone(),
            (None, Some(r)) => singular_runner::recording_path(&r.path, &label),
            (None, None) => PathBuf::from("out").join(format!("{}_{label}.mcap", scenario.name)),
        })
    };
    let bar = (std::io::stderr().is_terminal() && !args.json).then(|| {
        ProgressBar::new(1000)
            .with_style(bar_style())
            .with_prefix(label.clone())
    });
    let progress = |f: f64| {
        if let Some(b) = &bar {
            b.set_position((f * 1000.0) as u64);
        }
    };
    let result = match &args.live {
        Some(addr) => run_live(&scenario, &label, out, args, addr, interrupt, &progress),
        None => run_scenario(
            &scenario,
            &label,
            out,
            args.ignore_free_space,
            Some(interrupt),
            Some(&progress),
        ),
    };
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let output = result?;
    finish(&scenario, &[(label, &output)], args.json)
}

/// `singular compare`.
pub fn compare_cmd(args: &CompareArgs, interrupt: &AtomicBool) -> Result<ExitCode> {
    let mut scenario = Scenario::from_file(&args.scenario)?;
    args.flags.apply(&mut scenario)?;
    scenario.mesh_embedding = args.mesh_embedding;
    let labels = args
        .controllers
        .clone()
        .unwrap_or_else(|| scenario.labels());
    check_labels(&scenario, &labels, "--controllers")?;
    let multi = MultiProgress::new();
    let show = std::io::stderr().is_terminal() && !args.json;
    let bars: Vec<(String, ProgressBar)> = labels
        .iter()
        .map(|l| {
            let b = if show {
                multi.add(ProgressBar::new(1000))
            } else {
                ProgressBar::hidden()
            };
            b.set_style(bar_style());
            b.set_prefix(l.clone());
            (l.clone(), b)
        })
        .collect();
    let progress = |label: &str, f: f64| {
        if let Some((_, b)) = bars.iter().find(|(l, _)| l == label) {
            b.set_position((f * 1000.0) as u64);
        }
    };
    let result = compare_scenario(
        &scenario,
        &labels,
        args.record.as_deref(),
        Some(interrupt),
        Some(&progress),
    );
    for (_, b) in &bars {
        b.finish_and_clear();
    }
    let ok = result?;
    let refs: Vec<(String, &RunOutput)> = ok.iter().map(|(l, r)| (l.clone(), r)).collect();
    if let Some(dir) = &args.plots {
        let files = write_plots(dir, &scenario, &ok)?;
        if !args.json {
            println!("wrote {} report files to {}", files.len(), dir.display());
        }
    }
    finish(&scenario, &refs, args.json)
}
