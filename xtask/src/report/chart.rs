//! The report's charts: every run's error curves on log axes with the book's values marked, and
//! a merged sweep's final errors per cell.

use super::{RunFolder, Spread, Table};
use crate::svg::{COLOURS, Panel, Svg, decades};

/// The published values a chart marks: (label, positioning error in %, orientation error in
/// degrees).
pub(crate) const PUBLISHED: [(&str, f64, f64); 2] =
    [("the book (1992)", 0.6, 1.7), ("the 1990 paper", 0.3, 3.8)];

/// What the error curves are drawn against: a column of `metrics.csv`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Against {
    /// Training steps (`step`).
    Steps,
    /// Every arm move of the run (`total_moves`: the training steps' two each and a
    /// calibration's).
    Moves,
}

impl Against {
    fn column(self) -> &'static str {
        match self {
            Self::Steps => "step",
            Self::Moves => "total_moves",
        }
    }

    fn label(self) -> &'static str {
        match self {
            Self::Steps => "learning steps",
            Self::Moves => "total arm moves",
        }
    }

    /// Where the book's values stand: after its 10,000 steps, 20,000 moves.
    fn published_at(self) -> &'static str {
        match self {
            Self::Steps => "after 10,000 steps",
            Self::Moves => "after 10,000 steps (20,000 moves)",
        }
    }
}

/// Both errors of every run against training steps or total moves, on log axes, one colour per
/// run, the published values dashed. `None` if no run has a test (against moves: a test that
/// counted them).
pub(crate) fn error_curves(runs: &[RunFolder], against: Against) -> Option<String> {
    let x = against.column();
    let pos: Vec<Vec<(f64, f64)>> = runs.iter().map(|r| r.metrics.series(x, "position_pct")).collect();
    let ori: Vec<Vec<(f64, f64)>> = runs.iter().map(|r| r.metrics.series(x, "orientation_deg")).collect();
    if pos.iter().all(Vec::is_empty) {
        return None;
    }
    let has_orientation = ori.iter().any(|s| !s.is_empty());
    let (w, h, left, top, gap) = (420.0, 300.0, 86.0, 50.0, 100.0);
    let panels = if has_orientation { 2.0 } else { 1.0 };
    let legend = 16.0 * (runs.len() + PUBLISHED.len()) as f64;
    let mut svg = Svg::new(left + panels * (w + gap), top + h + 64.0 + legend);
    let steps = pos.iter().flatten().map(|p| p.0).fold(1.0, f64::max);
    let mut draw = |index: f64, series: &[Vec<(f64, f64)>], published: &[f64], label: &str, title: &str| {
        let y = decades(series.iter().flatten().map(|p| p.1).chain(published.iter().copied()));
        let panel = Panel { left: left + index * (w + gap), top, width: w, height: h, x: (0.0, steps), y };
        for (i, s) in series.iter().enumerate() {
            let pts: Vec<_> = s.iter().filter(|p| p.1 > 0.0).map(|&(x, v)| panel.map(x, v.log10())).collect();
            svg.polyline(&pts, COLOURS[i % COLOURS.len()], 1.3);
        }
        for (j, &v) in published.iter().enumerate() {
            let (a, b) = (panel.map(0.0, v.log10()), panel.map(steps, v.log10()));
            svg.dashed(a, b, if j == 0 { "#000000" } else { "#888888" }, 1.2);
        }
        panel.log_y_axes(&mut svg, against.label(), label, title);
    };
    let pos_book: Vec<f64> = PUBLISHED.iter().map(|p| p.1).collect();
    draw(0.0, &pos, &pos_book, "positioning error (%)", "positioning error (% of workspace length)");
    if has_orientation {
        let ori_book: Vec<f64> = PUBLISHED.iter().map(|p| p.2).collect();
        draw(1.0, &ori, &ori_book, "orientation error (deg)", "orientation error (degrees)");
    }
    let mut y = top + h + 60.0;
    for (i, r) in runs.iter().enumerate() {
        svg.line((left, y - 4.0), (left + 24.0, y - 4.0), COLOURS[i % COLOURS.len()], 2.0);
        svg.text((left + 30.0, y), &r.dir.display().to_string(), 11.0, "start", 0.0);
        y += 16.0;
    }
    for (j, (label, _, _)) in PUBLISHED.iter().enumerate() {
        svg.dashed((left, y - 4.0), (left + 24.0, y - 4.0), if j == 0 { "#000000" } else { "#888888" }, 1.2);
        svg.text((left + 30.0, y), &format!("{label}, {}", against.published_at()), 11.0, "start", 0.0);
        y += 16.0;
    }
    svg.text(
        (left + panels * (w + gap) / 2.0 - gap / 2.0, 20.0),
        &format!("Mean test errors against {}, every run of this report", against.label()),
        14.0,
        "middle",
        0.0,
    );
    Some(svg.finish())
}

