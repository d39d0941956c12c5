//! Cost of recording one sample of a 6-DOF arm into an in-memory MCAP, and file size per
//! simulated second at 1 kHz.

use std::hint::black_box;
use std::io::Cursor;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use singular_record::{
    ContactSample, FrameEdge, HealthCounters, McapOptions, McapRecorder, RecordRate, Recorder,
    RecordingHeader, Sample, SingularitySample, TrackingError,
};

const DOF: usize = 6;

fn header() -> RecordingHeader {
    let links: Vec<String> = [
        "base_link",
        "link1",
        "link2",
        "link3",
        "link4",
        "link5",
        "link6",
        "tool",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    let mut frames = vec![FrameEdge::new("world", "base_link")];
    frames.extend(
        links
            .windows(2)
            .map(|w| FrameEdge::new(w[0].clone(), w[1].clone())),
    );
    RecordingHeader {
        urdf_text: "<robot name=\"arm6\"/>".repeat(200), // a few kB, like a real URDF
        joint_names: (1..=DOF).map(|i| format!("joint{i}")).collect(),
        link_names: links,
        frames,
        singular_value_count: DOF,
        controller: "dls".into(),
        controller_params_json: "{\"lambda_max\":0.05}".into(),
        ..RecordingHeader::default()
    }
}

/// Owned data of one step of a smooth 6-DOF trajectory at time `t`.
struct Step {
    q: Vec<f64>,
    qd: Vec<f64>,
    tau: Vec<f64>,
    tfs: Vec<Isometry3<f64>>,
    sv: Vec<f64>,
    sv_scaled: Vec<f64>,
    contacts: Vec<ContactSample>,
}

fn step(t: f64, with_contacts: bool) -> Step {
    let q: Vec<f64> = (0..DOF)
        .map(|i| (0.5 + 0.1 * i as f64) * (t + i as f64).sin())
        .collect();
    let qd: Vec<f64> = (0..DOF)
        .map(|i| (0.5 + 0.1 * i as f64) * (t + i as f64).cos())
        .collect();
    let tau: Vec<f64> = q.iter().map(|x| 20.0 * x).collect();
    let mut tfs = vec![Isometry3::identity()];
    tfs.extend(q.iter().map(|&qi| {
        Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 0.3),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), qi),
        )
    }));
    tfs.push(Isometry3::translation(0.0, 0.0, 0.1));
    let sv: Vec<f64> = (0..DOF)
        .map(|i| 1.0 / (1.0 + i as f64) + 0.01 * t.sin())
        .collect();
    let sv_scaled = sv.iter().map(|s| 0.8 * s).collect();
    let contacts = if with_contacts {
        vec![
            ContactSample {
                link: 6,
                point_world: Point3::new(0.5, 0.1 * t.sin(), 0.0),
                normal_world: Vector3::z(),
                depth: 1e-4,
                force: 10.0 + t.cos(),
            };
            2
        ]
    } else {
        Vec::new()
    };
    Step {
        q,
        qd,
        tau,
        tfs,
        sv,
        sv_scaled,
        contacts,
    }
}

fn sample(s: &Step, t: f64) -> Sample<'_> {
    Sample {
        t,
        q: &s.q,
        qd: &s.qd,
        tau: &s.tau,
        frame_transforms: &s.tfs,
        tip_desired: Some(Isometry3::translation(0.5, 0.0, 0.4)),
        singularity: SingularitySample {
            singular_values: &s.sv,
            singular_values_scaled: &s.sv_scaled,
            sigma_min: s.sv[DOF - 1],
            sigma_min_scaled: s.sv_scaled[DOF - 1],
            manipulability: s.sv.iter().product(),
            condition_number: s.sv[0] / s.sv[DOF - 1],
            det_j: Some(s.sv.iter().product()),
            region_code: 0,
            region: "regular",
        },
        tracking: TrackingError {
            position: Vector3::new(1e-3 * t.sin(), 0.0, 0.0),
            orientation: Vector3::new(0.0, 1e-3 * t.cos(), 0.0),
        },
        contacts: &s.contacts,
        health: HealthCounters::default(),
    }
}

