//! What goes back across the boundary when a call fails: a status a host can
//! branch on and the message it shows as it is.

use std::any::Any;
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Status codes of the C functions (`SHREC_STATUS_*` in `shrec.h`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    /// The input or the parameters were refused, or the core failed; the
    /// message says why.
    Error = 1,
    /// The progress callback asked to stop.
    Cancelled = 2,
    /// A bug inside shrec: a panic, caught before it reached the host.
    Panic = 3,
    /// A null pointer, a buffer of the wrong size or a bad enum value.
    InvalidArgument = 4,
}

/// A failed call.
#[derive(Debug, Clone, PartialEq)]
pub struct FfiError {
    pub status: Status,
    pub message: String,
}

/// The message of a cancelled run, the core's own.
pub const CANCELLED_MESSAGE: &str = "cancelled";

impl FfiError {
    pub fn invalid(message: impl Into<String>) -> Self {
        Self {
            status: Status::InvalidArgument,
            message: message.into(),
        }
    }

    pub fn error(message: impl Into<String>) -> Self {
        Self {
            status: Status::Error,
            message: message.into(),
        }
    }

    pub fn cancelled() -> Self {
        Self {
            status: Status::Cancelled,
            message: CANCELLED_MESSAGE.into(),
        }
    }

    fn panic(payload: &(dyn Any + Send)) -> Self {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        Self {
            status: Status::Panic,
            message: format!("internal error in shrec (please report it): {what}"),
        }
    }
}

impl std::fmt::Display for FfiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for FfiError {}

impl From<shrec::Error> for FfiError {
    fn from(e: shrec::Error) -> Self {
        match e {
            shrec::Error::Cancelled => Self::cancelled(),
            e => Self::error(e.to_string()),
        }
    }
}

impl From<shrec_remesh::Error> for FfiError {
    fn from(e: shrec_remesh::Error) -> Self {
        match e {
            shrec_remesh::Error::Core(e) => e.into(),
            e => Self::error(e.to_string()),
        }
    }
}

/// Run `f`, turning a panic anywhere below it into a [`Status::Panic`]
/// error, so that no unwinding ever reaches the host's frames.
pub fn guarded<T>(f: impl FnOnce() -> Result<T, FfiError>) -> Result<T, FfiError> {
    // A panic leaves nothing half-built behind that a later call could see:
    // every call builds its own state, and the result handle is made only
    // after the run succeeded.
    catch_unwind(AssertUnwindSafe(f)).unwrap_or_else(|payload| Err(FfiError::panic(&*payload)))
}
