//! `cargo xtask report` and the files of the report page: what the page holds for runs and a
//! merged sweep, and what it refuses.

use std::path::Path;

use crate::{TempDir, stderr, xtask};

#[test]
fn a_run_writes_its_report_and_report_joins_runs() {
    let tmp = TempDir::new("report");
    let (a, b, page) = (tmp.path("a"), tmp.path("b"), tmp.path("both.html"));
    for (out, seed) in [(&a, "1"), (&b, "2")] {
        let o = xtask(&["run", "configs/chapter12.ron", "--steps", "300", "--seed", seed, "--out", out]);
        assert!(o.status.success(), "{}", stderr(&o));
        // The result line goes to stdout.
        assert!(String::from_utf8_lossy(&o.stdout).contains("position error"), "{}", stderr(&o));
    }
    let own = std::fs::read_to_string(Path::new(&a).join("report.html")).unwrap();
    assert!(own.contains("<h2>Beside the book</h2>") && own.contains("<svg"), "a run's own report");
    let o = xtask(&["report", &a, &b, "--out", &page]);
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(&page).unwrap();
    for section in ["Beside the book", "Runs", "Error curves", "Figures", "Configs"] {
        assert!(html.contains(&format!("<h2>{section}</h2>")), "section {section}");
    }
    // Mean and spread over the two seeds, each run's figures inline, nothing fetched.
    assert!(html.contains("mean &plusmn; sd (2 seeds)"));
    assert_eq!(html.matches("Fig. 12.7 (chapter12, seed").count(), 2, "both runs' Fig. 12.7");
    assert!(!html.contains("<script") && !html.contains("src=\"http") && !html.contains("href=\"http"));
    // The config as RON, as the experiment file writes it.
    assert!(html.contains("name: &quot;chapter12&quot;") || html.contains("name: \"chapter12\""));
    // The final errors with their units on Fig. 12.7.
    let fig = std::fs::read_to_string(Path::new(&a).join("fig12_7.svg")).unwrap();
    assert!(fig.contains(" %</text>") && fig.contains(" deg</text>"), "units on the finals");
}

#[test]
fn report_refuses_a_folder_that_holds_no_results() {
    let tmp = TempDir::new("report-refused");
    let empty = tmp.path("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let page = tmp.path("page.html");
    let o = xtask(&["report", &empty, "--out", &page]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("neither a run's results folder"), "{}", stderr(&o));
    assert!(!Path::new(&page).exists(), "nothing written");
    // A damaged summary names its file and place.
    std::fs::write(Path::new(&empty).join("summary.json"), "{ \"name\": ").unwrap();
    let o = xtask(&["report", &empty, "--out", &page]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("summary.json:1:"), "{}", stderr(&o));
    assert!(!Path::new(&page).exists());
}

#[test]
fn chapter_11_figures_speak_of_target_points_and_log_axes_are_an_option() {
    let tmp = TempDir::new("report-c11");
    let out = tmp.path("c11");
    let o = xtask(&["run", "configs/chapter11.ron", "--steps", "200", "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let fig = std::fs::read_to_string(Path::new(&out).join("fig12_7.svg")).unwrap();
    assert!(fig.contains("test target points") && !fig.contains("cylinders"), "chapter-11 title");
    assert!(!fig.contains("log scale"));
    // figures.log_errors: true draws Fig. 12.7 on log axes.
    let config = std::fs::read_to_string("../configs/chapter12.ron")
        .or_else(|_| std::fs::read_to_string("configs/chapter12.ron"))
        .unwrap();
    let logged = config.replacen("figures: (", "figures: (log_errors: true, ", 1);
    assert_ne!(logged, config, "the config has a figures section");
    let file = tmp.path("log.ron");
    std::fs::write(&file, logged).unwrap();
    let out = tmp.path("log");
    let o = xtask(&["run", &file, "--steps", "200", "--out", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    let fig = std::fs::read_to_string(Path::new(&out).join("fig12_7.svg")).unwrap();
    assert!(fig.contains("log scale"), "log axes");
}
