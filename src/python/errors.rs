//! Rust errors as Python exceptions, and the guard every call into Rust runs under: no GIL,
//! no panic crossing into Python, and Ctrl-C honoured while the call runs.

use crate::cancel::Cancel;
use crate::episode::StopReason;
use crate::error::SimError;
use pyo3::exceptions::{PyException, PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{mpsc, Arc, Mutex, OnceLock};
use std::time::Duration;

pyo3::create_exception!(
    _core,
    SurfEnvError,
    PyException,
    "An error of the surf_env simulator."
);
pyo3::create_exception!(
    _core,
    BlowUpError,
    SurfEnvError,
    "The flow or the board diverged numerically (the Rust message says where and why)."
);

/// The one conversion: each error kind to its exception, with the Rust message unchanged.
impl From<SimError> for PyErr {
    fn from(e: SimError) -> PyErr {
        let msg = e.to_string();
        match e {
            SimError::Scene { .. }
            | SimError::Parse(_)
            | SimError::UnknownScene { .. }
            | SimError::Argument { .. }
            | SimError::Control(_) => PyValueError::new_err(msg),
            SimError::Interrupted { .. } => PyKeyboardInterrupt::new_err(msg),
            e if StopReason::is_numerical(&e) => BlowUpError::new_err(msg),
            _ => SurfEnvError::new_err(msg),
        }
    }
}

/// A `ValueError` naming the argument.
pub(crate) fn argument(name: &str, message: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("invalid argument `{name}`: {message}"))
}

fn panic_message(payload: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".into()
    }
}

/// Spawns `job` on the scope's pool and waits for it, looking at Python's signal handlers
/// every [`SIGNAL_POLL`]; on a signal, requests `cancel` and keeps waiting. Returns the
/// signal's exception, if any.
fn run_polling_signals<'scope>(
    s: &rayon::Scope<'scope>,
    job: impl FnOnce() + Send + 'scope,
    cancel: &Cancel,
) -> Option<PyErr> {
    let (done_tx, done_rx) = mpsc::channel::<()>();
    s.spawn(move |_| {
        job();
        let _ = done_tx.send(());
    });
    let mut signal = None;
    while let Err(mpsc::RecvTimeoutError::Timeout) = done_rx.recv_timeout(SIGNAL_POLL) {
        if signal.is_none() {
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                signal = Some(e);
                cancel.request();
            }
        }
    }
    signal
}

/// How often a waiting call looks at Python's signal handlers.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// The process the module was imported in ([`note_import`]).
static IMPORTER: OnceLock<u32> = OnceLock::new();

/// Records this process as the one that imported the module (at import).
pub(crate) fn note_import() {
    IMPORTER.get_or_init(std::process::id);
}

/// In a process forked from the importer (gymnasium's `AsyncVectorEnv` forks its workers on
/// Linux), a pool of one thread of the child's own. No rayon thread survives a fork, so a call
/// sent to the global pool or to an env's own pool would wait forever once the parent had
/// started them. One thread, as a forked process is usually one worker among several.
fn forked_pool() -> Option<&'static rayon::ThreadPool> {
    let pid = std::process::id();
    if *IMPORTER.get()? == pid {
        return None;
    }
    static CHILD: Mutex<Option<(u32, &'static rayon::ThreadPool)>> = Mutex::new(None);
    let mut child = CHILD.lock().unwrap_or_else(|p| p.into_inner());
    match *child {
        Some((owner, pool)) if owner == pid => Some(pool),
        _ => {
            // Built once per forked process and kept for its lifetime.
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()
                .ok()?;
            let pool: &'static rayon::ThreadPool = Box::leak(Box::new(pool));
            *child = Some((pid, pool));
            Some(pool)
        }
    }
}

/// Runs `f` without the GIL: on the calling thread when `pool` is None (the SPH loops then
/// use the global pool, and `f`'s own [`Cancel::check`]s look at Python's signal handlers every
/// [`SIGNAL_POLL`]), else on `pool` as [`guarded_on`] does. In a forked process every call
/// runs on the child's own pool ([`forked_pool`]).
pub(crate) fn guarded<T: Send>(
    py: Python<'_>,
    pool: Option<&rayon::ThreadPool>,
    f: impl FnOnce(&Cancel) -> Result<T, SimError> + Send,
) -> PyResult<T> {
    if pool.is_some() || forked_pool().is_some() {
        return guarded_on(py, pool, f);
    }
    let signal: Arc<Mutex<Option<PyErr>>> = Arc::default();
    let seen = signal.clone();
    let cancel = Cancel::polling(SIGNAL_POLL, move || {
        match Python::attach(|py| py.check_signals()) {
            Ok(()) => false,
            Err(e) => {
                *seen.lock().unwrap_or_else(|p| p.into_inner()) = Some(e);
                true
            }
        }
    });
    let outcome = py.detach(|| catch_unwind(AssertUnwindSafe(|| f(&cancel))));
    let signal = signal.lock().unwrap_or_else(|p| p.into_inner()).take();
    settle(outcome, signal)
}

/// Runs `f` without the GIL on `pool` (or the global pool). The calling thread waits, looking
/// at Python's signal handlers every [`SIGNAL_POLL`]: on Ctrl-C it asks `f` to stop at its
/// next SPH step (through the [`Cancel`] flag `f` polls) and raises `KeyboardInterrupt` once
/// it has. A panic in `f` becomes `SurfEnvError`.
pub(crate) fn guarded_on<T: Send>(
    py: Python<'_>,
    pool: Option<&rayon::ThreadPool>,
    f: impl FnOnce(&Cancel) -> Result<T, SimError> + Send,
) -> PyResult<T> {
    let pool = forked_pool().or(pool);
    let cancel = Cancel::new();
    let mut outcome = None;
    let signal = py.detach(|| {
        let job = || outcome = Some(catch_unwind(AssertUnwindSafe(|| f(&cancel))));
        match pool {
            Some(p) => p.in_place_scope(|s| run_polling_signals(s, job, &cancel)),
            None => rayon::in_place_scope(|s| run_polling_signals(s, job, &cancel)),
        }
    });
    settle(outcome.expect("the scope ran the job"), signal)
}

type Outcome<T> = std::thread::Result<Result<T, SimError>>;

/// The call's result, the signal that interrupted it, or its panic as `SurfEnvError`.
fn settle<T>(outcome: Outcome<T>, signal: Option<PyErr>) -> PyResult<T> {
    match outcome {
        Ok(Err(SimError::Interrupted { .. })) if signal.is_some() => Err(signal.expect("checked")),
        Ok(r) => {
            if let Some(e) = signal {
                // The run finished before it saw the request: still honour the signal.
                return Err(e);
            }
            r.map_err(PyErr::from)
        }
        Err(payload) => Err(SurfEnvError::new_err(format!(
            "internal error (Rust panic, the environment must be reset): {}",
            panic_message(payload)
        ))),
    }
}
