//! `singular bench`: a quick in-process benchmark of every stage of one control step (a few
//! seconds). Criterion (`cargo bench`) is the trustworthy measurement; this is for a user's own
//! machine at a glance.

use std::hint::black_box;
use std::time::Instant;

use nalgebra::DVector;
use serde::Serialize;
use singular_analysis::{analyze, AnalysisParams, SingularityData};
use singular_control::{spec::ControllerSpec, stack::ControlStack};
use singular_kinematics::{
    bias_acceleration, coriolis_and_gravity, forward_kinematics, mass_matrix, rnea, tip_jacobian,
    update_kinematics, DynamicsData, KinematicsData,
};
use singular_model::{RobotModel, UrdfSource};

use crate::RunnerError;

/// A stage `singular bench` could not set up for this arm, and why (for example an arm that
/// never touches the contact bench's table, or a controller that does not build for its
/// joint count). Not an error: the other stages are still measured.
#[derive(Debug, Clone, Serialize)]
pub struct BenchSkip {
    /// Stage name, as it would have appeared among the measured stages.
    pub stage: String,
    /// Why it was not measured.
    pub reason: String,
}

/// What [`quick_bench`] measured: the stages in order, and the ones it had to leave out.
#[derive(Debug, Clone, Serialize)]
pub struct QuickBench {
    /// Measured stages.
    pub stages: Vec<BenchLine>,
    /// Stages not measured on this arm, with the reason.
    pub skipped: Vec<BenchSkip>,
}

impl QuickBench {
    pub(crate) fn skip(&mut self, stage: &str, reason: impl ToString) {
        self.skipped.push(BenchSkip {
            stage: stage.to_owned(),
            reason: reason.to_string(),
        });
    }

    /// Times `f` as [`time`] does, for a stage whose call can fail (an engine step): if any
    /// call fails, the figure would time the failures, so the stage is skipped with the
    /// first error instead.
    pub(crate) fn push_fallible<E: std::fmt::Display>(
        &mut self,
        stage: &str,
        budget_s: f64,
        mut f: impl FnMut() -> Result<(), E>,
    ) {
        let mut first_error = None;
        let line = time(stage, budget_s, || {
            if let Err(e) = f() {
                first_error.get_or_insert_with(|| e.to_string());
            }
        });
        match first_error {
            None => self.stages.push(line),
            Some(e) => self.skip(stage, format!("a timed step failed: {e}")),
        }
    }
}

/// One measured stage.
#[derive(Debug, Clone, Serialize)]
pub struct BenchLine {
    /// Stage name.
    pub stage: String,
    /// Median time per call (ns) over the batches.
    pub median_ns: f64,
    /// Calls measured.
    pub iterations: u64,
    /// The median of each round, in the order the rounds ran (one entry for a single run; see
    /// [`quick_bench_rounds`]); `median_ns` is the smallest of them.
    pub round_medians_ns: Vec<f64>,
}

pub(crate) fn time(stage: &str, budget_s: f64, mut f: impl FnMut()) -> BenchLine {
    // calibrate a batch of ~2 ms
    let mut batch = 1u64;
    loop {
        let t = Instant::now();
        for _ in 0..batch {
            f();
        }
        if t.elapsed().as_secs_f64() > 2e-3 || batch > 1 << 24 {
            break;
        }
        batch *= 2;
    }
    let batches = ((budget_s / 2e-3) as usize).clamp(5, 200);
    let mut per: Vec<f64> = (0..batches)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..batch {
                f();
            }
            t.elapsed().as_secs_f64() * 1e9 / batch as f64
        })
        .collect();
    per.sort_by(|a, b| a.total_cmp(b));
    let median_ns = per[per.len() / 2];
    BenchLine {
        stage: stage.to_string(),
        median_ns,
        iterations: batch * batches as u64,
        round_medians_ns: vec![median_ns],
    }
}

/// [`quick_bench`] `rounds` times in a row, so that every stage is measured once per round and
/// the stages alternate over the rounds; each stage keeps its smallest median (`median_ns`), the
/// median of every round (`round_medians_ns`) and the calls of all rounds (`iterations`). A
/// machine whose speed drifts within minutes then slows every stage in some round, not one stage
/// in all of them. A stage skipped in any round is listed as skipped (with the first reason)
/// and not as measured. `rounds` of 0 counts as 1.
pub fn quick_bench_rounds(
    urdf: &UrdfSource,
    model: &RobotModel,
    budget_s: f64,
    rounds: usize,
) -> Result<QuickBench, RunnerError> {
    let mut best = quick_bench(urdf, model, budget_s)?;
    for _ in 1..rounds {
        let next = quick_bench(urdf, model, budget_s)?;
        for line in next.stages {
            match best.stages.iter_mut().find(|b| b.stage == line.stage) {
                Some(b) => {
                    b.median_ns = b.median_ns.min(line.median_ns);
                    b.iterations += line.iterations;
                    b.round_medians_ns.extend(line.round_medians_ns);
                }
                None => best.stages.push(line),
            }
        }
        for skip in next.skipped {
            if !best.skipped.iter().any(|s| s.stage == skip.stage) {
                best.skipped.push(skip);
            }
        }
    }
    let skipped = &best.skipped;
    best.stages
        .retain(|l| !skipped.iter().any(|s| s.stage == l.stage));
    Ok(best)
}

