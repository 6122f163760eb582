//! The learner and **the learning step**: a nested Kohonen map whose leaves carry local linear
//! maps, trained from the plant's own gross and corrective moves (section 12.5), and the trial
//! (gross move and corrections, no learning).

use nalgebra::{SMatrix, SVector};
use nested_som::{Neighbourhood, NestedSom, Schedule, SharedSlice, Winner};
use rand::{Rng, RngExt};
use rand_distr::StandardNormal;

mod trial;

pub use trial::{CorrectionGain, Trial};

use crate::{
    ConfigError, ControllerConfig, InitError, LearnerState, LearningRule, LevelInit, LocalLinearMaps,
    NeighbourTargets, Plant, ScheduleRestart, TrialError,
};

/// How many targets in a row a level initialised from samples draws before it gives up.
pub const INIT_DRAWS: usize = 1000;

/// `v` if every component is finite.
fn finite<const N: usize, E>(v: SVector<f64, N>) -> Result<SVector<f64, N>, TrialError<E>> {
    if v.iter().all(|x| x.is_finite()) { Ok(v) } else { Err(TrialError::NotFinite) }
}

/// The signal of the end effector in posture `joints`, checked finite.
fn observe_effector<const IN: usize, const OUT: usize, P: Plant<IN, OUT>, R: Rng + ?Sized>(
    plant: &P,
    joints: &SVector<f64, OUT>,
    rng: &mut R,
) -> Result<SVector<f64, IN>, TrialError<P::Error>> {
    finite(plant.effector_signal(joints, rng).map_err(TrialError::EffectorUnseen)?)
}

/// A target's signal, the winner, the gross move and the effector's signal after it.
struct GrossObserved<const IN: usize, const OUT: usize> {
    u: SVector<f64, IN>,
    leaf: usize,
    winner: Winner,
    phi_i: SVector<f64, OUT>,
    v_i: SVector<f64, IN>,
}

/// A nested Kohonen map with local linear maps on its leaves: `IN` the signal dimension, `OUT`
/// the number of joints. It learns from any [`Plant`] of those dimensions and knows nothing
/// of what the plant is.
#[derive(Clone, Debug)]
pub struct Learner<const IN: usize, const OUT: usize> {
    som: NestedSom,
    maps: LocalLinearMaps<IN, OUT>,
    /// Scratch of the adaptation step, allocated once.
    nb: Neighbourhood,
    rule: LearningRule,
    /// Which level's weights a shared component of a reference point takes.
    shared: SharedSlice,
    output_rate: Schedule,
    /// Training steps taken.
    step: usize,
    /// `t_max` of the schedules (at least 1).
    steps_total: usize,
    /// A restart of the schedules in effect.
    restart: Option<ScheduleRestart>,
    /// `u~ - v~_f` of the last training step: the signal error left after its corrective move
    /// (NaN before the first step).
    residual: SVector<f64, IN>,
}

