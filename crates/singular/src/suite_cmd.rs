//! `singular suite` (generate and run a randomized benchmark, or one shard of it) and
//! `singular suite merge` (combine shard outputs into one report).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::AtomicBool;

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use singular_runner::suite::{
    controller_set_for, generate, parse_sweep, read_manifest, read_results, robot_available,
    run_units, suite_report, write_manifest, write_suite_report, Case, ControllerEntry, Family,
    Manifest, Shard, SuiteConfig, SuiteReport, SuiteRobot,
};
use singular_runner::Engine;

/// Arguments of `singular suite`.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SuiteArgs {
    #[command(subcommand)]
    pub command: Option<SuiteCommand>,
    #[command(flatten)]
    pub run: SuiteRunArgs,
}

/// `singular suite merge`.
#[derive(Subcommand, Debug)]
pub enum SuiteCommand {
    /// Combine the outputs of shards (or resumed runs) into one report, identical to a local run's.
    Merge(MergeArgs),
}

/// Arguments of a suite run.
#[derive(Args, Debug)]
pub struct SuiteRunArgs {
    /// Seed; the same seed gives the same cases, unit ids and report.
    #[arg(long, default_value_t = 7)]
    pub seed: u64,
    /// Number of cases, dealt round-robin over the families.
    #[arg(long, default_value_t = 120)]
    pub cases: usize,
    /// Output directory (suite.json, cases/, units/, report/).
    #[arg(long, default_value = "out/suite")]
    pub out: PathBuf,
    /// Families or groups, comma separated: family names, `ntu` (the NTU arm's families on
    /// both engines), `ntu_ideal`, `ntu_rapier`, `published` (the UR5, Panda and xArm 7
    /// families), `through` (velocity-level methods through singular poses), `all`. Default: `ntu`, and `published` too when its robots are found.
    #[arg(long, value_delimiter = ',')]
    pub families: Option<Vec<String>>,
    /// Directories searched for the published arms' `package://` URIs (`:`-separated), before
    /// `ROS_PACKAGE_PATH`: e.g. example-robot-data's `cmeel.prefix/share`.
    #[arg(long)]
    pub package_path: Option<String>,
    /// Extra parameter grid, `kind.param=v1,v2,...` (repeatable).
    #[arg(long)]
    pub sweep: Vec<String>,
    /// Leave out the default sweeps (osc_dls.lambda_max and osc_svf.sigma0).
    #[arg(long)]
    pub no_default_sweeps: bool,
    /// Run only shard I of N (0-based), e.g. `--shard 0/4`; merge the shards afterwards.
    #[arg(long)]
    pub shard: Option<String>,
    /// Run only these unit ids (comma separated).
    #[arg(long, value_delimiter = ',')]
    pub only: Option<Vec<String>>,
    /// Generate only these cases (comma separated names; with --only, for workers).
    #[arg(long, value_delimiter = ',')]
    pub only_cases: Option<Vec<String>>,
    /// Write suite.json and the case files, print the units (of the shard) as JSON lines, and
    /// exit without running.
    #[arg(long)]
    pub list_units: bool,
    /// The robots directory.
    #[arg(long, default_value = "robots")]
    pub robots: PathBuf,
}

/// Arguments of `singular suite merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// Shard output directories (each with suite.json and units/).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Write the merged suite.json, units/ index and report/ here (default: the first directory).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The families of a name or group of `--families`.
fn family_group(name: &str) -> Option<Vec<Family>> {
    let ntu = |f: &Family| {
        matches!(f.robot(), SuiteRobot::NtuIdeal | SuiteRobot::Ntu) && !f.velocity_level()
    };
    let pick = |keep: &dyn Fn(&Family) -> bool| Family::ALL.iter().copied().filter(keep).collect();
    match name {
        "all" => Some(Family::ALL.to_vec()),
        "ntu" => Some(pick(&ntu)),
        "ntu_ideal" => Some(pick(&|f| ntu(f) && f.engine() == Engine::Ideal)),
        "ntu_rapier" => Some(pick(&|f| ntu(f) && f.engine() == Engine::Rapier)),
        "published" => Some(pick(&|f| f.robot().is_published())),
        "through" => Some(pick(&|f| f.velocity_level())),
        _ => Family::from_name(name).map(|f| vec![f]),
    }
}

/// Said when the default families leave the published arms out.
const NO_PUBLISHED: &str = "note: the published-arm families are left out (example-robot-data not found; pass --package-path or ROS_PACKAGE_PATH, or --families ntu to silence this)";

