//! The grasp strategy: a short grasp-learning run with an asserted success rate.

use experiment::run;
use grasp::Approach;

use crate::reaching::short;
use crate::{checked, config};

#[test]
fn a_short_grasp_learning_run_grasps() {
    let mut c = short(config("grasp"), 10_000, 300);
    c.grasp.as_mut().unwrap().compare_direct = true;
    let report = run(&checked(&c), &mut |_| {}).unwrap();
    assert_eq!(report.grasps.len(), 2);
    let seed = &report.grasps[0].stats;
    let direct = &report.grasps[1].stats;
    assert_eq!(seed.approach, Approach::SlidOut);
    assert_eq!(direct.approach, Approach::Direct);
    assert_eq!(seed.trials, 300);
    // Measured: 58 % over the full test set of 1000 (cargo xtask run configs/grasp.ron).
    assert!(seed.success_rate > 0.45, "{seed:?}");
    // The point of the strategy: the pre-grasp posture stays clear of the cylinder, far more
    // often than the direct approach's, and so does the transit to it.
    assert!(seed.pregrasp_collision_rate < 0.5 * direct.pregrasp_collision_rate, "{seed:?} {direct:?}");
    assert!(seed.transit_collision_rate < 0.5 * direct.transit_collision_rate, "{seed:?} {direct:?}");
    assert!(seed.mean_moves == 3.0);
    let hits: usize = seed.hits_by_part.values().sum();
    assert_eq!(hits, seed.hits_by_move.iter().sum::<usize>());
    let (pre, app) = (seed.pregrasp_collision_rate * 300.0, seed.approach_collision_rate * 300.0);
    assert!(hits as f64 <= pre + app + 1e-9 && hits as f64 >= pre.max(app) - 1e-9);
    eprintln!("success {} direct {}", seed.success_rate, direct.success_rate);
    let (ok, bad) = (&report.grasps[0].success_example, &report.grasps[0].failure_example);
    assert!(ok.as_ref().is_some_and(|(_, o)| o.success && o.postures.len() == 5));
    assert!(bad.as_ref().is_some_and(|(_, o)| !o.success));
}
