//! The merge of a sweep's shards: every run found, grouped by grid cell, into `sweep.csv` (mean,
//! standard deviation, minimum and maximum of every final figure) and `sweep-summary.json`.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::{Merge, RunResult, SweepFile, cells};
use crate::Failure;
use crate::files::write_atomic;
use crate::report::Spread;
use crate::svg::to_png;

impl Merge {
    pub fn run(&self) -> Result<(), Failure> {
        merge(&self.dirs, &self.out)?;
        eprintln!("results in {}", self.out.join("sweep.csv").display());
        Ok(())
    }
}

/// The largest `sweep.json` read (a sweep file's JSON text, which is at most
/// `MAX_SWEEP_FILE_BYTES` as RON).
const MAX_SWEEP_JSON_BYTES: u64 = 16 << 20;
/// The largest `runs/cellC-seedS.json` read (a run writes some hundred bytes).
const MAX_RUN_FILE_BYTES: u64 = 1 << 20;
/// The most the run files of one merge may hold together.
const MAX_RUN_FILES_BYTES: u64 = 1 << 30;
/// The most final figures a run may name (a run names some tens).
const MAX_FIGURES: usize = 256;

/// Gathers the runs of `dirs` (one sweep's shards) into `out/sweep.csv` and `out/sweep.json`.
/// Every file is bounded: in size before it is read, the sweep in runs as a sweep file is, each
/// run in its cell, seed and figures.
pub(super) fn merge(dirs: &[PathBuf], out: &Path) -> Result<(), Failure> {
    let mut sweep: Option<SweepFile> = None;
    let mut runs: BTreeMap<(usize, u64), RunResult> = BTreeMap::new();
    let mut read_bytes = 0u64;
    for dir in dirs {
        let path = dir.join("sweep.json");
        let text = crate::report::read_at_most(&path, MAX_SWEEP_JSON_BYTES)?;
        let this: SweepFile =
            serde_json::from_str(&text).map_err(|e| Failure::Input(format!("{}: {e}", path.display())))?;
        if sweep.as_ref().is_some_and(|s| *s != this) {
            return Err(Failure::Input(format!(
                "{}: another sweep than {}",
                dir.display(),
                dirs[0].display()
            )));
        }
        let expected = this.check_size(&path)?;
        let (cells, first, last) = (cells(&this.grid).len(), this.seeds.0, this.seeds.1);
        sweep = Some(this);
        let runs_dir = dir.join("runs");
        let entries = std::fs::read_dir(&runs_dir)
            .map_err(|e| Failure::Input(format!("{}: {e}", runs_dir.display())))?;
        // The names first: a folder of more run files than the sweep has runs is refused before
        // any is read.
        let mut files = Vec::new();
        for entry in entries {
            let p = entry.map_err(|e| Failure::Input(format!("{}: {e}", runs_dir.display())))?.path();
            if p.extension().is_none_or(|x| x != "json") {
                continue;
            }
            if files.len() as u64 >= expected {
                return Err(Failure::Input(format!(
                    "{}: more run files than the sweep's {expected} runs",
                    runs_dir.display()
                )));
            }
            files.push(p);
        }
        files.sort();
        for p in files {
            let text = crate::report::read_at_most(&p, MAX_RUN_FILE_BYTES)?;
            read_bytes += text.len() as u64;
            if read_bytes > MAX_RUN_FILES_BYTES {
                return Err(Failure::Input(format!(
                    "{}: the run files of the folders given hold more than the limit of {} bytes together",
                    p.display(),
                    MAX_RUN_FILES_BYTES
                )));
            }
            let r: RunResult =
                serde_json::from_str(&text).map_err(|e| Failure::Input(format!("{}: {e}", p.display())))?;
            if r.cell >= cells || !(first..=last).contains(&r.seed) {
                return Err(Failure::Input(format!(
                    "{}: cell {} seed {} is not a run of the sweep's {cells} cells and seeds {first} to {last}",
                    p.display(),
                    r.cell,
                    r.seed
                )));
            }
            if r.figures.len() > MAX_FIGURES {
                return Err(Failure::Input(format!(
                    "{}: figures: {} is more than the limit of {MAX_FIGURES}",
                    p.display(),
                    r.figures.len()
                )));
            }
            runs.insert((r.cell, r.seed), r);
        }
    }
    let sweep = sweep.expect("at least one folder");
    let cells = cells(&sweep.grid);
    let seeds = sweep.seeds.1 - sweep.seeds.0 + 1;
    let expected = cells.len() as u64 * seeds;
    if (runs.len() as u64) != expected {
        return Err(Failure::Input(format!(
            "{} of the sweep's {expected} runs found in the folders given: a shard is missing or unfinished",
            runs.len()
        )));
    }
    let names: Vec<String> = {
        let mut n: Vec<String> = runs.values().flat_map(|r| r.figures.keys().cloned()).collect();
        n.sort();
        n.dedup();
        n
    };
    if names.len() > MAX_FIGURES {
        return Err(Failure::Input(format!(
            "the runs name {} final figures together, more than the limit of {MAX_FIGURES}",
            names.len()
        )));
    }
    let mut csv = String::from("cell,settings,runs");
    for n in &names {
        let _ = write!(csv, ",{n}_mean,{n}_sd,{n}_min,{n}_max");
    }
    csv.push('\n');
    let mut json_cells = Vec::new();
    for (c, cell) in cells.iter().enumerate() {
        let mine: Vec<&RunResult> = runs.range((c, 0)..=(c, u64::MAX)).map(|(_, r)| r).collect();
        let settings = sweep.settings(cell).join("; ");
        let _ = write!(csv, "{c},\"{}\",{}", settings.replace('"', "'"), mine.len());
        let mut stats = BTreeMap::new();
        for n in &names {
            let v: Vec<f64> = mine.iter().filter_map(|r| r.figures.get(n).copied()).collect();
            let Spread { mean, sd, min, max, .. } = Spread::of(&v).unwrap_or(Spread {
                n: 0,
                mean: f64::NAN,
                sd: f64::NAN,
                min: f64::NAN,
                max: f64::NAN,
            });
            let _ = write!(csv, ",{mean},{sd},{min},{max}");
            stats.insert(n.clone(), serde_json::json!({ "mean": mean, "sd": sd, "min": min, "max": max }));
        }
        csv.push('\n');
        json_cells.push(serde_json::json!({ "cell": c, "settings": sweep.settings(cell), "runs": mine.len(), "figures": stats }));
    }
    std::fs::create_dir_all(out).map_err(|e| Failure::Other(format!("{}: {e}", out.display())))?;
    write_atomic(&out.join("sweep.csv"), csv.as_bytes())?;
    let table = crate::report::Table::parse(&csv, &out.join("sweep.csv"))?;
    if let Some(svg) = crate::report::sweep_figure(&table, &sweep.config.display().to_string()) {
        write_atomic(&out.join("sweep.svg"), svg.as_bytes())?;
        let png = to_png(&svg, 1.5).map_err(|e| Failure::Other(format!("sweep.png: {e}")))?;
        write_atomic(&out.join("sweep.png"), &png)?;
    }
    let json = serde_json::json!({ "sweep": sweep, "cells": json_cells });
    let text = serde_json::to_string_pretty(&json).map_err(|e| Failure::Other(e.to_string()))?;
    write_atomic(&out.join("sweep-summary.json"), text.as_bytes())
}