/// The families of the arguments, in report order, each once; without `--families`, whether
/// the published arms were left out.
fn families(a: &SuiteRunArgs, package_path: &[PathBuf]) -> Result<(Vec<Family>, bool)> {
    let Some(names) = &a.families else {
        let published = family_group("published").unwrap_or_default();
        let found = published
            .iter()
            .all(|f| robot_available(*f, &a.robots, package_path));
        let group = if found { "all" } else { "ntu" };
        return Ok((family_group(group).unwrap_or_default(), !found));
    };
    let mut picked = Vec::new();
    for n in names {
        let fams = family_group(n).with_context(|| {
            let all: Vec<&str> = Family::ALL.iter().map(|f| f.name()).collect();
            format!(
                "--families: unknown family \"{n}\" (groups: all, ntu, ntu_ideal, ntu_rapier, published, through; families: {})",
                all.join(", ")
            )
        })?;
        picked.extend(fams);
    }
    let mut out: Vec<Family> = Family::ALL
        .iter()
        .copied()
        .filter(|f| picked.contains(f))
        .collect();
    out.dedup();
    Ok((out, false))
}

/// The families and sweeps of the arguments, and whether the default families left the
/// published arms out.
fn config(a: &SuiteRunArgs) -> Result<(SuiteConfig, Vec<singular_runner::suite::Sweep>, bool)> {
    let package_path: Vec<PathBuf> = a
        .package_path
        .as_deref()
        .map(|l| {
            l.split(':')
                .filter(|s| !s.trim().is_empty())
                .map(|s| PathBuf::from(s.trim()))
                .collect()
        })
        .unwrap_or_default();
    let (families, left_out) = families(a, &package_path)?;
    let mut sweeps = if a.no_default_sweeps {
        Vec::new()
    } else {
        singular_runner::suite::default_sweeps()
    };
    for s in &a.sweep {
        sweeps.push(parse_sweep(s)?);
    }
    Ok((
        SuiteConfig {
            seed: a.seed,
            cases: a.cases,
            families,
            robots_dir: a.robots.clone(),
            package_path,
            only_cases: a.only_cases.clone(),
        },
        sweeps,
        left_out,
    ))
}

fn headline(r: &SuiteReport) -> String {
    let mut s = format!(
        "{:<24} {:>6} {:>14} {:>10} {:>10} {:>10} {:>9} {:>9} {:>8} {:>4}\n",
        "family", "cases", "type2 gm mm", "÷svf", "÷dls", "÷best", "win", "tied", "worst", "NaN"
    );
    for f in r.families.iter().filter(|f| f.cases > 0) {
        if let Some(t) = f.rows.iter().find(|r| r.row == "osc_type2") {
            let p = |k: &str| t.position_ratio.get(k).copied().unwrap_or(f64::NAN);
            s += &format!(
                "{:<24} {:>6} {:>14.3} {:>10.3} {:>10.3} {:>10.3} {:>8.0}% {:>8.0}% {:>8.2} {:>4}\n",
                f.family,
                f.cases,
                t.geomean_rms_position_mm,
                p("osc_svf"),
                p("osc_dls"),
                p("best_baseline"),
                t.win_rate * 100.0,
                t.best_or_tied_rate * 100.0,
                t.worst_ratio_vs_best_baseline,
                t.nan_cases
            );
        }
    }
    for t in r.through.iter().filter(|t| t.cases > 0) {
        for row in &t.rows {
            s += &format!(
                "{:<24} {:>6} {:>14} completed {:>4.0}%  on path {:>4.0}%  worst {:.2} mm  NaN {}\n",
                t.family,
                t.cases,
                row.label,
                row.completion_rate * 100.0,
                row.on_path_rate * 100.0,
                row.worst_max_path_deviation_mm,
                row.nan_cases
            );
        }
    }
    s
}

/// The report of the results in `dirs` of manifest `m`; missing units are an error naming `out`.
fn build_report(out: &Path, m: &Manifest, dirs: &[PathBuf]) -> Result<SuiteReport> {
    let results = read_results(dirs)?;
    let r = suite_report(m, &results);
    if r.missing_units > 0 {
        bail!(
            "{}: {} of {} units have no result (run the missing shards, or re-run to resume)",
            out.display(),
            r.missing_units,
            r.units
        );
    }
    Ok(r)
}

fn report_and_print(out: &Path, m: &Manifest, dirs: &[PathBuf]) -> Result<ExitCode> {
    let r = build_report(out, m, dirs)?;
    let files = write_suite_report(&out.join("report"), &r)?;
    print!("{}", headline(&r));
    eprintln!(
        "wrote {} report files to {}",
        files.len(),
        out.join("report").display()
    );
    Ok(ExitCode::SUCCESS)
}

