//! The observers of a run: what `run_one` does around each [`singular_control::stack::ControlStack::tick`]
//! besides actuating. Each is sized once before the loop and allocates nothing per step.
//!
//! - [`SummaryObserver`]: the metrics of the summary, the mode changes and the per-step trace;
//! - [`RecordingSampler`]: one [`singular_record::Sample`] per step, frames from our own kinematics of
//!   the measured q.

use nalgebra::{DVector, Isometry3, Vector3};
use singular_analysis::{Region, SingularityKind, SingularityReport};
use singular_control::solution::{CommandKind, ModeTracker, Solution, Transition};
use singular_kinematics::{world_from_link, KinematicsData};
use singular_model::RobotModel;
use singular_record::{
    ContactSample, HealthCounters, RecordError, Recorder, RecordingHeader, Sample,
    SingularitySample, TrackingError,
};

use crate::trace::{ModeChange, RunSummary, SummaryAccumulator, Trace};

/// Room for this many mode changes before the list grows (a run has a handful).
const MODE_CHANGE_CAPACITY: usize = 256;

/// Summary metrics, mode changes, health counters and the optional trace of one run.
pub(crate) struct SummaryObserver {
    acc: SummaryAccumulator,
    modes: ModeTracker,
    trace: Trace,
    keep_trace: bool,
    /// Summed contact normal force per step (N), when the scene has obstacles.
    pub contact_force: Vec<f64>,
    /// Cumulative health counters (for the recording).
    pub health: HealthCounters,
}

impl SummaryObserver {
    /// Sized for `steps` steps of a `dof`-joint arm.
    pub fn new(label: &str, steps: usize, dof: usize, keep_trace: bool, contacts: bool) -> Self {
        let mut acc = SummaryAccumulator::new(label);
        acc.summary.mode_changes.reserve(MODE_CHANGE_CAPACITY);
        SummaryObserver {
            acc,
            modes: ModeTracker::default(),
            trace: if keep_trace {
                Trace::with_capacity(steps, dof)
            } else {
                Trace::default()
            },
            keep_trace,
            contact_force: Vec::with_capacity(if contacts { steps } else { 0 }),
            health: HealthCounters::default(),
        }
    }

    /// The summary so far (for flags set by the loop).
    pub fn summary_mut(&mut self) -> &mut RunSummary {
        &mut self.acc.summary
    }

    /// Counts a step at which a joint is beyond its position (1 mrad slack) or velocity limit,
    /// and a step at which a joint is within 1e-3 rad (or m) of a position limit (both engines:
    /// the measured q, before the tick).
    pub fn check_limits(&mut self, model: &RobotModel, q: &DVector<f64>, qd: &DVector<f64>) {
        let s = &mut self.acc.summary;
        for (j, joint) in model.joints().iter().enumerate() {
            let l = &joint.limits;
            if q[j] < l.lower - 1e-3 || q[j] > l.upper + 1e-3 || qd[j].abs() > l.velocity * 1.001 {
                s.limit_violations += 1;
                break;
            }
        }
        if model
            .joints()
            .iter()
            .zip(q.iter())
            .any(|(joint, x)| x - joint.limits.lower <= 1e-3 || joint.limits.upper - x <= 1e-3)
        {
            s.joint_limit_steps += 1;
        }
    }

    /// `(t, solution, q, q̇, errors, analysis) => metrics, trace`; returns the mode change of
    /// this step, if any (the first step's is recorded nowhere: it has no `from`).
    #[allow(clippy::too_many_arguments)]
    pub fn after_tick(
        &mut self,
        model: &RobotModel,
        t: f64,
        dt: f64,
        sol: &Solution,
        q: &DVector<f64>,
        qd: &DVector<f64>,
        error: (&Vector3<f64>, &Vector3<f64>),
        report: &SingularityReport,
    ) -> Option<Transition> {
        let status = sol.status;
        if sol.diagnostics.saturated {
            self.health.saturations += 1;
        }
        let change = self.modes.update(status).filter(|tr| tr.from.is_some());
        if let Some(tr) = change {
            self.acc.summary.mode_changes.push(ModeChange {
                t,
                from: tr.from.map_or("start", |f| f.name()),
                to: tr.to.name(),
            });
        }
        let s = &mut self.acc.summary;
        if status == singular_control::solution::Status::SelfMotion {
            s.self_motion_time += dt;
        }
        if sol.kind == CommandKind::JointTorque {
            for (c, joint) in sol.command.iter().zip(model.joints()) {
                s.max_torque = s.max_torque.max(c.abs().min(joint.limits.effort));
            }
        }
        for v in qd.iter() {
            s.max_joint_velocity = s.max_joint_velocity.max(v.abs());
        }
        let (pe, oe) = error;
        let cls = &report.classification;
        let in_region = cls.region != Region::Regular;
        let in_boundary = in_region && cls.kind == Some(SingularityKind::Boundary);
        self.acc.add(
            pe.norm(),
            oe.norm(),
            report.sigma_min_scaled,
            (in_region, in_boundary),
            dt,
        );
        if self.keep_trace {
            let tr = &mut self.trace;
            tr.t.push(t);
            tr.position_error.push([pe.x, pe.y, pe.z]);
            tr.orientation_error.push([oe.x, oe.y, oe.z]);
            tr.sigma_min_scaled.push(report.sigma_min_scaled);
            for (qj, x) in tr.q.iter_mut().zip(q.iter()) {
                qj.push(*x);
            }
            for (qj, x) in tr.qd.iter_mut().zip(qd.iter()) {
                qj.push(*x);
            }
            for (e, c) in tr.effort.iter_mut().zip(sol.command.iter()) {
                e.push(*c);
            }
            tr.status.push(status.code());
            tr.in_singular_region.push(in_region);
            tr.in_boundary_region.push(in_boundary);
            tr.handling.push(crate::run::is_handling(status));
        }
        change
    }

