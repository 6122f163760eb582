//! The trial: the gross move (12.8) and any number of corrective moves (12.9), no learning;
//! the step sizes of the corrections.

use nalgebra::SVector;
use nested_som::Winner;
use rand::Rng;

use super::{Learner, finite, observe_effector};
use crate::{Plant, TrialError};

/// A trial without learning: the gross move (12.8) and the corrective moves (12.9) made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Trial<const IN: usize, const OUT: usize> {
    /// The target signal.
    pub target: SVector<f64, IN>,
    /// The winner of the map.
    pub winner: Winner,
    /// The winning leaf.
    pub leaf: usize,
    /// Joint angles after the gross move.
    pub gross: SVector<f64, OUT>,
    /// Joint angles after the last corrective move.
    pub last: SVector<f64, OUT>,
}

/// Step sizes of the corrective moves of a trial.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum CorrectionGain {
    /// Every move the full step, `dphi = A (u~ - v~)` (12.9): the book's.
    #[default]
    Unit,
    /// Move `k` a `1/k` step: with noisy observations the posture then settles on the average
    /// of what the corrections saw instead of following each observation's noise (the gross move
    /// and the first correction are as the book's).
    Harmonic,
}

impl CorrectionGain {
    /// The step size of corrective move `k` (from 1).
    #[must_use]
    pub fn of(self, k: usize) -> f64 {
        match self {
            Self::Unit => 1.0,
            Self::Harmonic => 1.0 / k.max(1) as f64,
        }
    }
}

impl<const IN: usize, const OUT: usize> Learner<IN, OUT> {
    /// A trial without learning on `target`: the gross move and `corrections` corrective moves.
    ///
    /// # Errors
    /// If the plant cannot sense the target or its effector, or a signal is not finite.
    pub fn trial<P: Plant<IN, OUT>, R: Rng + ?Sized>(
        &self,
        plant: &P,
        target: &P::Target,
        corrections: usize,
        rng: &mut R,
    ) -> Result<Trial<IN, OUT>, TrialError<P::Error>> {
        let u = plant.target_signal(target, rng).map_err(TrialError::TargetUnseen)?;
        self.trial_from(plant, &u, corrections, rng)
    }

    /// As [`Learner::trial`], with the target's signal `u` already sensed (noise-free sensors
    /// give the same signal every time, so a test set can be sensed once).
    ///
    /// # Errors
    /// If the plant cannot sense its effector, or a signal is not finite.
    pub fn trial_from<P: Plant<IN, OUT>, R: Rng + ?Sized>(
        &self,
        plant: &P,
        u: &SVector<f64, IN>,
        corrections: usize,
        rng: &mut R,
    ) -> Result<Trial<IN, OUT>, TrialError<P::Error>> {
        self.trial_visiting(plant, u, corrections, CorrectionGain::Unit, rng, |_, _| {})
    }

    /// As [`Learner::trial_from`], with corrective moves of step sizes `gain`, showing `visit`
    /// every posture on the way: `visit(0, phi)` after the gross move, `visit(k, phi)` after
    /// corrective move `k` (closed-loop feedback: each correction observes the effector anew).
    /// Does not allocate.
    ///
    /// # Errors
    /// As [`Learner::trial_from`].
    #[inline]
    pub fn trial_visiting<P: Plant<IN, OUT>, R: Rng + ?Sized>(
        &self,
        plant: &P,
        u: &SVector<f64, IN>,
        corrections: usize,
        gain: CorrectionGain,
        rng: &mut R,
        mut visit: impl FnMut(usize, &SVector<f64, OUT>),
    ) -> Result<Trial<IN, OUT>, TrialError<P::Error>> {
        let u = finite(*u)?;
        let (leaf, gross, winner) = self.gross_move(&u);
        let mut phi = gross;
        visit(0, &phi);
        for k in 1..=corrections {
            let v = observe_effector(plant, &phi, rng)?;
            phi += self.maps.correction(leaf, &u, &v, gain.of(k));
            visit(k, &phi);
        }
        Ok(Trial { target: u, winner, leaf, gross, last: phi })
    }
}
