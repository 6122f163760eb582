//! A learner whose dimensions are chosen at run time: `local_linear_map::Learner<IN, OUT>` for
//! each pair of the list in [`dimensions!`], behind one trait, with the plant living in Python
//! (the caller's `effector(joints) -> signal`; targets are signals).

use local_linear_map::nalgebra::{Const, SVector};
use local_linear_map::{ControllerConfig, ControllerParams, Learner, LearnerState, Plant, TrialError};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rand::rngs::ChaCha8Rng;
use rand::{Rng, RngExt};

/// The (signal dimension, joints) pairs a controller may have, each one compiled.
macro_rules! dimensions {
    ($apply:ident) => {
        $apply!(
            (1, 1),
            (2, 1),
            (1, 2),
            (2, 2),
            (2, 3),
            (3, 2),
            (3, 3),
            (3, 4),
            (4, 2),
            (4, 3),
            (4, 4),
            (4, 5),
            (5, 5),
            (6, 3),
            (6, 4),
            (6, 6),
            (8, 5),
            (8, 6)
        )
    };
}

/// The caller's effector: joint angles in, the effector's signal out.
pub(crate) type Effector<'a> = &'a dyn Fn(&[f64]) -> PyResult<Vec<f64>>;

/// A plant whose targets are signals already and whose effector is sensed by Python code.
struct PythonPlant<'a> {
    effector: Effector<'a>,
}

impl<const IN: usize, const OUT: usize> Plant<Const<IN>, Const<OUT>> for PythonPlant<'_> {
    type Target = SVector<f64, IN>;
    type Error = PyErr;

    fn target_signal<R: Rng + ?Sized>(&self, t: &Self::Target, _: &mut R) -> PyResult<SVector<f64, IN>> {
        Ok(*t)
    }

    fn effector_signal<R: Rng + ?Sized>(
        &self,
        joints: &SVector<f64, OUT>,
        _: &mut R,
    ) -> PyResult<SVector<f64, IN>> {
        let v = (self.effector)(joints.as_slice())?;
        if v.len() != IN {
            return Err(PyValueError::new_err(format!(
                "effector returned {} values, the signal has {IN}",
                v.len()
            )));
        }
        if v.iter().any(|x| !x.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "effector returned {v:?} for joints {:?}: not finite",
                joints.as_slice()
            )));
        }
        Ok(SVector::from_column_slice(&v))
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
pub(crate) trait Dyn: Send + Sync {
    fn inputs(&self) -> usize;
    fn joints(&self) -> usize;
    fn step(&self) -> usize;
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

impl<const IN: usize, const OUT: usize> Dyn for Learner<Const<IN>, Const<OUT>> {
    fn inputs(&self) -> usize {
        IN
    }
    fn joints(&self) -> usize {
        OUT
    }
    fn step(&self) -> usize {
        Learner::step(self)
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
        let plant = PythonPlant { effector };
        Learner::train_step(self, &plant, &SVector::<f64, IN>::from_column_slice(target), rng)
            .map_err(trial_error)
    }
    fn gross(&self, target: &[f64]) -> (usize, Vec<f64>) {
        let (leaf, phi) = Learner::gross(self, &SVector::<f64, IN>::from_column_slice(target));
        (leaf, phi.as_slice().to_vec())
    }
    fn correction(&self, leaf: usize, target: &[f64], observed: &[f64], gain: f64) -> PyResult<Vec<f64>> {
        if leaf >= self.leaves() {
            return Err(PyValueError::new_err(format!("leaf {leaf}: the map has {} leaves", self.leaves())));
        }
        let (u, v) =
            (SVector::<f64, IN>::from_column_slice(target), SVector::<f64, IN>::from_column_slice(observed));
        Ok(self.maps().correction(leaf, &u, &v, gain).as_slice().to_vec())
    }
    fn trial(
        &self,
        target: &[f64],
        effector: Effector<'_>,
        corrections: usize,
        rng: &mut ChaCha8Rng,
    ) -> PyResult<(usize, Vec<f64>, Vec<f64>)> {
        let plant = PythonPlant { effector };
        let t =
            Learner::trial(self, &plant, &SVector::<f64, IN>::from_column_slice(target), corrections, rng)
                .map_err(trial_error)?;
        Ok((t.leaf, t.gross.as_slice().to_vec(), t.last.as_slice().to_vec()))
    }
    fn state(&self) -> LearnerState {
        Learner::state(self)
    }
}

/// A checked config of the given dimensions, and from it a new learner or one from a state.
fn build<const IN: usize, const OUT: usize>(
    params: ControllerParams,
    samples: &[f64],
    state: Option<LearnerState>,
    rng: &mut ChaCha8Rng,
) -> PyResult<Box<dyn Dyn>> {
    let per_leaf = (OUT * (IN + 1) * 8) as f64;
    crate::check_size(&params.network.hierarchy(IN), per_leaf, "params.network")?;
    let config: ControllerConfig<Const<IN>, Const<OUT>> =
        params.check().map_err(|e| PyValueError::new_err(format!("params: {e}")))?;
    let learner = match state {
        Some(state) => {
            Learner::from_state(&config, state).map_err(|e| PyValueError::new_err(e.to_string()))?
        }
        None => {
            let rows = samples.len() / IN;
            let plant = PythonPlant { effector: &|_| Ok(Vec::new()) };
            let draw = |rng: &mut ChaCha8Rng| {
                SVector::<f64, IN>::from_column_slice(&samples[rng.random_range(0..rows) * IN..][..IN])
            };
            Learner::new(&config, &plant, draw, rng).map_err(|e| PyValueError::new_err(e.to_string()))?
        }
    };
    Ok(Box::new(learner))
}

/// One of the compiled dimensions, or `None`.
pub(crate) fn build_any(
    inputs: usize,
    joints: usize,
    params: ControllerParams,
    samples: &[f64],
    state: Option<LearnerState>,
    rng: &mut ChaCha8Rng,
) -> Option<PyResult<Box<dyn Dyn>>> {
    macro_rules! arms {
        ($(($i:literal, $o:literal)),*) => {
            match (inputs, joints) {
                $(($i, $o) => Some(build::<$i, $o>(params, samples, state, rng)),)*
                _ => None,
            }
        };
    }
    dimensions!(arms)
}

/// The (inputs, joints) pairs a `Controller` may have.
#[pyfunction]
pub fn controller_dimensions() -> Vec<(usize, usize)> {
    macro_rules! list {
        ($(($i:literal, $o:literal)),*) => { vec![$(($i, $o)),*] };
    }
    dimensions!(list)
}
