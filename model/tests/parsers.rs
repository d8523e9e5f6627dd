//! The parameter-file and scenario parsers fed random TOML (issue 20 item 3): the shipped
//! files mutated line by line (lines dropped, doubled, swapped, cut short; values replaced by
//! other types, NaN, huge and negative numbers; unknown keys and garbage inserted), and random
//! `--set` arguments. Never a panic; every refusal a message that says where: the key (with its
//! section), the section, or the line of a TOML syntax error.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use vbs_model::params::Params;
use vbs_model::scenario::Scenario;

const NOTIONAL: &str = include_str!("../../data/notional_vehicle.toml");
const DEMO: &str = include_str!("../../data/demo_platform.toml");
const DIVE: &str = include_str!("../../data/demo_dive.toml");
const IDENT: &str = include_str!("../../data/identification_scenario.toml");
const HOLD: &str = include_str!("../../data/hold_pool.toml");

/// What may stand in for a value.
fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("\"text\"".to_string()),
        Just("[]".to_string()),
        Just("[1.0]".to_string()),
        Just("[1.0, \"m\"]".to_string()),
        Just("[1.0, \"furlong\", \"p\"]".to_string()),
        Just("{ a = 1 }".to_string()),
        Just("true".to_string()),
        Just("1e308".to_string()),
        Just("-1e308".to_string()),
        Just("0".to_string()),
        Just("-0.5".to_string()),
        (-1e6f64..1e6).prop_map(|x| format!("{x:?}")),
        "[a-z_]{1,8}",
    ]
}

#[derive(Debug, Clone)]
enum Edit {
    Drop(usize),
    Double(usize),
    Swap(usize, usize),
    Cut(usize, usize),
    Value(usize, String),
    Insert(usize, String),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        any::<usize>().prop_map(Edit::Drop),
        any::<usize>().prop_map(Edit::Double),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::Swap(a, b)),
        (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::Cut(a, b)),
        (any::<usize>(), token()).prop_map(|(a, t)| Edit::Value(a, t)),
        (
            any::<usize>(),
            prop_oneof![
                Just("colour = [1.0, \"1\", \"p\"]".to_string()),
                Just("[nowhere]".to_string()),
                Just("= = =".to_string()),
                Just("[[step]]".to_string()),
                Just("t_s = 1e9".to_string()),
                "[ -~]{0,30}",
            ]
        )
            .prop_map(|(a, t)| Edit::Insert(a, t)),
    ]
}

fn mutate(text: &str, edits: &[Edit]) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    for e in edits {
        let n = lines.len().max(1);
        match e {
            Edit::Drop(i) if !lines.is_empty() => {
                lines.remove(i % n);
            }
            Edit::Double(i) if !lines.is_empty() => {
                let l = lines[i % n].clone();
                lines.insert(i % n, l);
            }
            Edit::Swap(a, b) if !lines.is_empty() => lines.swap(a % n, b % n),
            Edit::Cut(i, k) if !lines.is_empty() => {
                let l = &mut lines[i % n];
                let cut = l
                    .char_indices()
                    .map(|(j, _)| j)
                    .nth(k % (l.len() + 1))
                    .unwrap_or(l.len());
                l.truncate(cut);
            }
            Edit::Value(i, t) if !lines.is_empty() => {
                let l = &mut lines[i % n];
                if let Some(eq) = l.find('=') {
                    *l = format!("{}= {t}", &l[..eq]);
                }
            }
            Edit::Insert(i, t) => lines.insert(i % (lines.len() + 1), t.clone()),
            _ => {}
        }
    }
    lines.join("\n")
}

/// The keys and sections a message may name: every `name =` and `[name]` of the text, and
/// the ones the parser knows.
fn says_where(message: &str, text: &str) -> bool {
    if message.contains("line") || message.contains("TOML") {
        return true;
    }
    let named = text.lines().filter_map(|l| {
        let l = l.trim();
        if let Some(s) = l.strip_prefix('[') {
            Some(s.trim_matches(|c| c == '[' || c == ']').trim().to_string())
        } else {
            l.split_once('=').map(|(k, _)| k.trim().to_string())
        }
    });
    let known = [
        "actuator",
        "hull",
        "environment",
        "vehicle",
        "scenario",
        "step",
        "setpoints",
        "duration",
        "initial_depth",
    ];
    named
        .filter(|k| !k.is_empty())
        .any(|k| message.contains(&k))
        || known.iter().any(|k| message.contains(k))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn parameter_files_never_panic_and_every_refusal_says_where(
        base in prop_oneof![Just(NOTIONAL), Just(DEMO)],
        edits in prop::collection::vec(edit(), 1..6),
    ) {
        let text = mutate(base, &edits);
        if let Err(e) = Params::parse(&text, "mutated.toml") {
            let m = e.to_string();
            prop_assert!(!m.is_empty());
            prop_assert!(says_where(&m, &text), "{m}\n--- in ---\n{text}");
        }
    }

    #[test]
    fn set_overrides_never_panic_and_every_refusal_names_the_argument(
        key in prop_oneof![
            Just("actuator.motor_resistance".to_string()),
            Just("vehicle.enclosure.x".to_string()),
            Just("hull.length".to_string()),
            Just("environment.rho".to_string()),
            Just("actuator.topology".to_string()),
            "[a-z._]{0,24}",
        ],
        value in token(),
    ) {
        let arg = format!("{key}={value}");
        let r = Params::parse_with_overrides(DEMO, "demo_platform.toml", std::slice::from_ref(&arg));
        if let Err(e) = r {
            let m = e.to_string();
            prop_assert!(m.contains(&key) || m.contains(&arg) || m.contains("--set"), "{m} (for {arg})");
        }
    }

    #[test]
    fn scenario_files_never_panic_and_every_refusal_names_the_key(
        base in prop_oneof![Just(DIVE), Just(IDENT), Just(HOLD)],
        edits in prop::collection::vec(edit(), 1..6),
    ) {
        let params = Params::demo_platform().unwrap();
        let text = mutate(base, &edits);
        if let Err(e) = Scenario::parse(&text, "mutated.toml", &params) {
            let m = e.to_string();
            prop_assert!(m.starts_with("scenario mutated.toml: "), "{m}");
            prop_assert!(says_where(&m, &text), "{m}\n--- in ---\n{text}");
        }
    }
}
