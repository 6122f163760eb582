//! Absurd numbers on the command line and absurd files in the folders read: every subcommand
//! refuses them as a config's fields are refused, with exit code 2 and a message naming the
//! argument or the file, within a second, before anything is written.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::{Duration, Instant};

use crate::{TempDir, stderr, xtask};

/// Runs `args`, which must be refused: exit code 2 within a second, the first line of standard
/// error holding `names`. The message.
fn refused(args: &[&str], names: &str) -> String {
    let start = Instant::now();
    let o = xtask(args);
    let took = start.elapsed();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
    let first = e.lines().next().unwrap_or_default();
    assert!(first.starts_with("error: ") && first.contains(names), "{args:?}: {names:?} not in {e}");
    assert!(took < Duration::from_secs(1), "{args:?}: refused after {took:?}");
    e
}

/// Every file under `dir` and its bytes (nothing if `dir` does not exist).
fn contents(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut all = BTreeMap::new();
    let Ok(entries) = std::fs::read_dir(dir) else { return all };
    for entry in entries {
        let path = entry.unwrap().path();
        if path.is_dir() {
            for (name, bytes) in contents(&path) {
                all.insert(format!("{}/{name}", path.file_name().unwrap().to_string_lossy()), bytes);
            }
        } else {
            let name = path.file_name().unwrap().to_string_lossy().into_owned();
            // A file made sparse by a test is not read back whole.
            let len = std::fs::metadata(&path).unwrap().len();
            let bytes =
                if len > 1 << 20 { len.to_le_bytes().to_vec() } else { std::fs::read(&path).unwrap() };
            all.insert(name, bytes);
        }
    }
    all
}

/// A file of `len` bytes that takes no room on disk (sparse: zeros), as an absurdly large file
/// stands for.
fn sparse(path: &Path, len: u64) {
    std::fs::File::create(path).unwrap().set_len(len).unwrap();
}

