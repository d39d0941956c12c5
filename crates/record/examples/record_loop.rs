//! Records `N` samples of a 6-DOF arm (every topic, no contact) into memory at the default
//! options, optionally `PACE_US` µs of busy work apart, and prints the caller's time per sample.
//! For instruction counts of the recording thread alone:
//! `valgrind --tool=callgrind --separate-threads=yes target/release/examples/record_loop 3000`.

use std::io::Cursor;
use std::time::{Duration, Instant};

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use singular_record::{
    FrameEdge, McapOptions, McapRecorder, Recorder, RecordingHeader, Sample, SingularitySample,
    TrackingError,
};

fn main() -> Result<(), singular_record::RecordError> {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(3000);
    let pace = Duration::from_micros(args.next().and_then(|a| a.parse().ok()).unwrap_or(0));
    let links: Vec<String> = (0..8).map(|i| format!("link{i}")).collect();
    let mut frames = vec![FrameEdge::new("world", links[0].clone())];
    frames.extend(
        links
            .windows(2)
            .map(|w| FrameEdge::new(w[0].clone(), w[1].clone())),
    );
    let header = RecordingHeader {
        joint_names: (1..=6).map(|i| format!("joint{i}")).collect(),
        link_names: links,
        frames,
        singular_value_count: 6,
        ..RecordingHeader::default()
    };
    let mut rec = McapRecorder::new(Cursor::new(Vec::new()), McapOptions::default())?;
    rec.begin(&header)?;
    let (mut q, mut tfs) = (
        vec![0.0; 6],
        vec![Isometry3::identity(); header.frames.len()],
    );
    let (qd, tau, sv_scaled) = (vec![0.3; 6], vec![1.5; 6], vec![0.5; 6]);
    let mut sv = vec![0.0; 6];
    let mut inside = Duration::ZERO;
    for k in 0..n {
        let t = k as f64 * 1e-3;
        let busy = Instant::now();
        while busy.elapsed() < pace {
            std::hint::spin_loop();
        }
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
        let start = Instant::now();
        rec.record(&sample)?;
        inside += start.elapsed();
    }
    let wall = Instant::now();
    let summary = rec.finish()?;
    println!(
        "{n} samples, pace {pace:?}: {:.2} µs per sample in record(), finish {:.1} ms, {} messages",
        inside.as_secs_f64() * 1e6 / n as f64,
        wall.elapsed().as_secs_f64() * 1e3,
        summary.messages
    );
    Ok(())
}