/// A merged sweep's final errors per cell: mean with a bar of one standard deviation either
/// side, minimum and maximum as small marks; one panel per error found (`None` if none).
pub(crate) fn sweep_cells(table: &Table, title: &str) -> Option<String> {
    let figures: Vec<(&str, &str)> = [
        ("position_pct_of_workspace", "positioning error (% of workspace)"),
        ("orientation_deg", "orientation error (degrees)"),
    ]
    .into_iter()
    .filter(|(n, _)| table.index(&format!("{n}_mean")).is_some())
    .collect();
    if figures.is_empty() || table.rows.is_empty() {
        return None;
    }
    let cells = table.rows.len();
    let (w, h, left, top, gap) = ((60.0 * cells as f64).clamp(240.0, 720.0), 260.0, 86.0, 50.0, 100.0);
    let label_rows = 16.0 * cells as f64;
    let mut svg = Svg::new(left + figures.len() as f64 * (w + gap), top + h + 56.0 + label_rows);
    let settings = table.index("settings");
    for (index, (name, label)) in figures.iter().enumerate() {
        let column = |s: &str| table.index(&format!("{name}_{s}"));
        let value = |row: &[String], s: &str| column(s).and_then(|i| row[i].parse::<f64>().ok());
        let stats: Vec<Option<Spread>> = table
            .rows
            .iter()
            .map(|r| {
                Some(Spread {
                    n: 0,
                    mean: value(r, "mean")?,
                    sd: value(r, "sd")?,
                    min: value(r, "min")?,
                    max: value(r, "max")?,
                })
            })
            .collect();
        let hi = stats.iter().flatten().map(|s| s.max.max(s.mean + s.sd)).fold(0.0, f64::max);
        let panel = Panel {
            left: left + index as f64 * (w + gap),
            top,
            width: w,
            height: h,
            x: (-0.5, cells as f64 - 0.5),
            y: (0.0, if hi > 0.0 { hi * 1.1 } else { 1.0 }),
        };
        let colour = COLOURS[index % COLOURS.len()];
        for (c, s) in stats.iter().enumerate() {
            let Some(s) = s else { continue };
            let x = c as f64;
            svg.line(panel.map(x, (s.mean - s.sd).max(0.0)), panel.map(x, s.mean + s.sd), colour, 2.0);
            svg.circle(panel.map(x, s.mean), 4.0, colour);
            for v in [s.min, s.max] {
                let (px, py) = panel.map(x, v);
                svg.line((px - 6.0, py), (px + 6.0, py), "#555555", 1.0);
            }
        }
        let cell_ticks: Vec<f64> = (0..cells).map(|c| c as f64).collect();
        panel.axes_with_x_ticks(&mut svg, &cell_ticks, "grid cell", label, label);
    }
    for (c, row) in table.rows.iter().enumerate() {
        let text = settings.map_or(String::new(), |i| row[i].clone());
        svg.text((left, top + h + 56.0 + 16.0 * c as f64), &format!("cell {c}: {text}"), 11.0, "start", 0.0);
    }
    svg.text(
        (left + figures.len() as f64 * (w + gap) / 2.0 - gap / 2.0, 20.0),
        &format!("{title}: mean +- sd over seeds (bars), min and max (marks)"),
        14.0,
        "middle",
        0.0,
    );
    Some(svg.finish())
}