impl<const IN: usize, const OUT: usize> Learner<IN, OUT> {
    /// A learner in its initial state, drawn from `rng`: each level's weights as its
    /// [`LevelInit`] says (`Samples`: the signal of a target from `sample_target`, drawn
    /// again while the plant cannot sense it), outputs at the initial posture plus Gaussian
    /// noise, matrices with Gaussian entries.
    ///
    /// # Errors
    /// If a level is initialised from samples and [`INIT_DRAWS`] targets in a row cannot be
    /// sensed.
    pub fn new<P: Plant<IN, OUT>, R: Rng + ?Sized>(
        config: &ControllerConfig<IN, OUT>,
        plant: &P,
        mut sample_target: impl FnMut(&mut R) -> P::Target,
        rng: &mut R,
    ) -> Result<Self, InitError<P::Error>> {
        let mut som = NestedSom::new(config.hierarchy()).expect("a checked config holds a valid hierarchy");
        som.set_cutoff(config.cutoff()).expect("a checked config holds a valid cut-off");
        for (k, init) in config.level_inits().enumerate() {
            match init {
                LevelInit::Uniform { low, high } => som.init_level_uniform(k, low, high, rng),
                LevelInit::Samples => {
                    let mut failure = None;
                    som.init_level_with(k, rng, |rng, out| {
                        if failure.is_some() {
                            return;
                        }
                        let mut last = None;
                        for _ in 0..INIT_DRAWS {
                            match plant.target_signal(&sample_target(rng), rng) {
                                Ok(s) => {
                                    out.copy_from_slice(s.as_slice());
                                    return;
                                }
                                Err(e) => last = Some(e),
                            }
                        }
                        failure = last;
                    });
                    if let Some(last) = failure {
                        return Err(InitError::NoSensedTarget { level: k, last });
                    }
                }
            }
        }
        let posture = *config.initial_posture();
        let (noise, std) = (config.posture_noise(), config.matrix_std());
        let maps = LocalLinearMaps::new(som.leaf_count(), |_| {
            let phi =
                posture + SVector::<f64, OUT>::from_fn(|_, _| noise * rng.sample::<f64, _>(StandardNormal));
            let a = SMatrix::<f64, OUT, IN>::from_fn(|_, _| std * rng.sample::<f64, _>(StandardNormal));
            (phi, a)
        })
        .with_precision(config.params().precision);
        Ok(Self::assemble(config, som, maps, 0, None))
    }

    fn assemble(
        config: &ControllerConfig<IN, OUT>,
        som: NestedSom,
        maps: LocalLinearMaps<IN, OUT>,
        step: usize,
        restart: Option<ScheduleRestart>,
    ) -> Self {
        let nb = som.neighbourhood();
        Self {
            som,
            maps,
            nb,
            rule: config.rule(),
            shared: config.shared_slice(),
            output_rate: config.output_rate(),
            step,
            steps_total: config.steps(),
            restart,
            residual: SVector::repeat(f64::NAN),
        }
    }

    /// The learned state, for a checkpoint or a saved result.
    #[must_use]
    pub fn state(&self) -> LearnerState {
        LearnerState {
            som: self.som.clone(),
            phi: self.maps.iter().flat_map(|(p, _)| p.as_slice().to_vec()).collect(),
            matrices: self.maps.iter().flat_map(|(_, m)| m.as_slice().to_vec()).collect(),
            step: self.step,
            restart: self.restart,
        }
    }

    /// A learner of `config` in the learned state `state` (see [`Learner::state`]).
    ///
    /// # Errors
    /// If the state does not fit the config (another network, wrong array lengths, values
    /// that are not finite, a step past the config's steps), with the field path in the state.
    pub fn from_state(config: &ControllerConfig<IN, OUT>, state: LearnerState) -> Result<Self, ConfigError> {
        let som = state.som;
        if som.spec() != *config.hierarchy() {
            return Err(ConfigError::new("som", "the saved network is not the config's network"));
        }
        if som.cutoff() != config.cutoff() {
            return Err(ConfigError::new(
                "som.cutoff",
                format!("{} is not the config's cut-off {}", som.cutoff(), config.cutoff()),
            ));
        }
        let leaves = som.leaf_count();
        if state.phi.len() != leaves * OUT || state.matrices.len() != leaves * OUT * IN {
            return Err(ConfigError::new(
                "",
                format!(
                    "{} outputs and {} matrix entries for {leaves} leaves of {OUT} joints and {IN} inputs",
                    state.phi.len(),
                    state.matrices.len()
                ),
            ));
        }
        if let Some(r) = state.restart
            && !(r.from.is_finite() && (0.0..=1.0).contains(&r.from) && r.over >= 1)
        {
            return Err(ConfigError::new(
                "restart",
                format!("from {} must be in [0, 1] and over {} at least 1", r.from, r.over),
            ));
        }
        let phi = state.phi.chunks_exact(OUT).map(SVector::<f64, OUT>::from_column_slice).collect();
        let a =
            state.matrices.chunks_exact(OUT * IN).map(SMatrix::<f64, OUT, IN>::from_column_slice).collect();
        let maps = LocalLinearMaps::from_parts(phi, a)
            .map_err(|e| ConfigError::new("", e.message))?
            .with_precision(config.params().precision);
        Ok(Self::assemble(config, som, maps, state.step, state.restart))
    }

