//! Suite figures (plotters, PNG and SVG): per-case ratio of `osc_type2` against the best
//! baseline by family on a log axis, boundary cases' excess over the unavoidable error, and one
//! figure per sweep (geometric-mean error against the swept value).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::report::SuiteReport;
use crate::RunnerError;

const COLORS: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

type Draw<'a> = dyn Fn(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String> + 'a;

fn out_err(path: &Path, e: impl std::fmt::Display) -> RunnerError {
    RunnerError::Output {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Log range covering `values` (positive, finite), padded.
fn log_range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for v in values.filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return 0.1..10.0;
    }
    (lo / 1.5).min(0.5)..(hi * 1.5).max(2.0)
}

fn ratio_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    r: &SuiteReport,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let fams: Vec<_> = r
        .families
        .iter()
        .filter(|f| !f.family.starts_with("all"))
        .collect();
    let range = log_range(
        fams.iter()
            .flat_map(|f| f.per_case.iter().map(|c| c.type2_ratio)),
    );
    let n = fams.len().max(1);
    let names: Vec<String> = fams.iter().map(|f| f.family.clone()).collect();
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!(
                "osc_type2 RMS position error ÷ best baseline, per case (seed {})",
                r.seed
            ),
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), range.clone().log_scale())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_labels(n)
        .x_label_formatter(&|x| {
            let k = x.round();
            if (x - k).abs() < 1e-6 && k >= 0.0 {
                names.get(k as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        })
        .x_label_style(("sans-serif", 11))
        .y_desc("ratio (log)")
        .disable_x_mesh()
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(LineSeries::new(
            [(-0.5, 1.0), (n as f64 - 0.5, 1.0)],
            BLACK.stroke_width(1),
        ))
        .map_err(|e| e.to_string())?;
    for (k, f) in fams.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        let m = f.per_case.len().max(1) as f64;
        chart
            .draw_series(f.per_case.iter().enumerate().map(|(i, c)| {
                let x = k as f64 - 0.3 + 0.6 * (i as f64 + 0.5) / m;
                Circle::new((x, c.type2_ratio.max(range.start)), 3, color.filled())
            }))
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn excess_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    r: &SuiteReport,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let fams: Vec<_> = r
        .families
        .iter()
        .filter(|f| !f.family.starts_with("all") && f.mean_unavoidable_mm.is_some())
        .collect();
    let pts: Vec<(usize, f64, f64)> = fams
        .iter()
        .enumerate()
        .flat_map(|(k, f)| {
            f.per_case.iter().filter_map(move |c| {
                let u = c.unavoidable_mm?;
                let best = ["osc_svf", "osc_dls", "best_dls", "best_svf"]
                    .iter()
                    .filter_map(|b| c.rms_position_mm.get(*b))
                    .fold(f64::INFINITY, |a, b| a.min(*b));
                Some((
                    k,
                    (best - u).max(1e-3),
                    (c.rms_position_mm.get("osc_type2")? - u).max(1e-3),
                ))
            })
        })
        .collect();
    let range = log_range(pts.iter().flat_map(|p| [p.1, p.2]));
    let range = (range.start.min(0.01))..range.end;
    let mut chart = ChartBuilder::on(area)
        .caption(
            "boundary cases: RMS error in excess of the unavoidable error (mm)",
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(range.clone().log_scale(), range.clone().log_scale())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc("best baseline excess, mm (log)")
        .y_desc("osc_type2 excess, mm (log)")
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(LineSeries::new(
            [(range.start, range.start), (range.end, range.end)],
            BLACK.stroke_width(1),
        ))
        .map_err(|e| e.to_string())?;
    for (k, f) in fams.iter().enumerate() {
        let color = COLORS[k % COLORS.len()];
        chart
            .draw_series(
                pts.iter()
                    .filter(|p| p.0 == k)
                    .map(|p| Circle::new((p.1, p.2), 3, color.filled())),
            )
            .map_err(|e| e.to_string())?
            .label(f.family.clone())
            .legend(move |(x, y)| Circle::new((x, y), 3, color.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

fn sweep_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    r: &SuiteReport,
    k: usize,
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let sw = &r.sweeps[k];
    let xs: Vec<(usize, f64)> = sw
        .points
        .iter()
        .enumerate()
        .filter_map(|(i, (v, _))| Some((i, (*v)?)))
        .collect();
    let xr = log_range(xs.iter().map(|x| x.1));
    let xr = (xs.iter().map(|x| x.1).fold(f64::INFINITY, f64::min) / 1.5).min(xr.start)
        ..xr.end.min(xs.iter().map(|x| x.1).fold(0.0, f64::max) * 1.5);
    let yr = log_range(sw.geomean_rms_position_mm.values().flatten().copied());
    let yr = (yr.start.min(0.01))..yr.end;
    let mut chart = ChartBuilder::on(area)
        .caption(
            format!(
                "sweep {}.{}: geometric-mean RMS position error",
                sw.kind, sw.param
            ),
            ("sans-serif", 18),
        )
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(xr.log_scale(), yr.log_scale())
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(format!("{} (log)", sw.param))
        .y_desc("mm (log)")
        .draw()
        .map_err(|e| e.to_string())?;
    for (c, (g, vals)) in sw.geomean_rms_position_mm.iter().enumerate() {
        let color = COLORS[c % COLORS.len()];
        let line: Vec<(f64, f64)> = xs.iter().map(|(i, x)| (*x, vals[*i])).collect();
        let width = if g == "all" { 3 } else { 1 };
        chart
            .draw_series(LineSeries::new(line.clone(), color.stroke_width(width)))
            .map_err(|e| e.to_string())?
            .label(g.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
            });
        chart
            .draw_series(line.iter().map(|p| Circle::new(*p, 3, color.filled())))
            .map_err(|e| e.to_string())?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .label_font(("sans-serif", 10))
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws `chart` to `<dir>/<stem>.png` and `.svg`.
fn figure(
    dir: &Path,
    stem: &str,
    size: (u32, u32),
    png_draw: &Draw<'_>,
    svg_draw: &dyn Fn(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<Vec<PathBuf>, RunnerError> {
    crate::report::ensure_font();
    std::fs::create_dir_all(dir).map_err(|e| out_err(dir, e))?;
    let png = dir.join(format!("{stem}.png"));
    let svg = dir.join(format!("{stem}.svg"));
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| out_err(&png, e))?;
        png_draw(&root).map_err(|e| out_err(&png, e))?;
        root.present().map_err(|e| out_err(&png, e))?;
    }
    {
        let root = SVGBackend::new(&svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| out_err(&svg, e))?;
        svg_draw(&root).map_err(|e| out_err(&svg, e))?;
        root.present().map_err(|e| out_err(&svg, e))?;
    }
    Ok(vec![png, svg])
}

/// Writes `ratio`, `boundary_excess` and `sweep_<kind>_<param>` figures into `dir`.
pub fn write_plots(dir: &Path, r: &SuiteReport) -> Result<Vec<PathBuf>, RunnerError> {
    let mut files = figure(dir, "ratio", (1500, 560), &|a| ratio_chart(a, r), &|a| {
        ratio_chart(a, r)
    })?;
    if r.families
        .iter()
        .any(|f| !f.family.starts_with("all") && f.mean_unavoidable_mm.is_some())
    {
        files.extend(figure(
            dir,
            "boundary_excess",
            (760, 620),
            &|a| excess_chart(a, r),
            &|a| excess_chart(a, r),
        )?);
    }
    for k in 0..r.sweeps.len() {
        let stem = format!("sweep_{}_{}", r.sweeps[k].kind, r.sweeps[k].param);
        files.extend(figure(
            dir,
            &stem,
            (860, 560),
            &|a| sweep_chart(a, r, k),
            &|a| sweep_chart(a, r, k),
        )?);
    }
    Ok(files)
}
