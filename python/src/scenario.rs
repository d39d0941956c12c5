//! `singular.Scenario`, `run`, `compare` and `suite`: the command line's runs and reports.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use nalgebra::DVector;
use numpy::PyArray1;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use singular_cli::robot_args::RobotFlags;
use singular_cli::scenario_cmds;
use singular_kinematics::{forward_kinematics, KinematicsData};
use singular_model::RobotModel;
use singular_runner::RunOutput;

use crate::arrays::out;
use crate::robot::{package_path_text, Robot};
use crate::scenario_error;

/// A validated scenario: robot, start, goal, controllers, engine, expectations.
#[pyclass(module = "singular")]
pub struct Scenario {
    pub(crate) inner: singular_runner::Scenario,
}

fn with_package_path(
    mut s: singular_runner::Scenario,
    package_path: Option<&Bound<'_, PyAny>>,
) -> PyResult<Scenario> {
    let flags = RobotFlags {
        lock: None,
        package_path: package_path_text(package_path)?,
    };
    flags.apply(&mut s).map_err(scenario_error)?;
    Ok(Scenario { inner: s })
}

#[pymethods]
impl Scenario {
    /// Reads and validates a scenario file, as `singular run FILE` does; `package_path` adds
    /// directories for `package://` URIs after the scenario's own. Raises `ScenarioError`.
    #[staticmethod]
    #[pyo3(signature = (path, package_path=None))]
    fn load(path: PathBuf, package_path: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let s = singular_runner::Scenario::from_file(&path).map_err(scenario_error)?;
        with_package_path(s, package_path)
    }

    /// Parses and validates scenario TOML text; relative paths in it are taken from the
    /// working directory, and errors name the file `<toml>`. Raises `ScenarioError`.
    #[staticmethod]
    #[pyo3(signature = (text, package_path=None))]
    fn from_toml(text: &str, package_path: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let s = singular_runner::Scenario::from_str(text, Path::new("<toml>"))
            .map_err(scenario_error)?;
        with_package_path(s, package_path)
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The controller labels, in the order of `compare`.
    #[getter]
    fn controllers(&self) -> Vec<String> {
        self.inner.labels()
    }

    /// The engine: `"ideal"` or `"rapier"`.
    #[getter]
    fn engine(&self) -> &'static str {
        self.inner.sim.engine.name()
    }

    /// Control and physics period (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.sim.dt
    }

    /// Duration (s).
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.sim.duration
    }

    /// The scenario's TOML text.
    #[getter]
    fn text(&self) -> String {
        self.inner.text.clone()
    }

    /// The robot of the scenario (its URDF, tip and locks).
    fn robot(&self) -> PyResult<Robot> {
        let p = singular_runner::prepare(&self.inner).map_err(scenario_error)?;
        Ok(Robot::new(p.model))
    }

    /// The start state `q0 (n,)` the runs begin from (after `start_on_goal` and the like).
    fn start<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let p = singular_runner::prepare(&self.inner).map_err(scenario_error)?;
        out(py, &[p.q0.len()], p.q0.as_slice().to_vec())
    }

    /// Controller `label`'s table as TOML (for `ControlStack.from_specs`).
    fn controller_toml(&self, label: &str) -> PyResult<String> {
        scenario_cmds::check_labels(&self.inner, &[label.to_string()], "label")
            .map_err(scenario_error)?;
        toml::to_string(&self.inner.controllers[label]).map_err(scenario_error)
    }

    /// The goal table as TOML (for `ControlStack.from_specs`).
    fn goal_toml(&self) -> PyResult<String> {
        toml::to_string(&self.inner.goal).map_err(scenario_error)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, engine={:?}, controllers={:?})",
            self.inner.name,
            self.inner.sim.engine.name(),
            self.inner.labels()
        )
    }
}

/// Runs `f` with the GIL released, on a worker thread, while this thread watches for
/// signals: Ctrl-C sets the interrupt flag (the run stops at its next step and finishes its
/// recording), then the `KeyboardInterrupt` is raised once `f` has returned.
fn interruptible<T: Send>(py: Python<'_>, f: impl FnOnce(&AtomicBool) -> T + Send) -> PyResult<T> {
    let flag = AtomicBool::new(false);
    let mut signal: Option<PyErr> = None;
    let joined = py.detach(|| {
        std::thread::scope(|scope| {
            let worker = scope.spawn(|| f(&flag));
            while !worker.is_finished() {
                std::thread::sleep(Duration::from_millis(10));
                if signal.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        flag.store(true, Ordering::SeqCst);
                        signal = Some(e);
                    }
                }
            }
            worker.join()
        })
    });
    let value = joined.map_err(|_| PyRuntimeError::new_err("the run panicked"))?;
    match signal {
        Some(e) => Err(e),
        None => Ok(value),
    }
}

