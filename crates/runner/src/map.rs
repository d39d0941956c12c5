//! Singularity maps: a measure over a 2-D slice of joint space with the singular sets drawn and
//! labelled by factor.

use std::path::{Path, PathBuf};

use nalgebra::DVector;
use plotters::prelude::*;
use singular_analysis::{analyze, AnalysisParams, Factor, Region, SingularityData, TaskSpace};
use singular_kinematics::{forward_kinematics, tip_jacobian, KinematicsData};
use singular_model::RobotModel;

use crate::RunnerError;

/// What the map colours.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapMeasure {
    /// Scaled σ_min.
    SigmaMin,
    /// Scaled manipulability.
    Manipulability,
}

/// A map request.
#[derive(Debug, Clone)]
pub struct MapRequest {
    /// Joint on the x axis (0-based).
    pub x_joint: usize,
    /// Joint on the y axis (0-based).
    pub y_joint: usize,
    /// The other joints' values.
    pub base_q: DVector<f64>,
    /// Cells per axis.
    pub resolution: usize,
    /// Measure.
    pub measure: MapMeasure,
    /// Task space.
    pub task: TaskSpace,
}

/// Counts of cells on each singular set (for tests and the CLI summary).
#[derive(Debug, Clone, Default, serde::Serialize)]
pub struct MapStats {
    /// Cells whose classification is singular or near-singular.
    pub near_or_singular: usize,
    /// Cells per named factor near zero: shoulder, wrist, elbow_boundary, elbow_internal, other.
    pub by_factor: [usize; 5],
    /// Smallest and largest measure value.
    pub range: (f64, f64),
}

fn factor_slot(f: Factor) -> usize {
    match f {
        Factor::Shoulder => 0,
        Factor::Wrist => 1,
        Factor::ElbowBoundary => 2,
        Factor::ElbowInternal => 3,
    }
}

const FACTOR_NAMES: [&str; 5] = [
    "shoulder (s2)",
    "wrist (c5)",
    "elbow_boundary (f2)",
    "elbow_internal (f1)",
    "singular (generic)",
];
const FACTOR_COLORS: [RGBColor; 5] = [
    RGBColor(230, 25, 75),
    RGBColor(255, 225, 25),
    RGBColor(245, 130, 48),
    RGBColor(240, 50, 230),
    RGBColor(255, 255, 255),
];

