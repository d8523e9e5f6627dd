//! Another vehicle in the FMUs: the start values that put a parameter set (a params file, a
//! `vbs fit` result) into an FMU, through the same typed table the FMU reads its parameters
//! by. The FMUs' variables are those of the built-in notional vehicle; a set's components go
//! onto its component slots (`vehicle.NAME.*`) — each tank onto the slot of its tank, the
//! others onto the remaining slots in order, the slots left over massless and without
//! buoyancy (a zero point adds nothing: the body is the set's, bit for bit). `cargo xtask
//! start-values FILE.toml [MODEL]` prints them as JSON for a master (fmpy's `start_values`).

use crate::models::Kind;
use crate::vars::{Causality, Var};
use vbs_model::params::{Component, Field, ParamKey, Params, Topology};

/// One start value: a variable's name and value (Booleans 0/1).
pub type StartValue = (String, f64);

/// The slots of `vars`' components (the `vehicle.NAME.*` names, in table order, each with the
/// tank it is, if any) against `p`'s components: slot name → the component of `p` on it
/// (None: left massless).
fn slots<'a>(
    vars: &[Var],
    notional: &Params,
    p: &'a Params,
) -> Result<Vec<(String, Option<&'a Component>)>, String> {
    let mut names: Vec<String> = Vec::new();
    for v in vars {
        if let Some(b) = &v.param
            && let ParamKey::Component { name, .. } = &b.key
            && !names.contains(name)
        {
            names.push(name.clone());
        }
    }
    if names.is_empty() {
        // An FMU without a body (VbsActuator).
        return Ok(Vec::new());
    }
    let tank_of = |slot: &str| {
        notional
            .components
            .iter()
            .find(|c| c.name == slot)
            .and_then(|c| c.tank)
    };
    let mut others = p.components.iter().filter(|c| c.tank.is_none());
    let mut out = Vec::new();
    for slot in names {
        let c = match tank_of(&slot) {
            Some(t) => p.tank_component(t),
            None => others.next(),
        };
        out.push((slot, c));
    }
    let rest: Vec<&str> = others.map(|c| c.name.as_str()).collect();
    if !rest.is_empty() {
        let free = out.iter().filter(|(s, _)| tank_of(s).is_none()).count();
        return Err(format!(
            "{}: {} components besides the tanks, the FMUs have {free} slots for them (merge components that sit together: {} left over)",
            p.source,
            p.components.iter().filter(|c| c.tank.is_none()).count(),
            rest.join(", ")
        ));
    }
    Ok(out)
}

/// The value of `field` of component `c` (None: a massless, buoyancy-free point at the hull's
/// origin).
fn field(c: Option<&Component>, f: Field) -> f64 {
    match (c, f) {
        (Some(c), Field::Mass) => c.mass,
        (Some(c), Field::Buoyancy) => c.buoyancy,
        (Some(c), Field::X) => c.x,
        (Some(c), Field::Z) => c.z,
        (None, _) => 0.0,
    }
}

/// The start values that make an FMU of `kind` the vehicle of `p`: every parameter the params
/// describe (the actuator's on each side, the environment, the supply, the hull, the
/// components, the pump topology; VbsController's initial fills), in table order. The
/// experiment's own parameters (initial depth and pitch, the controller's period and law) are
/// left to the master.
pub fn start_values(kind: Kind, p: &Params) -> Result<Vec<StartValue>, String> {
    let vars = kind.variables()?;
    let notional = crate::models::notional()?;
    let slots = slots(&vars, &notional, p)?;
    let mut out = Vec::new();
    for v in &vars {
        if v.causality != Causality::Parameter {
            continue;
        }
        let value = match (&v.param, v.name.as_str()) {
            (Some(b), _) => match &b.key {
                ParamKey::Table(k) => p
                    .effective(*k)
                    .ok_or_else(|| format!("{}: no value for {} ({})", p.source, b.key, v.name))?,
                ParamKey::Component { name, field: f } => {
                    let c = slots.iter().find(|(s, _)| s == name).and_then(|(_, c)| *c);
                    field(c, *f)
                }
            },
            (None, "shared_pump") => {
                f64::from(u8::from(p.actuator.topology == Topology::SharedPump))
            }
            (None, "fore.initial_fill" | "aft.initial_fill") if kind == Kind::Controller => {
                p.actuator.initial_fill
            }
            _ => continue,
        };
        v.check(value).map_err(|e| format!("{}: {e}", p.source))?;
        out.push((v.name.clone(), value));
    }
    Ok(out)
}

