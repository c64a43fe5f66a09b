//! Progress reporting and cancellation.

/// Receives (stage, fraction in [0, 1]) as extraction proceeds. Returning
/// `false` asks the extraction to stop; it then returns [`crate::Error::Cancelled`].
pub trait Progress {
    fn report(&mut self, stage: &str, fraction: f64) -> bool;
}

/// A sink that ignores reports and never cancels.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn report(&mut self, _stage: &str, _fraction: f64) -> bool {
        true
    }
}

impl<F: FnMut(&str, f64) -> bool> Progress for F {
    fn report(&mut self, stage: &str, fraction: f64) -> bool {
        self(stage, fraction)
    }
}
