//! Work units: one case × one controller label, with a stable id (a content hash of the case
//! text and the controller's TOML), the suite manifest, shards, resumable parallel runs and the
//! per-unit result files (`<out>/units/<id>.json`, written atomically).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::cases::{parse_case, resolve, Case, RobotDirs, SuiteConfig};
use super::rng::content_id;
use crate::run::{run_one, RunOptions};
use crate::RunnerError;

/// Manifest format version.
const MANIFEST_FORMAT: u32 = 1;

/// A parameter grid of one controller kind: `kind.param=v1,v2,...`.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// Controller kind (e.g. `osc_dls`).
    pub kind: String,
    /// Parameter (e.g. `lambda_max`).
    pub param: String,
    /// Values.
    pub values: Vec<f64>,
}

/// Label of the type-II paper's law (`kind = "osc_type2"`, `variant = "paper"`) in the suite.
pub const PAPER_LABEL: &str = "osc_type2_paper";

/// The default sweeps of the fair baselines: DLS λ_max and SVF σ0, each over two decades
/// around its default.
pub fn default_sweeps() -> Vec<Sweep> {
    vec![
        Sweep {
            kind: "osc_dls".into(),
            param: "lambda_max".into(),
            values: vec![0.01, 0.03, 0.1, 0.3, 1.0],
        },
        Sweep {
            kind: "osc_svf".into(),
            param: "sigma0".into(),
            values: vec![0.001, 0.002, 0.005, 0.01, 0.02],
        },
    ]
}

fn invalid(field: &str, message: impl Into<String>) -> RunnerError {
    RunnerError::Invalid {
        field: field.into(),
        message: message.into(),
    }
}

/// Parses `kind.param=v1,v2,...`.
pub fn parse_sweep(s: &str) -> Result<Sweep, RunnerError> {
    let bad = |m: &str| {
        invalid(
            "--sweep",
            format!(
                "\"{s}\": {m} (expected kind.param=v1,v2,..., e.g. osc_dls.lambda_max=0.01,0.1)"
            ),
        )
    };
    let (lhs, rhs) = s.split_once('=').ok_or_else(|| bad("no '='"))?;
    let (kind, param) = lhs
        .split_once('.')
        .ok_or_else(|| bad("no '.' between kind and parameter"))?;
    if singular_control::spec::ControllerSpec::default_for(kind).is_none() {
        return Err(bad(&format!("unknown controller kind \"{kind}\"")));
    }
    let values = rhs
        .split(',')
        .map(|v| v.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<Vec<f64>>>()
        .ok_or_else(|| bad("values must be finite numbers"))?;
    if values.is_empty() {
        return Err(bad("no values"));
    }
    Ok(Sweep {
        kind: kind.into(),
        param: param.into(),
        values,
    })
}

/// One controller of the suite.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerEntry {
    /// Label (`osc_dls`, or `osc_dls:lambda_max=0.03` for a sweep point).
    pub label: String,
    /// Its TOML table body (`kind = ...` and the swept parameter).
    pub toml: String,
    /// Kind.
    pub kind: String,
    /// The swept parameter and value, if any.
    pub sweep: Option<(String, f64)>,
}

impl ControllerEntry {
    /// `kind` with its default parameters, labelled by its kind.
    pub fn default_of(kind: &str) -> Self {
        ControllerEntry {
            label: kind.to_string(),
            toml: format!("kind = \"{kind}\"\n"),
            kind: kind.to_string(),
            sweep: None,
        }
    }

    /// The `[controllers."label"]` table.
    pub fn table(&self) -> String {
        format!("\n[controllers.\"{}\"]\n{}", self.label, self.toml)
    }
}

/// The suite's controllers: `osc_type2`, `osc_svf` and `osc_dls` with default parameters, then
/// one entry per sweep value. Every entry is checked to parse as a controller.
pub fn controller_set(sweeps: &[Sweep]) -> Result<Vec<ControllerEntry>, RunnerError> {
    let mut out: Vec<ControllerEntry> = ["osc_type2", "osc_svf", "osc_dls"]
        .iter()
        .map(|k| ControllerEntry::default_of(k))
        .collect();
    // the type-II paper's law, reported as its own row beside the need law
    out.push(ControllerEntry {
        label: PAPER_LABEL.into(),
        toml: "kind = \"osc_type2\"\nvariant = \"paper\"\n".into(),
        kind: "osc_type2".into(),
        sweep: None,
    });
    for sw in sweeps {
        for v in &sw.values {
            let label = format!("{}:{}={v:?}", sw.kind, sw.param);
            let toml = format!("kind = \"{}\"\n{} = {v:?}\n", sw.kind, sw.param);
            toml::from_str::<singular_control::spec::ControllerSpec>(&toml).map_err(|e| {
                invalid(
                    "--sweep",
                    format!("{}.{}: {}", sw.kind, sw.param, e.message().trim()),
                )
            })?;
            if !out.iter().any(|e| e.label == label) {
                out.push(ControllerEntry {
                    label,
                    toml,
                    kind: sw.kind.clone(),
                    sweep: Some((sw.param.clone(), *v)),
                });
            }
        }
    }
    Ok(out)
}

