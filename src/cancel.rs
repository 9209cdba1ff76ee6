//! Cooperative cancellation of long runs: the caller (the Python binding on Ctrl-C) raises a
//! flag, and the run loops poll it between SPH steps and stop with [`SimError::Interrupted`].
//! A step is never cut in half, so the state left behind is a valid one.

use crate::error::{Result, SimError};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A flag shared by the one who may cancel and the loop that polls it; clones share it.
#[derive(Clone, Debug, Default)]
pub struct Cancel(Arc<AtomicBool>);

impl Cancel {
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks the run polling this flag to stop at its next check.
    pub fn request(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    pub fn is_requested(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    /// `Err(Interrupted)` once a stop was requested; `what` names the run (for the message).
    pub fn check(&self, what: &str) -> Result<()> {
        if self.is_requested() {
            Err(SimError::Interrupted {
                what: what.to_string(),
            })
        } else {
            Ok(())
        }
    }
}