/// Computes the map and writes it as a PNG (and SVG next to it). Joint ranges are the model's
/// limits, clipped to ±π.
pub fn write_map(
    model: &RobotModel,
    req: &MapRequest,
    out: &Path,
) -> Result<(PathBuf, MapStats), RunnerError> {
    let n = model.dof();
    for (name, j) in [("--x-joint", req.x_joint), ("--y-joint", req.y_joint)] {
        if j >= n {
            return Err(RunnerError::Invalid {
                field: name.into(),
                message: format!("joint index {} out of range (robot has {n} joints)", j + 1),
            });
        }
    }
    if req.x_joint == req.y_joint {
        return Err(RunnerError::Invalid {
            field: "--y-joint".into(),
            message: "must differ from --x-joint".into(),
        });
    }
    let res = req.resolution.clamp(8, 1000);
    let range = |j: usize| {
        let l = &model.joints()[j].limits;
        (
            l.lower.max(-std::f64::consts::PI),
            l.upper.min(std::f64::consts::PI),
        )
    };
    let (x0, x1) = range(req.x_joint);
    let (y0, y1) = range(req.y_joint);
    let params = AnalysisParams::for_model(model);
    let mut kin = KinematicsData::new(model);
    let mut data = SingularityData::new(model, req.task);
    let mut q = req.base_q.clone();
    let mut values = vec![0.0; res * res];
    let mut marks: Vec<Option<usize>> = vec![None; res * res];
    let mut stats = MapStats {
        range: (f64::INFINITY, f64::NEG_INFINITY),
        ..Default::default()
    };
    for iy in 0..res {
        for ix in 0..res {
            q[req.x_joint] = x0 + (x1 - x0) * (ix as f64 + 0.5) / res as f64;
            q[req.y_joint] = y0 + (y1 - y0) * (iy as f64 + 0.5) / res as f64;
            forward_kinematics(model, &mut kin, &q);
            tip_jacobian(model, &mut kin);
            analyze(model, &kin, &params, &mut data);
            let r = &data.report;
            let v = match req.measure {
                MapMeasure::SigmaMin => r.sigma_min_scaled,
                MapMeasure::Manipulability => r.manipulability_scaled,
            };
            values[iy * res + ix] = v;
            stats.range = (stats.range.0.min(v), stats.range.1.max(v));
            if r.classification.region != Region::Regular {
                stats.near_or_singular += 1;
                let slot = r
                    .classification
                    .factors
                    .iter()
                    .flatten()
                    .next()
                    .map_or(4, |f| factor_slot(*f));
                // only the thin set close to the zero is drawn: the lower half of the region
                if r.sigma_min_scaled < 0.5 * params.near_singular_threshold
                    || r.classification.boundary_indicator < 0.5 * params.boundary_threshold
                {
                    marks[iy * res + ix] = Some(slot);
                    stats.by_factor[slot] += 1;
                }
            }
        }
    }
    let svg = out.with_extension("svg");
    let title = format!(
        "{}: {} over q{} × q{}",
        model.name(),
        match req.measure {
            MapMeasure::SigmaMin => "scaled σ_min",
            MapMeasure::Manipulability => "scaled manipulability",
        },
        req.x_joint + 1,
        req.y_joint + 1
    );
    let labels = (
        format!("q{} [deg]", req.x_joint + 1),
        format!("q{} [deg]", req.y_joint + 1),
    );
    let frame = (x0, x1, y0, y1);
    crate::report::ensure_font();
    let png_area = BitMapBackend::new(out, (820, 720)).into_drawing_area();
    draw_map(
        png_area,
        &title,
        &labels,
        frame,
        res,
        &values,
        &marks,
        stats.range,
    )
    .map_err(|e| RunnerError::Output {
        path: out.display().to_string(),
        message: e,
    })?;
    let svg_area = SVGBackend::new(&svg, (820, 720)).into_drawing_area();
    draw_map(
        svg_area,
        &title,
        &labels,
        frame,
        res,
        &values,
        &marks,
        stats.range,
    )
    .map_err(|e| RunnerError::Output {
        path: svg.display().to_string(),
        message: e,
    })?;
    Ok((out.to_path_buf(), stats))
}

#[allow(clippy::too_many_arguments)]
fn draw_map<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    (x_label, y_label): &(String, String),
    (x0, x1, y0, y1): (f64, f64, f64, f64),
    res: usize,
    values: &[f64],
    marks: &[Option<usize>],
    (lo, hi): (f64, f64),
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(50)
        .build_cartesian_2d(
            x0.to_degrees()..x1.to_degrees(),
            y0.to_degrees()..y1.to_degrees(),
        )
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(x_label.as_str())
        .y_desc(y_label.as_str())
        .disable_mesh()
        .draw()
        .map_err(|e| e.to_string())?;
    let dx = (x1 - x0).to_degrees() / res as f64;
    let dy = (y1 - y0).to_degrees() / res as f64;
    let span = (hi - lo).max(1e-12);
    let cells = (0..res * res).map(|k| {
        let (ix, iy) = (k % res, k / res);
        let xa = x0.to_degrees() + dx * ix as f64;
        let ya = y0.to_degrees() + dy * iy as f64;
        let color = match marks[k] {
            Some(slot) => FACTOR_COLORS[slot],
            None => {
                let v = ((values[k] - lo) / span).clamp(0.0, 1.0);
                ViridisRGB::get_color(v)
            }
        };
        Rectangle::new([(xa, ya), (xa + dx, ya + dy)], color.filled())
    });
    chart.draw_series(cells).map_err(|e| e.to_string())?;
    for (slot, (name, color)) in FACTOR_NAMES.iter().zip(FACTOR_COLORS).enumerate() {
        if marks.contains(&Some(slot)) {
            chart
                .draw_series(std::iter::once(Circle::new(
                    (x0.to_degrees(), y0.to_degrees()),
                    0,
                    color.filled(),
                )))
                .map_err(|e| e.to_string())?
                .label(*name)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 12, y + 5)], color.filled())
                });
        }
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())?;
    Ok(())
}
