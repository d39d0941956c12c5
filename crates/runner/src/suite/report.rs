//! The suite report: per family, geometric-mean RMS errors, ratios against each baseline (the
//! defaults and the best point of each sweep), win rates, the worst case, NaN and limit counts,
//! and for boundary families the unavoidable error and each controller's excess over it.
//! Deterministic from the manifest and the unit results (no times, no paths).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::units::{write_atomic, Manifest, UnitResult};
use crate::RunnerError;

/// A failed run (NaN, engine or build error) counts with this RMS error (m / rad).
pub const FAILED_ERROR: f64 = 1.0;
/// "Best" means within this factor of the smallest error of the case.
pub const WIN_MARGIN: f64 = 1.02;
/// "Tied" also means within this distance of the better default baseline (mm).
pub const TIE_MM: f64 = 0.1;

/// One row of a family table.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct ControllerRow {
    /// Row name (`osc_type2`, `osc_svf`, `osc_dls`, `best_dls`, `best_svf`).
    pub row: String,
    /// The controller label behind it.
    pub label: String,
    /// Geometric-mean RMS position error (mm).
    pub geomean_rms_position_mm: f64,
    /// Geometric-mean RMS orientation error (mrad).
    pub geomean_rms_orientation_mrad: f64,
    /// Geometric mean of the per-case position-error ratio against each baseline row.
    pub position_ratio: BTreeMap<String, f64>,
    /// Geometric mean of the per-case orientation-error ratio against `osc_svf`.
    pub orientation_ratio_vs_svf: f64,
    /// Share of the cases where this row is best or within 2 % of the best row.
    pub win_rate: f64,
    /// Share of the cases where this row is best or tied against the better of the default
    /// baselines `osc_svf` and `osc_dls`: within 2 % ([`WIN_MARGIN`]) or within 0.1 mm
    /// ([`TIE_MM`]) of it, or below it.
    #[serde(default)]
    pub best_or_tied_rate: f64,
    /// Largest per-case ratio against the better of `osc_svf` and `osc_dls`.
    #[serde(default)]
    pub worst_ratio_vs_default_baselines: f64,
    /// Largest per-case ratio against the best baseline, and its case.
    pub worst_ratio_vs_best_baseline: f64,
    /// The case of the worst ratio.
    pub worst_case: String,
    /// Cases with a non-finite state or command, or a failed run.
    pub nan_cases: usize,
    /// Cases with at least one limit violation or clamped command.
    pub limit_cases: usize,
    /// Boundary families: mean excess of the RMS position error over the unavoidable one (mm).
    pub mean_excess_mm: Option<f64>,
}

/// One case of a family table (errors in mm).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct CaseRow {
    /// Case name.
    pub case: String,
    /// Unavoidable RMS position error (mm), boundary families.
    pub unavoidable_mm: Option<f64>,
    /// RMS position error per row (mm).
    pub rms_position_mm: BTreeMap<String, f64>,
    /// The smallest baseline error of the case (mm).
    pub best_baseline_mm: f64,
    /// `osc_type2` / best baseline.
    pub type2_ratio: f64,
}

/// One family (or a union of families).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FamilyReport {
    /// Family name, or `all`, `all_ideal`, `all_rapier`.
    pub family: String,
    /// Cases.
    pub cases: usize,
    /// Draws rejected because the start was unreachable.
    pub rejected_draws: u64,
    /// Mean unavoidable RMS position error (mm), boundary families.
    pub mean_unavoidable_mm: Option<f64>,
    /// Rows.
    pub rows: Vec<ControllerRow>,
    /// Per-case errors.
    pub per_case: Vec<CaseRow>,
}

/// One sweep: geometric-mean RMS position error (mm) per value, overall and per family.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SweepReport {
    /// Controller kind.
    pub kind: String,
    /// Parameter.
    pub param: String,
    /// `(value, label)` of each point, the default (value `None`) first.
    pub points: Vec<(Option<f64>, String)>,
    /// Family (and `all`) → geometric mean per point, in `points` order.
    pub geomean_rms_position_mm: BTreeMap<String, Vec<f64>>,
}

