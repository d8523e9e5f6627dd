//! The admissible range of one value: a [`Rule`], its check, and the words of a refusal
//! ([`Violation`]).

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

/// Why a value breaks its [`Rule`], in words for a message naming the value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Violation {
    /// Why it is refused, e.g. `"must be positive"`.
    pub why: &'static str,
    /// What is allowed, e.g. `"> 0"` (the rule's [`Rule::describe`]; `"a finite number"` for
    /// NaN and infinities).
    pub allowed: &'static str,
}

impl Rule {
    /// Whether `x` is admissible: finite and within the range. This is the range check of the
    /// workspace: the loader and `--set` go through it, and so should any other place that
    /// holds a value to a rule (an FMU variable's setter, say) rather than restate it.
    pub fn admits(self, x: f64) -> bool {
        x.is_finite()
            && match self {
                Rule::Positive => x > 0.0,
                Rule::NonNegative => x >= 0.0,
                Rule::UnitInterval => (0.0..1.0).contains(&x),
                Rule::Efficiency => x > 0.0 && x <= 1.0,
                Rule::AtLeastOne => x >= 1.0,
                Rule::Finite => true,
            }
    }

    /// [`Rule::admits`], with the words for a refusal: why, and what is allowed.
    pub fn check(self, x: f64) -> Result<(), Violation> {
        if !x.is_finite() {
            return Err(Violation {
                why: "not a finite number",
                allowed: "a finite number",
            });
        }
        if self.admits(x) {
            return Ok(());
        }
        let why = match self {
            Rule::Positive => "must be positive",
            Rule::NonNegative => "must not be negative",
            Rule::UnitInterval => "must lie in [0, 1)",
            Rule::Efficiency => "an efficiency must lie in (0, 1]",
            Rule::AtLeastOne => {
                "a safety factor below 1 puts the precharge below the ambient pressure at the design depth"
            }
            // Every finite number is admitted.
            Rule::Finite => "not a finite number",
        };
        Err(Violation {
            why,
            allowed: self.describe(),
        })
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

    /// The least and the greatest admitted value (None: unbounded), for a description that
    /// has closed bounds only (an FMU's min and max): an open end is the admitted double
    /// nearest to it (`> 0`: 5e-324; `< 1`: 0.9999999999999999).
    pub fn extremes(self) -> (Option<f64>, Option<f64>) {
        let above_zero = f64::from_bits(1);
        match self {
            Rule::Positive => (Some(above_zero), None),
            Rule::NonNegative => (Some(0.0), None),
            Rule::UnitInterval => (Some(0.0), Some(1.0f64.next_down())),
            Rule::Efficiency => (Some(above_zero), Some(1.0)),
            Rule::AtLeastOne => (Some(1.0), None),
            Rule::Finite => (None, None),
        }
    }

    /// Lower and upper bounds of the range, its open ends included (the ends a value at a
    /// bound is reported against).
    pub fn bounds(self) -> (Option<f64>, Option<f64>) {
        match self {
            Rule::Positive | Rule::NonNegative => (Some(0.0), None),
            Rule::UnitInterval | Rule::Efficiency => (Some(0.0), Some(1.0)),
            Rule::AtLeastOne => (Some(1.0), None),
            Rule::Finite => (None, None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: [Rule; 6] = [
        Rule::Positive,
        Rule::NonNegative,
        Rule::UnitInterval,
        Rule::Efficiency,
        Rule::AtLeastOne,
        Rule::Finite,
    ];

    /// Each rule at the ends of its range (the ranges as the variants' docs state them), and
    /// no rule admits NaN or an infinity.
    #[test]
    fn each_rule_admits_its_range_and_its_closed_ends_only() {
        let cases: [(Rule, &[f64], &[f64]); 6] = [
            (Rule::Positive, &[1e-300, 1.0, 1e300], &[0.0, -0.0, -1e-300]),
            (Rule::NonNegative, &[0.0, -0.0, 1.0], &[-1e-300, -1.0]),
            (
                Rule::UnitInterval,
                &[0.0, 0.5, 1.0 - 1e-16],
                &[1.0, -1e-300],
            ),
            (Rule::Efficiency, &[1e-300, 1.0], &[0.0, 1.0 + 1e-15]),
            (Rule::AtLeastOne, &[1.0, 1e6], &[1.0 - 1e-16, 0.0]),
            (Rule::Finite, &[-1e300, 0.0, 1e300], &[]),
        ];
        for (rule, inside, outside) in cases {
            for &x in inside {
                assert!(rule.admits(x) && rule.check(x).is_ok(), "{rule:?} {x}");
            }
            for &x in outside {
                assert!(!rule.admits(x), "{rule:?} {x}");
                let v = rule.check(x).unwrap_err();
                assert_eq!(v.allowed, rule.describe(), "{rule:?} {x}");
            }
        }
        for rule in ALL {
            for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                assert!(!rule.admits(x), "{rule:?} {x}");
                assert_eq!(
                    rule.check(x),
                    Err(Violation {
                        why: "not a finite number",
                        allowed: "a finite number"
                    })
                );
            }
        }
    }

    /// The extremes are admitted, the doubles just beyond them refused: the closed bounds
    /// an FMU declares are exactly the rule.
    #[test]
    fn the_extremes_are_the_last_admitted_values() {
        for rule in ALL {
            let (lo, hi) = rule.extremes();
            if let Some(lo) = lo {
                assert!(
                    rule.admits(lo) && !rule.admits(lo.next_down()),
                    "{rule:?} {lo}"
                );
            }
            if let Some(hi) = hi {
                assert!(
                    rule.admits(hi) && !rule.admits(hi.next_up()),
                    "{rule:?} {hi}"
                );
            }
            // Unbounded where the range is: any finite number that far admitted.
            assert_eq!(lo.is_none(), rule.admits(-f64::MAX), "{rule:?}");
            assert_eq!(hi.is_none(), rule.admits(f64::MAX), "{rule:?}");
        }
        assert_eq!(
            format!("{:?}", Rule::Positive.extremes().0.unwrap()),
            "5e-324"
        );
        assert_eq!(
            format!("{:?}", Rule::UnitInterval.extremes().1.unwrap()),
            "0.9999999999999999"
        );
    }

    /// The bounds written into a model description agree with the rule: just inside them
    /// admitted, just outside refused.
    #[test]
    fn bounds_agree_with_the_rule() {
        for rule in ALL {
            let (lo, hi) = rule.bounds();
            if let Some(lo) = lo {
                assert!(
                    rule.admits(lo + 1e-9) && !rule.admits(lo - 1e-9),
                    "{rule:?}"
                );
            }
            if let Some(hi) = hi {
                assert!(
                    rule.admits(hi - 1e-9) && !rule.admits(hi + 1e-9),
                    "{rule:?}"
                );
            }
        }
    }
}