/// Measures every stage on `urdf` (the NTU arm in the CLI), `budget_s` per stage. A stage
/// that cannot be set up for this arm is listed in [`QuickBench::skipped`] with the reason;
/// an arm the engines cannot load is an error.
pub fn quick_bench(
    urdf: &UrdfSource,
    model: &RobotModel,
    budget_s: f64,
) -> Result<QuickBench, RunnerError> {
    let n = model.dof();
    let q = DVector::from_iterator(n, (0..n).map(|i| 0.3 + 0.1 * i as f64).map(|x| -x));
    let qd = DVector::from_element(n, 0.3);
    let mut kin = KinematicsData::new(model);
    let mut dy = DynamicsData::new(model);
    let mut out = QuickBench {
        stages: Vec::new(),
        skipped: Vec::new(),
    };
    out.stages.push(time("fk_jacobian", budget_s, || {
        forward_kinematics(model, &mut kin, black_box(&q));
        tip_jacobian(model, &mut kin);
    }));
    out.stages.push(time("bias_acceleration", budget_s, || {
        bias_acceleration(model, &mut kin, black_box(&qd))
    }));
    out.stages.push(time("mass_matrix", budget_s, || {
        mass_matrix(model, &kin, &mut dy)
    }));
    out.stages.push(time("rnea", budget_s, || {
        rnea(model, &kin, &mut dy, black_box(&qd), black_box(&qd), true)
    }));
    out.stages.push(time("coriolis_and_gravity", budget_s, || {
        coriolis_and_gravity(model, &kin, &mut dy, black_box(&qd))
    }));
    let params = AnalysisParams::for_model(model);
    let mut sdata = SingularityData::new(model, singular_analysis::TaskSpace::full());
    update_kinematics(model, &mut kin, &q, &qd);
    out.stages.push(time("singularity_analysis", budget_s, || {
        analyze(model, &kin, &params, &mut sdata)
    }));
    let goal_spec: singular_control::goal::GoalSpec =
        toml::from_str("kind = \"hold\"").map_err(|e| RunnerError::Invalid {
            field: "bench goal".into(),
            message: e.to_string(),
        })?;
    for kind in ControllerSpec::KINDS {
        let Some(spec) = ControllerSpec::default_for(kind) else {
            continue;
        };
        let mut stack = match ControlStack::from_specs(model, &spec, &goal_spec, &q, 1e-3) {
            Ok(stack) => stack,
            Err(e) => {
                out.skip(&format!("step/{kind} (controller only)"), e);
                continue;
            }
        };
        stack.tick(0.0, &q, &qd);
        let mut t = 0.0;
        out.stages.push(time(
            &format!("step/{kind} (controller only)"),
            budget_s,
            || {
                black_box(stack.step_controller(t));
                t += 1e-3;
            },
        ));
        if kind == "osc_type2" {
            let mut t = 0.0;
            out.stages.push(time(
                "tick/osc_type2 (kinematics + analysis + controller)",
                budget_s,
                || {
                    black_box(stack.tick(t, black_box(&q), black_box(&qd)));
                    t += 1e-3;
                },
            ));
        }
    }
    // engines
    let mut ideal = singular_sim::IdealEnv::new(model, &singular_sim::IdealOptions::default())?;
    singular_sim::Environment::set_state(&mut ideal, &q, &DVector::zeros(n))?;
    out.push_fallible("ideal_step (RK4)", budget_s, || {
        singular_sim::Environment::step(&mut ideal).map(drop)
    });
    let mut rapier =
        singular_sim::RapierEnv::new(&urdf.robot, model, &singular_sim::RapierOptions::default())?;
    singular_sim::Environment::set_state(&mut rapier, &q, &DVector::zeros(n))?;
    out.push_fallible("rapier_step (free)", budget_s, || {
        singular_sim::Environment::step(&mut rapier).map(drop)
    });
    crate::quickbench_record::record_sample(model, budget_s, &mut out.stages)?;
    crate::quickbench_engine::engine_stages(urdf, model, budget_s, &mut out)?;
    Ok(out)
}
