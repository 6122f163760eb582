//! Bit-for-bit expectations recorded from the const-generic controller before the change to
//! nalgebra's dimension types: the default options (no damping, no exploration, unit
//! corrections) must keep giving these states.

use local_linear_map::{ControllerParams, CorrectionGain, Learner, NeighbourTargets, Precision};
use nalgebra::U2;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

use crate::{ARM, Arm, params};

/// FNV-1a over the bits of every value.
fn fnv(values: impl IntoIterator<Item = f64>) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    for v in values {
        for b in v.to_bits().to_le_bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// A learner of `p` trained `steps` steps on seed `seed` (approach steps with gain 0.5 if
/// `approach`), the hash of its state and of a trial's postures after 3 corrections.
fn run(p: ControllerParams, steps: usize, seed: u64, approach: bool) -> (u64, u64) {
    let config = p.check::<U2, U2>().unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut learner = Learner::new(&config, &ARM, Arm::target, &mut rng).unwrap();
    while learner.step() < steps {
        let t = Arm::target(&mut rng);
        if approach {
            learner.train_step_approach(&ARM, &ARM, 0.5, &t, &mut rng).unwrap();
        } else {
            learner.train_step(&ARM, &t, &mut rng).unwrap();
        }
    }
    let s = learner.state();
    let state = fnv(s.phi.iter().chain(&s.matrices).copied().chain(learner.last_residual().iter().copied()));
    let mut trials = Vec::new();
    for _ in 0..20 {
        let t = Arm::target(&mut rng);
        let u = t.coords;
        let tr = learner.trial_visiting(&ARM, &u, 3, CorrectionGain::Harmonic, &mut rng, |_, _| {}).unwrap();
        trials.extend(tr.gross.iter().chain(tr.last.iter()).copied());
    }
    (state, fnv(trials))
}

/// The cases: plain, shifted targets, f32 storage, the approach step.
fn cases() -> Vec<(&'static str, (u64, u64))> {
    let mut shifted = params(800);
    shifted.neighbour_targets = NeighbourTargets::Shifted;
    let mut f32 = params(800);
    f32.precision = Precision::F32;
    vec![
        ("plain", run(params(800), 800, 11, false)),
        ("shifted", run(shifted, 800, 12, false)),
        ("f32", run(f32, 800, 13, false)),
        ("approach", run(params(800), 800, 14, true)),
    ]
}

/// Recorded from the const-generic code (commit 83ff042) before the change.
const RECORDED: [(&str, (u64, u64)); 4] = [
    ("plain", (0xc014_9b2c_eee0_152a, 0xf3a8_fe67_2eda_303e)),
    ("shifted", (0xa0bf_b9f5_6ec6_ea5c, 0x8500_e702_656c_3db0)),
    ("f32", (0xca00_1e1d_8e25_4b5b, 0x839d_c6d7_3945_814a)),
    ("approach", (0xa912_dc33_70c5_511e, 0xae2a_9bf1_766f_5fe2)),
];

#[test]
fn the_default_options_give_the_recorded_bits() {
    for ((name, got), (recorded_name, want)) in cases().into_iter().zip(RECORDED) {
        assert_eq!(name, recorded_name);
        assert_eq!(got, want, "{name}: {:#018x} {:#018x}", got.0, got.1);
    }
}
