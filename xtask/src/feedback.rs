//! `cargo xtask feedback DIR...`: closed-loop feedback at test. For each results folder's
//! trained gripper learner, the test errors after K = 1, 2, 3, 5, 10 (or `--corrections`)
//! corrective moves, as `feedback.json` and a figure of error against K on log scales, one
//! line per folder (the book's learner beside ours, say).

use std::path::PathBuf;

use experiment::CorrectionsError;

use crate::Failure;
use crate::files::write_atomic;
use crate::svg::{COLOURS, Panel, Svg, decades, to_png};

/// `cargo xtask feedback RESULTS_DIR... --out STEM`.
#[derive(Debug, clap::Args)]
pub struct Feedback {
    /// Results folders, each holding a gripper run's `learner.json`.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Numbers of corrective moves, increasing.
    #[arg(long, value_delimiter = ',', default_values_t = [1, 2, 3, 5, 10])]
    corrections: Vec<usize>,
    /// Output path without extension: STEM.json, STEM.svg and STEM.png are written.
    #[arg(long, default_value = "feedback")]
    out: PathBuf,
}

/// One folder's errors.
#[derive(serde::Serialize)]
struct Series {
    dir: String,
    name: String,
    seed: u64,
    by_corrections: Vec<CorrectionsError>,
}

/// The most the learner files of one feedback may hold together (they are held at once):
/// what one checked experiment's may.
const MAX_TOTAL_BYTES: u64 = experiment::limits::MAX_STATE_FILE_BYTES;

impl Feedback {
    pub fn run(&self) -> Result<(), Failure> {
        // Everything is checked before any test: the numbers of corrections, the files' sizes,
        // the learners, and the time of all the tests together.
        let limits = |e: experiment::ConfigError| Failure::Input(e.to_string());
        experiment::limits::check_corrections_list("--corrections", &self.corrections).map_err(limits)?;
        let mut total = 0u64;
        for dir in &self.dirs {
            let (path, size) = crate::analyse::saved_file(dir)?;
            crate::report::check_size(&path, size, experiment::limits::MAX_STATE_FILE_BYTES)?;
            total = total.saturating_add(size);
            if total > MAX_TOTAL_BYTES {
                return Err(Failure::Input(format!(
                    "{}: the learner files of one feedback hold more than the limit of {} together",
                    path.display(),
                    crate::report::shown_bytes(MAX_TOTAL_BYTES)
                )));
            }
        }
        let k_max = self.corrections.iter().copied().max().unwrap_or(1);
        let mut learners = Vec::new();
        let mut seconds = 0.0;
        for dir in &self.dirs {
            let (path, saved) = crate::analyse::load_from(dir)?;
            let (experiment, learner) =
                saved.restore().map_err(|e| Failure::Input(format!("{}: {e}", path.display())))?;
            let config = experiment.config();
            seconds += experiment::limits::test_seconds(config, k_max)
                + experiment::limits::calibration_seconds(config);
            learners.push((dir, experiment, learner));
        }
        experiment::limits::check_seconds(
            "--corrections",
            &format!("the test of {} learner(s) with up to {k_max} corrective moves", self.dirs.len()),
            seconds,
            experiment::limits::Budget::default(),
        )
        .map_err(limits)?;
        let mut series = Vec::new();
        for (dir, experiment, learner) in learners {
            let by_corrections =
                experiment::corrections_errors(&experiment, &learner, &self.corrections, None).map_err(
                    |e| match e {
                        experiment::RunError::Options(e) => Failure::Input(format!("--{e}")),
                        e => Failure::Other(format!("{}: {e}", dir.display())),
                    },
                )?;
            for c in &by_corrections {
                eprintln!(
                    "{} (seed {}): K = {}: {:.4} % / {:.3} deg (median {:.5} %, 95 % of the error in {:.1} % of the cylinders)",
                    experiment.config().name,
                    experiment.config().seed,
                    c.corrections,
                    c.position_pct_of_workspace,
                    c.orientation_deg.unwrap_or(f64::NAN),
                    c.median_position_pct,
                    100.0 * c.share_carrying_95pct
                );
            }
            series.push(Series {
                dir: dir.display().to_string(),
                name: experiment.config().name.clone(),
                seed: experiment.config().seed,
                by_corrections,
            });
        }
        let json = serde_json::to_string_pretty(&series).map_err(|e| Failure::Other(e.to_string()))?;
        let with = |ext: &str| {
            let mut p = self.out.clone().into_os_string();
            p.push(ext);
            PathBuf::from(p)
        };
        write_atomic(&with(".json"), json.as_bytes())?;
        let svg = figure(&series);
        write_atomic(&with(".svg"), svg.as_bytes())?;
        let png = to_png(&svg, 2.0).map_err(|e| Failure::Other(format!("png: {e}")))?;
        write_atomic(&with(".png"), &png)
    }
}

