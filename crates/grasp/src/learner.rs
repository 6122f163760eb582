//! The learner and its training step: a nested Kohonen map whose leaves carry local linear
//! maps, trained by gross and corrective moves observed through the cameras (section 12.5).

use local_linear_map::{LearningRule, LocalLinearMaps};
use nalgebra::{SMatrix, SVector};
use nested_som::{Neighbourhood, NestedSom, Schedule};
use rand::Rng;
use stereo::ObservationError;

use crate::config::{ExperimentConfig, LevelInit};
use crate::world::standard_normal;
use crate::{ConfigError, Cylinder, LearnerState, Plant, PostureError, World};

/// Why a trial could not be carried out.
#[derive(Clone, Debug, PartialEq)]
pub enum TrialError {
    /// The cameras could not see the cylinder.
    TargetUnseen(ObservationError),
    /// The cameras could not see the arm after a move.
    EffectorUnseen(ObservationError),
    /// A signal (or the winning leaf's output) held a NaN or an infinity; nothing is learned
    /// from it.
    NotFinite,
}

impl std::fmt::Display for TrialError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::TargetUnseen(e) => write!(f, "cylinder not seen: {e}"),
            Self::EffectorUnseen(e) => write!(f, "arm not seen: {e}"),
            Self::NotFinite => write!(f, "a signal or output is not finite"),
        }
    }
}

impl std::error::Error for TrialError {}

/// `v` if every component is finite.
fn finite<const N: usize>(v: SVector<f64, N>) -> Result<SVector<f64, N>, TrialError> {
    if v.iter().all(|x| x.is_finite()) { Ok(v) } else { Err(TrialError::NotFinite) }
}

/// The signal of the arm in posture `joints`, checked finite.
fn observe_effector<const IN: usize, const OUT: usize, P: Plant<IN, OUT>, R: Rng + ?Sized>(
    plant: &P,
    joints: &SVector<f64, OUT>,
    rng: &mut R,
) -> Result<SVector<f64, IN>, TrialError> {
    finite(plant.effector_signal(joints, rng).map_err(TrialError::EffectorUnseen)?)
}

/// A cylinder's signal, the winner, the gross move and the arm's signal after it.
struct GrossObserved<const IN: usize, const OUT: usize> {
    u: SVector<f64, IN>,
    leaf: usize,
    winner: nested_som::Winner,
    phi_i: SVector<f64, OUT>,
    v_i: SVector<f64, IN>,
}

/// The result of one trial (gross move and corrections) without learning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrialOutcome<const IN: usize, const OUT: usize> {
    /// The target signal.
    pub target: SVector<f64, IN>,
    /// The winner of the map.
    pub winner: nested_som::Winner,
    /// The winning leaf.
    pub leaf: usize,
    /// Joint angles after the gross move (12.8).
    pub gross: SVector<f64, OUT>,
    /// Joint angles after the corrective moves (12.9).
    pub last: SVector<f64, OUT>,
    /// Errors after the gross move.
    pub gross_error: PostureError,
    /// Errors after the corrective moves.
    pub error: PostureError,
}

/// A nested Kohonen map with local linear maps on its leaves: `IN` the signal dimension, `OUT`
/// the number of joints.
#[derive(Clone, Debug)]
pub struct Learner<const IN: usize, const OUT: usize> {
    som: NestedSom,
    maps: LocalLinearMaps<IN, OUT>,
    /// Scratch of the adaptation step, allocated once.
    nb: Neighbourhood,
    rule: LearningRule,
    output_rate: Schedule,
    /// Training steps taken.
    step: usize,
    /// `t_max` of the schedules.
    steps_total: usize,
}