/// The trace of a run as a dict of numpy arrays (tip pose by the model's forward kinematics).
fn trace_dict<'py>(
    py: Python<'py>,
    model: &RobotModel,
    r: &RunOutput,
) -> PyResult<Bound<'py, PyDict>> {
    let tr = &r.trace;
    let steps = tr.t.len();
    let n = tr.q.len();
    let by_step = |cols: &[Vec<f64>]| -> Vec<f64> {
        (0..steps)
            .flat_map(|k| cols.iter().map(move |c| c[k]))
            .collect()
    };
    let d = PyDict::new(py);
    d.set_item("t", out(py, &[steps], tr.t.clone())?)?;
    d.set_item("q", out(py, &[steps, n], by_step(&tr.q))?)?;
    d.set_item("qd", out(py, &[steps, n], by_step(&tr.qd))?)?;
    d.set_item("tau", out(py, &[steps, n], by_step(&tr.effort))?)?;
    let mut kin = KinematicsData::new(model);
    let mut q = DVector::zeros(n);
    let (mut pos, mut rot) = (Vec::with_capacity(3 * steps), Vec::with_capacity(9 * steps));
    for k in 0..steps {
        for j in 0..n {
            q[j] = tr.q[j][k];
        }
        forward_kinematics(model, &mut kin, &q);
        let t = kin.world_from_tip;
        pos.extend_from_slice(t.translation.vector.as_slice());
        let r = t.rotation.to_rotation_matrix();
        for i in 0..3 {
            for j in 0..3 {
                rot.push(r[(i, j)]);
            }
        }
    }
    d.set_item("tip_position", out(py, &[steps, 3], pos)?)?;
    d.set_item("tip_rotation", out(py, &[steps, 3, 3], rot)?)?;
    let flat3 = |v: &[[f64; 3]]| v.iter().flatten().copied().collect::<Vec<f64>>();
    d.set_item(
        "position_error",
        out(py, &[steps, 3], flat3(&tr.position_error))?,
    )?;
    d.set_item(
        "orientation_error",
        out(py, &[steps, 3], flat3(&tr.orientation_error))?,
    )?;
    d.set_item("sigma_min", out(py, &[steps], tr.sigma_min_scaled.clone())?)?;
    d.set_item("status", PyArray1::from_slice(py, &tr.status))?;
    d.set_item(
        "in_singular_region",
        PyArray1::from_slice(py, &tr.in_singular_region),
    )?;
    d.set_item("handling", PyArray1::from_slice(py, &tr.handling))?;
    Ok(d)
}

fn report<'py>(
    py: Python<'py>,
    s: &singular_runner::Scenario,
    runs: &[(String, RunOutput)],
) -> PyResult<Bound<'py, PyAny>> {
    let refs: Vec<(String, &RunOutput)> = runs.iter().map(|(l, r)| (l.clone(), r)).collect();
    let failures = singular_runner::check_expectations(s, &refs);
    crate::json_to_py(py, &scenario_cmds::json_report(s, &refs, &failures))
}

/// `run --json` of controller `controller` (default: the first) as a dict, and the trace;
/// `record`: the MCAP path (default: no recording). The Python `singular.run` wraps it.
#[pyfunction]
#[pyo3(signature = (scenario, controller=None, record=None, ignore_free_space=false))]
pub fn run<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    controller: Option<&str>,
    record: Option<PathBuf>,
    ignore_free_space: bool,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    let s = &scenario.inner;
    let label = scenario_cmds::run_label(s, controller, "controller").map_err(scenario_error)?;
    let output = interruptible(py, |flag| {
        scenario_cmds::run_scenario(s, &label, record, ignore_free_space, Some(flag), None)
    })?
    .map_err(scenario_error)?;
    let model = singular_runner::prepare(s).map_err(scenario_error)?.model;
    let trace = trace_dict(py, &model, &output)?;
    let runs = [(label, output)];
    Ok((report(py, s, &runs)?, trace))
}

/// `compare --json` of `controllers` (default: all) as a dict, and the traces by label;
/// `record`: a directory for one MCAP each; `plots`: a directory for the figures and
/// report.md. The Python `singular.compare` wraps it.
#[pyfunction]
#[pyo3(signature = (scenario, controllers=None, record=None, plots=None))]
pub fn compare<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    controllers: Option<Vec<String>>,
    record: Option<PathBuf>,
    plots: Option<PathBuf>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    let s = &scenario.inner;
    let labels = controllers.unwrap_or_else(|| s.labels());
    scenario_cmds::check_labels(s, &labels, "controllers").map_err(scenario_error)?;
    let runs = interruptible(py, |flag| {
        scenario_cmds::compare_scenario(s, &labels, record.as_deref(), Some(flag), None)
    })?
    .map_err(scenario_error)?;
    if let Some(dir) = &plots {
        scenario_cmds::write_plots(dir, s, &runs).map_err(scenario_error)?;
    }
    let model = singular_runner::prepare(s).map_err(scenario_error)?.model;
    let traces = PyDict::new(py);
    for (label, r) in &runs {
        traces.set_item(label, trace_dict(py, &model, r)?)?;
    }
    Ok((report(py, s, &runs)?, traces))
}

/// `singular suite --seed SEED --cases CASES --out OUT [--families ...] [--package-path ...]`:
/// generates and runs the randomized benchmark (resuming the units already in `out`), writes its
/// report into `out/report`, and returns the report (`suite.json`'s report object) as a dict.
#[pyfunction]
#[pyo3(signature = (seed, cases, out=None, families=None, robots=None, package_path=None))]
pub fn suite<'py>(
    py: Python<'py>,
    seed: u64,
    cases: usize,
    out: Option<PathBuf>,
    families: Option<Vec<String>>,
    robots: Option<PathBuf>,
    package_path: Option<String>,
) -> PyResult<Bound<'py, PyAny>> {
    let args = singular_cli::suite_cmd::SuiteRunArgs {
        seed,
        cases,
        out: out.unwrap_or_else(|| PathBuf::from("out/suite")),
        families,
        package_path,
        sweep: Vec::new(),
        no_default_sweeps: false,
        shard: None,
        only: None,
        only_cases: None,
        list_units: false,
        robots: robots.unwrap_or_else(|| PathBuf::from("robots")),
    };
    let report = interruptible(py, |flag| {
        singular_cli::suite_cmd::run_suite(&args, Some(flag))
    })?
    .map_err(scenario_error)?;
    crate::json_to_py(py, &report)
}