/// The whole report (`report/summary.json`).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct SuiteReport {
    /// Seed.
    pub seed: u64,
    /// Units in the suite.
    pub units: usize,
    /// Units without a result (0 for a complete report).
    pub missing_units: usize,
    /// Per family, then the unions of [`groups`] that hold a family of the suite (`all`,
    /// `all_ideal` and `all_rapier` always).
    pub families: Vec<FamilyReport>,
    /// Sweeps.
    pub sweeps: Vec<SweepReport>,
    /// Each rapier twin against its ideal-engine family, case by case.
    #[serde(default)]
    pub twins: Vec<TwinReport>,
    /// The through-singularity families (velocity-level methods, judged by the path).
    #[serde(default)]
    pub through: Vec<super::through::ThroughReport>,
}

/// A rapier family against the ideal-engine family it re-runs (the same paths).
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct TwinReport {
    /// The rapier family.
    pub family: String,
    /// The ideal-engine family.
    pub ideal: String,
    /// Cases present in both.
    pub cases: usize,
    /// Per default row (`osc_type2`, `osc_svf`, `osc_dls`): the geometric mean over the cases
    /// of rapier's RMS position error over the ideal engine's.
    pub rapier_over_ideal: BTreeMap<String, f64>,
    /// Per default row: the largest such ratio.
    pub worst_rapier_over_ideal: BTreeMap<String, f64>,
}

type Member = Box<dyn Fn(&str) -> bool>;

/// The report's unions of families, by name: `all`; per engine `all_ideal`, `all_rapier`;
/// per robot set `all_ntu`, `all_ntu_ideal`, `all_ntu_rapier`, `all_published`; per published
/// robot `robot_<name>`.
pub fn groups() -> Vec<(String, Member)> {
    use super::{Family, SuiteRobot};
    let fam = |f: &str| Family::from_name(f);
    let engine = move |e: crate::Engine| -> Member {
        Box::new(move |f: &str| fam(f).is_some_and(|f| f.engine() == e))
    };
    let ntu = move |f: &str| fam(f).is_some_and(|f| !f.robot().is_published());
    let mut out: Vec<(String, Member)> = vec![
        ("all".into(), Box::new(|_: &str| true)),
        ("all_ideal".into(), engine(crate::Engine::Ideal)),
        ("all_rapier".into(), engine(crate::Engine::Rapier)),
        ("all_ntu".into(), Box::new(ntu)),
        (
            "all_ntu_ideal".into(),
            Box::new(move |f: &str| {
                ntu(f) && fam(f).is_some_and(|f| f.engine() == crate::Engine::Ideal)
            }),
        ),
        (
            "all_ntu_rapier".into(),
            Box::new(move |f: &str| {
                ntu(f) && fam(f).is_some_and(|f| f.engine() == crate::Engine::Rapier)
            }),
        ),
        (
            "all_published".into(),
            Box::new(move |f: &str| fam(f).is_some_and(|f| f.robot().is_published())),
        ),
    ];
    for robot in [SuiteRobot::Ur5, SuiteRobot::Panda, SuiteRobot::Xarm7] {
        out.push((
            format!("robot_{}", robot.name()),
            Box::new(move |f: &str| fam(f).is_some_and(|f| f.robot() == robot)),
        ));
    }
    out
}

/// The rapier twins of `m`'s families whose ideal family is in the suite too.
fn twin_reports(m: &Manifest, results: &BTreeMap<String, UnitResult>) -> Vec<TwinReport> {
    let result = |case: &str, label: &str| {
        m.units
            .iter()
            .find(|u| u.case == case && u.label == label)
            .and_then(|u| results.get(&u.id))
    };
    let mut out = Vec::new();
    for name in &m.families {
        let Some(ideal) = super::Family::from_name(name).and_then(|f| f.twin_of()) else {
            continue;
        };
        if !m.families.iter().any(|f| f == ideal.name()) {
            continue;
        }
        let pairs: Vec<(&str, String)> = m
            .cases
            .iter()
            .filter(|c| c.family == *name)
            .filter_map(|c| {
                let twin = c.name.replacen(name.as_str(), ideal.name(), 1);
                m.cases
                    .iter()
                    .any(|d| d.name == twin)
                    .then_some((c.name.as_str(), twin))
            })
            .collect();
        let (mut mean, mut worst) = (BTreeMap::new(), BTreeMap::new());
        for row in ["osc_type2", "osc_svf", "osc_dls"] {
            let ratios: Vec<f64> = pairs
                .iter()
                .filter_map(|(r, i)| Some(pos(result(r, row)?) / pos(result(i, row)?).max(1e-12)))
                .collect();
            mean.insert(row.to_string(), geomean(ratios.iter().copied()));
            worst.insert(row.to_string(), ratios.iter().copied().fold(0.0, f64::max));
        }
        out.push(TwinReport {
            family: name.clone(),
            ideal: ideal.name().to_string(),
            cases: pairs.len(),
            rapier_over_ideal: mean,
            worst_rapier_over_ideal: worst,
        });
    }
    out
}

