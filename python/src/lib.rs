//! `visuomotor._core`: the Rust side of the Python package. Arrays cross as raw bytes of
//! native-endian `f64` (the Python layer, `visuomotor/__init__.py`, turns them into NumPy
//! arrays and back); specs and configs cross as JSON or RON text, read by the crates' own serde
//! types, so every error names its field. No panic crosses into Python: every entry point runs
//! under [`guarded`], and a panic becomes a `RuntimeError`.

use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

mod controller;
mod learner;
mod run;
mod som;

/// Runs `f`, turning a panic into a `RuntimeError`.
pub(crate) fn guarded<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        let message = payload
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| payload.downcast_ref::<&str>().map(|s| (*s).to_owned()))
            .unwrap_or_else(|| "unknown panic".to_owned());
        Err(PyRuntimeError::new_err(format!("internal error (a bug, please report it): {message}")))
    })
}

/// The `f64` values of native-endian bytes, checked to hold `rows x cols` of them, all finite.
pub(crate) fn floats(bytes: &[u8], rows: usize, cols: usize, what: &str) -> PyResult<Vec<f64>> {
    let expected = rows.checked_mul(cols).and_then(|n| n.checked_mul(8));
    if expected != Some(bytes.len()) {
        return Err(PyValueError::new_err(format!(
            "{what}: {} bytes for a ({rows}, {cols}) float64 array",
            bytes.len()
        )));
    }
    let values: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|c| f64::from_ne_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]))
        .collect();
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{what}: element ({}, {}) is {}, not finite",
            i / cols.max(1),
            i % cols.max(1),
            values[i]
        )));
    }
    Ok(values)
}

/// Native-endian bytes of `values`.
pub(crate) fn bytes_of(values: &[f64]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_ne_bytes()).collect()
}

/// The most memory a map or controller made from Python may be estimated to take: beyond, the
/// allocation could fail, and a failed allocation ends the process (Python with it).
pub(crate) const MAX_BYTES: f64 = 8.0 * 1024.0 * 1024.0 * 1024.0;

/// Refuses a hierarchy whose weights, lattices and scratch (and `per_leaf` bytes of outputs a
/// leaf) are estimated above [`MAX_BYTES`].
pub(crate) fn check_size(spec: &nested_som::HierarchySpec, per_leaf: f64, what: &str) -> PyResult<()> {
    let mut nodes = 1.0;
    let mut bytes = 0.0;
    for level in &spec.levels {
        let size: f64 = level.shape.iter().map(|&n| n as f64).product();
        nodes *= size;
        bytes += size * level.shape.len() as f64 * 12.0 + nodes * (level.input.len() as f64 * 8.0 + 24.0);
    }
    bytes += nodes * per_leaf;
    if bytes > MAX_BYTES {
        return Err(PyValueError::new_err(format!(
            "{what}: {nodes:.0} leaves would take about {:.1} GiB, above the {:.0} GiB allowed",
            bytes / 1024f64.powi(3),
            MAX_BYTES / 1024f64.powi(3)
        )));
    }
    Ok(())
}

/// Reads `text` as JSON or RON (`format`) into `T`; errors name line and column.
pub(crate) fn parse<T: serde::de::DeserializeOwned>(text: &str, format: &str, what: &str) -> PyResult<T> {
    match format {
        "json" => serde_json::from_str(text)
            .map_err(|e| PyValueError::new_err(format!("{what}:{}:{}: {e}", e.line(), e.column()))),
        "ron" => ron::from_str(text).map_err(|e| {
            PyValueError::new_err(format!("{what}:{}:{}: {}", e.span.start.line, e.span.start.col, e.code))
        }),
        other => Err(PyValueError::new_err(format!("format {other:?}: expected \"json\" or \"ron\""))),
    }
}

/// The module.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<som::NestedSom>()?;
    m.add_class::<controller::Controller>()?;
    m.add_function(wrap_pyfunction!(run::run_experiment, m)?)?;
    m.add_function(wrap_pyfunction!(learner::controller_dimensions, m)?)?;
    Ok(())
}