impl<const IN: usize, const OUT: usize> Learner<IN, OUT> {
    /// The learner an experiment describes, in its initial state (drawn from `rng`): position
    /// levels at the images of random workspace points (`LevelInit::Samples`), the others as
    /// configured, outputs at the initial posture plus noise, matrices with random entries.
    ///
    /// # Errors
    /// If the config does not validate or does not match `IN` and `OUT`.
    pub fn new<P: Plant<IN, OUT>, R: Rng + ?Sized>(
        config: &ExperimentConfig,
        world: &World,
        plant: &P,
        rng: &mut R,
    ) -> Result<Self, ConfigError> {
        config.validate()?;
        if config.task.input_dim() != IN || config.task.joints() != OUT {
            return Err(ConfigError::new(
                "task",
                format!("does not match a learner of {IN} inputs and {OUT} joints"),
            ));
        }
        let mut som =
            NestedSom::new(&config.network.hierarchy(IN)).map_err(|e| ConfigError::new(e.path, e.message))?;
        som.set_cutoff(config.network.cutoff).map_err(|e| ConfigError::new("network.cutoff", e.message))?;
        for (k, level) in config.network.levels.iter().enumerate() {
            match level.init {
                LevelInit::Uniform { low, high } => som.init_level_uniform(k, low, high, rng),
                LevelInit::Samples => som.init_level_with(k, rng, |rng, out| {
                    // Cylinders the cameras cannot see are drawn again (validation guarantees
                    // that the workspace is in front of both cameras).
                    for _ in 0..1000 {
                        if let Ok(s) = plant.target_signal(&world.sample_cylinder(rng), rng) {
                            out.copy_from_slice(s.as_slice());
                            return;
                        }
                    }
                    panic!("no visible cylinder in 1000 draws");
                }),
            }
        }
        let l = &config.learner;
        let posture = SVector::<f64, OUT>::from_iterator(l.initial_posture.iter().copied());
        let maps = LocalLinearMaps::new(som.leaf_count(), |_| {
            let phi = posture + SVector::<f64, OUT>::from_fn(|_, _| l.posture_noise * standard_normal(rng));
            let a = SMatrix::<f64, OUT, IN>::from_fn(|_, _| l.matrix_std * standard_normal(rng));
            (phi, a)
        });
        let nb = som.neighbourhood();
        Ok(Self {
            som,
            maps,
            nb,
            rule: LearningRule { delta1: l.delta1, min_dv_norm2: l.min_dv_norm2 },
            output_rate: l.output_rate,
            step: 0,
            steps_total: config.steps,
        })
    }

    /// The learned state, for a checkpoint.
    #[must_use]
    pub fn state(&self) -> LearnerState {
        LearnerState {
            som: self.som.clone(),
            phi: self.maps.outputs().iter().flat_map(|p| p.iter().copied()).collect(),
            matrices: self.maps.matrices().iter().flat_map(|m| m.iter().copied()).collect(),
            step: self.step,
        }
    }

