//! The closed loop of one 1 kHz control tick on the NTU arm (`robots/ntu_arm/ntu_arm.urdf`,
//! offset variant) in rapier, with the pieces `singular_runner::run_one` uses (crates/runner/src/run.rs):
//! `read_state` → `ControlStack::tick` (kinematics, analysis, `osc_type2` step) → `apply` →
//! rapier step (4 substeps, the default) → contacts → `RecordingSampler` → record.
//!
//! Two states, each kept alive by the loop itself (the arm is controlled while measured):
//! * `free`: osc_type2 holds q = (0, 60°, 0, −90°, 0, 0) in the air, gravity on, no contact;
//! * `contact`: osc_type2 presses the hand into a table (the start of
//!   `scenarios/contact_wipe_table.toml`): a resting contact, two points, ~5 N.
//!
//! Per state, `iter_custom` times only the named part of every tick (the rest of the tick runs
//! untimed, so every part sees the same kind of state):
//! * `control`             — kinematics + analysis + osc_type2 step (a);
//! * `rapier_step`         — the rapier step alone (b);
//! * `record`              — building the sample (frames, σ, errors, contacts) +
//!   `McapRecorder::record` into a `Cursor<Vec<u8>>`, every step;
//! * `tick`                — the full tick, recording off (c);
//! * `tick_recorded`       — the full tick, recording every step (d);
//! * `tick_recorded_100hz` — the full tick, `RecordRate::Hz(100)` (the sample is still built
//!   every step, as `run_one` does).
//!
//! Plus `closed_loop/controller/<kind>`: every `ControllerSpec::KINDS` step including FK, J,
//! J̇q̇ and the analysis, along a smooth 1 kHz joint trajectory of the NTU arm.
//!
//! At the end it prints the medians and "everything but the rapier step adds X % to it", both
//! from the medians and summed within the same ticks (robust to load drift between runs).
//! `cargo bench -p singular-runner --bench closed_loop`.

use std::hint::black_box;
use std::io::Cursor;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::{DVector, Isometry3, Translation3, UnitQuaternion};
use singular_control::{goal::Trajectory, spec::ControllerSpec, stack::ControlStack};
use singular_kinematics::{update_kinematics, KinematicsData};
use singular_record::{
    FrameEdge, HealthCounters, McapOptions, McapRecorder, RecordRate, Recorder, RecordingHeader,
};
use singular_runner::{
    collect_arm_contacts, prepare, RecordingSampler, Scenario, ShapeSpec, StepView,
};
use singular_sim::{Environment, RapierEnv, RapierOptions};

const FREE: &str = r#"
version = 1
name = "bench_free"
[robot]
urdf = "../robots/ntu_arm/ntu_arm.urdf"
[sim]
engine = "rapier"
dt = 0.001
duration = 1.0
initial_q_deg = [0.0, 60.0, 0.0, -90.0, 0.0, 0.0]
[goal]
kind = "hold"
[controllers.osc_type2]
kind = "osc_type2"
"#;

const CONTACT: &str = r#"
version = 1
name = "bench_contact"
[robot]
urdf = "../robots/ntu_arm/ntu_arm.urdf"
[sim]
engine = "rapier"
dt = 0.001
duration = 1.0
initial_q_deg = [90.0, 90.0, 90.0, -57.2958, 0.0, 28.6479]
start_on_goal = true
[goal]
kind = "waypoints"
from_start = false
points = [[0.241, 0.0, -0.531], [0.241, 0.0, -0.534]]
durations = [0.3]
[[obstacles]]
name = "table"
shape = { kind = "box", half_extents = [0.2, 0.3, 0.02] }
position = [0.35, 0.0, -0.551]
[controllers.osc_type2]
kind = "osc_type2"
"#;

/// Recordings are restarted (untimed) when the in-memory MCAP grows past this.
const MAX_RECORDING_BYTES: u64 = 64 << 20;

/// Which part of a tick an `iter_custom` measurement times.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Part {
    Control,
    RapierStep,
    Record,
    Tick,
    TickRecorded,
    /// Full tick, recorder at `RecordRate::Hz(100)`: the sample is still built every step (as
    /// `run_one` does), the recorder keeps every 10th.
    TickRecorded100Hz,
}

/// One closed loop: the scenario's arm, environment, controller and every per-tick buffer.
struct Loop {
    env: RapierEnv,
    stack: ControlStack,
    q: DVector<f64>,
    qd: DVector<f64>,
    dt: f64,
    k: u64,
    header: RecordingHeader,
    sampler: RecordingSampler,
    health: HealthCounters,
    /// [every step, 100 Hz]
    recorders: [McapRecorder<Cursor<Vec<u8>>>; 2],
    recorded: [u64; 2],
    contact_steps: u64,
    /// (whole tick, rapier step) summed over every timed tick of Tick, TickRecorded,
    /// TickRecorded100Hz: the overhead within the same ticks, immune to drift between runs.
    within: [(Duration, Duration); 3],
}

