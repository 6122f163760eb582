//! The trial: the gross move (12.8) and any number of corrective moves (12.9), no learning;
//! the step sizes of the corrections, and step control by backtracking.

use nalgebra::{DefaultAllocator, Dim, OVector};
use nested_som::Winner;
use rand::Rng;

use super::{Learner, finite, observe_effector};
use crate::{Dims, Plant, TrialError};

/// How many times [`CorrectionGain::Backtrack`] halves a corrective step that did not reduce
/// the sensed error before it keeps the posture: steps of 1, 1/2, 1/4, 1/8 and 1/16 are tried.
pub const BACKTRACK_HALVINGS: usize = 4;

/// A trial without learning: the gross move (12.8) and the corrective moves (12.9) made.
#[derive(Clone, Debug, PartialEq)]
pub struct Trial<I: Dim, O: Dim>
where
    DefaultAllocator: Dims<I, O>,
{
    /// The target signal.
    pub target: OVector<f64, I>,
    /// The winner of the map.
    pub winner: Winner,
    /// The winning leaf.
    pub leaf: usize,
    /// Joint angles after the gross move.
    pub gross: OVector<f64, O>,
    /// Joint angles after the last corrective move.
    pub last: OVector<f64, O>,
    /// The arm's moves made (see [`Trial::moves`]).
    moves: usize,
}

impl<const I: usize, const O: usize> Copy for Trial<nalgebra::Const<I>, nalgebra::Const<O>> {}

impl<I: Dim, O: Dim> Trial<I, O>
where
    DefaultAllocator: Dims<I, O>,
{
    /// How many moves of the arm the trial made, each one sensed: the gross move, every
    /// corrective move, and with [`CorrectionGain::Backtrack`] every rejected try and the
    /// move back to the kept posture when the last move made was a rejected try. With
    /// [`CorrectionGain::Unit`] and [`CorrectionGain::Harmonic`], `1 + corrections`.
    #[must_use]
    pub fn moves(&self) -> usize {
        self.moves
    }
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
    /// Step control: a correction is kept only if the sensed error `|u~ - v~|` after it is
    /// below the error before it; otherwise the step is halved and tried again, up to
    /// [`BACKTRACK_HALVINGS`] times, and if no try reduced the error the posture stays (and
    /// the remaining corrections, which would start from the same posture and observation,
    /// are not tried). Each try is a move of the arm, counted by [`Trial::moves`]. For a poor
    /// learned matrix, where a full step overshoots (on redundant arms ten book corrections
    /// end farther than one).
    Backtrack,
}

impl CorrectionGain {
    /// The step size of corrective move `k` (from 1); a [`CorrectionGain::Backtrack`] move's
    /// first try is a full step.
    #[must_use]
    pub fn of(self, k: usize) -> f64 {
        match self {
            Self::Unit | Self::Backtrack => 1.0,
            Self::Harmonic => 1.0 / k.max(1) as f64,
        }
    }
}

