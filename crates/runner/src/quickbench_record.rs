//! The recording stages of `singular bench`: one MCAP sample of `model` (every topic, no
//! contact) into an in-memory recorder at the default options (every step, zstd level 3).
//!
//! - `record_sample`: the caller's time in `record` when samples come at the pace of a 1 kHz
//!   loop, one per [`TICK_WORK`] of other work (about a rapier step). The MCAP writer (chunks,
//!   zstd, I/O) runs on the recorder's writer thread meanwhile; that time is not the caller's.
//! - `record_sample_back_to_back`: samples with no work between them. The writer thread cannot
//!   keep up, so this is the writer's throughput: the CPU time one sample costs in all.

use std::hint::black_box;
use std::io::Cursor;
use std::time::{Duration, Instant};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use singular_model::RobotModel;
use singular_record::{
    FrameEdge, McapOptions, McapRecorder, Recorder, RecordingHeader, Sample, SingularitySample,
    TrackingError,
};

use crate::quickbench::{time, BenchLine};
use crate::RunnerError;

/// Busy work between two paced samples: about one rapier step of the NTU arm.
const TICK_WORK: Duration = Duration::from_micros(35);
/// Paced samples per timed batch (about 2 ms).
const PACED_BATCH: usize = 50;

/// Times recording one sample of a smooth trajectory of `model` (6 task rows), paced and back
/// to back; appends both lines to `out`.
pub(crate) fn record_sample(
    model: &RobotModel,
    budget_s: f64,
    out: &mut Vec<BenchLine>,
) -> Result<(), RunnerError> {
    let n = model.dof();
    let links: Vec<String> = model.links().iter().map(|l| l.name.clone()).collect();
    let mut frames = vec![FrameEdge::new("world", links[0].clone())];
    frames.extend(
        links
            .windows(2)
            .map(|w| FrameEdge::new(w[0].clone(), w[1].clone())),
    );
    let header = RecordingHeader {
        joint_names: model.joint_names().map(str::to_owned).collect(),
        link_names: links,
        frames,
        singular_value_count: 6,
        ..RecordingHeader::default()
    };
    let mut rec = McapRecorder::new(Cursor::new(Vec::new()), McapOptions::default())?;
    rec.begin(&header)?;
    let (mut q, mut tfs) = (
        vec![0.0; n],
        vec![Isometry3::identity(); header.frames.len()],
    );
    let (qd, tau) = (vec![0.3; n], vec![1.5; n]);
    let (mut sv, sv_scaled) = (vec![0.0; 6], vec![0.5; 6]);
    let mut t = 0.0;
    let mut one = || {
        for (i, (qi, tf)) in q.iter_mut().zip(tfs.iter_mut().skip(1)).enumerate() {
            *qi = (t + i as f64).sin();
            *tf = Isometry3::from_parts(
                Translation3::new(0.0, 0.0, 0.3),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), *qi),
            );
        }
        for (i, s) in sv.iter_mut().enumerate() {
            *s = 1.0 / (1.0 + i as f64) + 0.01 * t.sin();
        }
        let sample = Sample {
            t,
            q: &q,
            qd: &qd,
            tau: &tau,
            frame_transforms: &tfs,
            tip_desired: Some(Isometry3::translation(0.5, 0.0, 0.3)),
            singularity: SingularitySample {
                singular_values: &sv,
                singular_values_scaled: &sv_scaled,
                sigma_min: sv[5],
                sigma_min_scaled: sv_scaled[5],
                manipulability: 0.01,
                condition_number: 6.0,
                det_j: Some(0.01),
                region_code: 0,
                region: "tracking",
            },
            tracking: TrackingError {
                position: Vector3::new(1e-3, 0.0, 0.0),
                orientation: Vector3::zeros(),
            },
            ..Sample::default()
        };
        let _ = black_box(rec.record(&sample));
        t += 1e-3;
    };
    // Paced first (the writer thread starts idle), then back to back.
    let batches = ((budget_s / 2e-3) as usize).clamp(5, 200);
    let mut per: Vec<f64> = (0..batches)
        .map(|_| {
            let mut inside = Duration::ZERO;
            for _ in 0..PACED_BATCH {
                let work = Instant::now();
                while work.elapsed() < TICK_WORK {
                    std::hint::spin_loop();
                }
                let start = Instant::now();
                one();
                inside += start.elapsed();
            }
            inside.as_secs_f64() * 1e9 / PACED_BATCH as f64
        })
        .collect();
    per.sort_by(|a, b| a.total_cmp(b));
    let median_ns = per[per.len() / 2];
    out.push(BenchLine {
        stage: "record_sample".to_owned(),
        median_ns,
        iterations: (batches * PACED_BATCH) as u64,
        round_medians_ns: vec![median_ns],
    });
    out.push(time("record_sample_back_to_back", budget_s, one));
    rec.finish()?;
    Ok(())
}
