//! A config that checks runs to its end: every experiment file of the project's own hostile
//! corpus (the fuzzer's minimised corpus, the malformed files of `tests/data/invalid-configs/`
//! and the experiments of `configs/`) either is refused by the check or, shortened as the
//! fuzzer shortens it (20 steps, or 20 past its last change of the world; 10 test cylinders),
//! runs to its end without an error.

use std::path::{Path, PathBuf};

use experiment::{Experiment, run};

/// Steps and test cylinders of the shortened run (as the fuzz target's).
const STEPS: usize = 20;
const CYLINDERS: usize = 10;

fn files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
}

#[test]
fn every_config_of_the_corpus_that_checks_runs_to_its_end() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut corpus = files(&root.join("fuzz/corpus/config"));
    corpus.extend(files(&root.join("tests/data/invalid-configs")));
    corpus.extend(
        files(&root.join("configs")).into_iter().filter(|p| p.extension().is_some_and(|e| e == "ron")),
    );
    assert!(corpus.len() > 1000, "{} files", corpus.len());
    let (mut checked, mut failed) = (0, Vec::new());
    for file in &corpus {
        let Ok(text) = std::fs::read_to_string(file) else { continue };
        let Ok(experiment) = Experiment::from_ron(&text, file) else { continue };
        let mut short = experiment.config().clone();
        // A run with changes of the world keeps them: it is shortened to a few steps past the last.
        let last_change = short.changes.iter().map(|c| c.at_step).max().unwrap_or(0);
        short.steps = short.steps.min(last_change + STEPS);
        short.evaluation.cylinders = short.evaluation.cylinders.min(CYLINDERS);
        short.figures.snapshots.retain(|&s| s <= short.steps);
        let short = short.check().unwrap_or_else(|e| panic!("{}: shortened: {e}", file.display()));
        checked += 1;
        if let Err(e) = run(&short, &mut |_| {}) {
            failed.push(format!("{}: {e}", file.display()));
        }
    }
    eprintln!("{checked} of {} files check; {} of them fail to run", corpus.len(), failed.len());
    assert!(checked > 100, "only {checked} files check");
    assert!(failed.is_empty(), "configs that check but do not run:\n{}", failed.join("\n"));
}
