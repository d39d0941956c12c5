//! `singular.Robot` (the workspace's model and kinematics) and `analyze`.

use std::path::PathBuf;

use nalgebra::{DVector, Isometry3, Rotation3, Translation3, UnitQuaternion};
use numpy::PyArrayDyn;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};
use singular_cli::robot_args::RobotFlags;
use singular_kinematics::{
    coriolis_and_gravity, forward_kinematics, mass_matrix, solve_ik_multistart, tip_jacobian,
    update_kinematics, DynamicsData, KinematicsData,
};
use singular_model::RobotModel;

use crate::arrays::{batched, matrix3, out, states, states_like, vector, States};

/// `lock` as the command line's `--lock` text: a dict `{joint: value}` or that text.
fn lock_text(lock: Option<&Bound<'_, PyAny>>) -> PyResult<Option<String>> {
    let Some(lock) = lock else { return Ok(None) };
    if let Ok(s) = lock.cast::<PyString>() {
        return Ok(Some(s.to_string()));
    }
    let Ok(d) = lock.cast::<PyDict>() else {
        return Err(PyValueError::new_err(
            "lock: expected a dict {joint: value} or a \"joint=value,...\" string",
        ));
    };
    let mut parts = Vec::new();
    for (k, v) in d.iter() {
        let name: String = k
            .extract()
            .map_err(|_| PyValueError::new_err("lock: joint names must be strings"))?;
        let value: f64 = v.extract().map_err(|_| {
            PyValueError::new_err(format!("lock: value of \"{name}\" is not a number"))
        })?;
        parts.push(format!("{name}={value:?}"));
    }
    Ok(Some(parts.join(",")))
}

/// `package_path` as the command line's `--package-path` text: a string (`:`-separated) or
/// a list of directories.
pub(crate) fn package_path_text(p: Option<&Bound<'_, PyAny>>) -> PyResult<Option<String>> {
    let Some(p) = p else { return Ok(None) };
    if let Ok(s) = p.extract::<PathBuf>() {
        return Ok(Some(s.to_string_lossy().into_owned()));
    }
    if p.cast::<PyList>().is_ok() || p.cast::<PyTuple>().is_ok() {
        let dirs: Vec<PathBuf> = p
            .extract()
            .map_err(|_| PyValueError::new_err("package_path: expected a list of directories"))?;
        let dirs: Vec<String> = dirs
            .iter()
            .map(|d| d.to_string_lossy().into_owned())
            .collect();
        return Ok(Some(dirs.join(":")));
    }
    Err(PyValueError::new_err(
        "package_path: expected a directory, a \":\"-separated string or a list of directories",
    ))
}

/// A serial arm: the workspace's model of a URDF chain, with its kinematics and dynamics.
///
/// Arrays are float64. A state argument `q` (and `qd`) has shape `(n,)`, or `(N, n)` for N
/// states at once; the results then have a leading dimension N.
#[pyclass(module = "singular")]
pub struct Robot {
    pub(crate) model: RobotModel,
    kin: KinematicsData,
    dy: DynamicsData,
    q: DVector<f64>,
    qd: DVector<f64>,
}

impl Robot {
    pub(crate) fn new(model: RobotModel) -> Self {
        let n = model.dof();
        Robot {
            kin: KinematicsData::new(&model),
            dy: DynamicsData::new(&model),
            model,
            q: DVector::zeros(n),
            qd: DVector::zeros(n),
        }
    }

    /// Evaluates `f` at every state of `q` (and `qd`), each giving `shape` numbers.
    fn each<'py>(
        &mut self,
        py: Python<'py>,
        q: &States,
        qd: Option<&States>,
        shape: &[usize],
        mut f: impl FnMut(
            &RobotModel,
            &mut KinematicsData,
            &mut DynamicsData,
            &DVector<f64>,
            &DVector<f64>,
            &mut Vec<f64>,
        ),
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let size: usize = shape.iter().product();
        let mut data = Vec::with_capacity(size * q.count());
        self.qd.fill(0.0);
        for k in 0..q.count() {
            q.load(k, &mut self.q);
            if let Some(qd) = qd {
                qd.load(k, &mut self.qd);
            }
            f(
                &self.model,
                &mut self.kin,
                &mut self.dy,
                &self.q,
                &self.qd,
                &mut data,
            );
        }
        out(py, &batched(q.batch, shape), data)
    }
}

