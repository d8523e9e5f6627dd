//! The admissible range of one value: a [`Rule`].

/// The admissible range of a parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rule {
    /// `x > 0`.
    Positive,
    /// `x ≥ 0`.
    NonNegative,
    /// `0 ≤ x < 1` (fill fractions, vent area ratios).
    UnitInterval,
    /// `0 < x ≤ 1` (efficiencies).
    Efficiency,
    /// `x ≥ 1` (safety factors).
    AtLeastOne,
    /// Any finite number (positions).
    Finite,
}

impl Rule {
    pub(super) fn check(self, x: f64) -> Result<(), (&'static str, &'static str)> {
        if !x.is_finite() {
            return Err(("not a finite number", "a finite number"));
        }
        let ok = match self {
            Rule::Positive => x > 0.0,
            Rule::NonNegative => x >= 0.0,
            Rule::UnitInterval => (0.0..1.0).contains(&x),
            Rule::Efficiency => x > 0.0 && x <= 1.0,
            Rule::AtLeastOne => x >= 1.0,
            Rule::Finite => true,
        };
        if ok {
            Ok(())
        } else {
            Err(match self {
                Rule::Positive => ("must be positive", "> 0"),
                Rule::NonNegative => ("must not be negative", ">= 0"),
                Rule::UnitInterval => ("must lie in [0, 1)", "0 <= x < 1"),
                Rule::Efficiency => ("an efficiency must lie in (0, 1]", "0 < x <= 1"),
                Rule::AtLeastOne => (
                    "a safety factor below 1 puts the precharge below the ambient pressure at the design depth",
                    ">= 1",
                ),
                Rule::Finite => ("not a finite number", "a finite number"),
            })
        }
    }

    /// The range as text, e.g. `"> 0"`.
    pub fn describe(self) -> &'static str {
        match self {
            Rule::Positive => "> 0",
            Rule::NonNegative => ">= 0",
            Rule::UnitInterval => "0 <= x < 1",
            Rule::Efficiency => "0 < x <= 1",
            Rule::AtLeastOne => ">= 1",
            Rule::Finite => "any finite number",
        }
    }

    /// Lower and upper bounds for a machine-readable description (e.g. FMU min/max).
    pub fn bounds(self) -> (Option<f64>, Option<f64>) {
        match self {
            Rule::Positive | Rule::NonNegative => (Some(0.0), None),
            Rule::UnitInterval | Rule::Efficiency => (Some(0.0), Some(1.0)),
            Rule::AtLeastOne => (Some(1.0), None),
            Rule::Finite => (None, None),
        }
    }
}