/// The same as JSON: `{"name": value, …}` (Booleans as true/false, for fmpy).
pub fn start_values_json(kind: Kind, p: &Params) -> Result<String, String> {
    let vars = kind.variables()?;
    let values = start_values(kind, p)?;
    let items: Vec<String> = values
        .iter()
        .map(|(name, x)| {
            let boolean = vars
                .iter()
                .any(|v| &v.name == name && v.ty == crate::vars::Type::Boolean);
            let text = if boolean {
                (*x != 0.0).to_string()
            } else {
                crate::md::real(*x)
            };
            format!("  \"{name}\": {text}")
        })
        .collect();
    Ok(format!("{{\n{}\n}}\n", items.join(",\n")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::table::Table;
    use vbs_model::params::Tank;
    use vbs_model::vehicle::Body;

    fn demo() -> Params {
        Params::demo_platform().unwrap()
    }

    /// The demo platform put into VbsVehicle and VbsController: the params each builds from
    /// its start values are the platform's, and so its body is, bit for bit (mass, CG,
    /// inertia, neutral water), with its shared pump.
    #[test]
    fn the_demo_platform_goes_into_the_fmus_bit_for_bit() {
        let p = demo();
        let want = Body::from_params(&p).unwrap();
        for kind in [Kind::Vehicle, Kind::Controller, Kind::Hull, Kind::Actuator] {
            let vars = kind.variables().unwrap();
            let mut values: Vec<f64> = vars.iter().map(|v| v.start.unwrap_or(0.0)).collect();
            let set = vec![true; vars.len()];
            for (name, x) in start_values(kind, &p).unwrap() {
                let i = vars.iter().position(|v| v.name == name).unwrap();
                values[i] = x;
            }
            let t = Table::new(&vars, &values, &set);
            let side = (kind == Kind::Vehicle).then_some(Tank::Fore);
            let q = t.params(side).unwrap();
            if kind != Kind::Hull {
                assert_eq!(q.actuator.tank_volume, p.actuator.tank_volume, "{kind:?}");
                assert_eq!(q.actuator.nozzle_efficiency, p.actuator.nozzle_efficiency);
                assert_eq!(q.supply_voltage(), p.supply_voltage());
            }
            if kind == Kind::Actuator {
                continue;
            }
            let got = Body::from_params(&q).unwrap();
            for w in [[0.0, 0.0], [1e-4, 0.5e-4], [2.5e-4, 2.5e-4]] {
                let (a, b) = (got.mass_properties(w), want.mass_properties(w));
                assert_eq!(a.mass.to_bits(), b.mass.to_bits(), "{kind:?}");
                assert_eq!(a.xg.to_bits(), b.xg.to_bits(), "{kind:?}");
                assert_eq!(a.zg.to_bits(), b.zg.to_bits(), "{kind:?}");
                assert_eq!(a.iy.to_bits(), b.iy.to_bits(), "{kind:?}");
            }
            assert_eq!(
                got.neutral_water_volume().to_bits(),
                want.neutral_water_volume().to_bits()
            );
            assert_eq!(got.spheres.len(), want.spheres.len());
            let shared = values[vars
                .iter()
                .position(|v| v.name == "shared_pump")
                .unwrap_or(0)];
            if kind != Kind::Hull {
                assert_eq!(shared, 1.0, "{kind:?}: the platform's one pump");
            }
        }
    }

    #[test]
    fn too_many_components_are_refused_naming_them() {
        let mut p = demo();
        for k in 0..3 {
            let mut c = p.components[4].clone();
            c.name = format!("extra{k}");
            p.components.push(c);
        }
        let e = start_values(Kind::Vehicle, &p).unwrap_err();
        assert!(e.contains("4 slots") && e.contains("extra2"), "{e}");
    }
}