    /// A learner of `config` in the learned state `state` (see [`Learner::state`]).
    ///
    /// # Errors
    /// If the config does not validate, or the state does not fit it (another network, wrong
    /// array lengths, values that are not finite).
    pub fn from_state(config: &ExperimentConfig, state: LearnerState) -> Result<Self, ConfigError> {
        config.validate()?;
        if config.task.input_dim() != IN || config.task.joints() != OUT {
            return Err(ConfigError::new(
                "task",
                format!("does not match a learner of {IN} inputs and {OUT} joints"),
            ));
        }
        let som = state.som;
        if som.spec() != config.network.hierarchy(IN) {
            return Err(ConfigError::new("learner.som", "the saved network is not the config's network"));
        }
        let leaves = som.leaf_count();
        if state.phi.len() != leaves * OUT || state.matrices.len() != leaves * OUT * IN {
            return Err(ConfigError::new(
                "learner",
                format!(
                    "{} outputs and {} matrix entries for {leaves} leaves of {OUT} joints and {IN} inputs",
                    state.phi.len(),
                    state.matrices.len()
                ),
            ));
        }
        let phi = state.phi.chunks_exact(OUT).map(SVector::<f64, OUT>::from_column_slice).collect();
        let a =
            state.matrices.chunks_exact(OUT * IN).map(SMatrix::<f64, OUT, IN>::from_column_slice).collect();
        let maps = LocalLinearMaps::from_parts(phi, a).map_err(|e| ConfigError::new("learner", e.message))?;
        let nb = som.neighbourhood();
        let l = &config.learner;
        Ok(Self {
            som,
            maps,
            nb,
            rule: LearningRule { delta1: l.delta1, min_dv_norm2: l.min_dv_norm2 },
            output_rate: l.output_rate,
            step: state.step,
            steps_total: config.steps,
        })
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

    /// `t / t_max` of the next step.
    #[must_use]
    pub fn progress(&self) -> f64 {
        self.step as f64 / self.steps_total as f64
    }

    /// Winner and gross move for the target signal `u`.
    fn gross_move(&self, u: &SVector<f64, IN>) -> (usize, SVector<f64, OUT>, nested_som::Winner) {
        let winner = self.som.winner(u.as_slice());
        let leaf = winner.leaf();
        let mut prototype = SVector::<f64, IN>::zeros();
        self.som.prototype_into(leaf, prototype.as_mut_slice());
        (leaf, self.maps.gross_move(leaf, u, &prototype), winner)
    }

    /// One training step on `cylinder` (section 12.5): observe it, find the winner, make the
    /// gross move (12.8) and one corrective move (12.9), observe both, estimate `phi*`, `A*`
    /// (12.10) and adapt the map (12.4)-(12.6) and the outputs (12.11). Does not allocate.
    ///
    /// # Errors
    /// If the cameras cannot see the cylinder or the arm; nothing is learned then.
    pub fn train_step<P: Plant<IN, OUT>, R: Rng + ?Sized>(
        &mut self,
        plant: &P,
        cylinder: &Cylinder,
        rng: &mut R,
    ) -> Result<usize, TrialError> {
        let g = self.gross_observed(plant, cylinder, rng)?;
        let dphi = self.maps.correction(g.leaf, &g.u, &g.v_i, 1.0);
        let v_f = observe_effector(plant, &(g.phi_i + dphi), rng)?;
        self.learn(&g.winner, &g.u, &g.v_i, &dphi, &(v_f - g.v_i));
        Ok(g.leaf)
    }

    /// One training step of the grasp strategy (section 12.7) on `cylinder`: the gross move
    /// (12.8) puts the slid-out point (`slid`) on the cylinder; the first approach move
    /// `dphi = gain A (u~ - v~'_i)` (12.12) then steers the gripper centre (`centre`, the same
    /// arm without the slide) towards it; learning by (12.13), `phi* = phi + delta1 A (u~ - v~_i)`
    /// with `v~_i` the slid point's signal after the gross move, and by the rank-one form of
    /// (12.15), `A* = A + (dphi - A dv) dv^T / |dv|^2` with `dv` the change of the slid point's
    /// signal over the approach move. Does not allocate.
    ///
    /// # Errors
    /// If the cameras cannot see the cylinder or the arm; nothing is learned then.
    pub fn train_step_approach<P: Plant<IN, OUT>, Q: Plant<IN, OUT>, R: Rng + ?Sized>(
        &mut self,
        slid: &P,
        centre: &Q,
        gain: f64,
        cylinder: &Cylinder,
        rng: &mut R,
    ) -> Result<usize, TrialError> {
        let g = self.gross_observed(slid, cylinder, rng)?;
        let v_centre = observe_effector(centre, &g.phi_i, rng)?;
        let dphi = self.maps.correction(g.leaf, &g.u, &v_centre, gain);
        let v_f = observe_effector(slid, &(g.phi_i + dphi), rng)?;
        self.learn(&g.winner, &g.u, &g.v_i, &dphi, &(v_f - g.v_i));
        Ok(g.leaf)
    }

    /// The first half of a training step: observe the cylinder (`u~`), find the winner, make the
    /// gross move (12.8) and observe the arm after it (`v~_i`), every signal checked finite.
    fn gross_observed<P: Plant<IN, OUT>, R: Rng + ?Sized>(
        &self,
        plant: &P,
        cylinder: &Cylinder,
        rng: &mut R,
    ) -> Result<GrossObserved<IN, OUT>, TrialError> {
        let u = finite(plant.target_signal(cylinder, rng).map_err(TrialError::TargetUnseen)?)?;
        let (leaf, phi_i, winner) = self.gross_move(&u);
        let phi_i = finite(phi_i)?;
        let v_i = observe_effector(plant, &phi_i, rng)?;
        Ok(GrossObserved { u, leaf, winner, phi_i, v_i })
    }

    /// The estimate (12.10) and the adaptation of map (12.4)-(12.6) and outputs (12.11).
    fn learn(
        &mut self,
        winner: &nested_som::Winner,
        u: &SVector<f64, IN>,
        v_i: &SVector<f64, IN>,
        dphi: &SVector<f64, OUT>,
        dv: &SVector<f64, IN>,
    ) {
        let estimate = self.maps.estimate(winner.leaf(), u, v_i, dphi, dv, &self.rule);
        let progress = self.progress();
        self.som.prepare(winner, progress, &mut self.nb);
        self.som.adapt(u.as_slice(), &self.nb);
        self.maps.adapt(&estimate, self.nb.outputs(), self.output_rate.value(progress));
        self.step += 1;
    }

    /// Winner and gross move (12.8) for the target signal `u`: the leaf and the joint angles.
    #[must_use]
    pub fn gross(&self, u: &SVector<f64, IN>) -> (usize, SVector<f64, OUT>) {
        let (leaf, phi, _) = self.gross_move(u);
        (leaf, phi)
    }

    /// A test trial without learning: gross move and `corrections` corrective moves, with the
    /// true errors after the gross move and after the last correction.
    ///
    /// # Errors
    /// If the cameras cannot see the cylinder or the arm.
    pub fn trial<P: Plant<IN, OUT>, R: Rng + ?Sized>(
        &self,
        plant: &P,
        cylinder: &Cylinder,
        corrections: usize,
        rng: &mut R,
    ) -> Result<TrialOutcome<IN, OUT>, TrialError> {
        let u = plant.target_signal(cylinder, rng).map_err(TrialError::TargetUnseen)?;
        self.trial_from(plant, cylinder, &u, corrections, rng)
    }

    /// As [`Learner::trial`], with the cylinder's target signal `u` already observed (a test
    /// set seen by ideal cameras gives the same signal every time).
    ///
    /// # Errors
    /// If the cameras cannot see the arm.
    pub fn trial_from<P: Plant<IN, OUT>, R: Rng + ?Sized>(
        &self,
        plant: &P,
        cylinder: &Cylinder,
        u: &SVector<f64, IN>,
        corrections: usize,
        rng: &mut R,
    ) -> Result<TrialOutcome<IN, OUT>, TrialError> {
        let u = finite(*u)?;
        let (leaf, gross, winner) = self.gross_move(&u);
        let mut phi = gross;
        let mut gross_error = None;
        for _ in 0..corrections {
            let v = if gross_error.is_none() {
                let (v, e) = plant
                    .effector_signal_and_error(cylinder, &phi, rng)
                    .map_err(TrialError::EffectorUnseen)?;
                gross_error = Some(e);
                finite(v)?
            } else {
                observe_effector(plant, &phi, rng)?
            };
            phi += self.maps.correction(leaf, &u, &v, 1.0);
        }
        Ok(TrialOutcome {
            target: u,
            winner,
            leaf,
            gross,
            last: phi,
            gross_error: gross_error.unwrap_or_else(|| plant.posture_error(cylinder, &gross)),
            error: plant.posture_error(cylinder, &phi),
        })
    }
}