fn geomean(xs: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for x in xs {
        s += x.max(1e-12).ln();
        n += 1;
    }
    if n == 0 {
        f64::NAN
    } else {
        (s / n as f64).exp()
    }
}

fn failed(r: &UnitResult) -> bool {
    r.nan_count > 0 || r.error.is_some()
}

fn pos(r: &UnitResult) -> f64 {
    if failed(r) {
        FAILED_ERROR.max(r.rms_position_error)
    } else {
        r.rms_position_error
    }
}

fn ori(r: &UnitResult) -> f64 {
    if failed(r) {
        FAILED_ERROR.max(r.rms_orientation_error)
    } else {
        r.rms_orientation_error
    }
}

/// Per-case results of one label set.
struct Table<'a> {
    cases: Vec<&'a str>,
    /// label → case → result
    by: BTreeMap<&'a str, BTreeMap<&'a str, &'a UnitResult>>,
}

impl Table<'_> {
    fn geomean_of(&self, label: &str) -> f64 {
        geomean(
            self.cases
                .iter()
                .filter_map(|c| self.by.get(label)?.get(c).map(|r| pos(r))),
        )
    }

    /// The label of `kind` (default and sweep points) with the smallest geometric mean.
    fn best_of(&self, m: &Manifest, kind: &str) -> String {
        let mut best = (kind.to_string(), self.geomean_of(kind));
        for e in m
            .controllers
            .iter()
            .filter(|e| e.kind == kind && e.sweep.is_some())
        {
            let g = self.geomean_of(&e.label);
            if g < best.1 {
                best = (e.label.clone(), g);
            }
        }
        best.0
    }
}

const BASELINES: [&str; 4] = ["osc_svf", "osc_dls", "best_dls", "best_svf"];