/// The cases, controller set and manifest of the arguments, the manifest and case files
/// written to `a.out`.
fn prepare(a: &SuiteRunArgs) -> Result<(SuiteConfig, Vec<ControllerEntry>, Vec<Case>, Manifest)> {
    let (cfg, sweeps, left_out) = config(a)?;
    let set = controller_set_for(&sweeps, &cfg.families)?;
    let cases = generate(&cfg)?;
    if left_out {
        eprintln!("{NO_PUBLISHED}");
    }
    let manifest = Manifest::new(cfg.seed, &cfg.families, &cases, &set);
    write_manifest(&a.out, &manifest, &cases, &cfg.robots_dir)?;
    Ok((cfg, set, cases, manifest))
}

/// Runs every unit of the suite of `a` (resuming: results already in `a.out` are kept),
/// writes its report into `a.out/report` and returns it as `report/summary.json`'s object.
pub fn run_suite(a: &SuiteRunArgs, interrupt: Option<&AtomicBool>) -> Result<serde_json::Value> {
    let (cfg, set, cases, manifest) = prepare(a)?;
    run_units(
        &cases,
        &set,
        &manifest.units,
        &cfg,
        &a.out,
        Shard::ALL,
        a.only.as_deref(),
        interrupt,
        None,
    )?;
    if interrupt.is_some_and(|f| f.load(std::sync::atomic::Ordering::Relaxed)) {
        bail!("interrupted; finished units are kept, re-run the same call to resume");
    }
    let r = build_report(&a.out, &manifest, std::slice::from_ref(&a.out))?;
    write_suite_report(&a.out.join("report"), &r)?;
    Ok(serde_json::to_value(&r)?)
}

/// `singular suite`.
pub fn run(args: &SuiteArgs, interrupt: &AtomicBool) -> Result<ExitCode> {
    if let Some(SuiteCommand::Merge(m)) = &args.command {
        return merge(m);
    }
    let a = &args.run;
    let shard = match &a.shard {
        Some(s) => Shard::parse(s)?,
        None => Shard::ALL,
    };
    let (cfg, set, cases, manifest) = prepare(a)?;
    if a.list_units {
        for u in manifest.units.iter().filter(|u| shard.contains(u)) {
            println!("{}", serde_json::to_string(u)?);
        }
        return Ok(ExitCode::SUCCESS);
    }
    let show = std::io::stderr().is_terminal();
    let bar = if show {
        ProgressBar::new(0)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} units {elapsed} (eta {eta})")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar.set_prefix(format!("suite seed {}", cfg.seed));
    let progress = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
    };
    let counts = run_units(
        &cases,
        &set,
        &manifest.units,
        &cfg,
        &a.out,
        shard,
        a.only.as_deref(),
        Some(interrupt),
        Some(&progress),
    )?;
    bar.finish_and_clear();
    if interrupt.load(std::sync::atomic::Ordering::Relaxed) {
        eprintln!("interrupted; finished units are kept, re-run the same command to resume");
        return Ok(ExitCode::from(crate::scenario_cmds::EXIT_INTERRUPTED));
    }
    eprintln!(
        "{}: {} cases, {} units in this shard: ran {}, kept {} existing results",
        a.out.display(),
        cases.len(),
        counts.ran + counts.skipped,
        counts.ran,
        counts.skipped
    );
    if shard != Shard::ALL || a.only.is_some() || a.only_cases.is_some() {
        eprintln!("partial run: combine the outputs with `singular suite merge DIR...`");
        return Ok(ExitCode::SUCCESS);
    }
    report_and_print(&a.out, &manifest, std::slice::from_ref(&a.out))
}

fn merge(m: &MergeArgs) -> Result<ExitCode> {
    let first = read_manifest(&m.dirs[0])?;
    for d in &m.dirs[1..] {
        let other = read_manifest(d)?;
        if other != first {
            bail!(
                "{}: suite.json differs from {}'s (another seed, case count, family or controller set)",
                d.join("suite.json").display(),
                m.dirs[0].display()
            );
        }
    }
    let out = m.out.clone().unwrap_or_else(|| m.dirs[0].clone());
    if m.out.is_some() {
        let json = serde_json::to_string_pretty(&first)?;
        std::fs::create_dir_all(&out)
            .with_context(|| format!("{}: cannot create", out.display()))?;
        std::fs::write(out.join("suite.json"), format!("{json}\n"))
            .with_context(|| format!("{}: cannot write", out.join("suite.json").display()))?;
    }
    report_and_print(&out, &first, &m.dirs)
}
