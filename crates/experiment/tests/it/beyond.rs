//! Beyond the book: the learned special-end rule, closed-loop feedback at test, and the line
//! servo with a planned transit, each in a short deterministic run with asserted bounds.

use experiment::{SpecialEndReport, run};
use grasp::{Approach, EndRule, SpecialEnd, Transit};
use local_linear_map::NeighbourTargets;

use crate::reaching::short;
use crate::{checked, config};

#[test]
fn the_beyond_config_learns_its_rule_and_its_errors_fall_with_the_corrections() {
    let c = short(config("beyond"), 3000, 300);
    assert_eq!(c.learner.special_end, SpecialEnd::Learned { postures: 10_000 });
    assert_eq!(c.learner.neighbour_targets, NeighbourTargets::Shifted);
    let report = run(&checked(&c), &mut |_| {}).unwrap();
    let ends: SpecialEndReport = **report.special_end.as_ref().unwrap();
    assert!(matches!(ends.rule, EndRule::Score(_)));
    let calibration = ends.calibration.unwrap();
    assert_eq!(calibration.kept, 10_000);
    assert!(calibration.moves >= 10_000, "{calibration:?}");
    // Measured: 99.4-99.6 % against the book's 83 %.
    assert!(ends.agreement_with_branch >= 0.985, "{ends:?}");
    assert!((0.80..0.86).contains(&ends.book_agreement_with_branch), "{ends:?}");
    let last = report.last();
    let ks: Vec<usize> = last.by_corrections.iter().map(|k| k.corrections).collect();
    assert_eq!(ks, [1, 2, 3, 5, 10]);
    // One correction is the run's own error measure (summed in another order).
    assert!((last.by_corrections[0].position_m - last.position_m).abs() < 1e-12 * last.position_m);
    for pair in last.by_corrections.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        assert!(b.position_m < a.position_m, "{a:?} {b:?}");
        assert!(b.orientation_deg.unwrap() < a.orientation_deg.unwrap(), "{a:?} {b:?}");
        assert!(b.median_position_pct <= a.median_position_pct, "{a:?} {b:?}");
    }
    let (one, ten) = (&last.by_corrections[0], &last.by_corrections[4]);
    // Measured at 3000 steps: about 0.5 % and 2 degrees, 0.05 % and 0.4 degrees.
    assert!(one.position_pct_of_workspace < 0.8, "{one:?}");
    assert!(ten.position_pct_of_workspace < 0.25 * one.position_pct_of_workspace, "{ten:?}");
    assert!(ten.orientation_deg.unwrap() < 0.4 * one.orientation_deg.unwrap(), "{ten:?}");
    // Feedback leaves a few outliers: the median falls far below the mean.
    assert!(ten.median_position_pct < 0.1 * ten.position_pct_of_workspace, "{ten:?}");
    assert!(ten.share_carrying_95pct < one.share_carrying_95pct, "{one:?} {ten:?}");
}

#[test]
fn the_chapter12_config_is_unchanged_by_the_options() {
    let c = config("chapter12");
    assert_eq!(c.learner.special_end, SpecialEnd::Book);
    assert_eq!(c.learner.neighbour_targets, NeighbourTargets::Plain);
    assert!(c.evaluation.report_corrections.is_empty());
    let short = short(c, 500, 50);
    let report = run(&checked(&short), &mut |_| {}).unwrap();
    let ends = report.special_end.as_ref().unwrap();
    assert_eq!(ends.rule, EndRule::Book);
    assert!(ends.calibration.is_none());
    assert!(report.last().by_corrections.is_empty());
}

#[test]
fn a_short_line_servo_run_grasps_end_to_end() {
    let mut c = short(config("grasp_beyond"), 4000, 300);
    if let SpecialEnd::Learned { postures } = &mut c.learner.special_end {
        *postures = 1000;
    }
    let g = c.grasp.as_ref().unwrap();
    assert_eq!(g.transit, Transit::Raised { lift: 0.6 });
    assert_eq!(g.line_servo.map(|s| (s.moves, s.final_moves)), Some((20, 3)));
    let report = run(&checked(&c), &mut |_| {}).unwrap();
    let servo = &report.grasps[0];
    assert_eq!(servo.stats.approach, Approach::LineServo);
    assert_eq!(servo.stats.mean_moves, 23.0);
    // Measured: 95 % end to end over 1000 cylinders after 10,000 steps (configs/grasp_beyond.ron).
    assert!(servo.stats.end_to_end_success_rate > 0.8, "{:?}", servo.stats);
    assert!(servo.stats.end_to_end_success_rate <= servo.stats.success_rate);
    assert!(servo.stats.transit_collision_rate < 0.05, "{:?}", servo.stats);
    let (ok, _) = (&servo.success_example, &servo.failure_example);
    assert!(ok.as_ref().is_some_and(|(_, o)| o.success && o.via.is_some() && o.postures.len() == 25));
}