fn family_report(
    name: &str,
    m: &Manifest,
    results: &BTreeMap<String, UnitResult>,
    member: &dyn Fn(&str) -> bool,
) -> FamilyReport {
    let cases: Vec<&super::units::ManifestCase> =
        m.cases.iter().filter(|c| member(&c.family)).collect();
    let mut by: BTreeMap<&str, BTreeMap<&str, &UnitResult>> = BTreeMap::new();
    for u in &m.units {
        if !cases.iter().any(|c| c.name == u.case) {
            continue;
        }
        if let Some(r) = results.get(&u.id) {
            by.entry(u.label.as_str())
                .or_default()
                .insert(u.case.as_str(), r);
        }
    }
    let table = Table {
        cases: cases.iter().map(|c| c.name.as_str()).collect(),
        by,
    };
    let mut rows_labels: Vec<(String, String)> = vec![
        ("osc_type2".into(), "osc_type2".into()),
        ("osc_svf".into(), "osc_svf".into()),
        ("osc_dls".into(), "osc_dls".into()),
        ("best_dls".into(), table.best_of(m, "osc_dls")),
        ("best_svf".into(), table.best_of(m, "osc_svf")),
    ];
    // the paper law's row, when the manifest has it (older manifests do not); it is left out
    // of the per-case best the other rows' wins are counted against
    let paper = super::units::PAPER_LABEL;
    if m.units.iter().any(|u| u.label == paper) {
        rows_labels.push((paper.into(), paper.into()));
    }
    let get = |label: &str, case: &str| table.by.get(label).and_then(|t| t.get(case)).copied();
    let mut per_case = Vec::new();
    let unavoidable: BTreeMap<&str, Option<f64>> = cases
        .iter()
        .map(|c| (c.name.as_str(), c.unavoidable_rms))
        .collect();
    for c in &table.cases {
        let rms: BTreeMap<String, f64> = rows_labels
            .iter()
            .filter_map(|(row, label)| Some((row.clone(), pos(get(label, c)?) * 1e3)))
            .collect();
        if rms.len() < rows_labels.len() {
            continue;
        }
        let best_baseline = BASELINES
            .iter()
            .map(|b| rms[*b])
            .fold(f64::INFINITY, f64::min);
        per_case.push(CaseRow {
            case: c.to_string(),
            unavoidable_mm: unavoidable[c].map(|u| u * 1e3),
            type2_ratio: rms["osc_type2"] / best_baseline,
            best_baseline_mm: best_baseline,
            rms_position_mm: rms,
        });
    }
    let rows = rows_labels
        .iter()
        .map(|(row, label)| {
            let mine: Vec<(&str, &UnitResult)> = table
                .cases
                .iter()
                .filter_map(|c| Some((*c, get(label, c)?)))
                .collect();
            let mut ratio = BTreeMap::new();
            for b in BASELINES {
                ratio.insert(
                    b.to_string(),
                    geomean(
                        per_case
                            .iter()
                            .map(|pc| pc.rms_position_mm[row] / pc.rms_position_mm[b]),
                    ),
                );
            }
            ratio.insert(
                "best_baseline".into(),
                geomean(
                    per_case
                        .iter()
                        .map(|pc| pc.rms_position_mm[row] / pc.best_baseline_mm),
                ),
            );
            let svf_ori = |c: &str| get("osc_svf", c).map(ori);
            let ori_ratio = geomean(mine.iter().filter_map(|(c, r)| Some(ori(r) / svf_ori(c)?)));
            let wins = per_case
                .iter()
                .filter(|pc| {
                    let best = pc
                        .rms_position_mm
                        .iter()
                        .filter(|(r, _)| r.as_str() != paper)
                        .map(|(_, v)| *v)
                        .fold(f64::INFINITY, f64::min);
                    pc.rms_position_mm[row] <= WIN_MARGIN * best
                })
                .count();
            let better_default =
                |pc: &CaseRow| pc.rms_position_mm["osc_svf"].min(pc.rms_position_mm["osc_dls"]);
            let tied = per_case
                .iter()
                .filter(|pc| {
                    let (mine, b) = (pc.rms_position_mm[row], better_default(pc));
                    mine <= WIN_MARGIN * b || mine <= b + TIE_MM
                })
                .count();
            let worst_default = per_case
                .iter()
                .map(|pc| pc.rms_position_mm[row] / better_default(pc))
                .fold(0.0, f64::max);
            let (worst, worst_case) = per_case
                .iter()
                .map(|pc| {
                    (
                        pc.rms_position_mm[row] / pc.best_baseline_mm,
                        pc.case.clone(),
                    )
                })
                .fold((0.0, String::new()), |a, b| if b.0 > a.0 { b } else { a });
            let excess: Vec<f64> = per_case
                .iter()
                .filter_map(|pc| Some(pc.rms_position_mm[row] - pc.unavoidable_mm?))
                .collect();
            ControllerRow {
                row: row.clone(),
                label: label.clone(),
                geomean_rms_position_mm: geomean(mine.iter().map(|(_, r)| pos(r))) * 1e3,
                geomean_rms_orientation_mrad: geomean(mine.iter().map(|(_, r)| ori(r))) * 1e3,
                position_ratio: ratio,
                orientation_ratio_vs_svf: ori_ratio,
                win_rate: wins as f64 / per_case.len().max(1) as f64,
                best_or_tied_rate: tied as f64 / per_case.len().max(1) as f64,
                worst_ratio_vs_default_baselines: worst_default,
                worst_ratio_vs_best_baseline: worst,
                worst_case,
                nan_cases: mine.iter().filter(|(_, r)| failed(r)).count(),
                limit_cases: mine.iter().filter(|(_, r)| r.limit_violations > 0).count(),
                mean_excess_mm: (!excess.is_empty())
                    .then(|| excess.iter().sum::<f64>() / excess.len() as f64),
            }
        })
        .collect();
    let unav: Vec<f64> = cases.iter().filter_map(|c| c.unavoidable_rms).collect();
    FamilyReport {
        family: name.to_string(),
        cases: cases.len(),
        rejected_draws: cases.iter().map(|c| c.rejected).sum(),
        mean_unavoidable_mm: (!unav.is_empty())
            .then(|| unav.iter().sum::<f64>() / unav.len() as f64 * 1e3),
        rows,
        per_case,
    }
}

