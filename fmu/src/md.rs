//! modelDescription.xml, written from a model's variable table (the same table the binary
//! checks every call against). Deterministic: no dates, no host names.

use crate::info::{LogCategory, ModelInfo};
use crate::vars::{Causality, Type, UNITS, Var};
use std::fmt::Write as _;

pub(crate) fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&apos;")
}

pub(crate) fn real(v: f64) -> String {
    // Shortest text that parses back to the same f64.
    let s = format!("{v:?}");
    s
}

/// A variable's variability: parameters fixed, Real inputs and outputs continuous, the
/// others discrete.
pub(crate) fn variability(v: &Var) -> &'static str {
    match (v.causality, v.ty) {
        (Causality::Parameter, _) => "fixed",
        (Causality::Independent, _) | (_, Type::Real) => "continuous",
        (_, Type::Boolean | Type::Integer) => "discrete",
    }
}

/// A variable's `initial` attribute: parameters exact, no attribute otherwise (inputs exact
/// and outputs calculated by default).
pub(crate) fn initial(v: &Var) -> Option<&'static str> {
    (v.causality == Causality::Parameter).then_some("exact")
}

/// The type's attributes of a variable (FMI 2.0 on its type element, FMI 3.0 on the variable):
/// a Real's `unit`, `displayUnit`, `min`, `max`, `start`; a Boolean's `start`; an Integer's
/// `min`, `max`, `start`.
pub(crate) fn type_attributes(v: &Var) -> String {
    let mut a = String::new();
    match v.ty {
        Type::Real => {
            if let Some(u) = v.unit {
                let _ = write!(a, r#" unit="{}""#, escape(u));
            }
            if let Some(d) = v.display_unit {
                let _ = write!(a, r#" displayUnit="{}""#, escape(d));
            }
            for (name, value) in [("min", v.min), ("max", v.max), ("start", v.start)] {
                if let Some(x) = value {
                    let _ = write!(a, r#" {name}="{}""#, real(x));
                }
            }
        }
        Type::Boolean => {
            if let Some(s) = v.start {
                let _ = write!(a, r#" start="{}""#, s != 0.0);
            }
        }
        Type::Integer => a.push_str(&integer_attributes(v)),
    }
    a
}

/// The `min`, `max` and `start` attributes of an Integer variable.
pub(crate) fn integer_attributes(v: &Var) -> String {
    let mut a = String::new();
    for (name, value) in [("min", v.min), ("max", v.max), ("start", v.start)] {
        if let Some(x) = value {
            let _ = write!(a, r#" {name}="{}""#, x as i64);
        }
    }
    a
}

/// The units the variables use, in the order of [`UNITS`], as `<UnitDefinitions>`.
pub(crate) fn unit_definitions(x: &mut String, vars: &[Var]) {
    let used: Vec<&str> = UNITS
        .iter()
        .map(|u| u.name)
        .filter(|n| vars.iter().any(|v| v.unit == Some(*n)))
        .collect();
    let _ = writeln!(x, "  <UnitDefinitions>");
    for u in UNITS.iter().filter(|u| used.contains(&u.name)) {
        let _ = writeln!(x, r#"    <Unit name="{}">"#, escape(u.name));
        let mut base = String::new();
        for (e, n) in u.exponents.iter().zip(["kg", "m", "s", "A", "rad"]) {
            if *e != 0 {
                let _ = write!(base, r#" {n}="{e}""#);
            }
        }
        if u.factor != 1.0 {
            let _ = write!(base, r#" factor="{}""#, real(u.factor));
        }
        let _ = writeln!(x, "      <BaseUnit{base}/>");
        for (name, factor) in u.display {
            let _ = writeln!(
                x,
                r#"      <DisplayUnit name="{}" factor="{}"/>"#,
                escape(name),
                real(*factor)
            );
        }
        let _ = writeln!(x, "    </Unit>");
    }
    let _ = writeln!(x, "  </UnitDefinitions>");
}

/// `<LogCategories>` and `<DefaultExperiment>`.
pub(crate) fn categories_and_experiment(x: &mut String, info: &ModelInfo) {
    let _ = writeln!(x, "  <LogCategories>");
    for c in LogCategory::DECLARED {
        let _ = writeln!(
            x,
            r#"    <Category name="{}" description="{}"/>"#,
            c.name(),
            escape(c.description())
        );
    }
    let _ = writeln!(x, "  </LogCategories>");
    let _ = writeln!(
        x,
        r#"  <DefaultExperiment startTime="0.0" stopTime="{}" stepSize="{}"/>"#,
        real(info.stop_time),
        real(info.step_size)
    );
}

/// The FMI 2.0 XML text.
pub fn model_description(info: &ModelInfo, vars: &[Var], guid: &str) -> String {
    let mut x = String::new();
    let _ = writeln!(x, r#"<?xml version="1.0" encoding="UTF-8"?>"#);
    let _ = writeln!(
        x,
        r#"<fmiModelDescription fmiVersion="2.0" modelName="{}" guid="{}" description="{}" generationTool="vbs-fmu {}" variableNamingConvention="structured" numberOfEventIndicators="0">"#,
        info.name,
        guid,
        escape(info.description),
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(
        x,
        r#"  <CoSimulation modelIdentifier="{}" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>"#,
        info.name
    );
    unit_definitions(&mut x, vars);
    categories_and_experiment(&mut x, info);
    let _ = writeln!(x, "  <ModelVariables>");
    // The independent variable is FMI 3.0's requirement; FMI 2.0 Co-Simulation does without
    // it, and the FMI Library (libcosim, OMSimulator) refuses one without a start value.
    for (vr, v) in vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality != Causality::Independent)
    {
        let (variability, initial) = (variability(v), initial(v));
        let mut attrs = format!(
            r#"name="{}" valueReference="{vr}" causality="{}" variability="{variability}""#,
            escape(&v.name),
            v.causality.name()
        );
        if let Some(i) = initial {
            let _ = write!(attrs, r#" initial="{i}""#);
        }
        let _ = write!(attrs, r#" description="{}""#, escape(&v.description));
        let _ = writeln!(x, "    <ScalarVariable {attrs}>");
        let _ = writeln!(x, "      <{}{}/>", v.ty.fmi2_name(), type_attributes(v));
        let _ = writeln!(x, "    </ScalarVariable>");
    }
    let _ = writeln!(x, "  </ModelVariables>");
    let _ = writeln!(x, "  <ModelStructure>");
    let outputs: Vec<usize> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    let _ = writeln!(x, "    <Outputs>");
    for i in &outputs {
        let _ = writeln!(x, r#"      <Unknown index="{i}"/>"#);
    }
    let _ = writeln!(x, "    </Outputs>");
    let _ = writeln!(x, "    <InitialUnknowns>");
    for i in &outputs {
        let _ = writeln!(x, r#"      <Unknown index="{i}"/>"#);
    }
    let _ = writeln!(x, "    </InitialUnknowns>");
    let _ = writeln!(x, "  </ModelStructure>");
    let _ = writeln!(x, "</fmiModelDescription>");
    x
}