/// The controllers of a suite of `families`: [`controller_set`], then, when a family runs the
/// velocity-level methods ([`super::THROUGH_KINDS`]) with default parameters.
pub fn controller_set_for(
    sweeps: &[Sweep],
    families: &[super::Family],
) -> Result<Vec<ControllerEntry>, RunnerError> {
    let mut out = controller_set(sweeps)?;
    if families.iter().any(|f| f.velocity_level()) {
        out.extend(
            super::through::THROUGH_KINDS
                .iter()
                .map(|k| ControllerEntry::default_of(k)),
        );
    }
    Ok(out)
}

/// One case under one controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorkUnit {
    /// Content hash of the case text and the controller table (32 hex digits).
    pub id: String,
    /// Case name.
    pub case: String,
    /// Controller label.
    pub label: String,
}

/// Every unit of the suite, case-major, controllers in set order (each case under the
/// controllers its family runs).
pub fn work_units(cases: &[Case], set: &[ControllerEntry]) -> Vec<WorkUnit> {
    cases
        .iter()
        .flat_map(|c| {
            set.iter()
                .filter(|e| c.family.runs(&e.kind))
                .map(move |e| WorkUnit {
                    id: content_id(format!("{}{}", c.text, e.table()).as_bytes()),
                    case: c.name.clone(),
                    label: e.label.clone(),
                })
        })
        .collect()
}

/// Shard `index` of `count` (0-based): the units whose id, read as a number, is `index` mod
/// `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based index.
    pub index: u64,
    /// Number of shards.
    pub count: u64,
}

impl Shard {
    /// The whole suite.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/N` with 0 ≤ I < N.
    pub fn parse(s: &str) -> Result<Shard, RunnerError> {
        let parsed = s.split_once('/').and_then(|(i, n)| {
            Some((i.trim().parse::<u64>().ok()?, n.trim().parse::<u64>().ok()?))
        });
        match parsed {
            Some((index, count)) if count > 0 && index < count => Ok(Shard { index, count }),
            _ => Err(invalid(
                "--shard",
                format!("\"{s}\": expected I/N with 0 <= I < N, e.g. 0/4"),
            )),
        }
    }

    /// Whether `unit` belongs to this shard.
    pub fn contains(&self, unit: &WorkUnit) -> bool {
        let head = u64::from_str_radix(&unit.id[..16], 16).unwrap_or(0);
        head % self.count == self.index
    }
}

/// Everything that fixes a suite's report (written as `<out>/suite.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Format version.
    pub format: u32,
    /// Seed.
    pub seed: u64,
    /// Families in report order.
    pub families: Vec<String>,
    /// Controllers.
    pub controllers: Vec<ControllerEntry>,
    /// Cases.
    pub cases: Vec<ManifestCase>,
    /// Units.
    pub units: Vec<WorkUnit>,
}

/// A case in the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ManifestCase {
    /// Name.
    pub name: String,
    /// Family name.
    pub family: String,
    /// Unavoidable RMS position error (m), boundary families.
    pub unavoidable_rms: Option<f64>,
    /// Draws rejected before it (unreachable start).
    pub rejected: u64,
}

impl Manifest {
    /// The manifest of `cases` under `set`.
    pub fn new(
        seed: u64,
        families: &[super::Family],
        cases: &[Case],
        set: &[ControllerEntry],
    ) -> Self {
        Manifest {
            format: MANIFEST_FORMAT,
            seed,
            families: families.iter().map(|f| f.name().to_string()).collect(),
            controllers: set.to_vec(),
            cases: cases
                .iter()
                .map(|c| ManifestCase {
                    name: c.name.clone(),
                    family: c.family.name().to_string(),
                    unavoidable_rms: c.unavoidable_rms,
                    rejected: c.rejected,
                })
                .collect(),
            units: work_units(cases, set),
        }
    }
}

