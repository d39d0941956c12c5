//! Reports: PNG and SVG figures (plotters) and a markdown table, like the type-II paper's Figures 8, 10, 11.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::trace::{RunSummary, Trace};
use crate::RunnerError;

static FONT: Once = Once::new();

/// Registers the embedded font once (plots need one for text).
pub(crate) fn ensure_font() {
    FONT.call_once(|| {
        // DejaVu Sans (Bitstream Vera licence, see crates/runner/assets/fonts/DejaVu-LICENSE.txt), embedded so
        // plots have text on machines without fonts.
        let bytes: &'static [u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// One controller's run for the report.
pub struct ReportRun<'a> {
    /// Its summary.
    pub summary: &'a RunSummary,
    /// Its trace.
    pub trace: &'a Trace,
}

fn plot_err(e: impl std::fmt::Display, path: &Path) -> RunnerError {
    RunnerError::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

fn series_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-9);
    (lo - pad, hi + pad)
}

/// Spans of `true` in a flag series, as (t_start, t_end).
fn spans(t: &[f64], flags: &[bool]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut start = None;
    for (i, &f) in flags.iter().enumerate() {
        match (f, start) {
            (true, None) => start = Some(t[i]),
            (false, Some(s)) => {
                out.push((s, t[i]));
                start = None;
            }
            _ => {}
        }
    }
    if let (Some(s), Some(&last)) = (start, t.last()) {
        out.push((s, last));
    }
    out
}

type Series<'a> = (String, &'a [f64], Vec<f64>);

fn line_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    y_label: &str,
    series: &[Series<'_>],
    shade: &[(f64, f64)],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let t_max = series
        .iter()
        .filter_map(|s| s.1.last().copied())
        .fold(0.0f64, f64::max)
        .max(1e-6);
    let (lo, hi) = series_range(series.iter().flat_map(|s| s.2.iter().copied()));
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 18))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..t_max, lo..hi)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("t [s]")
        .y_desc(y_label)
        .draw()
        .map_err(|e| e.to_string())?;
    for &(a, b) in shade {
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(a, lo), (b, hi)],
                RGBColor(200, 200, 200).mix(0.35).filled(),
            )))
            .map_err(|e| e.to_string())?;
    }
    for (k, (name, t, y)) in series.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                t.iter().copied().zip(y.iter().copied()),
                color.stroke_width(2),
            ))
            .map_err(|e| e.to_string())?
            .label(name.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
            });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws one figure to `<stem>.png` and `<stem>.svg`.
fn figure(
    dir: &Path,
    stem: &str,
    size: (u32, u32),
    draw: &dyn Fn(
        &mut dyn FnMut(&str, &str, &[Series<'_>], &[(f64, f64)], usize, usize) -> Result<(), String>,
    ) -> Result<(), String>,
    rows: usize,
) -> Result<Vec<PathBuf>, RunnerError> {
    ensure_font();
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(e, &png))?;
        let areas = root.split_evenly((rows, 1));
        draw(&mut |title, y, s, shade, row, _| line_chart(&areas[row], title, y, s, shade))
            .map_err(|e| plot_err(e, &png))?;
        root.present().map_err(|e| plot_err(e, &png))?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(e, &svg))?;
        let areas = root.split_evenly((rows, 1));
        draw(&mut |title, y, s, shade, row, _| line_chart(&areas[row], title, y, s, shade))
            .map_err(|e| plot_err(e, &svg))?;
        root.present().map_err(|e| plot_err(e, &svg))?;
    }
    Ok(vec![png, svg])
}