/// Bytes of an MCAP holding `seconds` of simulation at 1 kHz, recorded at `rate`.
fn file_size(seconds: f64, rate: RecordRate, with_contacts: bool) -> usize {
    let opts = McapOptions {
        rate,
        ..McapOptions::default()
    };
    let mut rec = McapRecorder::new(Cursor::new(Vec::new()), opts).expect("recorder");
    rec.begin(&header()).expect("begin");
    let steps = (seconds * 1000.0).round() as usize;
    for k in 0..steps {
        let t = k as f64 * 1e-3;
        let s = step(t, with_contacts);
        rec.record(&sample(&s, t)).expect("record");
    }
    rec.finish().expect("finish");
    rec.into_inner().map(|c| c.into_inner().len()).unwrap_or(0)
}

fn report_sizes() {
    let header_only = file_size(0.0, RecordRate::EveryStep, false);
    for (label, rate, contacts) in [
        ("1 kHz, no contacts", RecordRate::EveryStep, false),
        ("1 kHz, 2 contacts", RecordRate::EveryStep, true),
        ("100 Hz (of 1 kHz)", RecordRate::Hz(100.0), false),
    ] {
        let ten = file_size(10.0, rate, contacts);
        let per_s = (ten - header_only) as f64 / 10.0;
        println!(
            "record: 6-DOF arm, {label}: {:.1} KiB per simulated second ({} B for 10 s incl. {} B header)",
            per_s / 1024.0,
            ten,
            header_only
        );
    }
}

fn bench_record(c: &mut Criterion) {
    report_sizes();
    let level1 = McapOptions {
        zstd_level: 1,
        ..McapOptions::default()
    };
    let stored = McapOptions {
        compress: false,
        ..McapOptions::default()
    };
    let hz100 = McapOptions {
        rate: RecordRate::Hz(100.0),
        ..McapOptions::default()
    };
    // The default, then peers in the same run that isolate the compressor's share (zstd level 1,
    // no compression) and the cost of an offered sample at 100 Hz (9 of 10 dropped).
    for (name, contacts, opts) in [
        ("record_6dof_sample", false, McapOptions::default()),
        (
            "record_6dof_sample_2_contacts",
            true,
            McapOptions::default(),
        ),
        ("record_6dof_sample_zstd1", false, level1),
        ("record_6dof_sample_uncompressed", false, stored),
        ("record_6dof_offered_at_100hz", false, hz100),
    ] {
        let steps: Vec<Step> = (0..1000).map(|k| step(k as f64 * 1e-3, contacts)).collect();
        c.bench_function(name, |b| {
            b.iter_custom(|iters| {
                // Fresh recorder every 50k samples, so the Cursor stays small; setup and finish
                // are not timed.
                let mut total = Duration::ZERO;
                let mut done = 0u64;
                while done < iters {
                    let batch = (iters - done).min(50_000);
                    let mut rec =
                        McapRecorder::new(Cursor::new(Vec::new()), opts.clone()).expect("recorder");
                    rec.begin(&header()).expect("begin");
                    let start = Instant::now();
                    for k in 0..batch {
                        let t = (done + k) as f64 * 1e-3;
                        let s = &steps[(k % 1000) as usize];
                        rec.record(black_box(&sample(s, t))).expect("record");
                    }
                    total += start.elapsed();
                    rec.finish().expect("finish");
                    done += batch;
                }
                total
            })
        });
    }
}

/// The caller's time in `record` when samples come one per `work` of other (busy) work, as in a
/// 1 kHz loop whose rapier step takes about 35 µs. The writer thread compresses meanwhile.
fn bench_paced(c: &mut Criterion) {
    let steps: Vec<Step> = (0..1000).map(|k| step(k as f64 * 1e-3, false)).collect();
    for (name, work_us) in [
        ("record_6dof_sample_paced_35us", 35),
        ("record_6dof_sample_paced_100us", 100),
    ] {
        let work = Duration::from_micros(work_us);
        c.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let mut rec = McapRecorder::new(Cursor::new(Vec::new()), McapOptions::default())
                    .expect("recorder");
                rec.begin(&header()).expect("begin");
                let mut total = Duration::ZERO;
                for k in 0..iters {
                    let busy = Instant::now();
                    while busy.elapsed() < work {
                        std::hint::spin_loop();
                    }
                    let t = k as f64 * 1e-3;
                    let s = &steps[(k % 1000) as usize];
                    let start = Instant::now();
                    rec.record(black_box(&sample(s, t))).expect("record");
                    total += start.elapsed();
                }
                rec.finish().expect("finish");
                total
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    targets = bench_paced, bench_record
}
criterion_main!(benches);