/// A trained gripper learner's results folder, from a short run.
fn trained(tmp: &TempDir, name: &str) -> String {
    let out = tmp.path(name);
    let o = xtask(&["run", "configs/chapter12.ron", "--steps", "50", "--no-figures", "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    out
}

/// Edits the JSON file at `path` with `edit`.
fn edit_json(path: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let mut value: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    edit(&mut value);
    std::fs::write(path, serde_json::to_string(&value).unwrap()).unwrap();
}

#[test]
fn run_refuses_absurd_arguments_and_files_before_it_claims_a_folder() {
    let tmp = TempDir::new("args-run");
    let out = tmp.path("r");
    let run = |more: &[&str], names: &str| {
        let args = [&["run", "configs/chapter12.ron", "--out", &out, "--no-figures"][..], more].concat();
        refused(&args, names);
        assert!(!Path::new(&out).exists(), "{more:?}: nothing written");
    };
    run(&["--threads", "1000000000"], "--threads: 1000000000 is more than the limit of 256");
    run(&["--threads", "0"], "--threads: must be at least 1");
    run(&["--steps", "1000000000"], "--steps: 1000000000: the experiment is estimated to take");
    run(&["--time-budget", "1e300"], "--time-budget: 1.000e300 is more than the limit of 2592000 s");
    run(&["--time-budget=-1"], "--time-budget: -1 must be finite and positive");
    // A checkpoint of chapter 12 every step: 10,000 checkpoints are far past the budget.
    run(
        &["--checkpoint-every", "1"],
        "--checkpoint-every: the run with a checkpoint every 1 steps is estimated",
    );
    run(&["--checkpoint-every", "0"], "--checkpoint-every: must be at least 1");
    // An experiment file larger than any config, and a learner larger than any run writes.
    let big = tmp.path("big.ron");
    sparse(Path::new(&big), 1 << 30);
    let o = refused(&["run", &big, "--out", &out], &big);
    assert!(o.contains("1073741824 bytes is more than the limit of 1048576 bytes"), "{o}");
    assert!(!Path::new(&out).exists());
    let from = tmp.path("from");
    std::fs::create_dir_all(&from).unwrap();
    sparse(&Path::new(&from).join("learner.json"), 3 << 30);
    let e = refused(
        &["run", "configs/chapter12.ron", "--from", &from, "--out", &out],
        &format!("{from}/learner.json: 3221225472 bytes is more than the limit"),
    );
    assert!(e.contains("(2 GiB)"), "{e}");
    assert!(!Path::new(&out).exists());
}

#[test]
fn resume_bounds_the_options_and_the_budget_its_checkpoint_keeps() {
    let tmp = TempDir::new("args-resume");
    let out = tmp.path("r");
    let o = xtask(&[
        "run",
        "configs/chapter12.ron",
        "--steps",
        "200",
        "--time-budget",
        "1",
        "--stop-at-step",
        "50",
        "--no-figures",
        "--out",
        &out,
    ]);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let dir = Path::new(&out);
    let checkpoint = dir.join("checkpoint.json");
    let before = contents(dir);
    let resume = |more: &[&str], names: &str| {
        refused(&[&["resume", &out][..], more].concat(), names);
        assert_eq!(contents(dir), before, "{more:?}: nothing written");
    };
    resume(&["--threads", "100000"], "--threads: 100000 is more than the limit of 256");
    // 150 checkpoints of chapter 12 do not fit the run's budget of 1 s, kept by its checkpoint.
    resume(&["--checkpoint-every", "1"], "--checkpoint-every: the run with a checkpoint every 1 steps");
    // The options a checkpoint keeps, edited by hand, are bounded as the command line's.
    let original = std::fs::read(&checkpoint).unwrap();
    let path = checkpoint.to_string_lossy().into_owned();
    for (field, value, message) in [
        (
            "threads",
            serde_json::json!(1_000_000_000u64),
            "options.threads: 1000000000 is more than the limit of 256",
        ),
        ("time_budget", serde_json::json!(1e300), "options.time_budget: 1.000e300 is more than the limit"),
        ("checkpoint_every", serde_json::json!(0), "options.checkpoint_every: must be at least 1"),
    ] {
        edit_json(&checkpoint, |cp| cp["options"][field] = value);
        let edited = contents(dir);
        refused(&["resume", &out], &format!("{path}: {message}"));
        assert_eq!(contents(dir), edited, "{field}: nothing written");
        std::fs::write(&checkpoint, &original).unwrap();
    }
    // A checkpoint larger than any run writes is not read.
    sparse(&checkpoint, 5 << 30);
    refused(&["resume", &out], &format!("{path}: 5368709120 bytes is more than the limit"));
    assert!(!dir.join("summary.json").exists() && !dir.join(".lock").exists());
}

#[test]
fn feedback_refuses_absurd_corrections_and_learners_before_any_test() {
    let tmp = TempDir::new("args-feedback");
    let run = trained(&tmp, "run");
    let stem = tmp.path("fb");
    let written = || ["json", "svg", "png"].iter().any(|x| Path::new(&format!("{stem}.{x}")).exists());
    let feedback = |dir: &str, corrections: &str, names: &str| {
        refused(&["feedback", dir, "--corrections", corrections, "--out", &stem], names);
        assert!(!written(), "{corrections}: nothing written");
    };
    feedback(&run, "1,1000000000", "--corrections: 1000000000 is more than the limit of 1000");
    feedback(&run, "0,1", "--corrections: must be at least 1");
    feedback(&run, "3,2", "--corrections[1]: 2 does not follow 3 in increasing order");
    feedback(&run, "1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16,17", "--corrections: 17 entries; at most 16");
    // A learner with a million test cylinders: the tests with a thousand corrections each are
    // estimated past the budget.
    let big = tmp.path("big");
    std::fs::create_dir_all(&big).unwrap();
    let learner = Path::new(&big).join("learner.json");
    std::fs::copy(Path::new(&run).join("learner.json"), &learner).unwrap();
    edit_json(&learner, |l| l["config"]["evaluation"]["cylinders"] = serde_json::json!(1_000_000));
    feedback(
        &big,
        "1,1000",
        "--corrections: the test of 1 learner(s) with up to 1000 corrective moves is estimated",
    );
    // A learner file larger than any run writes is not read; nor are two that together are.
    sparse(&learner, 3 << 30);
    feedback(&big, "1,2", &format!("{big}/learner.json: 3221225472 bytes is more than the limit"));
    let other = tmp.path("other");
    std::fs::create_dir_all(&other).unwrap();
    for dir in [&big, &other] {
        sparse(&Path::new(dir).join("learner.json"), 3 << 29);
    }
    let names =
        format!("{other}/learner.json: the learner files of one feedback hold more than the limit of 2 GiB");
    refused(&["feedback", &big, &other, "--out", &stem], &names);
    assert!(!written());
}

#[test]
fn noise_estimates_its_whole_sweep_before_it_runs() {
    let tmp = TempDir::new("args-noise");
    let out = tmp.path("noise");
    let seeds: Vec<String> = (1..=1000).map(|s| s.to_string()).collect();
    let seeds = seeds.join(",");
    let noise = |more: &[&str], names: &str| {
        refused(&[&["noise", "configs/chapter12.ron", "--out", &out][..], more].concat(), names);
        assert!(!Path::new(&out).exists(), "{more:?}: nothing written");
    };
    noise(&["--seeds", &seeds], "--seeds: the sweep of 8 settings x 1000 seeds");
    noise(
        &["--sigmas", "5"],
        "--sigmas: 5: configs/chapter12.ron: world.cameras[0].noise_sigma: 5 is more than",
    );
    // The last setting is checked before the first runs.
    noise(&["--sigmas", "0,0.001", "--pitches", "0.001,10"], "--pitches: 10: configs/chapter12.ron");
    noise(&["--pitches=-1"], "--pitches: -1 must be finite and not negative");
    let big = tmp.path("big.ron");
    sparse(Path::new(&big), 1 << 30);
    refused(&["noise", &big, "--out", &out], &format!("{big}: 1073741824 bytes is more than the limit"));
    assert!(!Path::new(&out).exists());
}

/// A sweep file over chapter 12 with `grid` (RON) and `seeds`.
fn sweep_file(tmp: &TempDir, name: &str, seeds: &str, grid: &str) -> String {
    let path = tmp.path(name);
    std::fs::write(&path, format!("(config: \"configs/chapter12.ron\", seeds: {seeds}, grid: [{grid}])"))
        .unwrap();
    path
}

#[test]
fn sweep_bounds_its_grid_seeds_shards_and_jobs_before_it_makes_a_cell() {
    let tmp = TempDir::new("args-sweep");
    let out = tmp.path("sweep");
    let axis = "(fields: [\"network.cutoff\"], values: [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9])";
    // Ten axes of ten values: ten billion cells, refused before a cell is made.
    let huge = sweep_file(&tmp, "huge.ron", "(1, 1)", &[axis; 10].join(", "));
    let small = sweep_file(&tmp, "small.ron", "(1, 2)", axis);
    let forever = sweep_file(&tmp, "forever.ron", "(0, 18446744073709551615)", axis);
    let sweep = |args: &[&str], names: &str| {
        refused(&[&["sweep"][..], args, &["--out", &out]].concat(), names);
        assert!(!Path::new(&out).exists(), "{args:?}: nothing written");
    };
    sweep(&[&huge], "grid: 10000000000 cells x 1 seeds is more than the limit of 100000 runs");
    sweep(&[&forever], "seeds: 10 cells x 18446744073709551615 seeds is more than the limit");
    sweep(&[&small, "--jobs", "100000"], "--jobs: 100000 is more than the limit of 256");
    sweep(&[&small, "--jobs", "0"], "--jobs: must be at least 1");
    sweep(&[&small, "--shard", "0/1000000000"], "--shard: \"0/1000000000\": 1000000000 shards is more than");
    sweep(&[&small, "--shard", "3/2"], "--shard: \"3/2\" must be i/n with 0 <= i < n");
    // 90,000 runs (within the limit on runs): their time together is estimated, and refused.
    let long = sweep_file(&tmp, "long.ron", "(1, 9000)", axis);
    sweep(&[&long], "--time-budget: 90000 runs on");
    sweep(&[&small, "--time-budget", "nan"], "--time-budget");
    let big = tmp.path("big.ron");
    sparse(Path::new(&big), 1 << 30);
    sweep(&[&big], &format!("{big}: 1073741824 bytes is more than the limit"));
}

#[test]
fn merge_bounds_the_shards_files() {
    let tmp = TempDir::new("args-merge");
    let out = tmp.path("merged");
    let shard = tmp.path("shard");
    let runs = Path::new(&shard).join("runs");
    std::fs::create_dir_all(&runs).unwrap();
    let sweep_json = Path::new(&shard).join("sweep.json");
    let axis = serde_json::json!({ "fields": ["network.cutoff"], "values": [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9] });
    let write_sweep = |axes: usize| {
        let sweep = serde_json::json!({ "config": "configs/chapter12.ron", "seeds": [1, 1], "grid": vec![axis.clone(); axes] });
        std::fs::write(&sweep_json, sweep.to_string()).unwrap();
    };
    let merge = |names: &str| {
        refused(&["merge", &shard, "--out", &out], names);
        assert!(!Path::new(&out).exists(), "{names}: nothing written");
    };
    // A sweep of ten billion runs is refused before its cells are made.
    write_sweep(10);
    merge("sweep.json: grid: 10000000000 cells x 1 seeds is more than the limit of 100000 runs");
    write_sweep(1);
    let run = |cell: usize| {
        serde_json::json!({ "cell": cell, "seed": 1, "settings": [], "figures": { "position_m": 0.01 } })
            .to_string()
    };
    std::fs::write(runs.join("cell0-seed1.json"), run(0)).unwrap();
    std::fs::write(runs.join("cell99-seed1.json"), run(99)).unwrap();
    merge("cell99-seed1.json: cell 99 seed 1 is not a run of the sweep's 10 cells and seeds 1 to 1");
    std::fs::remove_file(runs.join("cell99-seed1.json")).unwrap();
    sparse(&runs.join("cell1-seed1.json"), 1 << 30);
    merge("cell1-seed1.json: 1073741824 bytes is more than the limit of 1048576 bytes");
    for c in 1..12 {
        std::fs::write(runs.join(format!("cell{c}-seed1.json")), run(c % 10)).unwrap();
    }
    merge("more run files than the sweep's 10 runs");
    sparse(&sweep_json, 1 << 30);
    merge(&format!("{}: 1073741824 bytes is more than the limit", sweep_json.display()));
}

#[test]
fn report_bounds_what_it_reads() {
    let tmp = TempDir::new("args-report");
    let page = tmp.path("page.html");
    let dir = tmp.path("run");
    std::fs::create_dir_all(&dir).unwrap();
    let summary = Path::new(&dir).join("summary.json");
    let metrics = Path::new(&dir).join("metrics.csv");
    std::fs::write(&summary, r#"{"name": "x", "seed": 1, "final": {"position_pct_of_workspace": 1.0}}"#)
        .unwrap();
    std::fs::write(&metrics, "step,position_pct\n0,2\n100,1\n").unwrap();
    let report = |names: &str| {
        refused(&["report", &dir, "--out", &page], names);
        assert!(!Path::new(&page).exists(), "{names}: nothing written");
    };
    sparse(&metrics, 3 << 30);
    report(&format!("{}: 3221225472 bytes is more than the limit", metrics.display()));
    std::fs::write(&metrics, "step,position_pct\n0,2\n100,1\n").unwrap();
    let text = std::fs::read(&summary).unwrap();
    sparse(&summary, 3 << 30);
    report(&format!("{}: 3221225472 bytes is more than the limit", summary.display()));
    std::fs::write(&summary, text).unwrap();
    // A figure too large to place inline is left out with a note; the page is written.
    sparse(&Path::new(&dir).join("fig12_7.svg"), 3 << 30);
    let start = Instant::now();
    let o = xtask(&["report", &dir, "--out", &page]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(start.elapsed() < Duration::from_secs(1));
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains("fig12_7.svg holds 3221225472 bytes, more than the 64 MiB"), "{html}");
}

#[test]
fn analyse_refuses_absurd_arguments_and_learners_before_it_analyses() {
    let tmp = TempDir::new("args-analyse");
    let run = trained(&tmp, "run");
    let written = |dir: &str| {
        std::fs::read_dir(dir)
            .unwrap()
            .any(|e| e.unwrap().file_name().to_string_lossy().starts_with("analysis"))
    };
    let analyse = |dir: &str, more: &[&str], names: &str| {
        refused(&[&["analyse", dir][..], more].concat(), names);
        assert!(!written(dir), "{more:?}: nothing written");
    };
    analyse(&run, &["--h", "5"], "--h: 5 is more than the limit of 0.1 rad");
    analyse(&run, &["--h", "0"], "--h: 0 must be finite and positive");
    analyse(
        &run,
        &["--worst", "18446744073709551615"],
        "--worst: 18446744073709551615 is more than the limit of 10000",
    );
    // A learner with a million test cylinders of a thousand corrections each.
    let big = tmp.path("big");
    std::fs::create_dir_all(&big).unwrap();
    let learner = Path::new(&big).join("learner.json");
    std::fs::copy(Path::new(&run).join("learner.json"), &learner).unwrap();
    edit_json(&learner, |l| {
        l["config"]["evaluation"]["cylinders"] = serde_json::json!(1_000_000);
        l["config"]["evaluation"]["corrections"] = serde_json::json!(1000);
    });
    let path = learner.to_string_lossy().into_owned();
    analyse(
        &big,
        &[],
        &format!("{path}: the analysis of every leaf and of 1000000 test cylinders is estimated"),
    );
    sparse(&learner, 3 << 30);
    analyse(&big, &[], &format!("{path}: 3221225472 bytes is more than the limit"));
}
