//! The adaptation figure: both errors from before the first change of a run to its end, each
//! change marked, the error before it and the recovery threshold drawn.

use experiment::{ExperimentConfig, RECOVERY_FACTOR, RunReport};

use crate::svg::{Panel, Svg};

/// Steps shown before the first change.
const BEFORE: usize = 1000;

/// Positioning and orientation error against training steps around the changes, each change a
/// dashed line with its description, and `RECOVERY_FACTOR` times the error before it dotted.
pub(super) fn figure(config: &ExperimentConfig, report: &RunReport) -> Option<String> {
    let first = config.changes.first()?.at_step;
    let from = first.saturating_sub(BEFORE);
    let evals: Vec<_> = report.evaluations.iter().filter(|e| e.step >= from).collect();
    if evals.is_empty() {
        return None;
    }
    let adaptation = experiment::adaptation(&report.evaluations, &config.changes);
    let (w, h, left, top, gap) = (460.0, 300.0, 80.0, 60.0, 90.0);
    let has_orientation = evals.iter().any(|e| e.orientation_deg.is_some());
    let panels = if has_orientation { 2.0 } else { 1.0 };
    let lines = config.changes.len() + usize::from(!report.restarts.is_empty());
    let mut svg = Svg::new(left + panels * (w + gap), top + h + 60.0 + 16.0 * lines as f64);
    let x = (from as f64, config.steps as f64);
    let mut draw =
        |index: f64, values: Vec<(f64, f64)>, label: &str, title: &str, colour: &str, before: &[f64]| {
            let max = values.iter().map(|v| v.1).fold(0.0, f64::max);
            let panel =
                Panel { left: left + index * (w + gap), top, width: w, height: h, x, y: (0.0, max * 1.08) };
            let pts: Vec<_> = values.iter().map(|&(x, y)| panel.map(x, y)).collect();
            svg.polyline(&pts, colour, 1.5);
            for (c, &b) in config.changes.iter().zip(before) {
                let (px, top_y) = panel.map(c.at_step as f64, max * 1.08);
                let (_, bottom) = panel.map(c.at_step as f64, 0.0);
                let mut y = top_y;
                while y < bottom {
                    svg.line((px, y), (px, (y + 5.0).min(bottom)), "#555555", 1.0);
                    y += 9.0;
                }
                // The recovery threshold after the change.
                let limit = RECOVERY_FACTOR * b;
                let (x0, ly) = panel.map(c.at_step as f64, limit);
                let (x1, _) = panel.map(config.steps as f64, limit);
                let mut xx = x0;
                while xx < x1 {
                    svg.line((xx, ly), ((xx + 2.0).min(x1), ly), "#555555", 1.0);
                    xx += 6.0;
                }
            }
            panel.axes(&mut svg, "learning steps", label, title);
        };
    let pos = evals.iter().map(|e| (e.step as f64, e.position_pct)).collect();
    let before_pos: Vec<f64> = adaptation.iter().map(|a| a.error_before).collect();
    draw(0.0, pos, "positioning error (% of workspace length)", "positioning error", "#1f4e9c", &before_pos);
    if has_orientation {
        let ori = evals.iter().filter_map(|e| Some((e.step as f64, e.orientation_deg?))).collect();
        let before_ori: Vec<f64> =
            adaptation.iter().map(|a| a.orientation_before.unwrap_or(f64::NAN)).collect();
        draw(1.0, ori, "orientation error (degrees)", "orientation error", "#b5351b", &before_ori);
    }
    for (i, a) in adaptation.iter().enumerate() {
        let recovery =
            a.recovery_steps.map_or("not recovered".to_owned(), |s| format!("recovered in {s} steps"));
        svg.text(
            (left, top + h + 56.0 + 16.0 * i as f64),
            &format!(
                "step {}: {}; positioning error {:.3} % before, {:.3} % just after, {recovery} (within {RECOVERY_FACTOR}x, dotted)",
                a.at_step, a.change, a.error_before, a.error_after
            ),
            11.0,
            "start",
            0.0,
        );
    }
    if !report.restarts.is_empty() {
        let steps: Vec<String> = report.restarts.iter().map(ToString::to_string).collect();
        svg.text(
            (left, top + h + 56.0 + 16.0 * config.changes.len() as f64),
            &format!("the remedy restarted the schedules at steps {}", steps.join(", ")),
            11.0,
            "start",
            0.0,
        );
    }
    svg.text(
        (left + panels * (w + gap) / 2.0 - gap / 2.0, 20.0),
        &format!(
            "Adaptation ({}, seed {}): mean errors of {} test cylinders, learning paused; changes dashed",
            config.name, config.seed, config.evaluation.cylinders
        ),
        14.0,
        "middle",
        0.0,
    );
    Some(svg.finish())
}
