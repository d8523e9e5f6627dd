//! Access by key: a key parsed once into a [`ParamKey`] ([`Params::key`]), one value got and
//! set by it (`section.key` or `vehicle.COMPONENT.FIELD`, typed or as text: [`AsKey`]), the
//! `--set` overrides, and the values derived from others (precharge, supply voltage).

use super::components::{Component, Tank};
use super::error::ParamError;
use super::schema::{FIELDS, Field, KEYS, Key, ParamKey, SECTIONS, Section, VEHICLE, allowed_keys};
use super::set::{Environment, Params, Topology};
use std::borrow::Cow;

/// What names a parameter: a typed key ([`ParamKey`], [`Key`]), or its text, parsed against
/// the set on the way ([`Params::key`]). [`Params::get`] and [`Params::set`] take any of them;
/// a program parses a key once and keeps the typed one.
pub trait AsKey {
    /// The typed key, checked against `p` where it is text.
    fn param_key(&self, p: &Params) -> Result<Cow<'_, ParamKey>, ParamError>;
}

impl AsKey for ParamKey {
    fn param_key(&self, _: &Params) -> Result<Cow<'_, ParamKey>, ParamError> {
        Ok(Cow::Borrowed(self))
    }
}

impl AsKey for Key {
    fn param_key(&self, _: &Params) -> Result<Cow<'_, ParamKey>, ParamError> {
        Ok(Cow::Owned(ParamKey::Table(*self)))
    }
}

impl AsKey for str {
    fn param_key(&self, p: &Params) -> Result<Cow<'_, ParamKey>, ParamError> {
        p.key(self).map(Cow::Owned)
    }
}

impl<T: AsKey + ?Sized> AsKey for &T {
    fn param_key(&self, p: &Params) -> Result<Cow<'_, ParamKey>, ParamError> {
        (**self).param_key(p)
    }
}

impl AsKey for String {
    fn param_key(&self, p: &Params) -> Result<Cow<'_, ParamKey>, ParamError> {
        p.key(self).map(Cow::Owned)
    }
}

impl Params {
    /// Apply one `section.key=value` override (the `--set` syntax), without validating.
    pub fn apply_override(&mut self, arg: &str) -> Result<(), ParamError> {
        let Some((key, value)) = arg.split_once('=') else {
            return Err(ParamError::BadOverride {
                arg: arg.to_string(),
                message: format!("expected section.key=value, e.g. {}=0.5", Key::InitialFill),
            });
        };
        let (key, value) = (key.trim(), value.trim());
        let key = self.key(key)?;
        if key == ParamKey::Table(Key::Topology) {
            self.actuator.topology =
                Topology::parse(value).ok_or_else(|| ParamError::BadOverride {
                    arg: arg.to_string(),
                    message: format!(
                        "\"{value}\" is not a topology (allowed: {})",
                        Topology::names()
                    ),
                })?;
        } else {
            let number: f64 = value.parse().map_err(|_| ParamError::BadOverride {
                arg: arg.to_string(),
                message: format!("\"{value}\" is not a number"),
            })?;
            self.set(&key, number)?;
        }
        self.provenance
            .insert(key.to_string(), "set on the command line".to_string());
        Ok(())
    }

