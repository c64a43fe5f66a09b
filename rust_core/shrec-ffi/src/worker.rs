//! Runs a job on a worker thread while the calling thread relays its
//! progress to the host, so that the host's callback is called on the
//! host's own thread at least every [`HEARTBEAT`], even inside a long stage,
//! and a cancel returns at once.
//!
//! The job owns everything it reads (the host's buffers were converted
//! before it started), so when the host cancels, the call returns without
//! waiting: the worker stops at its next stage boundary and its result is
//! dropped. A panic on the worker is caught there and comes back as an
//! error like any other.

use crate::error::{guarded, FfiError};
use shrec::Progress;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{sync_channel, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// The longest the host waits between two calls of its progress callback.
pub const HEARTBEAT: Duration = Duration::from_millis(20);

/// The stage the host hears until the job's first report.
pub const START_STAGE: &str = "starting";

/// The worker's stack: the core's sequential stages run on it (the CLI's
/// main thread has 8 MiB; this leaves room).
const WORKER_STACK: usize = 16 << 20;

#[derive(Default)]
struct Shared {
    /// Reports not yet relayed, in order.
    reports: Mutex<Vec<(String, f64)>>,
    cancel: AtomicBool,
}

struct Relay(Arc<Shared>);

impl Progress for Relay {
    fn report(&mut self, stage: &str, fraction: f64) -> bool {
        if let Ok(mut r) = self.0.reports.lock() {
            r.push((stage.to_string(), fraction));
        }
        !self.0.cancel.load(Ordering::Relaxed)
    }
}

/// Run `job` on a worker thread and relay its progress to `progress` here;
/// with `threads`, the job's parallel stages use a pool of that many threads
/// of their own instead of the process's (a host with a UI leaves a core to
/// it). The output does not depend on the number of threads.
pub fn run_relayed<T: Send + 'static>(
    job: impl FnOnce(&mut dyn Progress) -> Result<T, FfiError> + Send + 'static,
    threads: Option<usize>,
    progress: &mut dyn Progress,
) -> Result<T, FfiError> {
    let pool = match threads {
        Some(0) => return Err(FfiError::invalid("threads must be at least 1")),
        Some(n) => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| FfiError::error(format!("could not start {n} threads: {e}")))?,
        ),
        None => None,
    };
    let shared = Arc::new(Shared::default());
    let (tx, rx) = sync_channel(1);
    let mut relay = Relay(Arc::clone(&shared));
    std::thread::Builder::new()
        .name("shrec-run".into())
        .stack_size(WORKER_STACK)
        .spawn(move || {
            let r = match pool {
                Some(pool) => pool.install(|| guarded(|| job(&mut relay))),
                None => guarded(|| job(&mut relay)),
            };
            // The host may have cancelled and gone: nobody to tell then.
            let _ = tx.send(r);
        })
        .map_err(|e| FfiError::error(format!("could not start a worker thread: {e}")))?;
    // Until the job's first report, the host hears that it started, at
    // once and then at every beat.
    let mut last: Option<(String, f64)> = Some((START_STAGE.to_string(), 0.0));
    if !progress.report(START_STAGE, 0.0) {
        shared.cancel.store(true, Ordering::Relaxed);
        return Err(FfiError::cancelled());
    }
    loop {
        let outcome = match rx.recv_timeout(HEARTBEAT) {
            Ok(r) => Some(r),
            Err(RecvTimeoutError::Timeout) => None,
            Err(RecvTimeoutError::Disconnected) => Some(Err(FfiError::error(
                "internal error in shrec (please report it): the worker thread ended without a result",
            ))),
        };
        let fresh = std::mem::take(&mut *shared.reports.lock().unwrap_or_else(|p| p.into_inner()));
        let beat = if fresh.is_empty() && outcome.is_none() {
            // Nothing new inside a long stage: the last report again, so the
            // host can still cancel.
            last.clone().into_iter().collect()
        } else {
            fresh
        };
        for (stage, fraction) in beat {
            if !progress.report(&stage, fraction) {
                shared.cancel.store(true, Ordering::Relaxed);
                return Err(FfiError::cancelled());
            }
            last = Some((stage, fraction));
        }
        if let Some(r) = outcome {
            return r;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Status;

    #[test]
    fn reports_arrive_in_order_and_beat_inside_a_long_stage() {
        let mut seen = Vec::new();
        let mut sink = |s: &str, f: f64| {
            seen.push((s.to_string(), f));
            true
        };
        let r = run_relayed(
            |p| {
                p.report("a", 0.1);
                std::thread::sleep(Duration::from_millis(120));
                p.report("b", 1.0);
                Ok(7)
            },
            None,
            &mut sink,
        );
        assert_eq!(r.unwrap(), 7);
        seen.retain(|(s, _)| s != START_STAGE);
        assert_eq!(seen.first().unwrap(), &("a".to_string(), 0.1));
        assert_eq!(seen.last().unwrap(), &("b".to_string(), 1.0));
        // The 120 ms stage gave the host several beats of the last report.
        assert!(
            seen.iter().filter(|(s, _)| s == "a").count() >= 3,
            "{seen:?}"
        );
    }

    #[test]
    fn cancel_returns_without_waiting_for_the_stage() {
        use std::sync::mpsc::channel;
        let (go, wait) = channel::<()>();
        let finished = Arc::new(AtomicBool::new(false));
        let done = Arc::clone(&finished);
        let mut calls = 0;
        let mut sink = |_: &str, _: f64| {
            calls += 1;
            calls < 3
        };
        let r: Result<(), _> = run_relayed(
            move |p| {
                p.report("long", 0.0);
                // The stage lasts until the test lets it end, long after
                // the call has returned (or 10 s if it wrongly waited).
                let _ = wait.recv_timeout(Duration::from_secs(10));
                done.store(true, Ordering::SeqCst);
                p.report("never seen", 1.0);
                Ok(())
            },
            Some(1),
            &mut sink,
        );
        assert_eq!(r.unwrap_err().status, Status::Cancelled);
        assert!(
            !finished.load(Ordering::SeqCst),
            "the call waited for the stage"
        );
        let _ = go.send(());
    }

    #[test]
    fn a_worker_panic_is_an_error() {
        let r: Result<(), _> = run_relayed(|_| panic!("boom"), None, &mut shrec::NoProgress);
        let e = r.unwrap_err();
        assert_eq!(e.status, Status::Panic);
        assert!(e.message.ends_with("boom"));
    }
}