fn sweep_reports(m: &Manifest, results: &BTreeMap<String, UnitResult>) -> Vec<SweepReport> {
    let mut keys: Vec<(String, String)> = Vec::new();
    for e in &m.controllers {
        if let Some((p, _)) = &e.sweep {
            let k = (e.kind.clone(), p.clone());
            if !keys.contains(&k) {
                keys.push(k);
            }
        }
    }
    let fam_of: BTreeMap<&str, &str> = m
        .cases
        .iter()
        .map(|c| (c.name.as_str(), c.family.as_str()))
        .collect();
    keys.into_iter()
        .map(|(kind, param)| {
            let mut points: Vec<(Option<f64>, String)> = vec![(None, kind.clone())];
            for e in &m.controllers {
                if e.kind == kind {
                    if let Some((p, v)) = &e.sweep {
                        if *p == param {
                            points.push((Some(*v), e.label.clone()));
                        }
                    }
                }
            }
            let mut table = BTreeMap::new();
            let groups: Vec<String> = m
                .families
                .iter()
                .cloned()
                .chain(std::iter::once("all".to_string()))
                .collect();
            for g in groups {
                let vals: Vec<f64> = points
                    .iter()
                    .map(|(_, label)| {
                        geomean(
                            m.units
                                .iter()
                                .filter(|u| {
                                    u.label == *label
                                        && (g == "all"
                                            || fam_of.get(u.case.as_str()) == Some(&g.as_str()))
                                })
                                .filter_map(|u| results.get(&u.id).map(pos)),
                        ) * 1e3
                    })
                    .collect();
                // a family that does not run this kind (the velocity-level `through_*`
                // families under a torque sweep) has no row
                if vals.iter().any(|v| !v.is_nan()) {
                    table.insert(g, vals);
                }
            }
            SweepReport {
                kind,
                param,
                points,
                geomean_rms_position_mm: table,
            }
        })
        .collect()
}

/// The report of `m` from `results` (units without a result are left out and counted).
pub fn suite_report(m: &Manifest, results: &BTreeMap<String, UnitResult>) -> SuiteReport {
    let torque = |f: &str| !super::Family::from_name(f).is_some_and(|f| f.velocity_level());
    let mut families: Vec<FamilyReport> = m
        .families
        .iter()
        .filter(|f| torque(f))
        .map(|f| family_report(f, m, results, &|x| x == f))
        .collect();
    for (name, member) in groups() {
        let member = move |f: &str| torque(f) && member(f);
        let present = m.families.iter().any(|f| member(f.as_str()));
        if present || ["all", "all_ideal", "all_rapier"].contains(&name.as_str()) {
            families.push(family_report(&name, m, results, &member));
        }
    }
    SuiteReport {
        seed: m.seed,
        units: m.units.len(),
        missing_units: m
            .units
            .iter()
            .filter(|u| !results.contains_key(&u.id))
            .count(),
        families,
        sweeps: sweep_reports(m, results),
        twins: twin_reports(m, results),
        through: super::through::through_reports(m, results),
    }
}

fn fmt_opt(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "—".to_string(), |v| format!("{v:.digits$}"))
}

/// The markdown table of one family.
pub fn family_markdown(f: &FamilyReport) -> String {
    let mut s = format!(
        "### {} ({} cases, {} rejected draws{})\n\n| row | label | geomean RMS pos mm | ÷ osc_svf | ÷ osc_dls | ÷ best_dls | ÷ best_svf | ÷ best baseline | ori ÷ svf | win rate | best or tied | worst ÷ better default | worst ÷ best baseline (case) | NaN | limit | excess mm |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        f.family,
        f.cases,
        f.rejected_draws,
        f.mean_unavoidable_mm.map_or(String::new(), |u| format!(", mean unavoidable {u:.2} mm"))
    );
    for r in &f.rows {
        let p = |k: &str| r.position_ratio.get(k).copied().unwrap_or(f64::NAN);
        let _ = writeln!(
            s,
            "| {} | `{}` | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.3} | {:.0} % | {:.0} % | {:.2} | {:.2} ({}) | {} | {} | {} |",
            r.row,
            r.label,
            r.geomean_rms_position_mm,
            p("osc_svf"),
            p("osc_dls"),
            p("best_dls"),
            p("best_svf"),
            p("best_baseline"),
            r.orientation_ratio_vs_svf,
            r.win_rate * 100.0,
            r.best_or_tied_rate * 100.0,
            r.worst_ratio_vs_default_baselines,
            r.worst_ratio_vs_best_baseline,
            r.worst_case,
            r.nan_cases,
            r.limit_cases,
            fmt_opt(r.mean_excess_mm, 2)
        );
    }
    s
}

