//! A learner whose dimensions are chosen at run time: `local_linear_map::Learner<I, O>` behind
//! one trait, with the plant living in Python (the caller's `effector(joints) -> signal`;
//! targets are signals). The book's sizes ([`FIXED`]) are compiled with fixed dimensions
//! (`Const`, on the stack); every other size within [`MAX_INPUTS`] and [`MAX_JOINTS`] runs with
//! run-time dimensions (`Dyn`). The dimensions are picked once, in [`build_any`].

use local_linear_map::nalgebra::{Const, DefaultAllocator, Dim, Dyn, OVector, U1};
use local_linear_map::{ControllerConfig, ControllerParams, Dims, Learner, LearnerState, Plant, TrialError};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rand::rngs::ChaCha8Rng;
use rand::{Rng, RngExt};

/// The largest signal dimension a controller may have.
pub(crate) const MAX_INPUTS: usize = 64;

/// The most joints a controller may have.
pub(crate) const MAX_JOINTS: usize = 200;

/// The (signal dimension, joints) pairs compiled with fixed dimensions: the book's arm, eight
/// camera coordinates to five joints, and its four-coordinate, three-joint variant (chapter 11).
/// Every other pair runs with run-time dimensions.
const FIXED: [(usize, usize); 2] = [(8, 5), (4, 3)];

/// The caller's effector: joint angles in, the effector's signal out.
pub(crate) type Effector<'a> = &'a dyn Fn(&[f64]) -> PyResult<Vec<f64>>;

/// A plant whose targets are signals already and whose effector is sensed by Python code.
struct PythonPlant<'a, I> {
    effector: Effector<'a>,
    /// The signal dimension every effector signal must have.
    inputs: I,
}

impl<I: Dim, O: Dim> Plant<I, O> for PythonPlant<'_, I>
where
    DefaultAllocator: Dims<I, O>,
{
    type Target = OVector<f64, I>;
    type Error = PyErr;

    fn target_signal<R: Rng + ?Sized>(&self, t: &Self::Target, _: &mut R) -> PyResult<OVector<f64, I>> {
        Ok(t.clone())
    }

    fn effector_signal<R: Rng + ?Sized>(
        &self,
        joints: &OVector<f64, O>,
        _: &mut R,
    ) -> PyResult<OVector<f64, I>> {
        let v = (self.effector)(joints.as_slice())?;
        let n = self.inputs.value();
        if v.len() != n {
            return Err(PyValueError::new_err(format!(
                "effector returned {} values, the signal has {n}",
                v.len()
            )));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "effector returned {v:?} for joints {:?}: not finite",
                joints.as_slice()
            )));
        }
        Ok(OVector::from_column_slice_generic(self.inputs, U1, &v))
    }
}

/// A trial error as a Python exception: the plant's own exception passes through.
fn trial_error(e: TrialError<PyErr>) -> PyErr {
    match e {
        TrialError::TargetUnseen(e) | TrialError::EffectorUnseen(e) => e,
        TrialError::NotFinite => PyValueError::new_err("a signal or output is not finite"),
    }
}

