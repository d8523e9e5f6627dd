//! The one JSON style of every `--json` (docs/interfaces.md §1), checked on a command's stdout:
//! one object, pretty-printed (each line indented two spaces a level, as serde_json writes it)
//! and ended by one newline; keys in snake_case (a key naming a parameter, `section.key` or
//! `vehicle.NAME.FIELD`, in snake_case segments); no NaN or infinity, as a token or a string;
//! every number the shortest text that reads back to the same f64 (or an integer); a null
//! number beside a `null_reason` saying why, unless its key is one that names an optional
//! thing not given (a file not written, an event's tank).
//!
//! Shared by the tests of `vbs` (cli/tests/json_style.rs) and `vbs-bridge`
//! (bridge/tests/record_plot.rs), included by path.

use serde_json::Value;

/// Keys whose null means "not given" (a path not written, no tank, no plan), not a number that
/// could not be computed; docs/interfaces.md §3 names them nullable so.
pub const ABSENT_OK: &[&str] = &[
    "output",
    "plot",
    "residual_plot",
    "tank",
    "plan",
    "params",
    "scenario",
    "setpoint",
    "first_failure",
    "shard",
];

/// What is wrong with `text` as the one JSON style (empty: nothing).
pub fn problems(what: &str, text: &str) -> Vec<String> {
    let mut bad = Vec::new();
    if !text.ends_with("}\n") || text.ends_with("\n\n") || !text.starts_with('{') {
        bad.push(format!(
            "{what}: not one object ended by one newline: starts {:?}, ends {:?}",
            text.chars().take(20).collect::<String>(),
            text.chars()
                .rev()
                .take(20)
                .collect::<String>()
                .chars()
                .rev()
                .collect::<String>()
        ));
    }
    let value: Value = match serde_json::from_str(text) {
        Ok(v) => v,
        Err(e) => {
            bad.push(format!("{what}: not JSON: {e}"));
            return bad;
        }
    };
    let empty = value.as_object().is_some_and(|m| m.is_empty());
    if !empty && text.lines().next() != Some("{") {
        bad.push(format!(
            "{what}: not pretty-printed (the first line is not a lone `{{`)"
        ));
    }
    indentation(what, text, &mut bad);
    numbers(what, text, &mut bad);
    walk(what, "", &value, &mut bad);
    bad
}

/// Panic listing every problem.
pub fn assert_style(what: &str, text: &str) {
    let bad = problems(what, text);
    assert!(
        bad.is_empty(),
        "{}\n--- the output:\n{text}",
        bad.join("\n")
    );
}

/// Each line indented two spaces per open bracket before it (closing brackets one less), as
/// serde_json's pretty printer writes.
fn indentation(what: &str, text: &str, bad: &mut Vec<String>) {
    let mut depth: i64 = 0;
    for (n, line) in text.lines().enumerate() {
        let indent = line.len() - line.trim_start_matches(' ').len();
        let body = line.trim_start_matches(' ');
        let closing = body.starts_with('}') || body.starts_with(']');
        let want = 2 * (depth - i64::from(closing));
        if indent as i64 != want || body.starts_with('\t') {
            bad.push(format!(
                "{what}: line {}: indented {indent}, not {want}: {line:?}",
                n + 1
            ));
            return;
        }
        // Brackets outside strings.
        let mut in_str = false;
        let mut esc = false;
        for c in body.chars() {
            match (in_str, esc, c) {
                (true, true, _) => esc = false,
                (true, false, '\\') => esc = true,
                (true, false, '"') => in_str = false,
                (false, _, '"') => in_str = true,
                (false, _, '{' | '[') => depth += 1,
                (false, _, '}' | ']') => depth -= 1,
                _ => {}
            }
        }
        // `{}` and `[]` on one line open nothing.
    }
}

/// The number tokens of `text` (outside strings).
fn number_tokens(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_str = false;
    let mut esc = false;
    let mut cur = String::new();
    for c in text.chars() {
        if in_str {
            match (esc, c) {
                (true, _) => esc = false,
                (false, '\\') => esc = true,
                (false, '"') => in_str = false,
                _ => {}
            }
            continue;
        }
        let starts = c.is_ascii_digit() || c == '-';
        let goes_on = c.is_ascii_digit() || matches!(c, '-' | '+' | '.' | 'e' | 'E');
        if (cur.is_empty() && starts) || (!cur.is_empty() && goes_on) {
            cur.push(c);
            continue;
        }
        if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
        if c == '"' {
            in_str = true;
        }
    }
    out
}

/// Every number an integer, or the shortest text that reads back to the same bits.
fn numbers(what: &str, text: &str, bad: &mut Vec<String>) {
    for tok in number_tokens(text) {
        if tok.parse::<i128>().is_ok() {
            continue;
        }
        match tok.parse::<f64>() {
            Ok(x) => {
                let shortest = serde_json::to_string(&x).unwrap_or_default();
                if shortest != tok {
                    bad.push(format!(
                        "{what}: the number {tok} is not written shortest ({shortest})"
                    ));
                }
            }
            Err(_) => bad.push(format!("{what}: {tok:?} is no number")),
        }
    }
    for token in ["NaN", "Infinity"] {
        if text.contains(token) {
            bad.push(format!("{what}: {token} in the output"));
        }
    }
}

fn snake(s: &str) -> bool {
    let mut chars = s.chars();
    chars.next().is_some_and(|c| c.is_ascii_lowercase())
        && s.chars()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == '_')
        && !s.contains("__")
        && !s.ends_with('_')
}

/// A key: snake_case, or a parameter's key in snake_case segments.
fn key_ok(k: &str) -> bool {
    snake(k) || (k.contains('.') && k.split('.').all(snake))
}

/// An array holding a null, at any depth of arrays.
fn nulls_within(v: &Value) -> bool {
    match v {
        Value::Array(items) => items.iter().any(|i| i.is_null() || nulls_within(i)),
        _ => false,
    }
}

fn walk(what: &str, path: &str, v: &Value, bad: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            let reason = m
                .iter()
                .any(|(k, v)| k.ends_with("reason") && v.as_str().is_some_and(|s| !s.is_empty()));
            for (k, v) in m {
                let here = format!("{path}.{k}");
                if !key_ok(k) {
                    bad.push(format!("{what}: key {here} is not snake_case"));
                }
                if (v.is_null() || nulls_within(v)) && !reason && !ABSENT_OK.contains(&k.as_str()) {
                    bad.push(format!(
                        "{what}: {here} is null with no null_reason beside it saying why"
                    ));
                }
                walk(what, &here, v, bad);
            }
        }
        Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                walk(what, &format!("{path}[{i}]"), item, bad);
            }
        }
        Value::String(s) => {
            let t = s.trim().to_ascii_lowercase();
            if matches!(
                t.as_str(),
                "nan" | "inf" | "-inf" | "infinity" | "-infinity"
            ) {
                bad.push(format!("{what}: {path} is the string {s:?}"));
            }
        }
        _ => {}
    }
}