fn new_recorder(header: &RecordingHeader, which: usize) -> McapRecorder<Cursor<Vec<u8>>> {
    let rate = if which == 0 {
        RecordRate::EveryStep
    } else {
        RecordRate::Hz(100.0)
    };
    let options = McapOptions {
        rate,
        ..Default::default()
    };
    let mut r =
        McapRecorder::new(Cursor::new(Vec::with_capacity(8 << 20)), options).expect("recorder");
    r.begin(header).expect("begin");
    r
}

impl Loop {
    fn new(text: &str) -> Loop {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/bench_closed_loop.toml");
        let s = Scenario::from_str(text, &path).expect("scenario");
        let p = prepare(&s).expect("prepare");
        let model = p.model.clone();
        let n = model.dof();
        let spec = &s.controllers["osc_type2"];
        let mut env = RapierEnv::new(
            &p.urdf.robot,
            &model,
            &RapierOptions {
                dt: s.sim.dt,
                ..Default::default()
            },
        )
        .expect("env");
        let mut fixed_frames = Vec::new();
        let links = model.links();
        let mut frames: Vec<FrameEdge> = links
            .windows(2)
            .map(|w| FrameEdge::new(&w[0].name, &w[1].name))
            .collect();
        for (i, o) in s.obstacles.iter().enumerate() {
            let shape = match &o.shape {
                ShapeSpec::Box { half_extents: h } => singular_sim::Shape::Box {
                    half_extents: nalgebra::Vector3::new(h[0], h[1], h[2]),
                },
                ShapeSpec::Cylinder {
                    radius,
                    half_height,
                } => singular_sim::Shape::Cylinder {
                    radius: *radius,
                    half_height: *half_height,
                },
                ShapeSpec::Sphere { radius } => singular_sim::Shape::Sphere { radius: *radius },
            };
            let pose = Isometry3::translation(o.position[0], o.position[1], o.position[2]);
            env.add_obstacle(&singular_sim::Obstacle {
                shape,
                pose,
                friction: o.friction,
            })
            .expect("obstacle");
            frames.push(FrameEdge::new("world", format!("env_{i}")));
            fixed_frames.push(pose);
        }
        env.set_state(&p.q0, &DVector::zeros(n)).expect("state");
        let (mut q, mut qd) = (DVector::zeros(n), DVector::zeros(n));
        env.read_state(&mut q, &mut qd);
        let stack = singular_runner::build_stack(&s, &p, "osc_type2", spec, &q).expect("stack");
        let m = stack.analysis().report.raw.sigma.len();
        let header = RecordingHeader {
            urdf_text: p.urdf.text.clone(),
            env_urdf_text: singular_runner::obstacles_urdf(&s),
            joint_names: model.joint_names().map(str::to_string).collect(),
            link_names: links.iter().map(|l| l.name.clone()).collect(),
            frames,
            singular_value_count: m,
            scenario_text: s.text.clone(),
            controller: "osc_type2".into(),
            controller_params_json: serde_json::to_string(spec).unwrap_or_default(),
            program_version: "closed_loop bench".into(),
            ..Default::default()
        };
        let recorders = [new_recorder(&header, 0), new_recorder(&header, 1)];
        let sampler = RecordingSampler::new(&model, &header, fixed_frames, m);
        Loop {
            env,
            stack,
            q,
            qd,
            dt: s.sim.dt,
            k: 0,
            header,
            sampler,
            health: HealthCounters::default(),
            recorders,
            recorded: [0, 0],
            contact_steps: 0,
            within: [(Duration::ZERO, Duration::ZERO); 3],
        }
    }

