//! Cooperative cancellation of long runs: the caller (the Python binding on Ctrl-C) raises a
//! flag, and the run loops poll it between SPH steps and stop with [`SimError::Interrupted`].
//! A step is never cut in half, so the state left behind is a valid one.

use crate::error::{Result, SimError};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;
use std::thread::ThreadId;
use std::time::{Duration, Instant};

/// Asks, from the thread that made the [`Cancel`], whether to stop (e.g. Python's pending
/// signals); returns true to stop.
type Ask = Box<dyn Fn() -> bool + Send + Sync>;

/// A hook [`Cancel::check`] calls at most every `every`, and only on `thread`.
struct Poll {
    thread: ThreadId,
    every: Duration,
    last: Mutex<Instant>,
    ask: Ask,
}

/// A flag shared by the one who may cancel and the loop that polls it.
#[derive(Default)]
pub struct Cancel {
    flag: AtomicBool,
    poll: Option<Poll>,
}

impl Cancel {
    pub fn new() -> Self {
        Self::default()
    }

    /// A flag that also asks `ask` whether to stop, at most every `every`, whenever it is
    /// checked on the calling thread (a run that the caller executes itself).
    pub fn polling(every: Duration, ask: impl Fn() -> bool + Send + Sync + 'static) -> Self {
        Self {
            flag: AtomicBool::new(false),
            poll: Some(Poll {
                thread: std::thread::current().id(),
                every,
                last: Mutex::new(Instant::now()),
                ask: Box::new(ask),
            }),
        }
    }

    /// Asks the run polling this flag to stop at its next check.
    pub fn request(&self) {
        self.flag.store(true, Ordering::Relaxed);
    }

    pub fn is_requested(&self) -> bool {
        self.flag.load(Ordering::Relaxed)
    }

    /// `Err(Interrupted)` once a stop was requested; `what` names the run (for the message).
    pub fn check(&self, what: &str) -> Result<()> {
        if let Some(p) = &self.poll {
            if std::thread::current().id() == p.thread {
                let mut last = p.last.lock().unwrap_or_else(|e| e.into_inner());
                if last.elapsed() >= p.every {
                    *last = Instant::now();
                    if (p.ask)() {
                        self.request();
                    }
                }
            }
        }
        if self.is_requested() {
            Err(SimError::Interrupted {
                what: what.to_string(),
            })
        } else {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    #[test]
    fn a_request_stops_the_next_check_and_the_poll_runs_on_its_thread_only() {
        let c = Cancel::new();
        assert!(c.check("run").is_ok());
        c.request();
        let e = c.check("the run").unwrap_err().to_string();
        assert_eq!(e, "interrupted: the run stopped at the caller's request");

        let p = Arc::new(Cancel::polling(Duration::ZERO, || true));
        let q = p.clone();
        std::thread::spawn(move || assert!(q.check("elsewhere").is_ok()))
            .join()
            .unwrap();
        assert!(p.check("here").is_err());
    }
}