fn push_matrix(data: &mut Vec<f64>, rows: usize, cols: usize, at: impl Fn(usize, usize) -> f64) {
    for i in 0..rows {
        for j in 0..cols {
            data.push(at(i, j));
        }
    }
}

#[pymethods]
impl Robot {
    /// Loads the chain of a URDF file (or a `package://` URI) as the command line does.
    ///
    /// `tip`: the tip link (default: the end of the single chain). `lock`: values of joints
    /// off the chain, a dict `{joint: value}` or `"joint=value,..."` (others are locked at 0).
    /// `package_path`: directories searched for `package://` URIs (a list, or `:`-separated).
    /// Raises `ModelError` with the command line's one-line message.
    #[staticmethod]
    #[pyo3(signature = (path, tip=None, lock=None, package_path=None))]
    fn from_urdf(
        path: PathBuf,
        tip: Option<String>,
        lock: Option<&Bound<'_, PyAny>>,
        package_path: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let flags = RobotFlags {
            lock: lock_text(lock)?,
            package_path: package_path_text(package_path)?,
        };
        let model = flags.load(&path, tip).map_err(crate::model_error)?;
        Ok(Robot::new(model))
    }

    /// The robot's name (the URDF's).
    #[getter]
    fn name(&self) -> String {
        self.model.name().to_string()
    }

    /// The tip link.
    #[getter]
    fn tip(&self) -> String {
        self.model.link(self.model.tip()).name.clone()
    }

    /// Number of joints n of the chain.
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// The chain's joint names, root to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().map(str::to_string).collect()
    }

    /// `(lower (n,), upper (n,))` joint position limits (rad or m).
    #[getter]
    fn limits<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<f64>>)> {
        let n = self.model.dof();
        Ok((
            out(py, &[n], self.model.lower_limits().collect())?,
            out(py, &[n], self.model.upper_limits().collect())?,
        ))
    }

    /// `q (n,) -> (p (3,), R (3, 3))`: the tip pose in the world; `(N, n) -> ((N, 3), (N, 3, 3))`.
    fn fk<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<f64>>)> {
        let q = states(q, "q", self.model.dof())?;
        let mut rot = Vec::with_capacity(9 * q.count());
        let p = self.each(py, &q, None, &[3], |m, kin, _, q, _, data| {
            forward_kinematics(m, kin, q);
            let t = kin.world_from_tip;
            data.extend_from_slice(t.translation.vector.as_slice());
            let r = t.rotation.to_rotation_matrix();
            push_matrix(&mut rot, 3, 3, |i, j| r[(i, j)]);
        })?;
        Ok((p, out(py, &batched(q.batch, &[3, 3]), rot)?))
    }

    /// `q (n,) -> J (6, n)`: the geometric Jacobian of the tip origin in the world frame,
    /// linear rows first; `(N, n) -> (N, 6, n)`.
    fn jacobian<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.dof();
        let q = states(q, "q", n)?;
        self.each(py, &q, None, &[6, n], |m, kin, _, q, _, data| {
            forward_kinematics(m, kin, q);
            tip_jacobian(m, kin);
            push_matrix(data, 6, n, |i, j| kin.jacobian[(i, j)]);
        })
    }

    /// `(q, qd) (n,) -> J̇q̇ (6,)`: the bias acceleration of the tip (world, linear first);
    /// `(N, n) -> (N, 6)`.
    fn jacobian_dot_qdot<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let q = states(q, "q", self.model.dof())?;
        let qd = states_like(qd, "qd", &q, "q")?;
        self.each(py, &q, Some(&qd), &[6], |m, kin, _, q, qd, data| {
            update_kinematics(m, kin, q, qd);
            data.extend_from_slice(kin.bias_acceleration.as_slice());
        })
    }

    /// `q (n,) -> M (n, n)`: the joint-space mass matrix; `(N, n) -> (N, n, n)`.
    fn mass_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.dof();
        let q = states(q, "q", n)?;
        self.each(py, &q, None, &[n, n], |m, kin, dy, q, qd, data| {
            update_kinematics(m, kin, q, qd);
            mass_matrix(m, kin, dy);
            push_matrix(data, n, n, |i, j| dy.mass_matrix[(i, j)]);
        })
    }

    /// `q (n,) -> g (n,)`: the gravity torque; `(N, n) -> (N, n)`.
    fn gravity<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.dof();
        let q = states(q, "q", n)?;
        self.each(py, &q, None, &[n], |m, kin, dy, q, qd, data| {
            update_kinematics(m, kin, q, qd);
            coriolis_and_gravity(m, kin, dy, qd);
            data.extend_from_slice(dy.gravity.as_slice());
        })
    }

    /// `(q, qd) (n,) -> b (n,)`: the Coriolis and centrifugal torque (gravity excluded, so that
    /// `M q̈ + b + g = τ`); `(N, n) -> (N, n)`.
    fn bias<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let n = self.model.dof();
        let q = states(q, "q", n)?;
        let qd = states_like(qd, "qd", &q, "q")?;
        self.each(py, &q, Some(&qd), &[n], |m, kin, dy, q, qd, data| {
            update_kinematics(m, kin, q, qd);
            coriolis_and_gravity(m, kin, dy, qd);
            data.extend_from_slice(dy.coriolis.as_slice());
        })
    }

    /// `(p (3,), R (3, 3), q0 (n,)) -> (q (n,), residual)`: joint positions near `q0` (within
    /// the limits) whose tip pose is `(p, R)`; `residual` is the norm of the remaining pose
    /// error (m, rad), about 0 when the pose is reached.
    fn inverse_kinematics<'py>(
        &self,
        py: Python<'py>,
        p: &Bound<'py, PyAny>,
        #[allow(non_snake_case)] R: &Bound<'py, PyAny>,
        q0: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArrayDyn<f64>>, f64)> {
        let n = self.model.dof();
        let pos = vector(p, "p", 3)?;
        let rot = matrix3(R, "R")?;
        let q0 = vector(q0, "q0", n)?;
        let target = Isometry3::from_parts(
            Translation3::new(pos[0], pos[1], pos[2]),
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&rot)),
        );
        let (q, residual) = py.detach(|| solve_ik_multistart(&self.model, &target, &q0, [true; 6]));
        Ok((out(py, &[n], q.as_slice().to_vec())?, residual))
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={:?}, dof={}, tip={:?})",
            self.model.name(),
            self.model.dof(),
            self.model.link(self.model.tip()).name
        )
    }
}