fn io_err(path: &Path, e: impl std::fmt::Display) -> RunnerError {
    RunnerError::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes `bytes` to `path` through a temporary file and a rename (no half-written results).
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RunnerError> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    }
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    std::fs::write(&tmp, bytes).map_err(|e| io_err(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| io_err(path, e))
}

/// Writes `<out>/suite.json` and the case files `<out>/cases/<name>.toml` (every controller).
pub fn write_manifest(
    out: &Path,
    manifest: &Manifest,
    cases: &[Case],
    robots_dir: &Path,
) -> Result<(), RunnerError> {
    let json = serde_json::to_string_pretty(manifest).map_err(|e| io_err(out, e))?;
    write_atomic(&out.join("suite.json"), format!("{json}\n").as_bytes())?;
    let robots = std::fs::canonicalize(robots_dir).unwrap_or_else(|_| robots_dir.to_path_buf());
    let tables: String = manifest
        .controllers
        .iter()
        .map(ControllerEntry::table)
        .collect();
    for c in cases {
        let text = format!("{}{tables}", resolve(&c.text, &robots));
        write_atomic(
            &out.join("cases").join(format!("{}.toml", c.name)),
            text.as_bytes(),
        )?;
    }
    Ok(())
}

/// Reads `<dir>/suite.json`.
pub fn read_manifest(dir: &Path) -> Result<Manifest, RunnerError> {
    let path = dir.join("suite.json");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| invalid(&path.display().to_string(), format!("cannot read: {e}")))?;
    serde_json::from_str(&text).map_err(|e| invalid(&path.display().to_string(), e.to_string()))
}

/// The metrics of one unit (`<out>/units/<id>.json`). No wall times: results are reproducible.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnitResult {
    /// Unit id.
    pub id: String,
    /// Case name.
    pub case: String,
    /// Controller label.
    pub label: String,
    /// RMS position error (m).
    pub rms_position_error: f64,
    /// RMS orientation error (rad).
    pub rms_orientation_error: f64,
    /// Max position error (m).
    pub max_position_error: f64,
    /// Non-finite values met (the run stops at the first).
    pub nan_count: u64,
    /// Steps beyond a limit or with a clamped command.
    pub limit_violations: u64,
    /// Status at the end.
    pub final_status: String,
    /// Steps run.
    pub steps: u64,
    /// Build or engine error, if the run failed.
    pub error: Option<String>,
    /// Max distance of the tip from the goal's path, timing ignored (m).
    #[serde(default)]
    pub max_path_deviation: f64,
    /// RMS distance of the tip from the goal's path (m).
    #[serde(default)]
    pub rms_path_deviation: f64,
    /// Max angle of the tip's orientation from the path's (rad).
    #[serde(default)]
    pub max_path_orientation_deviation: f64,
    /// Fraction of the path passed, 0..1.
    #[serde(default)]
    pub path_completion: f64,
    /// When the path was completed (s), if it was.
    #[serde(default)]
    pub completion_time: Option<f64>,
}

fn finite_or(x: f64, fallback: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        fallback
    }
}

fn run_unit(
    case: &Case,
    entry: &ControllerEntry,
    unit: &WorkUnit,
    dirs: RobotDirs,
    interrupt: Option<&AtomicBool>,
) -> Option<UnitResult> {
    let path = PathBuf::from(format!("{}.toml", case.name));
    let result = parse_case(&case.text, &entry.table(), dirs, &path).and_then(|s| {
        run_one(
            &s,
            &entry.label,
            &RunOptions {
                out: None,
                interrupt,
                progress: None,
                keep_trace: false,
                prepared: None,
                ..Default::default()
            },
        )
    });
    let base = UnitResult {
        id: unit.id.clone(),
        case: unit.case.clone(),
        label: unit.label.clone(),
        rms_position_error: 0.0,
        rms_orientation_error: 0.0,
        max_position_error: 0.0,
        nan_count: 0,
        limit_violations: 0,
        final_status: String::new(),
        steps: 0,
        error: None,
        max_path_deviation: 0.0,
        rms_path_deviation: 0.0,
        max_path_orientation_deviation: 0.0,
        path_completion: 0.0,
        completion_time: None,
    };
    Some(match result {
        Ok(out) => {
            let m = out.summary;
            if m.interrupted {
                return None;
            }
            UnitResult {
                rms_position_error: finite_or(m.rms_position_error, 1.0),
                rms_orientation_error: finite_or(m.rms_orientation_error, 1.0),
                max_position_error: finite_or(m.max_position_error, 1.0),
                nan_count: m.nan_count,
                limit_violations: m.limit_violations,
                final_status: m.final_status,
                steps: m.steps,
                max_path_deviation: finite_or(m.max_path_deviation, 1.0),
                rms_path_deviation: finite_or(m.rms_path_deviation, 1.0),
                max_path_orientation_deviation: finite_or(m.max_path_orientation_deviation, 1.0),
                path_completion: finite_or(m.path_completion, 0.0),
                completion_time: m.completion_time,
                ..base
            }
        }
        Err(e) => UnitResult {
            final_status: "error".into(),
            error: Some(e.to_string()),
            ..base
        },
    })
}

