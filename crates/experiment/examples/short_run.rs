//! An experiment file, loaded and checked once, run with an observer that prints every test,
//! then stopped half way and resumed from its checkpoint to the same end.
//!
//! Run with `cargo run --release -p visuomotor-experiment --example short_run`.

use std::path::Path;

use experiment::{Control, Event, Experiment, Outcome, RunOptions, resume, run_with_options};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/chapter12.ron");
    let mut config = experiment::ExperimentConfig::read(&path)?;
    config.steps = 2000;
    config.evaluation.every = 500;
    config.evaluation.cylinders = 300;
    config.figures.snapshots.clear();
    let experiment: Experiment = config.check()?;
    let options = RunOptions::default();
    let print = |e: Event<'_>| {
        if let Event::Evaluated(t) = e {
            println!(
                "step {:>5}: position {:.3} % of the workspace, orientation {:.2} deg",
                t.step,
                t.position_pct,
                t.orientation_deg.unwrap_or(f64::NAN)
            );
        }
    };
    let whole = run_with_options(&experiment, &options, &mut |e| {
        print(e);
        Control::Continue
    })?;
    let Outcome::Finished(whole) = whole else { unreachable!("never stopped") };
    // The same run, stopped after step 1000 and resumed from the checkpoint.
    let stopped = run_with_options(&experiment, &options, &mut |e| match e {
        Event::Step(1000, _) => Control::Stop,
        _ => Control::Continue,
    })?;
    let Outcome::Stopped(checkpoint) = stopped else { unreachable!("stopped at step 1000") };
    println!("stopped after step {}; resuming", checkpoint.learner.step);
    let Outcome::Finished(resumed) = resume(checkpoint.check()?, &options, &mut |_| Control::Continue)?
    else {
        unreachable!("never stopped")
    };
    println!("resumed run ends as the whole run: {}", resumed.evaluations == whole.evaluations);
    Ok(())
}