/// `analyze --json` of state `(q, qd)` as a dict, with the full SVD `(U, V)` of the raw
/// Jacobian's task rows (the Python `singular.analyze` wraps it).
#[pyfunction]
#[pyo3(signature = (robot, q, qd=None, task="full"))]
pub fn analyze_json<'py>(
    py: Python<'py>,
    robot: &Robot,
    q: &Bound<'py, PyAny>,
    qd: Option<&Bound<'py, PyAny>>,
    task: &str,
) -> PyResult<(
    Bound<'py, PyAny>,
    Bound<'py, PyArrayDyn<f64>>,
    Bound<'py, PyArrayDyn<f64>>,
)> {
    let model = &robot.model;
    let n = model.dof();
    let q = vector(q, "q", n)?;
    let qd = match qd {
        Some(qd) => vector(qd, "qd", n)?,
        None => DVector::zeros(n),
    };
    let report = singular_cli::analyze::report(model, &q, &qd, task)
        .map_err(|e| PyValueError::new_err(singular_cli::one_line(&e)))?;
    let space = match task {
        "planar" => singular_analysis::TaskSpace::planar(),
        _ => singular_analysis::TaskSpace::full(),
    };
    let mut kin = KinematicsData::new(model);
    update_kinematics(model, &mut kin, &q, &qd);
    let params = singular_analysis::AnalysisParams::for_model(model);
    let mut sdata = singular_analysis::SingularityData::new(model, space);
    singular_analysis::analyze(model, &kin, &params, &mut sdata);
    let raw = &sdata.report.raw;
    let mat = |m: &nalgebra::DMatrix<f64>| {
        let mut data = Vec::with_capacity(m.len());
        push_matrix(&mut data, m.nrows(), m.ncols(), |i, j| m[(i, j)]);
        out(py, &[m.nrows(), m.ncols()], data)
    };
    Ok((crate::json_to_py(py, &report)?, mat(&raw.u)?, mat(&raw.v)?))
}