    /// One tick; returns the time spent in `part` (the whole tick for `Tick*`).
    #[inline(never)]
    fn tick(&mut self, part: Part) -> Duration {
        let t = self.k as f64 * self.dt;
        let t_start = Instant::now();
        // sense
        self.env.read_state(&mut self.q, &mut self.qd);
        // kinematics, analysis, control
        let t0 = Instant::now();
        self.stack.tick(t, &self.q, &self.qd);
        let control = t0.elapsed();
        let sol = self.stack.solution();
        if sol.diagnostics.saturated {
            self.health.saturations += 1;
        }
        // actuate
        let act = self
            .env
            .apply(singular_sim::solution_command(sol))
            .expect("apply");
        if act.clamped > 0 {
            self.health.saturations += 1;
        }
        let status = sol.status;
        // physics step
        let t1 = Instant::now();
        black_box(self.env.step().expect("step"));
        let rapier = t1.elapsed();
        // contacts (run_one gathers them every step, recording or not)
        collect_arm_contacts(self.env.contacts(), &mut self.sampler.contacts);
        if !self.sampler.contacts.is_empty() {
            self.contact_steps += 1;
        }
        let mut record = Duration::ZERO;
        if matches!(
            part,
            Part::Record | Part::TickRecorded | Part::TickRecorded100Hz
        ) {
            let which = usize::from(part == Part::TickRecorded100Hz);
            let t2 = Instant::now();
            self.record_sample(t, status, which);
            record = t2.elapsed();
        }
        let whole = t_start.elapsed();
        self.k += 1;
        let slot = match part {
            Part::Tick => Some(0),
            Part::TickRecorded => Some(1),
            Part::TickRecorded100Hz => Some(2),
            _ => None,
        };
        if let Some(i) = slot {
            self.within[i].0 += whole;
            self.within[i].1 += rapier;
        }
        match part {
            Part::Control => control,
            Part::RapierStep => rapier,
            Part::Record => record,
            Part::Tick | Part::TickRecorded | Part::TickRecorded100Hz => whole,
        }
    }

    /// The recording block of `run_one`: the runner's sampler → one MCAP sample.
    fn record_sample(&mut self, t: f64, status: singular_control::solution::Status, which: usize) {
        let stack = &self.stack;
        let reference = stack.goal().sample(t);
        let sol = stack.solution();
        let view = StepView {
            t,
            q: &self.q,
            qd: &self.qd,
            tau: self.env.applied_torques().unwrap_or(sol.command.as_slice()),
            desired: Isometry3::from_parts(
                Translation3::from(reference.position),
                UnitQuaternion::from_rotation_matrix(&reference.rotation),
            ),
            error: stack.pose_error(&reference),
            status,
            health: self.health,
        };
        self.sampler
            .record(
                &mut self.recorders[which],
                stack.model(),
                stack.kinematics(),
                &stack.analysis().report,
                &view,
            )
            .expect("record");
        self.recorded[which] += 1;
    }

    /// Restarts the in-memory recording when it has grown large (untimed): ~0.6 KiB per
    /// sample, so every ~100k samples.
    fn maybe_restart_recording(&mut self) {
        for which in 0..2 {
            if self.recorded[which] >= MAX_RECORDING_BYTES / 640 {
                self.recorders[which] = new_recorder(&self.header, which);
                self.recorded[which] = 0;
            }
        }
    }

    fn settle(&mut self, steps: usize) {
        for _ in 0..steps {
            self.tick(Part::Control);
        }
    }
}

fn measure(lp: &mut Loop, part: Part, iters: u64) -> Duration {
    let mut total = Duration::ZERO;
    for _ in 0..iters {
        if matches!(
            part,
            Part::Record | Part::TickRecorded | Part::TickRecorded100Hz
        ) {
            lp.maybe_restart_recording();
        }
        total += lp.tick(part);
    }
    total
}

fn closed_loop(c: &mut Criterion) {
    for (name, text) in [("free", FREE), ("contact", CONTACT)] {
        let mut lp = Loop::new(text);
        lp.settle(500);
        let contact_before = lp.contact_steps;
        let mut g = c.benchmark_group(format!("closed_loop/{name}"));
        for (id, part) in [
            ("control", Part::Control),
            ("rapier_step", Part::RapierStep),
            ("record", Part::Record),
            ("tick", Part::Tick),
            ("tick_recorded", Part::TickRecorded),
            ("tick_recorded_100hz", Part::TickRecorded100Hz),
        ] {
            g.bench_function(id, |b| b.iter_custom(|iters| measure(&mut lp, part, iters)));
        }
        g.finish();
        // the state stayed what it claims to be
        let steps = lp.k - 500;
        let in_contact = (lp.contact_steps - contact_before) as f64 / steps.max(1) as f64;
        let e = (lp.stack.goal().sample(lp.k as f64 * lp.dt).position
            - lp.stack.kinematics().world_from_tip.translation.vector)
            .norm();
        eprintln!(
            "closed_loop/{name}: {} ticks simulated ({:.0} s), contact in {:.1} % of them, tool error at the end {:.2} mm, last status {}",
            lp.k,
            lp.k as f64 * lp.dt,
            in_contact * 100.0,
            e * 1e3,
            lp.stack.solution().status.name()
        );
        for (i, label) in [
            "tick (recording off)",
            "tick_recorded (every step)",
            "tick_recorded_100hz",
        ]
        .iter()
        .enumerate()
        {
            let (whole, rapier) = lp.within[i];
            if rapier > Duration::ZERO {
                eprintln!(
                    "closed_loop/{name}: within the same ticks, {label}: everything but the rapier step adds {:.1} % to it",
                    (whole.as_secs_f64() - rapier.as_secs_f64()) / rapier.as_secs_f64() * 100.0
                );
            }
        }
        if steps == 0 {
            // filtered out on the command line: nothing was measured
        } else if name == "free" {
            assert!(in_contact == 0.0, "the free state touched something");
        } else {
            assert!(in_contact > 0.99, "the contact state lost the contact");
        }
    }
}

