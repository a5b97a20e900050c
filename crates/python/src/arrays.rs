//! Checked views of numpy arrays, and arrays built from the crates' structure-of-arrays data.

use numpy::{PyArray1, PyArrayDescrMethods, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::error;

/// A float64 numpy array of `ndim` dimensions, or an error naming `what`, its dtype or shape,
/// and what would be valid (`shape` describes the expected shape in words).
pub fn f64_array<'py, D: numpy::ndarray::Dimension>(
    obj: &Bound<'py, PyAny>,
    what: &str,
    shape: &str,
) -> PyResult<Bound<'py, numpy::PyArray<f64, D>>> {
    let Ok(a) = obj.downcast::<numpy::PyUntypedArray>() else {
        return Err(error(format!(
            "{what} is a {}, not a numpy array; expected a float64 array of shape {shape} \
             (numpy.asarray(..., dtype=numpy.float64))",
            obj.get_type().name()?
        )));
    };
    let ndim = D::NDIM.unwrap_or(0);
    if a.ndim() != ndim {
        return Err(error(format!(
            "{what} has shape {} ({} dimension(s)); expected {ndim} dimensions: {shape}",
            shape_text(a.shape()),
            a.ndim()
        )));
    }
    let dtype = a.dtype();
    if !dtype.is_equiv_to(&numpy::dtype::<f64>(obj.py())) {
        return Err(error(format!(
            "{what} has dtype {}; expected float64 (convert with .astype(numpy.float64))",
            dtype.str()?
        )));
    }
    Ok(a.downcast::<numpy::PyArray<f64, D>>()?.clone())
}

/// A shape as Python writes it: `(4, 64)`, `(3,)`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        s => format!(
            "({})",
            s.iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The first value that is not finite, with its flat index.
pub fn first_non_finite(v: &[f64]) -> Option<(usize, f64)> {
    v.iter()
        .enumerate()
        .find(|(_, x)| !x.is_finite())
        .map(|(i, &x)| (i, x))
}

/// A `(n, 180, 3)` array (or `(n, 3)` with `per = 1`) of the structure-of-arrays coordinates.
pub fn xyz_array<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    x: &[T],
    y: &[T],
    z: &[T],
    per: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let mut v = Vec::with_capacity(3 * x.len());
    for i in 0..x.len() {
        v.extend_from_slice(&[x[i], y[i], z[i]]);
    }
    let a = PyArray1::from_vec(py, v);
    Ok(if per == 1 {
        a.reshape([x.len(), 3])?.into_any()
    } else {
        a.reshape([x.len() / per, per, 3])?.into_any()
    })
}
