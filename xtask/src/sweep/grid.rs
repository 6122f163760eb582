//! The grid of a sweep: its cells, the part of them a shard runs, and setting a config field
//! by its path.

use crate::Failure;

use super::{Axis, MAX_RUNS};

/// The grid's cells: for each, the value index of every axis (row-major, the last axis fastest).
pub(super) fn cells(grid: &[Axis]) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new()];
    for axis in grid {
        out = out
            .into_iter()
            .flat_map(|c| {
                (0..axis.values.len()).map(move |v| {
                    let mut c = c.clone();
                    c.push(v);
                    c
                })
            })
            .collect();
    }
    out
}

/// Parses `i/n`: 0 <= i < n, n at most [`MAX_RUNS`] (a sweep has no more runs to share).
pub(super) fn shard(text: &str) -> Result<(usize, usize), Failure> {
    let bad = || Failure::Input(format!("--shard: {text:?} must be i/n with 0 <= i < n"));
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if n == 0 || i >= n {
        return Err(bad());
    }
    if n > MAX_RUNS {
        return Err(Failure::Input(format!(
            "--shard: {text:?}: {n} shards is more than the limit of {MAX_RUNS} (the most runs a sweep may hold)"
        )));
    }
    Ok((i, n))
}

/// Sets `path` (`a.b[2].c`) in `value` to `new`.
pub(super) fn set_path(
    value: &mut serde_json::Value,
    path: &str,
    new: serde_json::Value,
) -> Result<(), String> {
    let mut here = value;
    let mut parts = Vec::new();
    for segment in path.split('.') {
        let (name, rest) = segment.split_once('[').map_or((segment, ""), |(n, r)| (n, r));
        parts.push(Step::Field(name.to_owned()));
        for index in rest.split('[') {
            if index.is_empty() {
                continue;
            }
            let i: usize =
                index.trim_end_matches(']').parse().map_err(|_| format!("{path}: bad index {index:?}"))?;
            parts.push(Step::Index(i));
        }
    }
    for step in &parts {
        here = match step {
            Step::Field(name) => here
                .as_object_mut()
                .and_then(|o| o.get_mut(name))
                .ok_or_else(|| format!("{path}: no field {name:?}"))?,
            Step::Index(i) => here
                .as_array_mut()
                .and_then(|a| a.get_mut(*i))
                .ok_or_else(|| format!("{path}: no entry [{i}]"))?,
        };
    }
    *here = new;
    Ok(())
}

enum Step {
    Field(String),
    Index(usize),
}