/// Every controller kind's step including `update_kinematics` (FK, J, J̇q̇) and `analyze`,
/// along a smooth 1 kHz joint trajectory through a regular q (|q̇| ≈ 1–6 rad/s, the trajectory
/// of `crates/singularity/benches/analysis.rs`), so the analysis' warm start sees a moving J,
/// not a repeated one. The reference is a 5 cm line over the same 1 s.
fn controller_steps(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots/ntu_arm/ntu_arm.urdf");
    let model =
        singular_model::RobotModel::from_file(path, &singular_model::ModelOptions::default())
            .expect("model");
    let q0 = DVector::from_vec(vec![0.3, 0.7, -0.4, -1.2, 0.5, 0.2]);
    let dir = DVector::from_vec(vec![0.8, -0.5, 0.9, 0.6, -1.0, 0.7]);
    let w = 2.0 * std::f64::consts::PI;
    let states: Vec<(DVector<f64>, DVector<f64>)> = (0..1000)
        .map(|k| {
            let t = k as f64 * 1e-3;
            (&q0 + &dir * (w * t).sin(), &dir * (w * (w * t).cos()))
        })
        .collect();
    let mut kin = KinematicsData::new(&model);
    update_kinematics(&model, &mut kin, &states[0].0, &states[0].1);
    // a world-frame line 5 cm along x from the tip position at the start
    let p = kin.world_from_tip.translation.vector;
    let spec: singular_control::goal::GoalSpec = toml::from_str(&format!(
        "kind = \"line\"\nto = [{}, {}, {}]\nduration = 1.0",
        p.x + 0.05,
        p.y,
        p.z
    ))
    .expect("goal");
    let goal = spec.build(&model, &kin.world_from_tip).expect("goal");
    let mut g = c.benchmark_group("closed_loop/controller");
    for kind in ControllerSpec::KINDS {
        let spec = ControllerSpec::default_for(kind).expect("kind");
        let ctrl = spec.build(&model).expect("build");
        let mut stack = ControlStack::new(&model, ctrl, goal.clone(), 1e-3).expect("stack");
        let mut k = 0usize;
        g.bench_function(kind, |b| {
            b.iter(|| {
                k = (k + 1) % states.len();
                let (q, qd) = &states[k];
                black_box(
                    stack
                        .tick(k as f64 * 1e-3, black_box(q), black_box(qd))
                        .command[0],
                )
            })
        });
    }
    g.finish();
}

/// Prints the overhead table from the medians criterion just wrote.
fn summary(_c: &mut Criterion) {
    let dir = std::env::var_os("CARGO_TARGET_DIR")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target"))
        .join("criterion");
    let median = |id: &str| -> Option<f64> {
        let p = dir.join(id).join("new/estimates.json");
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(p).ok()?).ok()?;
        v["median"]["point_estimate"].as_f64()
    };
    eprintln!("\nmedians (µs)   control  rapier_step  record    tick  tick_rec  tick_rec_100hz | added to the rapier step: off / every step / 100 Hz; control+record parts");
    for name in ["free", "contact"] {
        let get = |part: &str| {
            median(&format!("closed_loop_{name}/{part}"))
                .or_else(|| median(&format!("closed_loop/{name}/{part}")))
        };
        let parts = [
            "control",
            "rapier_step",
            "record",
            "tick",
            "tick_recorded",
            "tick_recorded_100hz",
        ]
        .map(get);
        if let [Some(c), Some(r), Some(rec), Some(t), Some(tr), Some(t100)] = parts {
            let pct = |x: f64| (x - r) / r * 100.0;
            eprintln!(
                "{name:<12} {:8.2} {:12.2} {:7.2} {:7.2} {:9.2} {:15.2} | {:+.1} % / {:+.1} % / {:+.1} %; {:+.1} %",
                c / 1e3,
                r / 1e3,
                rec / 1e3,
                t / 1e3,
                tr / 1e3,
                t100 / 1e3,
                pct(t),
                pct(tr),
                pct(t100),
                (c + rec) / r * 100.0
            );
        }
    }
    for kind in ControllerSpec::KINDS {
        if let Some(m) = median(&format!("closed_loop_controller/{kind}"))
            .or_else(|| median(&format!("closed_loop/controller/{kind}")))
        {
            eprintln!("controller {kind:<16} {:8.3} µs", m / 1e3);
        }
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3)).sample_size(40);
    targets = closed_loop, controller_steps, summary
}
criterion_main!(benches);
