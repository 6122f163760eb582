//! Helper threads beside the training thread: training hands them jobs (the chunks of a test,
//! the special-end agreement) and goes on; whoever waits for a result works on the queue
//! meanwhile. Results never depend on the number of threads: each job computes the same
//! thing wherever it runs, and its results are put together in a fixed order by the caller.

use std::collections::VecDeque;
use std::sync::{Condvar, Mutex, PoisonError};

/// A job for a helper: it sends its result wherever it was told to.
pub(crate) type Job<'env> = Box<dyn FnOnce() + Send + 'env>;

/// The queue the helpers work on, shared by the training thread.
pub(crate) struct Helpers<'env> {
    /// Threads beside the calling one (0: every job runs when it is given).
    helpers: usize,
    state: Mutex<Queue<'env>>,
    ready: Condvar,
}

struct Queue<'env> {
    jobs: VecDeque<Job<'env>>,
    /// No more jobs will come: helpers leave once the queue is empty.
    closed: bool,
}

/// Closes the queue when dropped, so that the helpers leave (and the scope can end) however
/// the body returns.
struct CloseOnDrop<'h, 'env>(&'h Helpers<'env>);

impl Drop for CloseOnDrop<'_, '_> {
    fn drop(&mut self) {
        self.0.lock().closed = true;
        self.0.ready.notify_all();
    }
}

impl<'env> Helpers<'env> {
    /// Runs `body` on the calling thread with `threads - 1` helper threads beside it (none for
    /// `threads <= 1`); returns when `body` has and every job given has run.
    pub(crate) fn run<T>(threads: usize, body: impl FnOnce(&Helpers<'env>) -> T) -> T {
        let helpers = Helpers {
            helpers: threads.saturating_sub(1),
            state: Mutex::new(Queue { jobs: VecDeque::new(), closed: false }),
            ready: Condvar::new(),
        };
        if helpers.helpers == 0 {
            return body(&helpers);
        }
        std::thread::scope(|s| {
            for i in 0..helpers.helpers {
                // A helper the system cannot start is done without: whoever waits for a result
                // works on the queue too, so every job still runs, with the same results.
                let _ = std::thread::Builder::new()
                    .name(format!("test helper {i}"))
                    .spawn_scoped(s, || helpers.work());
            }
            let _close = CloseOnDrop(&helpers);
            body(&helpers)
        })
    }

    /// Whether jobs run beside the caller (otherwise [`Helpers::give`] runs them at once).
    pub(crate) fn beside(&self) -> bool {
        self.helpers > 0
    }

    /// Gives a job to the helpers, or runs it at once if there are none.
    pub(crate) fn give(&self, job: Job<'env>) {
        if self.helpers == 0 {
            job();
            return;
        }
        self.lock().jobs.push_back(job);
        self.ready.notify_one();
    }

    /// Runs the next job waiting, if any, on the calling thread; whether there was one.
    pub(crate) fn help(&self) -> bool {
        let job = self.lock().jobs.pop_front();
        job.map(|job| job()).is_some()
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Queue<'env>> {
        // A job that panicked poisons nothing shared: the queue stays consistent.
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// A helper's loop: the next job, or wait; leave when the queue is closed and empty.
    fn work(&self) {
        loop {
            let mut queue = self.lock();
            let job = loop {
                if let Some(job) = queue.jobs.pop_front() {
                    break job;
                }
                if queue.closed {
                    return;
                }
                queue = self.ready.wait(queue).unwrap_or_else(PoisonError::into_inner);
            };
            drop(queue);
            job();
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::mpsc;

    use super::*;

    #[test]
    fn every_job_runs_once_for_any_number_of_threads() {
        for threads in [1, 2, 3] {
            let (tx, rx) = mpsc::channel();
            Helpers::run(threads, |h| {
                assert_eq!(h.beside(), threads > 1);
                for i in 0..100 {
                    let tx = tx.clone();
                    h.give(Box::new(move || tx.send(i * i).expect("receiver alive")));
                }
                while h.help() {}
            });
            drop(tx);
            let mut got: Vec<i32> = rx.iter().collect();
            got.sort_unstable();
            assert_eq!(got, (0..100).map(|i| i * i).collect::<Vec<_>>(), "{threads} threads");
        }
    }

    #[test]
    fn an_early_return_of_the_body_still_ends_the_helpers() {
        let r: Result<(), &str> = Helpers::run(2, |h| {
            h.give(Box::new(|| {}));
            Err("stopped")
        });
        assert_eq!(r, Err("stopped"));
    }
}
