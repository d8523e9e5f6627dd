//! One entry of a parameter file as TOML: `[value, "unit", "provenance"]`, and the words for
//! what a TOML value is, for the messages.

use super::error::ParamError;

pub(super) fn describe_toml_type(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

pub(super) fn as_number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

pub(super) fn parse_entry(
    key: &str,
    unit: &str,
    value: &toml::Value,
) -> Result<(f64, String), ParamError> {
    let form = || ParamError::Form {
        key: key.to_string(),
        message: format!(
            "expected [value, \"{unit}\", \"provenance\"], found {}",
            describe_toml_type(value)
        ),
    };
    let toml::Value::Array(items) = value else {
        return Err(form());
    };
    if items.len() != 3 {
        return Err(ParamError::Form {
            key: key.to_string(),
            message: format!(
                "expected [value, \"{unit}\", \"provenance\"] (3 items), found {} items",
                items.len()
            ),
        });
    }
    let number = as_number(&items[0]).ok_or_else(|| ParamError::Form {
        key: key.to_string(),
        message: format!(
            "the value (first item) must be a number, found {}",
            describe_toml_type(&items[0])
        ),
    })?;
    let toml::Value::String(found_unit) = &items[1] else {
        return Err(ParamError::Form {
            key: key.to_string(),
            message: format!(
                "the unit (second item) must be the string \"{unit}\", found {}",
                describe_toml_type(&items[1])
            ),
        });
    };
    if found_unit != unit {
        return Err(ParamError::Unit {
            key: key.to_string(),
            found: found_unit.clone(),
            expected: unit.to_string(),
        });
    }
    let toml::Value::String(provenance) = &items[2] else {
        return Err(ParamError::Form {
            key: key.to_string(),
            message: format!(
                "the provenance (third item) must be a string, found {}",
                describe_toml_type(&items[2])
            ),
        });
    };
    Ok((number, provenance.clone()))
}
