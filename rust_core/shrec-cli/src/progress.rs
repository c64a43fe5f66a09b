//! indicatif progress bars for anything that takes more than a moment.

use indicatif::{ProgressBar, ProgressStyle};
use std::time::Duration;

/// A bar that appears only when the work lasts over a second and stderr is a
/// terminal (indicatif draws nothing otherwise).
pub fn bar(len: u64, what: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    pb.set_style(
        ProgressStyle::with_template("{msg:>18} [{bar:40}] {pos}/{len} {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    pb.set_message(what.to_string());
    // Drawing starts after a second, so quick commands print nothing extra.
    pb.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    let shown = pb.clone();
    std::thread::spawn(move || {
        std::thread::sleep(Duration::from_secs(1));
        if !shown.is_finished() {
            shown.set_draw_target(indicatif::ProgressDrawTarget::stderr());
        }
    });
    pb
}

/// A spinner for one long call whose progress cannot be measured, with the
/// same one-second delay as [`bar`].
pub fn spinner(what: &str) -> ProgressBar {
    let pb = bar(0, what);
    pb.set_style(
        ProgressStyle::with_template("{spinner} {msg} {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    pb.enable_steady_tick(Duration::from_millis(120));
    pb
}

/// Adapts the core's progress sink to a bar measured in thousandths.
pub struct StageBar(pub ProgressBar);

impl shrec::Progress for StageBar {
    fn report(&mut self, stage: &str, fraction: f64) -> bool {
        self.0.set_message(stage.to_string());
        self.0
            .set_position((fraction.clamp(0.0, 1.0) * 1000.0) as u64);
        true
    }
}