/// The markdown of the whole report.
pub fn suite_markdown(r: &SuiteReport) -> String {
    let mut s = format!(
        "# Suite report (seed {}, {} units{})\n\nRatios are geometric means of per-case RMS position-error ratios; `best_dls` / `best_svf` are the sweep points with the smallest geometric-mean error in that family; the best baseline of a case is the smallest of osc_svf, osc_dls, best_dls and best_svf. A failed run counts with {} m. Win rate: best or within 2 % of the best row of the case. Best or tied: within 2 % or 0.1 mm of the better of osc_svf and osc_dls (or below it); worst ÷ better default is the largest ratio to that baseline.\n\n",
        r.seed,
        r.units,
        if r.missing_units > 0 { format!(", **{} missing**", r.missing_units) } else { String::new() },
        FAILED_ERROR
    );
    for f in &r.families {
        s += &family_markdown(f);
        s.push('\n');
    }
    s += &super::through::through_markdown(&r.through);
    if !r.twins.is_empty() {
        s += "### rapier twins (rapier RMS ÷ ideal-engine RMS on the same paths: geomean, worst)\n\n| family | ideal family | cases | osc_type2 | osc_svf | osc_dls |\n|---|---|---|---|---|---|\n";
        for t in &r.twins {
            let c = |row: &str| {
                format!(
                    "{:.3}, {:.2}",
                    t.rapier_over_ideal.get(row).copied().unwrap_or(f64::NAN),
                    t.worst_rapier_over_ideal
                        .get(row)
                        .copied()
                        .unwrap_or(f64::NAN)
                )
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} |",
                t.family,
                t.ideal,
                t.cases,
                c("osc_type2"),
                c("osc_svf"),
                c("osc_dls")
            );
        }
        s.push('\n');
    }
    for sw in &r.sweeps {
        let _ = writeln!(
            s,
            "### sweep {}.{} (geomean RMS position error, mm)\n",
            sw.kind, sw.param
        );
        let head: Vec<String> = sw
            .points
            .iter()
            .map(|(v, _)| v.map_or("default".to_string(), |v| format!("{v}")))
            .collect();
        let _ = writeln!(
            s,
            "| family | {} |\n|---|{}",
            head.join(" | "),
            "---|".repeat(head.len())
        );
        for (g, vals) in &sw.geomean_rms_position_mm {
            let v: Vec<String> = vals.iter().map(|x| format!("{x:.3}")).collect();
            let _ = writeln!(s, "| {g} | {} |", v.join(" | "));
        }
        s.push('\n');
    }
    s
}

/// Writes `<dir>/summary.json`, `summary.md`, per family `<family>.json` and `<family>.md`, and
/// the plots; returns the files written.
pub fn write_suite_report(dir: &Path, r: &SuiteReport) -> Result<Vec<PathBuf>, RunnerError> {
    let mut files = Vec::new();
    let summary = dir.join("summary.json");
    write_atomic(&summary, json(r).as_bytes())?;
    files.push(summary);
    let md = dir.join("summary.md");
    write_atomic(&md, suite_markdown(r).as_bytes())?;
    files.push(md);
    for f in &r.families {
        let p = dir.join(format!("{}.json", f.family));
        write_atomic(&p, json(f).as_bytes())?;
        files.push(p);
        let p = dir.join(format!("{}.md", f.family));
        write_atomic(&p, family_markdown(f).as_bytes())?;
        files.push(p);
    }
    if !r.through.is_empty() {
        let p = dir.join("through.json");
        write_atomic(&p, json(&r.through).as_bytes())?;
        files.push(p);
        let p = dir.join("through.md");
        write_atomic(&p, super::through::through_markdown(&r.through).as_bytes())?;
        files.push(p);
    }
    files.extend(super::plot::write_plots(dir, r)?);
    Ok(files)
}

fn json<T: Serialize>(v: &T) -> String {
    format!("{}\n", serde_json::to_string_pretty(v).unwrap_or_default())
}
