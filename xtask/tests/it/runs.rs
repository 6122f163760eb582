//! Runs through the command line: deterministic results, the folder kept, URDF, analysis.

use std::path::Path;

use crate::{TempDir, stderr, xtask};

#[test]
fn the_same_seed_gives_byte_identical_metrics() {
    let tmp = TempDir::new("determinism");
    let (a, b) = (tmp.path("a"), tmp.path("b"));
    for out in [&a, &b] {
        let o = xtask(&["run", "configs/chapter12.ron", "--steps", "500", "--seed", "7", "--out", out]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let read = |dir: &str, f: &str| std::fs::read(Path::new(dir).join(f)).unwrap();
    assert_eq!(read(&a, "metrics.csv"), read(&b, "metrics.csv"));
    let csv = String::from_utf8(read(&a, "metrics.csv")).unwrap();
    assert!(csv.starts_with("step,total_moves,position_m,position_pct,orientation_deg,"));
    assert_eq!(csv.lines().count(), 1 + 6, "header and tests at steps 0, 100, ..., 500");
    let summary: serde_json::Value = serde_json::from_slice(&read(&a, "summary.json")).unwrap();
    assert_eq!(summary["seed"], 7);
    assert!(summary["final"]["position_m"].as_f64().unwrap() > 0.0);
    assert!(summary["wall_time_s"].as_f64().is_some());
    for fig in ["fig12_5", "fig12_6", "fig12_7"] {
        for ext in ["svg", "png"] {
            assert!(Path::new(&a).join(format!("{fig}.{ext}")).is_file(), "{fig}.{ext}");
        }
    }
}

#[test]
fn an_existing_results_folder_is_not_overwritten() {
    let tmp = TempDir::new("exists");
    let out = tmp.path("r");
    std::fs::create_dir_all(&out).unwrap();
    let o = xtask(&["run", "configs/chapter12.ron", "--steps", "10", "--out", &out, "--no-figures"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert!(std::fs::read_dir(&out).unwrap().next().is_none(), "nothing written");
    let o =
        xtask(&["run", "configs/chapter12.ron", "--steps", "10", "--out", &out, "--no-figures", "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The same experiment and seed again replace their own results, without --force.
    let o = xtask(&["run", "configs/chapter12.ron", "--steps", "20", "--out", &out, "--no-figures"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let metrics = std::fs::read_to_string(Path::new(&out).join("metrics.csv")).unwrap();
    assert!(metrics.lines().last().unwrap().starts_with("20,"), "{metrics}");
    // Another seed's run, or a file no run writes, keeps the folder as it is.
    let o = xtask(&["run", "configs/chapter12.ron", "--steps", "10", "--seed", "2", "--out", &out]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("holds the results of chapter12 seed 1"), "{}", stderr(&o));
    std::fs::write(Path::new(&out).join("notes.txt"), "mine").unwrap();
    let o = xtask(&["run", "configs/chapter12.ron", "--steps", "10", "--out", &out]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("holds notes.txt, which no run writes"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(Path::new(&out).join("metrics.csv")).unwrap(), metrics);
}

/// The corpus of malformed experiment files in `tests/data/invalid-configs/`: each file's first
/// line says what the error must read after the file's path. Every one exits with code 2 and
/// writes nothing.

#[test]
fn urdf_is_written() {
    let tmp = TempDir::new("urdf");
    let out = tmp.path("arm.urdf");
    let o = xtask(&["urdf", "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains(r#"<joint name="beta2" type="revolute">"#));
}

#[test]
fn analyse_reports_every_leaf_of_a_trained_learner() {
    let tmp = TempDir::new("analyse");
    let out = tmp.path("run");
    let o = xtask(&["run", "configs/chapter12.ron", "--steps", "2000", "--no-figures", "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(Path::new(&out).join("learner.json").is_file());
    let o = xtask(&["analyse", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("504 leaves analysed"), "{table}");
    for row in ["cond(A)", "cond(A J)", "|A - J+| / |J+|", "rho(I - A J)", "eig(A J): real part"] {
        assert!(table.contains(row), "{row} missing:\n{table}");
    }
    for f in ["analysis.txt", "analysis.csv", "analysis.json", "analysis.svg", "analysis.png"] {
        assert!(Path::new(&out).join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(Path::new(&out).join("analysis.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 504);
    // Trained, most local maps contract: the eigenvalues of A J gather near 1.
    let leaves: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(Path::new(&out).join("analysis.json")).unwrap())
            .unwrap();
    let rho: Vec<f64> =
        leaves.as_array().unwrap().iter().map(|l| l["contraction"].as_f64().unwrap()).collect();
    let contracting = rho.iter().filter(|&&r| r < 1.0).count();
    assert!(contracting > 400, "{contracting} of 504 leaves contract");
    // The wins of the leaves add up to the test set.
    let wins: u64 = leaves.as_array().unwrap().iter().map(|l| l["wins"].as_u64().unwrap()).sum();
    assert_eq!(wins, 1000);
    // A checkpoint serves as well.
    let stopped = tmp.path("stopped");
    let o = xtask(&[
        "run",
        "configs/chapter12.ron",
        "--steps",
        "2000",
        "--stop-at-step",
        "700",
        "--out",
        &stopped,
    ]);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let o = xtask(&["analyse", &stopped]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("504 leaves analysed"));
    // A folder with neither, or no folder, is refused with exit code 2.
    std::fs::create_dir_all(tmp.path("empty")).unwrap();
    let o = xtask(&["analyse", &tmp.path("empty")]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("holds neither learner.json nor checkpoint.json"), "{}", stderr(&o));
    let o = xtask(&["analyse", &tmp.path("nothing-here")]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a results folder"), "{}", stderr(&o));
}

#[test]
fn a_beyond_run_reports_errors_by_corrections_and_feedback_draws_them() {
    let tmp = TempDir::new("beyond");
    let out = tmp.path("run");
    let o = xtask(&["run", "configs/beyond.ron", "--steps", "1000", "--no-figures", "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(Path::new(&out).join("summary.json")).unwrap())
            .unwrap();
    let by = summary["final"]["by_corrections"].as_array().unwrap();
    let ks: Vec<u64> = by.iter().map(|k| k["corrections"].as_u64().unwrap()).collect();
    assert_eq!(ks, [1, 2, 3, 5, 10]);
    for k in by {
        for key in [
            "position_m",
            "position_pct_of_workspace",
            "orientation_deg",
            "median_position_pct",
            "share_carrying_95pct",
        ] {
            assert!(k[key].as_f64().is_some_and(f64::is_finite), "{key}: {k}");
        }
    }
    let ends = &summary["special_end"];
    assert_eq!(ends["rule"], "learned");
    // A start of 200 calibration postures (measured: 96 %); 1000 steps watch 2000 moves, short
    // of the first fit to training's own moves.
    assert!(ends["agreement_with_branch"].as_f64().unwrap() > 0.95, "{ends}");
    assert_eq!(ends["fits"], serde_json::json!([]));
    assert_eq!(ends["training_moves_watched"], 2000);
    assert_eq!(ends["learned_from"], "calibration, then training moves");
    let calibration = ends["calibration_moves"].as_u64().unwrap();
    assert!((200..1000).contains(&calibration), "{ends}");
    assert_eq!(summary["budget"]["calibration_moves"], ends["calibration_moves"]);
    assert_eq!(summary["budget"]["by_phase"]["training"], 2000);
    assert_eq!(summary["budget"]["total_moves"], calibration + 2000);
    let csv = std::fs::read_to_string(Path::new(&out).join("metrics.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.ends_with(",position_pct_k10,orientation_deg_k10,median_position_pct_k10"), "{header}");
    assert!(csv.lines().skip(1).all(|l| l.split(',').count() == header.split(',').count()));
    let stem = tmp.path("feedback");
    let o = xtask(&["feedback", &out, "--corrections", "1,3,10", "--out", &stem]);
    assert!(o.status.success(), "{}", stderr(&o));
    let fb: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{stem}.json")).unwrap()).unwrap();
    // The same learner and test set: the same errors as the run's own report.
    assert_eq!(fb[0]["by_corrections"][2]["position_m"], by[4]["position_m"]);
    assert!(Path::new(&format!("{stem}.png")).is_file());
    let o = xtask(&["feedback", &out, "--corrections", "3,1", "--out", &stem]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn the_noise_sweep_writes_the_learner_beside_the_floor() {
    let tmp = TempDir::new("noise");
    let out = tmp.path("noise");
    let o =
        xtask(&["noise", "configs/chapter12.ron", "--sigmas", "0.0075", "--pitches", "0.01", "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(Path::new(&out).join("noise.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 2);
    assert_eq!((rows[0][0], rows[1][0]), ("sigma", "pitch"));
    let ratio: f64 = rows[0][9].parse().unwrap();
    assert!(ratio > 0.5 && ratio < 2.0, "{csv}");
    assert!(Path::new(&out).join("noise.png").is_file());
    let o = xtask(&["noise", "--pitches", "0", "--out", &out]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn a_run_from_a_trained_learner_adapts_and_reports_it() {
    let tmp = TempDir::new("from");
    let trained = tmp.path("trained");
    let o = xtask(&["run", "configs/chapter12.ron", "--no-figures", "--out", &trained]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = tmp.path("adapted");
    let o = xtask(&["run", "configs/adapt_forearm.ron", "--from", &trained, "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(Path::new(&out).join("summary.json")).unwrap())
            .unwrap();
    let a = &summary["adaptation"][0];
    for key in ["at_step", "change", "error_before", "error_after", "recovery_steps"] {
        assert!(!a[key].is_null(), "{key}: {a}");
    }
    assert!(a["error_after"].as_f64().unwrap() > a["error_before"].as_f64().unwrap());
    let csv = std::fs::read_to_string(Path::new(&out).join("metrics.csv")).unwrap();
    assert!(csv.lines().next().unwrap().ends_with(",world"));
    assert!(Path::new(&out).join("adaptation.png").is_file());
    // Another network cannot be continued.
    let flat = tmp.path("flat");
    let o = xtask(&["run", "configs/flat.ron", "--steps", "100", "--no-figures", "--out", &flat]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = xtask(&["run", "configs/adapt_forearm.ron", "--from", &flat, "--out", &tmp.path("bad")]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!Path::new(&tmp.path("bad")).exists());
}

#[test]
fn a_sweep_run_whole_equals_its_shards_merged() {
    let tmp = TempDir::new("sweep");
    let whole = tmp.path("whole");
    let o = xtask(&["sweep", "tests/data/sweeps/small.ron", "--out", &whole, "--jobs", "2"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(Path::new(&whole).join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 3, "{csv}");
    assert!(
        lines[1]
            .starts_with("0,\"world.cameras[0].noise_sigma = 0.0; world.cameras[1].noise_sigma = 0.0\",2,")
    );
    let (a, b) = (tmp.path("a"), tmp.path("b"));
    for (i, dir) in [(0, &a), (1, &b)] {
        let o = xtask(&[
            "sweep",
            "tests/data/sweeps/small.ron",
            "--out",
            dir,
            "--shard",
            &format!("{i}/2"),
            "--jobs",
            "1",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let merged = tmp.path("merged");
    let o = xtask(&["merge", &a, &b, "--out", &merged]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(Path::new(&merged).join("sweep.csv")).unwrap(), csv);
    // Its figure, and the report of the merged sweep with its table and figure.
    let svg = std::fs::read_to_string(Path::new(&merged).join("sweep.svg")).unwrap();
    assert!(svg.contains("cell 1: world.cameras[0].noise_sigma"), "{svg}");
    assert!(Path::new(&merged).join("sweep.png").is_file());
    let page = tmp.path("sweep.html");
    let o = xtask(&["report", &merged, "--out", &page]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains("<h2>Sweep: ") && html.contains("<th>position pct of workspace</th>"));
    // One shard alone is not the sweep.
    let o = xtask(&["merge", &a, "--out", &tmp.path("half")]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("2 of the sweep's 4 runs"), "{}", stderr(&o));
    for bad in ["2/2", "1", "x/3", "0/0"] {
        let o = xtask(&["sweep", "tests/data/sweeps/small.ron", "--out", &tmp.path("bad"), "--shard", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
    }
    let o = xtask(&["sweep", "tests/data/sweeps/bad-field.ron", "--out", &tmp.path("bad")]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("network.cutof: no field \"cutof\""), "{}", stderr(&o));
    assert!(!Path::new(&tmp.path("bad")).exists());
}

#[test]
fn only_the_figures_asked_for_are_rasterised() {
    let tmp = TempDir::new("png");
    let (all, some, none, bad, parts) =
        (tmp.path("all"), tmp.path("some"), tmp.path("none"), tmp.path("bad"), tmp.path("parts"));
    let run = |out: &str, extra: &[&str]| {
        let args = [&["run", "configs/chapter12.ron", "--steps", "200", "--out", out][..], extra].concat();
        xtask(&args)
    };
    let files = |dir: &str, ext: &str| {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.ends_with(ext))
            .collect();
        names.sort();
        names
    };
    for (out, extra) in [
        (&all, &[][..]),
        (&some, &["--png", "fig12_7, fig12_5,fig12_7"][..]),
        (&none, &["--png", "none"][..]),
    ] {
        let o = run(out, extra);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        assert_eq!(files(out, ".svg"), ["fig12_5.svg", "fig12_6.svg", "fig12_7.svg"], "{extra:?}: every SVG");
        assert!(Path::new(out).join("report.html").is_file(), "{extra:?}: the report");
    }
    assert_eq!(files(&all, ".png"), ["fig12_5.png", "fig12_6.png", "fig12_7.png"]);
    assert_eq!(files(&some, ".png"), ["fig12_5.png", "fig12_7.png"]);
    assert!(files(&none, ".png").is_empty());
    for f in ["fig12_5.png", "fig12_7.png", "fig12_7.svg", "metrics.csv"] {
        let read = |dir: &str| std::fs::read(Path::new(dir).join(f)).unwrap();
        assert_eq!(read(&all), read(&some), "{f} whatever else is rasterised");
    }
    // A name that is no figure's: the figures listed, exit 2, nothing written.
    let o = run(&bad, &["--png", "fig12_5,fig12_8"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("`fig12_8` is not a figure: the figures are fig12_5, fig12_6"),
        "{}",
        stderr(&o)
    );
    assert!(!Path::new(&bad).exists(), "nothing written");
    let o = run(&bad, &["--png", "none", "--no-figures"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    // A resumed run keeps the choice, unless given another.
    let o = run(&parts, &["--png", "fig12_6", "--stop-at-step", "120"]);
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let o = xtask(&["resume", &parts]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(files(&parts, ".png"), ["fig12_6.png"]);
}