impl<I: Dim, O: Dim> Learner<I, O>
where
    DefaultAllocator: Dims<I, O>,
{
    /// A trial without learning on `target`: the gross move and `corrections` corrective moves.
    ///
    /// # Errors
    /// If the plant cannot sense the target or its effector, or a signal is not finite.
    pub fn trial<P: Plant<I, O>, R: Rng + ?Sized>(
        &self,
        plant: &P,
        target: &P::Target,
        corrections: usize,
        rng: &mut R,
    ) -> Result<Trial<I, O>, TrialError<P::Error>> {
        let u = plant.target_signal(target, rng).map_err(TrialError::TargetUnseen)?;
        self.trial_from(plant, &u, corrections, rng)
    }

    /// As [`Learner::trial`], with the target's signal `u` already sensed (noise-free sensors
    /// give the same signal every time, so a test set can be sensed once).
    ///
    /// # Errors
    /// If the plant cannot sense its effector, or a signal is not finite.
    pub fn trial_from<P: Plant<I, O>, R: Rng + ?Sized>(
        &self,
        plant: &P,
        u: &OVector<f64, I>,
        corrections: usize,
        rng: &mut R,
    ) -> Result<Trial<I, O>, TrialError<P::Error>> {
        self.trial_visiting(plant, u, corrections, CorrectionGain::Unit, rng, |_, _| {})
    }

    /// As [`Learner::trial_from`], with corrective moves of step sizes `gain`, showing `visit`
    /// every posture on the way: `visit(0, phi)` after the gross move, `visit(k, phi)` after
    /// corrective move `k` (closed-loop feedback: each correction observes the effector anew;
    /// with [`CorrectionGain::Backtrack`] the posture kept after correction `k`). Does not
    /// allocate for `Const` dimensions.
    ///
    /// # Errors
    /// As [`Learner::trial_from`].
    ///
    /// # Panics
    /// If `u` (or a signal of the plant) is not of the learner's signal dimension.
    #[inline]
    #[track_caller]
    pub fn trial_visiting<P: Plant<I, O>, R: Rng + ?Sized>(
        &self,
        plant: &P,
        u: &OVector<f64, I>,
        corrections: usize,
        gain: CorrectionGain,
        rng: &mut R,
        mut visit: impl FnMut(usize, &OVector<f64, O>),
    ) -> Result<Trial<I, O>, TrialError<P::Error>> {
        let inputs = self.maps.inputs();
        let u = super::signal(u.clone(), inputs)?;
        let (leaf, mut gross, winner) = self.gross_move(&u);
        plant.execute(&mut gross);
        let mut phi = gross.clone();
        visit(0, &phi);
        let mut moves = 1;
        if gain == CorrectionGain::Backtrack {
            self.backtrack(plant, &u, leaf, corrections, rng, &mut phi, &mut moves, &mut visit)?;
        } else {
            for k in 1..=corrections {
                let v = observe_effector(plant, inputs, &phi, rng)?;
                phi += self.maps.correction(leaf, &u, &v, gain.of(k));
                plant.execute(&mut phi);
                moves += 1;
                visit(k, &phi);
            }
        }
        Ok(Trial { target: u, winner, leaf, gross, last: phi, moves })
    }

    /// The corrections of [`CorrectionGain::Backtrack`] from posture `phi` (the gross move's),
    /// counting the moves in `moves`.
    #[allow(clippy::too_many_arguments)]
    fn backtrack<P: Plant<I, O>, R: Rng + ?Sized>(
        &self,
        plant: &P,
        u: &OVector<f64, I>,
        leaf: usize,
        corrections: usize,
        rng: &mut R,
        phi: &mut OVector<f64, O>,
        moves: &mut usize,
        visit: &mut impl FnMut(usize, &OVector<f64, O>),
    ) -> Result<(), TrialError<P::Error>> {
        if corrections == 0 {
            return Ok(());
        }
        let inputs = self.maps.inputs();
        let mut v = observe_effector(plant, inputs, phi, rng)?;
        let mut error = (u - &v).norm_squared();
        // Whether the arm stands at `phi` (not at a rejected try).
        let mut at_kept = true;
        let mut stalled = false;
        for k in 1..=corrections {
            if !stalled {
                let dphi = self.maps.correction(leaf, u, &v, 1.0);
                let mut step = 1.0;
                stalled = true;
                for _ in 0..=BACKTRACK_HALVINGS {
                    let mut candidate = finite(&*phi + &dphi * step)?;
                    plant.execute(&mut candidate);
                    *moves += 1;
                    let v_c = observe_effector(plant, inputs, &candidate, rng)?;
                    let e = (u - &v_c).norm_squared();
                    if e < error {
                        (*phi, v, error, stalled) = (candidate, v_c, e, false);
                        break;
                    }
                    step *= 0.5;
                }
                at_kept = !stalled;
            }
            visit(k, phi);
        }
        if !at_kept {
            *moves += 1;
        }
        Ok(())
    }
}