    /// The nested map.
    #[must_use]
    pub fn som(&self) -> &NestedSom {
        &self.som
    }

    /// The local linear maps.
    #[must_use]
    pub fn maps(&self) -> &LocalLinearMaps<IN, OUT> {
        &self.maps
    }

    /// Training steps taken so far.
    #[must_use]
    pub fn step(&self) -> usize {
        self.step
    }

    /// `t_max` of the schedules.
    #[must_use]
    pub fn steps_total(&self) -> usize {
        self.steps_total
    }

    /// The schedules' progress for the next step: `t / t_max` (past 1 once the schedules have
    /// ended: they stay at their final values), or as a [`ScheduleRestart`] in effect says.
    #[must_use]
    pub fn progress(&self) -> f64 {
        let base = self.step as f64 / self.steps_total as f64;
        self.restart.map_or(base, |r| r.progress(self.step, base))
    }

    /// The progress of the map's weight schedules and of the output schedules for the next
    /// step (they differ under a restart of the outputs only).
    fn progresses(&self) -> (f64, f64) {
        let base = self.step as f64 / self.steps_total as f64;
        match self.restart {
            Some(r) if r.outputs_only => (base, r.progress(self.step, base)),
            Some(r) => {
                let p = r.progress(self.step, base);
                (p, p)
            }
            None => (base, base),
        }
    }

    /// Restarts the schedules now: from progress `from` (in `[0, 1]`: the rates and widths go
    /// back to their values there) to their end over `over` steps, all of them or only the
    /// outputs'. For relearning after the plant changed, once the schedules have ended.
    /// Replaces a restart in effect.
    ///
    /// # Panics
    /// If `from` is not in `[0, 1]` or `over` is 0.
    #[track_caller]
    pub fn restart_schedules(&mut self, from: f64, over: usize, outputs_only: bool) {
        assert!((0.0..=1.0).contains(&from) && over >= 1, "restart from {from} over {over} steps");
        self.restart = Some(ScheduleRestart { at: self.step, from, over, outputs_only });
    }

    /// The schedules' restart in effect, if any.
    #[must_use]
    pub fn restart(&self) -> Option<ScheduleRestart> {
        self.restart
    }

    /// `u~ - v~_f`, the signal error left after the last training step's corrective move (NaN
    /// before the first step): what the learner sees of its own accuracy, for detecting that
    /// the plant changed.
    #[must_use]
    pub fn last_residual(&self) -> &SVector<f64, IN> {
        &self.residual
    }

    /// Winner and gross move for the target signal `u`.
    fn gross_move(&self, u: &SVector<f64, IN>) -> (usize, SVector<f64, OUT>, Winner) {
        let winner = self.som.winner(u.as_slice());
        let leaf = winner.leaf();
        let mut prototype = SVector::<f64, IN>::zeros();
        self.som.prototype_into_by(leaf, prototype.as_mut_slice(), self.shared);
        (leaf, self.maps.gross_move(leaf, u, &prototype), winner)
    }

    /// Winner and gross move (12.8) for the target signal `u`: the leaf and the joint angles.
    #[must_use]
    pub fn gross(&self, u: &SVector<f64, IN>) -> (usize, SVector<f64, OUT>) {
        let (leaf, phi, _) = self.gross_move(u);
        (leaf, phi)
    }

    /// One training step on `target` (section 12.5): sense it, find the winner, make the gross
    /// move (12.8) and one corrective move (12.9), sense both, estimate `phi*`, `A*` (12.10)
    /// and adapt the map (12.4)-(12.6) and the outputs (12.11). Returns the winning leaf. Does
    /// not allocate.
    ///
    /// # Errors
    /// If the plant cannot sense the target or its effector, or a signal is not finite;
    /// nothing is learned then.
    pub fn train_step<P: Plant<IN, OUT>, R: Rng + ?Sized>(
        &mut self,
        plant: &P,
        target: &P::Target,
        rng: &mut R,
    ) -> Result<usize, TrialError<P::Error>> {
        let g = self.gross_observed(plant, target, rng)?;
        let dphi = self.maps.correction(g.leaf, &g.u, &g.v_i, 1.0);
        let v_f = observe_effector(plant, &(g.phi_i + dphi), rng)?;
        self.learn(&g.winner, &g.u, &g.v_i, &dphi, &(v_f - g.v_i));
        Ok(g.leaf)
    }

