//! The values a sweep sets: a swept key's value or a flag's, as the spec writes it and as a
//! row and a `--set` show it.

/// A swept value or a flag's value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number.
    Num(f64),
    /// A whole number, as written (an integer flag such as `--curve-points`).
    Int(i64),
    /// Text (e.g. `actuator.topology`'s `shared_pump`).
    Text(String),
}

impl Value {
    /// As written in the CSV and handed to `--set`/a flag: a number in the shortest form that
    /// reads back to the same bits (as the JSON of `vbs` prints it).
    pub fn text(&self) -> String {
        match self {
            Value::Num(x) => number(*x),
            Value::Int(i) => i.to_string(),
            Value::Text(s) => s.clone(),
        }
    }

    /// As a number, if it is one.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Num(x) => Some(*x),
            Value::Int(i) => Some(*i as f64),
            Value::Text(_) => None,
        }
    }
}

/// `x` in the shortest decimal form that reads back to the same bits; empty if not finite.
pub fn number(x: f64) -> String {
    serde_json::Number::from_f64(x).map_or_else(String::new, |n| n.to_string())
}

/// A TOML value as a swept or flag value: a number or a string.
pub fn value_of(v: &toml::Value) -> Option<Value> {
    match v {
        toml::Value::Float(x) => Some(Value::Num(*x)),
        toml::Value::Integer(i) => Some(Value::Int(*i)),
        toml::Value::String(s) => Some(Value::Text(s.clone())),
        _ => None,
    }
}

/// Flags and their values as written on a command line (`--FLAG=TEXT`).
pub fn texts(args: &[(String, Value)]) -> Vec<(String, String)> {
    args.iter().map(|(f, v)| (f.clone(), v.text())).collect()
}
