//! Logging through the host's callback: which categories are on (fmi2SetDebugLogging) and
//! whether a message passes. Errors always reach the logger, whatever is enabled.

use crate::info::LogCategory;
use crate::state::Status;

/// How messages reach the host: `(status, category, message)`.
pub type LogSink = Box<dyn Fn(Status, &str, &str)>;

/// A set of log categories.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Categories(u8);

impl Categories {
    /// No category.
    pub const NONE: Self = Self(0);
    /// Enabled at instantiation when logging is on: all but the per-call `logAll`.
    pub const DEFAULT: Self = Self::NONE
        .with(LogCategory::Events)
        .with(LogCategory::StatusWarning)
        .with(LogCategory::StatusError);
    /// Every declared category.
    pub const EVERY: Self = Self::DEFAULT.with(LogCategory::All);

    const fn bit(c: LogCategory) -> u8 {
        1 << c as u8
    }

    /// This set and `c`.
    pub const fn with(self, c: LogCategory) -> Self {
        Self(self.0 | Self::bit(c))
    }

    /// Whether `c` is in the set.
    pub const fn contains(self, c: LogCategory) -> bool {
        self.0 & Self::bit(c) != 0
    }
}

/// An instance's logger: the host's callback (if any), whether logging is on, and the
/// enabled categories.
pub struct Logger {
    sink: Option<LogSink>,
    on: bool,
    categories: Categories,
}

impl Logger {
    /// A logger as fmi2Instantiate leaves it: `on` as asked, the default categories.
    pub fn new(sink: Option<LogSink>, on: bool) -> Self {
        Self {
            sink,
            on,
            categories: Categories::DEFAULT,
        }
    }

    /// Pass a message to the host if its category is enabled (errors always pass).
    #[inline]
    pub fn log(&self, status: Status, category: LogCategory, msg: &str) {
        let Some(sink) = &self.sink else { return };
        let enabled = status >= Status::Error
            || (self.on
                && (self.categories.contains(LogCategory::All)
                    || self.categories.contains(category)));
        if enabled {
            sink(status, category.name(), msg);
        }
    }

    /// fmi2SetDebugLogging: logging on or off, and the categories named (none named: all).
    /// An unknown name is refused with a message listing the declared ones; logging is then
    /// switched as asked and the categories are left as they were.
    pub fn set_debug_logging(&mut self, on: bool, names: &[String]) -> Result<(), String> {
        self.on = on;
        if names.is_empty() {
            self.categories = Categories::EVERY;
            return Ok(());
        }
        let mut flags = Categories::NONE;
        for name in names {
            match LogCategory::from_name(name) {
                Some(c) => flags = flags.with(c),
                None => {
                    let known: Vec<&str> = LogCategory::DECLARED.iter().map(|c| c.name()).collect();
                    return Err(format!(
                        "unknown log category \"{name}\" (declared: {})",
                        known.join(", ")
                    ));
                }
            }
        }
        self.categories = flags;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;
    use std::rc::Rc;

    fn logger(on: bool) -> (Logger, Rc<RefCell<Vec<String>>>) {
        let lines = Rc::new(RefCell::new(Vec::new()));
        let l = lines.clone();
        let sink: LogSink = Box::new(move |_, c, m| l.borrow_mut().push(format!("{c}: {m}")));
        (Logger::new(Some(sink), on), lines)
    }

    #[test]
    fn the_default_passes_all_but_the_per_call_category() {
        let (log, lines) = logger(true);
        for c in LogCategory::DECLARED {
            log.log(Status::Ok, c, "x");
        }
        assert_eq!(
            *lines.borrow(),
            ["logEvents: x", "logStatusWarning: x", "logStatusError: x"]
        );
    }

    #[test]
    fn an_unknown_category_is_refused_and_changes_nothing() {
        let (mut log, lines) = logger(true);
        let e = log
            .set_debug_logging(true, &["logEvents".into(), "logEverything".into()])
            .unwrap_err();
        assert!(
            e.contains("\"logEverything\"") && e.contains("logAll"),
            "{e}"
        );
        log.log(Status::Ok, LogCategory::StatusWarning, "still on");
        assert_eq!(*lines.borrow(), ["logStatusWarning: still on"]);
    }

    #[test]
    fn errors_pass_with_logging_off() {
        let (log, lines) = logger(false);
        log.log(Status::Warning, LogCategory::StatusWarning, "w");
        log.log(Status::Error, LogCategory::StatusError, "e");
        assert_eq!(*lines.borrow(), ["logStatusError: e"]);
    }
}
