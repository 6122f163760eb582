//! Progress of a long run on stderr: a bar per phase on a terminal (redrawn at most ten times a
//! second), and off one (a log file, CI) a line every ten seconds, so that a long run is never
//! silent and a short one's log stays clean.

use std::io::{IsTerminal, Write as _};
use std::time::{Duration, Instant};

/// Progress of the phases of one run.
#[derive(Debug)]
pub struct Progress {
    terminal: bool,
    phase: String,
    last: Instant,
    /// Whether a bar is drawn and not yet ended by a newline.
    open: bool,
}

impl Progress {
    /// Progress on stderr, as a bar if stderr is a terminal.
    pub fn new() -> Self {
        Self {
            terminal: std::io::stderr().is_terminal(),
            phase: String::new(),
            last: Instant::now(),
            open: false,
        }
    }

    /// `done` of `total` units of `phase` are done.
    pub fn update(&mut self, phase: &str, done: usize, total: usize) {
        let new_phase = phase != self.phase;
        if new_phase {
            self.end_line();
            phase.clone_into(&mut self.phase);
        }
        let finished = done >= total;
        let every = if self.terminal { Duration::from_millis(100) } else { Duration::from_secs(10) };
        if !(new_phase && self.terminal || finished && self.open || self.last.elapsed() >= every) {
            return;
        }
        self.last = Instant::now();
        let total = total.max(1);
        let done = done.min(total);
        if self.terminal {
            let width = 30;
            let filled = done * width / total;
            eprint!("\r{phase:<32} [{}{}] {done}/{total}", "#".repeat(filled), " ".repeat(width - filled));
            let _ = std::io::stderr().flush();
            self.open = true;
            if finished {
                self.end_line();
            }
        } else if !new_phase || finished {
            eprintln!("{phase}: {done}/{total} ({:.0} %)", 100.0 * done as f64 / total as f64);
        }
    }

    /// Ends a bar's line, so that the next message starts on its own.
    pub fn end_line(&mut self) {
        if self.open {
            eprintln!();
            self.open = false;
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        self.end_line();
    }
}
