//! numpy arguments and results: float64 only, shapes checked, errors naming the argument.

use nalgebra::{DVector, Matrix3};
use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{IntoPyArray, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [a] => format!("({a},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// `obj` as a float64 array: a float64 ndarray as it is, a list or tuple of numbers converted;
/// an ndarray of another dtype, or anything else, is a `ValueError` naming `name`.
fn float_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(a.clone());
    }
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        return Err(PyValueError::new_err(format!(
            "{name}: dtype {} is not float64",
            a.dtype()
        )));
    }
    let converted = obj
        .py()
        .import("numpy")?
        .call_method1("asarray", (obj, "float64"))
        .map_err(|_| {
            PyValueError::new_err(format!(
                "{name}: expected a float64 array, got {}",
                obj.get_type()
                    .name()
                    .map_or_else(|_| "an object".to_string(), |n| n.to_string())
            ))
        })?;
    Ok(converted.cast::<PyArrayDyn<f64>>()?.clone())
}

/// The entries of `obj` (row-major) and its shape, every entry finite.
fn finite_entries(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let a = float_array(obj, name)?;
    let ro = a.readonly();
    let view = ro.as_array();
    let shape = view.shape().to_vec();
    let data: Vec<f64> = view.iter().copied().collect();
    if let Some(i) = data.iter().position(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{name}: entry {i} is not finite ({})",
            data[i]
        )));
    }
    Ok((data, shape))
}

/// A state argument: shape `(n,)` (one state, `batch` None) or `(N, n)` (N states).
pub(crate) struct States {
    pub data: Vec<f64>,
    pub batch: Option<usize>,
    pub n: usize,
}

impl States {
    /// The number of states.
    pub fn count(&self) -> usize {
        self.batch.unwrap_or(1)
    }

    /// Copies state `k` into `out`.
    pub fn load(&self, k: usize, out: &mut DVector<f64>) {
        out.as_mut_slice()
            .copy_from_slice(&self.data[k * self.n..(k + 1) * self.n]);
    }
}

/// `obj` as states of `n` entries, shape `(n,)` or `(N, n)`.
pub(crate) fn states(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<States> {
    let (data, shape) = finite_entries(obj, name)?;
    let batch = match shape.as_slice() {
        [m] if *m == n => None,
        [k, m] if *m == n => Some(*k),
        _ => {
            return Err(PyValueError::new_err(format!(
                "{name}: expected shape ({n},) or (N, {n}), got {}",
                shape_text(&shape)
            )))
        }
    };
    Ok(States { data, batch, n })
}

/// A second state argument that must have the shape of `first` (named `first_name`).
pub(crate) fn states_like(
    obj: &Bound<'_, PyAny>,
    name: &str,
    first: &States,
    first_name: &str,
) -> PyResult<States> {
    let s = states(obj, name, first.n)?;
    if s.batch != first.batch {
        return Err(PyValueError::new_err(format!(
            "{name}: shape differs from {first_name}'s ({} states against {})",
            s.count(),
            first.count()
        )));
    }
    Ok(s)
}

/// `obj` as one vector of `n` entries, shape `(n,)`.
pub(crate) fn vector(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<DVector<f64>> {
    let (data, shape) = finite_entries(obj, name)?;
    if shape != [n] {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape ({n},), got {}",
            shape_text(&shape)
        )));
    }
    Ok(DVector::from_vec(data))
}

/// `obj` as a 3×3 matrix, shape `(3, 3)`.
pub(crate) fn matrix3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Matrix3<f64>> {
    let (data, shape) = finite_entries(obj, name)?;
    if shape != [3, 3] {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape (3, 3), got {}",
            shape_text(&shape)
        )));
    }
    Ok(Matrix3::from_row_slice(&data))
}

/// A float64 array of `shape` from row-major `data`.
pub(crate) fn out<'py>(
    py: Python<'py>,
    shape: &[usize],
    data: Vec<f64>,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    ArrayD::from_shape_vec(IxDyn(shape), data)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// `shape` of one result, with the batch dimension in front when there is one.
pub(crate) fn batched(batch: Option<usize>, shape: &[usize]) -> Vec<usize> {
    batch.into_iter().chain(shape.iter().copied()).collect()
}