/// What a controller does, whatever its dimensions; vectors as slices checked to fit.
pub(crate) trait AnyLearner: Send + Sync {
    fn inputs(&self) -> usize;
    fn joints(&self) -> usize;
    /// Whether the dimensions are fixed at compile time (`Const`) rather than `Dyn`.
    fn fixed_size(&self) -> bool;
    fn step(&self) -> usize;
    fn moves(&self) -> u64;
    fn leaves(&self) -> usize;
    fn train_step(&mut self, target: &[f64], effector: Effector<'_>, rng: &mut ChaCha8Rng)
    -> PyResult<usize>;
    fn gross(&self, target: &[f64]) -> (usize, Vec<f64>);
    fn correction(&self, leaf: usize, target: &[f64], observed: &[f64], gain: f64) -> PyResult<Vec<f64>>;
    fn trial(
        &self,
        target: &[f64],
        effector: Effector<'_>,
        corrections: usize,
        rng: &mut ChaCha8Rng,
    ) -> PyResult<(usize, Vec<f64>, Vec<f64>)>;
    fn state(&self) -> LearnerState;
}

impl<I: Dim, O: Dim> AnyLearner for Learner<I, O>
where
    DefaultAllocator: Dims<I, O>,
{
    fn inputs(&self) -> usize {
        self.maps().inputs().value()
    }
    fn joints(&self) -> usize {
        self.maps().joints().value()
    }
    fn fixed_size(&self) -> bool {
        I::try_to_usize().is_some() && O::try_to_usize().is_some()
    }
    fn step(&self) -> usize {
        Learner::step(self)
    }
    fn moves(&self) -> u64 {
        Learner::moves(self)
    }
    fn leaves(&self) -> usize {
        self.som().leaf_count()
    }
    fn train_step(
        &mut self,
        target: &[f64],
        effector: Effector<'_>,
        rng: &mut ChaCha8Rng,
    ) -> PyResult<usize> {
        let inputs = self.maps().inputs();
        let plant = PythonPlant { effector, inputs };
        Learner::train_step(self, &plant, &signal(inputs, target), rng).map_err(trial_error)
    }
    fn gross(&self, target: &[f64]) -> (usize, Vec<f64>) {
        let (leaf, phi) = Learner::gross(self, &signal(self.maps().inputs(), target));
        (leaf, phi.as_slice().to_vec())
    }
    fn correction(&self, leaf: usize, target: &[f64], observed: &[f64], gain: f64) -> PyResult<Vec<f64>> {
        if leaf >= self.leaves() {
            return Err(PyValueError::new_err(format!("leaf {leaf}: the map has {} leaves", self.leaves())));
        }
        let inputs = self.maps().inputs();
        let (u, v) = (signal(inputs, target), signal(inputs, observed));
        Ok(self.maps().correction(leaf, &u, &v, gain).as_slice().to_vec())
    }
    fn trial(
        &self,
        target: &[f64],
        effector: Effector<'_>,
        corrections: usize,
        rng: &mut ChaCha8Rng,
    ) -> PyResult<(usize, Vec<f64>, Vec<f64>)> {
        let inputs = self.maps().inputs();
        let plant = PythonPlant { effector, inputs };
        let t =
            Learner::trial(self, &plant, &signal(inputs, target), corrections, rng).map_err(trial_error)?;
        Ok((t.leaf, t.gross.as_slice().to_vec(), t.last.as_slice().to_vec()))
    }
    fn state(&self) -> LearnerState {
        Learner::state(self)
    }
}

/// A signal vector of dimension `inputs` from a slice of that length (checked by the callers).
fn signal<I: Dim>(inputs: I, values: &[f64]) -> OVector<f64, I>
where
    DefaultAllocator: local_linear_map::nalgebra::allocator::Allocator<I>,
{
    OVector::from_column_slice_generic(inputs, U1, values)
}

/// A checked config of the given dimensions, and from it a new learner or one from a state.
fn build<I: Dim, O: Dim>(
    inputs: I,
    joints: O,
    params: ControllerParams,
    samples: &[f64],
    state: Option<LearnerState>,
    rng: &mut ChaCha8Rng,
) -> PyResult<Box<dyn AnyLearner>>
where
    DefaultAllocator: Dims<I, O>,
{
    let (n, m) = (inputs.value(), joints.value());
    let per_leaf = (m * (n + 1) * 8) as f64;
    crate::check_size(&params.network.hierarchy(n), per_leaf, "params.network")?;
    let config: ControllerConfig<I, O> =
        params.check_dims(inputs, joints).map_err(|e| PyValueError::new_err(format!("params: {e}")))?;
    let learner = match state {
        Some(state) => {
            Learner::from_state(&config, state).map_err(|e| PyValueError::new_err(e.to_string()))?
        }
        None => {
            let rows = samples.len() / n;
            let plant = PythonPlant { effector: &|_| Ok(Vec::new()), inputs };
            let draw = |rng: &mut ChaCha8Rng| signal(inputs, &samples[rng.random_range(0..rows) * n..][..n]);
            Learner::new(&config, &plant, draw, rng).map_err(|e| PyValueError::new_err(e.to_string()))?
        }
    };
    Ok(Box::new(learner))
}

/// Refuses a signal dimension or a number of joints outside `1..=MAX_INPUTS` or
/// `1..=MAX_JOINTS`, naming the value.
pub(crate) fn check_dimensions(inputs: usize, joints: usize) -> PyResult<()> {
    for (what, value, max) in [("inputs", inputs, MAX_INPUTS), ("joints", joints, MAX_JOINTS)] {
        if !(1..=max).contains(&value) {
            return Err(PyValueError::new_err(format!(
                "{what}: {value} is outside 1..={max}, the {what} a controller may have"
            )));
        }
    }
    Ok(())
}

/// A learner of `inputs` signal dimensions and `joints` joints (checked by
/// [`check_dimensions`]): fixed dimensions for the pairs of [`FIXED`], run-time ones otherwise.
pub(crate) fn build_any(
    inputs: usize,
    joints: usize,
    params: ControllerParams,
    samples: &[f64],
    state: Option<LearnerState>,
    rng: &mut ChaCha8Rng,
) -> PyResult<Box<dyn AnyLearner>> {
    check_dimensions(inputs, joints)?;
    match (inputs, joints) {
        (8, 5) => build(Const::<8>, Const::<5>, params, samples, state, rng),
        (4, 3) => build(Const::<4>, Const::<3>, params, samples, state, rng),
        _ => build(Dyn(inputs), Dyn(joints), params, samples, state, rng),
    }
}

/// The (inputs, joints) pairs a `Controller` runs with fixed (compiled) dimensions, the fastest;
/// every other pair within the bounds runs with run-time dimensions.
#[pyfunction]
pub fn controller_dimensions() -> Vec<(usize, usize)> {
    FIXED.to_vec()
}