    /// One training step that learns a point other than the one it steers (the grasp strategy
    /// of section 12.7): the gross move (12.8) puts `slid`'s effector (the learned point) on
    /// the target; the move `dphi = gain A (u~ - v~')` (12.12) then steers `centre`'s effector
    /// towards it. Learning by (12.13), `phi* = phi + delta1 A (u~ - v~_i)` with `v~_i` the
    /// learned point's signal after the gross move, and by the rank-one form of (12.15),
    /// `A* = A + (dphi - A dv) dv^T / |dv|^2` with `dv` the change of the learned point's
    /// signal over the move. Does not allocate.
    ///
    /// # Errors
    /// As [`Learner::train_step`].
    pub fn train_step_approach<P, Q, R>(
        &mut self,
        slid: &P,
        centre: &Q,
        gain: f64,
        target: &P::Target,
        rng: &mut R,
    ) -> Result<usize, TrialError<P::Error>>
    where
        P: Plant<IN, OUT>,
        Q: Plant<IN, OUT, Error = P::Error>,
        R: Rng + ?Sized,
    {
        let g = self.gross_observed(slid, target, rng)?;
        let v_centre = observe_effector(centre, &g.phi_i, rng)?;
        let dphi = self.maps.correction(g.leaf, &g.u, &v_centre, gain);
        let v_f = observe_effector(slid, &(g.phi_i + dphi), rng)?;
        self.learn(&g.winner, &g.u, &g.v_i, &dphi, &(v_f - g.v_i));
        Ok(g.leaf)
    }

    /// The first half of a training step: sense the target (`u~`), find the winner, make the
    /// gross move (12.8) and sense the effector after it (`v~_i`), every signal checked finite.
    fn gross_observed<P: Plant<IN, OUT>, R: Rng + ?Sized>(
        &self,
        plant: &P,
        target: &P::Target,
        rng: &mut R,
    ) -> Result<GrossObserved<IN, OUT>, TrialError<P::Error>> {
        let u = finite(plant.target_signal(target, rng).map_err(TrialError::TargetUnseen)?)?;
        let (leaf, phi_i, winner) = self.gross_move(&u);
        let phi_i = finite(phi_i)?;
        let v_i = observe_effector(plant, &phi_i, rng)?;
        Ok(GrossObserved { u, leaf, winner, phi_i, v_i })
    }

    /// The estimate (12.10) and the adaptation of map (12.4)-(12.6) and outputs (12.11).
    fn learn(
        &mut self,
        winner: &Winner,
        u: &SVector<f64, IN>,
        v_i: &SVector<f64, IN>,
        dphi: &SVector<f64, OUT>,
        dv: &SVector<f64, IN>,
    ) {
        self.residual = u - v_i - dv;
        let estimate = self.maps.estimate(winner.leaf(), u, v_i, dphi, dv, &self.rule);
        let (weights, outputs) = self.progresses();
        self.som.prepare_split(winner, weights, outputs, &mut self.nb);
        self.som.adapt(u.as_slice(), &self.nb);
        let rate = self.output_rate.value(outputs);
        match self.rule.neighbour_targets {
            NeighbourTargets::Plain => self.maps.adapt(&estimate, self.nb.outputs(), rate),
            NeighbourTargets::Shifted => {
                let (som, shared) = (&self.som, self.shared);
                let leaf = winner.leaf();
                let mut centre = SVector::<f64, IN>::zeros();
                som.prototype_into_by(leaf, centre.as_mut_slice(), shared);
                self.maps.adapt_shifted(&estimate, leaf, &centre, self.nb.outputs(), rate, |r, out| {
                    som.prototype_into_by(r, out, shared);
                });
            }
        }
        self.step += 1;
    }
}
