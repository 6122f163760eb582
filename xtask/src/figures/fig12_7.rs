//! Fig. 12.7: the learning curves of a run, both errors of its tests against training steps or
//! against every arm move it made.

use experiment::{ExperimentConfig, RunReport};

use crate::svg::{Panel, Svg, decades};

/// Fig. 12.7: the mean positioning error (in % of the workspace length) and the mean
/// orientation error (degrees) of the tests against training steps (or, with
/// `figures.against: Moves`, against every arm move of the run), on linear axes as in the book
/// or, with `figures.log_errors`, on log axes.
pub(super) fn fig12_7(config: &ExperimentConfig, report: &RunReport) -> String {
    let evals = &report.evaluations;
    let has_orientation = evals.iter().any(|e| e.orientation_deg.is_some());
    let log = config.figures.log_errors;
    let (w, h, left, top, gap) = (420.0, 300.0, 86.0, 50.0, 90.0);
    let panels = if has_orientation { 2.0 } else { 1.0 };
    let mut svg = Svg::new(left + panels * (w + gap), top + h + 60.0);
    let moves = config.figures.against == experiment::Against::Moves;
    let x_of = |e: &experiment::Evaluation| {
        if moves { e.total_moves.map(|m| m as f64) } else { Some(e.step as f64) }
    };
    let (x_label, steps) = if moves {
        ("total arm moves", evals.iter().filter_map(x_of).fold(1.0, f64::max))
    } else {
        ("learning steps", config.steps as f64)
    };
    let mut draw = |index: f64,
                    values: Vec<(f64, f64)>,
                    label: &str,
                    title: &str,
                    unit: &str,
                    colour: &str| {
        let y = if log {
            decades(values.iter().map(|v| v.1))
        } else {
            (0.0, values.iter().map(|v| v.1).fold(0.0, f64::max) * 1.05)
        };
        let panel = Panel { left: left + index * (w + gap), top, width: w, height: h, x: (0.0, steps), y };
        let at = |x: f64, v: f64| panel.map(x, if log { v.log10() } else { v });
        let pts: Vec<_> = values.iter().filter(|v| !log || v.1 > 0.0).map(|&(x, v)| at(x, v)).collect();
        svg.polyline(&pts, colour, 1.5);
        if log {
            panel.log_y_axes(&mut svg, x_label, label, title);
        } else {
            panel.axes(&mut svg, x_label, label, title);
        }
        // The final value, with its unit, written in the panel.
        if let Some(&(_, y)) = values.last() {
            svg.text((panel.left + w - 8.0, top + 20.0), &format!("final {y:.3} {unit}"), 11.0, "end", 0.0);
        }
    };
    let pos = evals.iter().filter_map(|e| Some((x_of(e)?, e.position_pct))).collect();
    let label =
        format!("positioning error (% of {})", config.task.position_scale().trim_start_matches("the "));
    draw(0.0, pos, &label, "positioning error", "%", "#1f4e9c");
    if has_orientation {
        let ori = evals.iter().filter_map(|e| Some((x_of(e)?, e.orientation_deg?))).collect();
        draw(1.0, ori, "orientation error (degrees)", "orientation error", "deg", "#b5351b");
    }
    // The arm without gripper (chapter 11) reaches for points, not cylinders.
    let (figure, targets) = if has_orientation {
        ("Fig. 12.7", "test cylinders")
    } else {
        ("Chapter 11 (as Fig. 12.7)", "test target points")
    };
    svg.text(
        (left + panels * (w + gap) / 2.0 - gap / 2.0, 20.0),
        &format!(
            "{figure} ({}, seed {}): mean errors of {} {targets}, learning paused",
            config.name, config.seed, config.evaluation.cylinders
        ),
        14.0,
        "middle",
        0.0,
    );
    svg.finish()
}
