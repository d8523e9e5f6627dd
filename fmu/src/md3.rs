//! The FMI 3.0 modelDescription.xml, written from the same variable table as the FMI 2.0 one
//! ([`crate::md`]): the same names, value references, units, start values, causalities and
//! ranges, in FMI 3.0's words — `Float64`, `Boolean` and `Int32` elements with their
//! attributes, an `instantiationToken` (the GUID), `<Output>` and `<InitialUnknown>`
//! elements by value reference, and the Co-Simulation capabilities of FMI 3.0 (Event Mode,
//! early return). Deterministic: no dates, no host names.

use crate::info::ModelInfo;
use crate::md::{
    categories_and_experiment, escape, initial, type_attributes, unit_definitions, variability,
};
use crate::vars::{Causality, Var};
use std::fmt::Write as _;

/// The Co-Simulation capability flags, as written (docs/guide.md, FMUs, explains each).
pub const CAPABILITIES: &[(&str, &str)] = &[
    ("needsExecutionTool", "false"),
    ("canBeInstantiatedOnlyOncePerProcess", "false"),
    ("canGetAndSetFMUState", "true"),
    ("canSerializeFMUState", "true"),
    ("providesDirectionalDerivatives", "false"),
    ("providesAdjointDerivatives", "false"),
    ("providesPerElementDependencies", "false"),
    ("canHandleVariableCommunicationStepSize", "true"),
    ("maxOutputDerivativeOrder", "0"),
    ("providesIntermediateUpdate", "false"),
    ("mightReturnEarlyFromDoStep", "true"),
    ("canReturnEarlyAfterIntermediateUpdate", "false"),
    ("hasEventMode", "true"),
    ("providesEvaluateDiscreteStates", "false"),
];

/// The XML text.
pub fn model_description(info: &ModelInfo, vars: &[Var], token: &str) -> String {
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="3.0" modelName="{}" instantiationToken="{}" description="{}" generationTool="vbs-fmu {}" variableNamingConvention="structured">"#,
        info.name,
        token,
        escape(info.description),
        env!("CARGO_PKG_VERSION")
    );
    let mut caps = String::new();
    for (name, value) in CAPABILITIES {
        let _ = write!(caps, r#" {name}="{value}""#);
    }
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}"{caps}/>"#,
        info.name
    );
    unit_definitions(&mut x, vars);
    categories_and_experiment(&mut x, info);
    let _ = writeln!(x, "  <ModelVariables>");
    for (vr, v) in vars.iter().enumerate() {
        let mut a = format!(
            r#"name="{}" valueReference="{vr}" causality="{}" variability="{}""#,
            escape(&v.name),
            v.causality.name(),
            variability(v)
        );
        if let Some(i) = initial(v) {
            let _ = write!(a, r#" initial="{i}""#);
        }
        let _ = write!(a, r#" description="{}""#, escape(&v.description));
        a.push_str(&type_attributes(v));
        let _ = writeln!(x, "    <{} {a}/>", v.ty.fmi3_name());
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    let outputs: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i)
        .collect();
    for vr in &outputs {
        let _ = writeln!(x, r#"    <Output valueReference="{vr}"/>"#);
    }
    for vr in &outputs {
        let _ = writeln!(x, r#"    <InitialUnknown valueReference="{vr}"/>"#);
    }
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}
