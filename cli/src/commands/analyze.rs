//! `vbs analyze …`: the design analyses, as JSON or a summary, each with an optional plot.
//! The evaluation is `vbs_sweep::analysis::evaluate`, the function a sweep's rows come from; a
//! result with null numbers says why in `null_reason`.

use crate::cli::Analyze;
use crate::commands::{load_params, plot_error, print_result};
use crate::error::CliError;
use serde_json::Value;
use vbs_figures::plot;
use vbs_sweep::analysis::evaluate;

/// Run one analysis.
pub fn run(a: Analyze) -> Result<(), CliError> {
    let (analysis, params, out) = a.parts();
    // A plot file the command cannot write is refused before any work.
    if let Some(path) = &out.plot {
        plot::check_extension(path).map_err(|e| plot_error(path, e))?;
    }
    let params = load_params(params)?;
    let done = evaluate(&analysis, &params)?;
    if let Some(path) = &out.plot {
        let fig = (done.figure)()?;
        plot::render_to(&fig, path).map_err(|e| plot_error(path, e))?;
    }
    let mut json = done.json;
    if let (Some(reason), Value::Object(m)) = (null_reason(&json), &mut json) {
        m.insert("null_reason".into(), Value::String(reason));
    }
    print_result(&json, out.json)
}

/// Why the result's null numbers are null (docs/interfaces.md §3.1), None where none is: the
/// efficiency where the pump cannot start or the fill stops short of 0.8, the CABS comparison
/// no efficiency wins. A null no rule here explains is named as such, never left unexplained.
fn null_reason(json: &Value) -> Option<String> {
    let Value::Object(m) = json else { return None };
    let nulls: Vec<&str> = m
        .iter()
        .filter(|(_, v)| v.is_null())
        .map(|(k, _)| k.as_str())
        .collect();
    if nulls.is_empty() {
        return None;
    }
    let limit = m.get("fill_fraction_limit").and_then(Value::as_f64);
    let mut why = Vec::new();
    let mut explained: Vec<&str> = Vec::new();
    if let Some(h) = limit.filter(|h| *h <= 0.0) {
        why.push(format!(
            "the pump cannot start (fill_fraction_limit {h} ≤ 0: the stall or the pressure limit \
             is below the tank's pressure before any water is in), so there is no fill to \
             average, time or draw"
        ));
        explained.extend([
            "average_efficiency",
            "average_efficiency_04_08",
            "fill_time_s",
            "energy_j",
            "curve",
        ]);
    } else if let (Some(h), true) = (limit, nulls.contains(&"average_efficiency_04_08")) {
        why.push(format!(
            "average_efficiency_04_08: the fill ends at fill_fraction_limit {h}, short of 0.8"
        ));
        explained.push("average_efficiency_04_08");
    }
    if nulls.contains(&"break_even_efficiency") {
        why.push(
            "break_even_efficiency: no efficiency ≤ 1 lets the VBS store less than the CABS \
             (vbs_cannot_win)"
                .to_string(),
        );
        explained.push("break_even_efficiency");
    }
    let rest: Vec<&str> = nulls
        .iter()
        .filter(|k| !explained.contains(k))
        .copied()
        .collect();
    if !rest.is_empty() {
        why.push(format!("{}: not defined at this point", rest.join(", ")));
    }
    Some(why.join("; "))
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn every_null_is_explained() {
        let r = null_reason(
            &json!({"average_efficiency": null, "fill_fraction_limit": -2.5,
            "curve": null}),
        )
        .unwrap();
        assert!(
            r.starts_with("the pump cannot start (fill_fraction_limit -2.5"),
            "{r}"
        );
        let r = null_reason(&json!({"average_efficiency_04_08": null,
            "fill_fraction_limit": 0.62}))
        .unwrap();
        assert!(
            r.contains("ends at fill_fraction_limit 0.62, short of 0.8"),
            "{r}"
        );
        let r = null_reason(&json!({"break_even_efficiency": null, "other_m": null})).unwrap();
        assert!(r.contains("vbs_cannot_win") && r.ends_with("other_m: not defined at this point"));
        assert_eq!(null_reason(&json!({"a": 1.0})), None);
    }
}