    /// The typed key of `key` (`section.key` or `vehicle.COMPONENT.FIELD`): a key of the
    /// table, or a field of one of this set's components; a key it does not have is refused,
    /// naming what is allowed.
    pub fn key(&self, key: &str) -> Result<ParamKey, ParamError> {
        let unknown = |allowed: String| ParamError::UnknownKey {
            key: key.to_string(),
            allowed,
        };
        let (section, rest) = key.split_once('.').unwrap_or((key, ""));
        if section == VEHICLE {
            let names = || {
                self.components
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let Some((name, field)) = rest.rsplit_once('.') else {
                return Err(unknown(format!(
                    "{VEHICLE}.COMPONENT.FIELD with COMPONENT among: {}",
                    names()
                )));
            };
            if !self.components.iter().any(|c| c.name == name) {
                return Err(unknown(format!("components: {}", names())));
            }
            let Some(field) = Field::parse(field) else {
                let fields: Vec<&str> = FIELDS.iter().map(|f| f.name).collect();
                return Err(unknown(format!("fields: {}", fields.join(", "))));
            };
            return Ok(ParamKey::Component {
                name: name.to_string(),
                field,
            });
        }
        if let Some(k) = Key::parse(key) {
            return Ok(ParamKey::Table(k));
        }
        Err(unknown(match Section::parse(section) {
            Some(s) => allowed_keys(s),
            None => format!(
                "section.key with a section among {SECTIONS} (scenarios are set in a scenario file)"
            ),
        }))
    }

    /// The value of a parameter by key: `section.key`, or `vehicle.COMPONENT.FIELD`, as text
    /// or typed ([`AsKey`]). The precharge is the effective one ([`Params::precharge`]).
    pub fn get(&self, key: &(impl AsKey + ?Sized)) -> Result<f64, ParamError> {
        let key = key.param_key(self)?;
        match key.as_ref() {
            ParamKey::Component { name, field } => {
                Ok(field.spec().get(self.component_named(&key, name)?))
            }
            ParamKey::Table(k) => {
                self.numeric(&key, *k, "this parameter set has no [hull]")?;
                if *k == Key::Precharge {
                    return Ok(self.precharge());
                }
                k.spec().get(self).ok_or_else(|| ParamError::Missing {
                    key: key.to_string(),
                    why: "not given in this parameter set".to_string(),
                })
            }
        }
    }

    /// Set a parameter by key, as text or typed ([`AsKey`]); no validation: call
    /// [`Params::validate`] after a batch. Typed, it formats nothing and allocates nothing.
    pub fn set(&mut self, key: &(impl AsKey + ?Sized), value: f64) -> Result<(), ParamError> {
        let key = key.param_key(self)?;
        match key.as_ref() {
            ParamKey::Component { name, field } => {
                let Some(c) = self.components.iter_mut().find(|c| c.name == *name) else {
                    return Err(self.no_component(&key));
                };
                field.spec().set(c, value);
            }
            ParamKey::Table(k) => {
                self.numeric(&key, *k, "this parameter set has no [hull] to set it in")?;
                (k.spec().set)(self, value);
            }
        }
        Ok(())
    }

    /// Refuse the topology (not a number) and a hull key where there is no hull.
    fn numeric(&self, key: &ParamKey, k: Key, no_hull: &str) -> Result<(), ParamError> {
        if !k.is_number() {
            return Err(ParamError::Form {
                key: key.to_string(),
                message: format!(
                    "not a number: the topology is a name ({}), set with --set {k}=NAME",
                    Topology::names()
                ),
            });
        }
        if k.spec().section == Section::Hull && self.hull.is_none() {
            return Err(ParamError::Missing {
                key: key.to_string(),
                why: no_hull.to_string(),
            });
        }
        Ok(())
    }

    fn component_named(&self, key: &ParamKey, name: &str) -> Result<&Component, ParamError> {
        self.components
            .iter()
            .find(|c| c.name == name)
            .ok_or_else(|| self.no_component(key))
    }

    fn no_component(&self, key: &ParamKey) -> ParamError {
        let names: Vec<&str> = self.components.iter().map(|c| c.name.as_str()).collect();
        ParamError::UnknownKey {
            key: key.to_string(),
            allowed: format!("components: {}", names.join(", ")),
        }
    }

    /// The effective precharge Pg0 [Pa]: as given, else eq. 3, `σ (Patm + ρ g Zmax)`.
    /// NaN when neither is available (refused by [`Params::validate`]).
    pub fn precharge(&self) -> f64 {
        if let Some(p) = self.actuator.precharge_given {
            return p;
        }
        match (self.actuator.safety_factor, self.actuator.depth_limit) {
            (Some(sigma), Some(z)) => precharge_rule(sigma, z, &self.environment),
            _ => f64::NAN,
        }
    }

    /// The safety factor σ of eq. 3: `actuator.safety_factor`, else [`DEFAULT_SAFETY_FACTOR`].
    /// (The precharge itself is never derived with the default: [`Params::with_depth_limit`]
    /// refuses a set without a safety factor.)
    pub fn safety_factor(&self) -> f64 {
        self.actuator.safety_factor.unwrap_or(DEFAULT_SAFETY_FACTOR)
    }

    /// The value in force for `key`: as given, else the one it is derived from (the
    /// precharge by eq. 3, the supply voltage from the nominal voltage); None for a key
    /// neither given nor derived (or not a number).
    pub fn effective(&self, key: Key) -> Option<f64> {
        match key {
            Key::SupplyVoltage => Some(self.supply_voltage()),
            k => self.get(&k).ok(),
        }
    }

    /// The pump supply voltage at full throttle: `supply_voltage`, else `nominal_voltage`.
    pub fn supply_voltage(&self) -> f64 {
        self.actuator
            .supply_voltage
            .unwrap_or(self.actuator.nominal_voltage)
    }

    /// A copy whose precharge is re-derived by eq. 3 at design depth limit `z` (and, if given,
    /// safety factor `sigma`), as the analyses' `--depth-limit` does.
    pub fn with_depth_limit(&self, z: f64, sigma: Option<f64>) -> Result<Self, ParamError> {
        let mut p = self.clone();
        if let Some(s) = sigma {
            p.actuator.safety_factor = Some(s);
        }
        if p.actuator.safety_factor.is_none() {
            return Err(ParamError::Missing {
                key: Key::SafetyFactor.full_key(),
                why: "a depth limit sets the precharge by eq. 3, which needs the safety factor; give it in the file, with --set or --safety-factor".to_string(),
            });
        }
        p.actuator.depth_limit = Some(z);
        p.actuator.precharge_given = None;
        p.validate()?;
        Ok(p)
    }

    /// The component that is tank `t`.
    pub fn tank_component(&self, t: Tank) -> Option<&Component> {
        self.components.iter().find(|c| c.tank == Some(t))
    }

    /// Every numeric key this set has a value for, typed, in table order, with the vehicle's
    /// component fields last.
    pub fn param_keys(&self) -> Vec<ParamKey> {
        let mut out: Vec<ParamKey> = KEYS
            .iter()
            .map(|k| k.id)
            .filter(|k| self.get(k).is_ok())
            .map(ParamKey::Table)
            .collect();
        for c in &self.components {
            for field in Field::ALL {
                out.push(ParamKey::Component {
                    name: c.name.clone(),
                    field,
                });
            }
        }
        out
    }

    /// [`Params::param_keys`] as text.
    pub fn keys(&self) -> Vec<String> {
        self.param_keys().iter().map(ToString::to_string).collect()
    }
}

/// The safety factor σ of eq. 3 the analyses use where a parameter set gives none: the
/// thesis' 1.1, which with fresh water reproduces the precharges of its Fig. 3 (2.7, 4.4 and
/// 7.6 bar at 15, 30 and 60 m).
pub const DEFAULT_SAFETY_FACTOR: f64 = 1.1;

/// Eq. 3: `Pg0 = σ (Patm + ρ g Zmax)`.
pub fn precharge_rule(sigma: f64, depth_limit: f64, env: &Environment) -> f64 {
    sigma * (env.p_atm + env.rho * env.g * depth_limit)
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{edited, load, notional};
    use super::super::*;

    #[test]
    fn precharge_rules() {
        // Without precharge and without safety factor there is no way to get it.
        let t = edited(
            "safety_factor    = [1.1,     \"1\",     \"assumed: reproduces 2.7/4.4/7.6 bar at 15/30/60 m (Fig. 3)\"]\n",
            "",
        );
        let e = load(&t).unwrap_err();
        assert!(
            matches!(&e, ParamError::Missing { key, .. } if key == "actuator.precharge"),
            "{e}"
        );
        // A given precharge wins over eq. 3.
        let p = Params::parse_with_overrides(
            NOTIONAL_VEHICLE_TOML,
            "t",
            &["actuator.precharge=5e5".to_string()],
        )
        .unwrap();
        assert_eq!(p.precharge(), 5e5);
        // --depth-limit re-derives it by eq. 3: 1.1 × (101325 + 9810 × 60) = 758917.5 Pa.
        let q = p.with_depth_limit(60.0, None).unwrap();
        assert!((q.precharge() - 758_917.5).abs() < 1e-6);
        // The demo platform has no safety factor: a depth limit alone cannot set a precharge.
        let d = Params::demo_platform().unwrap();
        assert!(matches!(
            d.with_depth_limit(10.0, None),
            Err(ParamError::Missing { .. })
        ));
        assert!(d.with_depth_limit(10.0, Some(1.1)).is_ok());
    }

    #[test]
    fn the_safety_factor_is_the_files_else_the_default() {
        // data/notional_vehicle.toml gives 1.1; data/demo_platform.toml gives none.
        let p = Params::parse_with_overrides(
            NOTIONAL_VEHICLE_TOML,
            "t",
            &["actuator.safety_factor=1.3".to_string()],
        )
        .unwrap();
        assert_eq!(p.safety_factor(), 1.3);
        let d = Params::demo_platform().unwrap();
        assert_eq!(d.actuator.safety_factor, None);
        assert_eq!(d.safety_factor(), DEFAULT_SAFETY_FACTOR);
        // Eq. 3 with the default at 15 m: 1.1 × (101325 + 1000 × 9.81 × 15) = 273322.5 Pa,
        // Fig. 3's 2.7 bar.
        let pg0 = precharge_rule(DEFAULT_SAFETY_FACTOR, 15.0, &notional().environment);
        assert!((pg0 - 273_322.5).abs() < 1e-6, "{pg0}");
    }

    #[test]
    fn overrides_reach_every_kind_of_key() {
        let p = Params::parse_with_overrides(
            NOTIONAL_VEHICLE_TOML,
            "t",
            &[
                "actuator.initial_fill=0.5".to_string(),
                "vehicle.electronics.buoyancy = 10.4".to_string(),
                "hull.length=0.7".to_string(),
                "actuator.topology=shared_pump".to_string(),
            ],
        )
        .unwrap();
        assert_eq!(p.actuator.initial_fill, 0.5);
        assert_eq!(p.get("vehicle.electronics.buoyancy").unwrap(), 10.4);
        assert_eq!(p.hull.unwrap().length, 0.7);
        assert_eq!(p.actuator.topology, Topology::SharedPump);
        assert_eq!(
            p.provenance["actuator.initial_fill"],
            "set on the command line"
        );
        for (arg, needle) in [
            ("actuator.initial_fil=0.5", "unknown key"),
            ("actuator.initial_fill", "section.key=value"),
            ("actuator.initial_fill=abc", "not a number"),
            ("actuator.initial_fill=1.0", "[0, 1)"),
            ("vehicle.nothing.mass=1", "components:"),
            ("vehicle.keel.volume=1", "fields:"),
            ("scenario.pitch.duration=3", "scenario file"),
        ] {
            let e = Params::parse_with_overrides(NOTIONAL_VEHICLE_TOML, "t", &[arg.to_string()])
                .unwrap_err();
            assert!(e.to_string().contains(needle), "{arg}: {e}");
        }
    }

    #[test]
    fn get_and_set_round_trip_every_key() {
        let mut p = notional();
        for key in p.keys() {
            let v = p.get(&key).unwrap();
            p.set(&key, v * 1.0).unwrap();
            assert_eq!(p.get(&key).unwrap(), v, "{key}");
        }
        assert!(p.keys().contains(&"vehicle.keel.x".to_string()));
        assert!(p.validate().is_ok());
    }
}

/// What a typed key saves the fit's every evaluation: a set by typed key, by text (parsed
/// once per call), and by the lookup the text went through before the table was typed (each
/// row's full key formatted and compared). A measurement, not a check: run it with
/// `cargo test --release -p vbs-model --lib typed_against_text -- --ignored --nocapture`.
#[cfg(test)]
mod timing {
    use super::super::*;
    #[test]
    #[ignore = "a timing measurement, not a check: run it with --ignored --nocapture"]
    fn typed_against_text() {
        let mut p = Params::notional().unwrap();
        let keys = [
            "actuator.nozzle_efficiency",
            "actuator.motor_resistance",
            "actuator.pump_displacement",
            "vehicle.electronics.buoyancy",
        ];
        let typed: Vec<ParamKey> = keys.iter().map(|k| p.key(k).unwrap()).collect();
        let n = 200_000;
        let t = std::time::Instant::now();
        for i in 0..n {
            for k in &typed {
                p.set(k, 0.5 + (i % 7) as f64 * 1e-3).unwrap();
            }
        }
        let typed_ns = t.elapsed().as_nanos() as f64 / (n * 4) as f64;
        let t = std::time::Instant::now();
        for i in 0..n {
            for k in &keys {
                p.set(*k, 0.5 + (i % 7) as f64 * 1e-3).unwrap();
            }
        }
        let text_ns = t.elapsed().as_nanos() as f64 / (n * 4) as f64;
        // The old lookup: the table searched by formatting each row's full key.
        let t = std::time::Instant::now();
        for i in 0..n {
            for k in &keys {
                if let Some(rest) = k.strip_prefix("vehicle.") {
                    let (name, _) = rest.rsplit_once('.').unwrap();
                    let c = p.components.iter_mut().find(|c| c.name == name).unwrap();
                    c.buoyancy = 0.5 + (i % 7) as f64 * 1e-3;
                } else {
                    let spec = KEYS
                        .iter()
                        .find(|s| s.key != "topology" && s.full_key() == *k)
                        .unwrap();
                    (spec.set)(&mut p, 0.5 + (i % 7) as f64 * 1e-3);
                }
            }
        }
        let old_ns = t.elapsed().as_nanos() as f64 / (n * 4) as f64;
        println!(
            "per set: typed {typed_ns:.1} ns, text {text_ns:.1} ns, old text lookup {old_ns:.1} ns"
        );
    }
}