/// Writes the figures and `report.md` for `runs` into `dir`; returns the files written.
pub fn write_report(
    dir: &Path,
    scenario: &str,
    runs: &[ReportRun<'_>],
) -> Result<Vec<PathBuf>, RunnerError> {
    std::fs::create_dir_all(dir).map_err(|e| plot_err(e, dir))?;
    let mut files = Vec::new();
    // tracking error components per controller, singular regions shaded
    for run in runs {
        let tr = run.trace;
        let name = &run.summary.controller;
        let shade = spans(&tr.t, &tr.handling);
        let region = spans(&tr.t, &tr.in_singular_region);
        let comp = |k: usize| {
            tr.position_error
                .iter()
                .map(|e| e[k] * 1000.0)
                .collect::<Vec<_>>()
        };
        let ocomp = |k: usize| {
            tr.orientation_error
                .iter()
                .map(|e| e[k])
                .collect::<Vec<_>>()
        };
        let pos = vec![
            ("e_x".to_string(), &tr.t[..], comp(0)),
            ("e_y".to_string(), &tr.t[..], comp(1)),
            ("e_z".to_string(), &tr.t[..], comp(2)),
        ];
        let ori = vec![
            ("e_rx".to_string(), &tr.t[..], ocomp(0)),
            ("e_ry".to_string(), &tr.t[..], ocomp(1)),
            ("e_rz".to_string(), &tr.t[..], ocomp(2)),
        ];
        let shade_all: Vec<(f64, f64)> = if shade.is_empty() { region } else { shade };
        files.extend(figure(
            dir,
            &format!("error_{name}"),
            (900, 640),
            &|f| {
                f(
                    &format!(
                        "{scenario}: {name} position error (shaded: singularity handling / region)"
                    ),
                    "mm",
                    &pos,
                    &shade_all,
                    0,
                    0,
                )?;
                f(
                    &format!("{name} orientation error"),
                    "rad",
                    &ori,
                    &shade_all,
                    1,
                    0,
                )
            },
            2,
        )?);
        let torques: Vec<Series<'_>> = tr
            .effort
            .iter()
            .enumerate()
            .map(|(j, v)| (format!("joint{}", j + 1), &tr.t[..], v.clone()))
            .collect();
        files.extend(figure(
            dir,
            &format!("torque_{name}"),
            (900, 420),
            &|f| {
                f(
                    &format!("{scenario}: {name} joint effort"),
                    "N·m (or rad/s)",
                    &torques,
                    &shade_all,
                    0,
                    0,
                )
            },
            1,
        )?);
    }
    // comparison: position error norm and σ_min of every controller
    let norms: Vec<Series<'_>> = runs
        .iter()
        .map(|r| {
            let n = r
                .trace
                .position_error
                .iter()
                .map(|e| (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt() * 1000.0)
                .collect();
            (r.summary.controller.clone(), &r.trace.t[..], n)
        })
        .collect();
    let sig: Vec<Series<'_>> = runs
        .iter()
        .map(|r| {
            (
                r.summary.controller.clone(),
                &r.trace.t[..],
                r.trace.sigma_min_scaled.clone(),
            )
        })
        .collect();
    files.extend(figure(
        dir,
        "compare",
        (900, 640),
        &|f| {
            f(
                &format!("{scenario}: position error norm"),
                "mm",
                &norms,
                &[],
                0,
                0,
            )?;
            f("scaled sigma_min", "σ̃_min", &sig, &[], 1, 0)
        },
        2,
    )?);
    let md = dir.join("report.md");
    std::fs::write(
        &md,
        markdown_table(scenario, runs.iter().map(|r| r.summary)),
    )
    .map_err(|e| plot_err(e, &md))?;
    files.push(md);
    Ok(files)
}

/// The metrics table in markdown.
pub fn markdown_table<'a>(scenario: &str, runs: impl Iterator<Item = &'a RunSummary>) -> String {
    let mut s = format!("## {scenario}\n\n| controller | RMS pos [mm] | max pos [mm] | RMS ori [rad] | min σ̃ | t in region [s] | max q̇ [rad/s] | max τ [N·m] | NaN | limit viol. | mode changes | final status |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in runs {
        s += &format!(
            "| {} | {:.3} | {:.3} | {:.4} | {:.4} | {:.3} | {:.3} | {:.2} | {} | {} | {} | {} |\n",
            r.controller,
            r.rms_position_error * 1000.0,
            r.max_position_error * 1000.0,
            r.rms_orientation_error,
            r.min_sigma,
            r.time_in_singular_region,
            r.max_joint_velocity,
            r.max_torque,
            r.nan_count,
            r.limit_violations,
            r.mode_changes.len(),
            r.final_status
        );
    }
    s
}
