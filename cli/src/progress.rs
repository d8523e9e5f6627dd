//! Progress on stderr for work that may take long: a bar that appears only once the work has
//! run for a second (short runs stay quiet), with the rate and the time left.

use std::time::{Duration, Instant};

/// A progress bar shown after the first second.
pub struct Progress {
    label: &'static str,
    total: u64,
    quiet: bool,
    started: Instant,
    bar: Option<indicatif::ProgressBar>,
}

/// How long work runs before its bar appears.
const QUIET_FOR: Duration = Duration::from_secs(1);

impl Progress {
    /// Progress of `total` units of `label` (quiet: never shown).
    pub fn new(label: &'static str, total: u64, quiet: bool) -> Self {
        Self {
            label,
            total,
            quiet,
            started: Instant::now(),
            bar: None,
        }
    }

    /// `done` units are done (cheap to call often: it only looks at the clock every 1024).
    pub fn set(&mut self, done: u64) {
        if self.quiet || (self.bar.is_none() && !done.is_multiple_of(1024)) {
            return;
        }
        if self.bar.is_none() && self.started.elapsed() > QUIET_FOR {
            let b = indicatif::ProgressBar::new(self.total);
            let template = format!(
                "{{spinner}} {} [{{bar:40}}] {{percent}}% ({{per_sec}}, eta {{eta}})",
                self.label
            );
            b.set_style(
                indicatif::ProgressStyle::with_template(&template)
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            self.bar = Some(b);
        }
        if let Some(b) = &self.bar {
            b.set_position(done);
        }
    }

    /// Done: the bar, if shown, goes away.
    pub fn finish(self) {
        if let Some(b) = self.bar {
            b.finish_and_clear();
        }
    }
}
