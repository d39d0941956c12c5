//! `singular._singular`: the Python extension module of the workspace (import it as `singular`).
//!
//! Thin bindings: every computation is the workspace's own (the model and kinematics crates,
//! the analysis, `ControlStack`, the runner), every report and error message the command line's
//! (`singular_cli`). Arrays are float64 numpy arrays; a wrong shape or dtype is a `ValueError`
//! naming the argument; bad files are `ModelError` / `ScenarioError` (both `ValueError`s) with
//! the command line's one-line message.

mod arrays;
mod robot;
mod scenario;
mod stack;

use pyo3::create_exception;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

create_exception!(
    singular,
    ModelError,
    PyValueError,
    "A robot file (URDF) or robot option that cannot be loaded: the command line's one-line message."
);
create_exception!(
    singular,
    ScenarioError,
    PyValueError,
    "A scenario, controller or goal that is invalid, or a run that failed: the command line's one-line message."
);

/// The command line's one-line message of `e`, as a `ModelError`.
pub(crate) fn model_error(e: impl Into<anyhow::Error>) -> PyErr {
    ModelError::new_err(singular_cli::one_line(&e.into()))
}

/// The command line's one-line message of `e`, as a `ScenarioError`.
pub(crate) fn scenario_error(e: impl Into<anyhow::Error>) -> PyErr {
    ScenarioError::new_err(singular_cli::one_line(&e.into()))
}

/// A JSON value as Python objects (through `json.loads`, so that floats, nulls and key order
/// are the command line's `--json` output exactly).
pub(crate) fn json_to_py<'py>(
    py: Python<'py>,
    v: &serde_json::Value,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v).map_err(|e| PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

#[pymodule]
fn _singular(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<robot::Robot>()?;
    m.add_function(wrap_pyfunction!(robot::analyze_json, m)?)?;
    m.add_class::<scenario::Scenario>()?;
    m.add_function(wrap_pyfunction!(scenario::run, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::compare, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::suite, m)?)?;
    m.add_class::<stack::ControlStack>()?;
    m.add_class::<stack::IdealEnv>()?;
    Ok(())
}