    /// Counts a step whose command the engine clamped.
    pub fn clamped(&mut self) {
        self.acc.summary.limit_violations += 1;
        self.health.saturations += 1;
    }

    /// The finished summary and the trace.
    pub fn finish(self) -> (RunSummary, Trace, Vec<f64>) {
        (self.acc.finish(), self.trace, self.contact_force)
    }
}

/// Contacts of the arm's links after a step: their summed normal force, and (up to the
/// sample buffer's capacity) the contact samples for the recording.
pub fn collect_arm_contacts(
    contacts: &[singular_sim::Contact],
    out: &mut Vec<ContactSample>,
) -> f64 {
    let mut force_sum = 0.0;
    out.clear();
    for c in contacts {
        if let Some(link) = c.link() {
            force_sum += c.force;
            if out.len() < out.capacity() {
                out.push(ContactSample {
                    link: link.index(),
                    point_world: c.point_world,
                    normal_world: c.normal_world,
                    depth: c.depth,
                    force: c.force,
                });
            }
        }
    }
    force_sum
}

/// Builds one recording sample per step from the stack's kinematics and analysis.
pub struct RecordingSampler {
    link_poses: Vec<Isometry3<f64>>,
    fixed_frames: Vec<Isometry3<f64>>,
    frame_tf: Vec<Isometry3<f64>>,
    sigma_raw: Vec<f64>,
    sigma_scaled: Vec<f64>,
    /// Contact samples of the current step (capacity fixed at 64).
    pub contacts: Vec<ContactSample>,
}

/// What one sample reads besides the sampler's own buffers and the stack.
pub struct StepView<'a> {
    /// Time of the tick (s).
    pub t: f64,
    /// Measured joint positions.
    pub q: &'a DVector<f64>,
    /// Measured joint velocities.
    pub qd: &'a DVector<f64>,
    /// Applied joint torques (or the velocity command of a velocity controller).
    pub tau: &'a [f64],
    /// `world_from_tool_desired` at `t`.
    pub desired: Isometry3<f64>,
    /// Tool position and orientation error (m, rad), world frame.
    pub error: (Vector3<f64>, Vector3<f64>),
    /// The controller's status.
    pub status: singular_control::solution::Status,
    /// Health counters so far.
    pub health: HealthCounters,
}

impl RecordingSampler {
    /// Sized for `model`, the header's frames (links first, then `fixed_frames`) and `m`
    /// singular values.
    pub fn new(
        model: &RobotModel,
        header: &RecordingHeader,
        fixed_frames: Vec<Isometry3<f64>>,
        m: usize,
    ) -> Self {
        RecordingSampler {
            link_poses: vec![Isometry3::identity(); model.links().len()],
            fixed_frames,
            frame_tf: vec![Isometry3::identity(); header.frames.len()],
            sigma_raw: vec![0.0; m],
            sigma_scaled: vec![0.0; m],
            contacts: Vec::with_capacity(64),
        }
    }

    /// Records one step: frames from our kinematics of the measured q (one kinematics).
    pub fn record(
        &mut self,
        recorder: &mut dyn Recorder,
        model: &RobotModel,
        kin: &KinematicsData,
        report: &SingularityReport,
        v: &StepView<'_>,
    ) -> Result<(), RecordError> {
        for (pose, link) in self.link_poses.iter_mut().zip(model.link_ids()) {
            *pose = world_from_link(model, kin, link);
        }
        let n_links = self.link_poses.len();
        for (i, tf) in self.frame_tf.iter_mut().enumerate() {
            *tf = if i + 1 < n_links {
                self.link_poses[i].inverse() * self.link_poses[i + 1]
            } else {
                self.fixed_frames[i + 1 - n_links]
            };
        }
        let m = self.sigma_raw.len();
        self.sigma_raw
            .copy_from_slice(&report.raw.sigma.as_slice()[..m]);
        self.sigma_scaled
            .copy_from_slice(&report.scaled.sigma.as_slice()[..m]);
        let sample = Sample {
            t: v.t,
            q: v.q.as_slice(),
            qd: v.qd.as_slice(),
            tau: v.tau,
            frame_transforms: &self.frame_tf,
            tip_desired: Some(v.desired),
            singularity: SingularitySample {
                singular_values: &self.sigma_raw,
                singular_values_scaled: &self.sigma_scaled,
                sigma_min: report.sigma_min,
                sigma_min_scaled: report.sigma_min_scaled,
                manipulability: report.manipulability,
                condition_number: report.condition_number,
                det_j: report.det,
                region_code: v.status.code() as i32,
                region: v.status.name(),
            },
            tracking: TrackingError {
                position: v.error.0,
                orientation: v.error.1,
            },
            contacts: &self.contacts,
            health: v.health,
        };
        recorder.record(&sample)
    }
}
