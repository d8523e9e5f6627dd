//! What an FMU declares about itself besides its variables: the model's name, description and
//! default experiment, and the log categories. Plain data that depends on nothing else of this
//! crate, so that the modelDescription writer and the instance both read it without reading
//! each other.

/// What the modelDescription says about a model besides its variables.
pub struct ModelInfo {
    /// modelName and modelIdentifier.
    pub name: &'static str,
    /// Description.
    pub description: &'static str,
    /// Default experiment stop time, s.
    pub stop_time: f64,
    /// Default experiment step size, s.
    pub step_size: f64,
}

/// A log category, declared in the modelDescription and honoured by the instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LogCategory {
    /// `logEvents`: model events.
    Events,
    /// `logStatusWarning`: calls that return fmi2Warning.
    StatusWarning,
    /// `logStatusError`: calls that return fmi2Error.
    StatusError,
    /// `logAll`: everything, each call included.
    All,
}

impl LogCategory {
    /// Every category, in the order the modelDescription declares them.
    pub const DECLARED: [LogCategory; 4] = [
        LogCategory::Events,
        LogCategory::StatusWarning,
        LogCategory::StatusError,
        LogCategory::All,
    ];

    /// The name a master passes to fmi2SetDebugLogging.
    pub fn name(self) -> &'static str {
        match self {
            LogCategory::Events => "logEvents",
            LogCategory::StatusWarning => "logStatusWarning",
            LogCategory::StatusError => "logStatusError",
            LogCategory::All => "logAll",
        }
    }

    /// The description in the modelDescription.
    pub fn description(self) -> &'static str {
        match self {
            LogCategory::Events => {
                "Model events: pump start and stop, stall, empty tank, warnings of the model's validity"
            }
            LogCategory::StatusWarning => "Calls that return a warning (fmi2Warning, fmi3Warning)",
            LogCategory::StatusError => {
                "Calls that return an error (fmi2Error, fmi3Error; always passed to the logger)"
            }
            LogCategory::All => "Everything, including each call",
        }
    }

    /// The category of a name, if declared.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::DECLARED.into_iter().find(|c| c.name() == name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_distinct_and_found_back() {
        for c in LogCategory::DECLARED {
            assert_eq!(LogCategory::from_name(c.name()), Some(c));
            assert!(!c.description().is_empty());
        }
        assert_eq!(LogCategory::from_name("logevents"), None, "names are exact");
        assert_eq!(LogCategory::from_name(""), None);
    }
}
