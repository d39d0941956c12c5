//! `singular.ControlStack` (the library's control stack, ticked from Python) and
//! `singular.IdealEnv` (the ideal engine, stepped from Python).

use nalgebra::DVector;
use numpy::PyArrayDyn;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use singular_control::{goal::GoalSpec, spec::ControllerSpec};
use singular_sim::Environment;

use crate::arrays::{out, vector};
use crate::robot::Robot;
use crate::scenario_error;

/// `text` as a TOML table of `what` (`controller` or `goal`); errors name the table.
fn parse_table<T: serde::de::DeserializeOwned>(text: &str, what: &str) -> PyResult<T> {
    toml::from_str(text).map_err(|e| {
        crate::ScenarioError::new_err(format!(
            "{what}: {}",
            e.message().split_whitespace().collect::<Vec<_>>().join(" ")
        ))
    })
}

/// The control stack of one controller and goal, ticked at the state of your own loop: each
/// tick runs the kinematics, the singularity analysis and the controller step.
#[pyclass(module = "singular", unsendable)]
pub struct ControlStack {
    inner: singular_control::stack::ControlStack,
    q: DVector<f64>,
    qd: DVector<f64>,
}

#[pymethods]
impl ControlStack {
    /// Builds the stack of `robot` from a controller table and a goal table (the TOML of a
    /// scenario's `[controllers.X]` and `[goal]` bodies, e.g. `kind = "dls"`), starting at
    /// `q0 (n,)` with period `dt` (s). Raises `ScenarioError` naming the table and field.
    #[staticmethod]
    fn from_specs(
        robot: &Robot,
        controller_toml: &str,
        goal_toml: &str,
        q0: &Bound<'_, PyAny>,
        dt: f64,
    ) -> PyResult<Self> {
        let model = &robot.model;
        let n = model.dof();
        let q0 = vector(q0, "q0", n)?;
        let spec: ControllerSpec = parse_table(controller_toml, "controller")?;
        let goal: GoalSpec = parse_table(goal_toml, "goal")?;
        let inner = singular_control::stack::ControlStack::from_specs(model, &spec, &goal, &q0, dt)
            .map_err(scenario_error)?;
        Ok(ControlStack {
            inner,
            q: DVector::zeros(n),
            qd: DVector::zeros(n),
        })
    }

    /// `(t, q (n,), qd (n,)) -> (command (n,), status)`: one control step at time `t` (s).
    /// `command` is joint torques or joint velocities (see `command_kind`); `status` is the
    /// step's status name (`"tracking"`, `"near_singular"`, ...; its code is `status_code`).
    fn tick<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArrayDyn<f64>>, &'static str)> {
        if !t.is_finite() {
            return Err(PyValueError::new_err(format!("t: not finite ({t})")));
        }
        let n = self.q.len();
        self.q = vector(q, "q", n)?;
        self.qd = vector(qd, "qd", n)?;
        let sol = self.inner.tick(t, &self.q, &self.qd);
        Ok((
            out(py, &[n], sol.command.as_slice().to_vec())?,
            sol.status.name(),
        ))
    }

    /// The code of the last tick's status (the trace's `status` codes).
    #[getter]
    fn status_code(&self) -> u8 {
        self.inner.solution().status.code()
    }

    /// `"joint_torque"` or `"joint_velocity"`: what `tick`'s command is.
    #[getter]
    fn command_kind(&self) -> &'static str {
        self.inner.solution().kind.name()
    }

    /// The scaled σ_min of the last tick's analysis.
    #[getter]
    fn sigma_min_scaled(&self) -> f64 {
        self.inner.analysis().report.sigma_min_scaled
    }
}

/// The ideal engine: RK4 on the model's own dynamics, as a scenario's `engine = "ideal"`.
#[pyclass(module = "singular", unsendable)]
pub struct IdealEnv {
    inner: singular_sim::IdealEnv,
    n: usize,
}

fn sim_error(e: singular_sim::SimError) -> PyErr {
    scenario_error(e)
}

#[pymethods]
impl IdealEnv {
    /// The ideal engine of `robot` with step `dt` (s), at rest at q = 0.
    #[new]
    #[pyo3(signature = (robot, dt=0.001))]
    fn new(robot: &Robot, dt: f64) -> PyResult<Self> {
        let inner = singular_sim::IdealEnv::new(
            &robot.model,
            &singular_sim::IdealOptions {
                dt,
                ..Default::default()
            },
        )
        .map_err(sim_error)?;
        Ok(IdealEnv {
            inner,
            n: robot.model.dof(),
        })
    }

    /// Sets the state `(q (n,), qd (n,))`.
    fn set_state(&mut self, q: &Bound<'_, PyAny>, qd: &Bound<'_, PyAny>) -> PyResult<()> {
        let q = vector(q, "q", self.n)?;
        let qd = vector(qd, "qd", self.n)?;
        self.inner.set_state(&q, &qd).map_err(sim_error)
    }

    /// The state `(q (n,), qd (n,))`.
    fn state<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<f64>>)> {
        let (mut q, mut qd) = (DVector::zeros(self.n), DVector::zeros(self.n));
        self.inner.read_state(&mut q, &mut qd);
        Ok((
            out(py, &[self.n], q.as_slice().to_vec())?,
            out(py, &[self.n], qd.as_slice().to_vec())?,
        ))
    }

    /// Applies `command (n,)` of kind `"joint_torque"` or `"joint_velocity"` (clamped to the
    /// effort or velocity limits); returns how many entries were clamped.
    fn apply(&mut self, command: &Bound<'_, PyAny>, kind: &str) -> PyResult<usize> {
        let c = vector(command, "command", self.n)?;
        let a = match kind {
            "joint_torque" => self.inner.apply_torques(c.as_slice()),
            "joint_velocity" => self.inner.apply_velocities(c.as_slice()),
            other => {
                return Err(PyValueError::new_err(format!(
                    "kind: unknown command kind \"{other}\" (joint_torque or joint_velocity)"
                )))
            }
        }
        .map_err(sim_error)?;
        Ok(a.clamped)
    }

    /// Advances one step `dt`.
    fn step(&mut self) -> PyResult<()> {
        self.inner.step().map(|_| ()).map_err(sim_error)
    }
}