/// Counts of a [`run_units`] call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunCounts {
    /// Units run now.
    pub ran: usize,
    /// Units of the shard skipped because their result exists (resume).
    pub skipped: usize,
}

/// Runs the units of `shard` in parallel (rayon) whose `<out>/units/<id>.json` does not exist
/// yet, writing each result as it finishes; the robots are found through `cfg`'s robots
/// directory and package path. `only`: restrict to these ids. `progress(done,
/// total)` is called after each unit.
#[allow(clippy::too_many_arguments)]
pub fn run_units(
    cases: &[Case],
    set: &[ControllerEntry],
    units: &[WorkUnit],
    cfg: &SuiteConfig,
    out: &Path,
    shard: Shard,
    only: Option<&[String]>,
    interrupt: Option<&AtomicBool>,
    progress: Option<&(dyn Fn(usize, usize) + Sync)>,
) -> Result<RunCounts, RunnerError> {
    let by_case: BTreeMap<&str, &Case> = cases.iter().map(|c| (c.name.as_str(), c)).collect();
    let by_label: BTreeMap<&str, &ControllerEntry> =
        set.iter().map(|e| (e.label.as_str(), e)).collect();
    let dir = out.join("units");
    std::fs::create_dir_all(&dir).map_err(|e| io_err(&dir, e))?;
    let mine: Vec<&WorkUnit> = units
        .iter()
        .filter(|u| shard.contains(u) && only.is_none_or(|o| o.contains(&u.id)))
        .collect();
    let todo: Vec<&WorkUnit> = mine
        .iter()
        .copied()
        .filter(|u| !dir.join(format!("{}.json", u.id)).exists())
        .collect();
    let done = AtomicUsize::new(0);
    let total = todo.len();
    todo.par_iter()
        .map(|u| {
            let (Some(case), Some(entry)) =
                (by_case.get(u.case.as_str()), by_label.get(u.label.as_str()))
            else {
                return Err(invalid(
                    "suite",
                    format!("unit {} names an unknown case or label", u.id),
                ));
            };
            let dirs = RobotDirs {
                robots: &cfg.robots_dir,
                packages: &cfg.package_path,
            };
            if let Some(r) = run_unit(case, entry, u, dirs, interrupt) {
                let json = serde_json::to_string_pretty(&r).map_err(|e| io_err(&dir, e))?;
                write_atomic(
                    &dir.join(format!("{}.json", u.id)),
                    format!("{json}\n").as_bytes(),
                )?;
            }
            let k = done.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(p) = progress {
                p(k, total);
            }
            Ok(())
        })
        .collect::<Result<Vec<()>, RunnerError>>()?;
    Ok(RunCounts {
        ran: total,
        skipped: mine.len() - total,
    })
}

/// Reads every `<dir>/units/*.json` of `dirs` (later directories do not override earlier ones).
pub fn read_results(dirs: &[PathBuf]) -> Result<BTreeMap<String, UnitResult>, RunnerError> {
    let mut out = BTreeMap::new();
    for d in dirs {
        let dir = d.join("units");
        let Ok(entries) = std::fs::read_dir(&dir) else {
            continue;
        };
        let mut paths: Vec<PathBuf> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect();
        paths.sort();
        for p in paths {
            let text = std::fs::read_to_string(&p).map_err(|e| io_err(&p, e))?;
            let r: UnitResult = serde_json::from_str(&text)
                .map_err(|e| invalid(&p.display().to_string(), e.to_string()))?;
            out.entry(r.id.clone()).or_insert(r);
        }
    }
    Ok(out)
}