/// Which error of a [`CorrectionsError`] a panel shows.
type Measure = fn(&CorrectionsError) -> Option<f64>;

/// Error against K on log-log axes: positioning error (% of the workspace) and orientation
/// error (degrees), one line per series.
fn figure(series: &[Series]) -> String {
    let (w, h, left, top, gap) = (380.0, 300.0, 80.0, 50.0, 90.0);
    let mut svg = Svg::new(left + 2.0 * (w + gap), top + h + 60.0 + 16.0 * series.len() as f64);
    let k_max = series.iter().flat_map(|s| s.by_corrections.iter().map(|c| c.corrections)).max().unwrap_or(1);
    let x = (0.0, (k_max as f64).log10().max(0.1) * 1.05);
    let panel_of = |index: usize, values: &mut dyn Iterator<Item = f64>| Panel {
        left: left + index as f64 * (w + gap),
        top,
        width: w,
        height: h,
        x,
        y: decades(values),
    };
    let parts: [(&str, &str, Measure); 2] = [
        ("positioning error (% of workspace length)", "positioning error", |c| {
            Some(c.position_pct_of_workspace)
        }),
        ("orientation error (degrees)", "orientation error", |c| c.orientation_deg),
    ];
    for (index, (label, title, value)) in parts.iter().enumerate() {
        let panel =
            panel_of(index, &mut series.iter().flat_map(|s| s.by_corrections.iter().filter_map(value)));
        for (i, s) in series.iter().enumerate() {
            let pts: Vec<_> = s
                .by_corrections
                .iter()
                .filter_map(|c| {
                    value(c)
                        .filter(|v| *v > 0.0)
                        .map(|v| panel.map((c.corrections as f64).log10(), v.log10()))
                })
                .collect();
            let colour = COLOURS[i % COLOURS.len()];
            svg.polyline(&pts, colour, 1.8);
            for p in &pts {
                svg.circle(*p, 3.0, colour);
            }
        }
        // Log axes: the frame, decade ticks on y, the K values on x.
        svg.rect(panel.left, panel.top, panel.width, panel.height, "black");
        let mut d = panel.y.0;
        while d <= panel.y.1 + 1e-9 {
            let (px, py) = panel.map(panel.x.0, d);
            svg.line((px - 4.0, py), (px, py), "black", 1.0);
            svg.text((px - 6.0, py + 3.5), &format!("{}", 10f64.powf(d)), 10.0, "end", 0.0);
            d += 1.0;
        }
        let ks: Vec<usize> =
            series.first().map_or(Vec::new(), |s| s.by_corrections.iter().map(|c| c.corrections).collect());
        for k in ks {
            let (px, py) = panel.map((k as f64).log10(), panel.y.0);
            svg.line((px, py), (px, py + 4.0), "black", 1.0);
            svg.text((px, py + 15.0), &k.to_string(), 10.0, "middle", 0.0);
        }
        svg.text(
            (panel.left + w / 2.0, top + h + 32.0),
            "corrective moves K (log scale)",
            11.0,
            "middle",
            0.0,
        );
        svg.text((panel.left - 42.0, top + h / 2.0), &format!("{label}, log scale"), 11.0, "middle", -90.0);
        svg.text((panel.left + w / 2.0, top - 8.0), title, 12.0, "middle", 0.0);
    }
    for (i, s) in series.iter().enumerate() {
        let y = top + h + 56.0 + 16.0 * i as f64;
        svg.line((left, y - 4.0), (left + 24.0, y - 4.0), COLOURS[i % COLOURS.len()], 2.0);
        svg.text((left + 30.0, y), &format!("{} (seed {})", s.name, s.seed), 11.0, "start", 0.0);
    }
    svg.text(
        (left + w + gap / 2.0, 20.0),
        "Closed-loop feedback at test: mean errors after K corrective moves (gain 1)",
        14.0,
        "middle",
        0.0,
    );
    svg.finish()
}
