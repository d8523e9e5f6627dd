//! A parameter set written back as a parameter file: every value as used (the file's, and
//! those `--set` changed), with its unit and provenance, the components and the scenario
//! tables. Reading the text back gives the same set — for a log that must say exactly which
//! vehicle it was made with (a simulated log's metadata).

use super::components::COMPONENT_FIELDS;
use super::schema::KEYS;
use super::set::Params;
use toml::{Table, Value};

impl Params {
    /// The set as parameter-file TOML, read back by [`Params::parse`] to the same values.
    pub fn to_toml(&self) -> String {
        let mut doc = Table::new();
        let mut sections: [(&str, Table); 3] = [
            ("environment", Table::new()),
            ("actuator", Table::new()),
            ("hull", Table::new()),
        ];
        sections[1].1.insert(
            "topology".into(),
            Value::String(self.actuator.topology.name().into()),
        );
        for spec in KEYS.iter() {
            let Some(v) = spec.get(self) else { continue };
            let full = spec.full_key();
            let provenance = self.provenance.get(&full).cloned().unwrap_or_default();
            let entry = Value::Array(vec![
                Value::Float(v),
                Value::String(spec.unit.into()),
                Value::String(provenance),
            ]);
            if let Some((_, t)) = sections.iter_mut().find(|(n, _)| *n == spec.section.name()) {
                t.insert(spec.key.into(), entry);
            }
        }
        for (name, t) in sections {
            if !t.is_empty() {
                doc.insert(name.into(), Value::Table(t));
            }
        }
        if !self.components.is_empty() {
            let lines = self
                .components
                .iter()
                .map(|c| {
                    let mut t = Table::new();
                    t.insert("name".into(), Value::String(c.name.clone()));
                    for (field, v) in [
                        ("mass", c.mass),
                        ("buoyancy", c.buoyancy),
                        ("x", c.x),
                        ("z", c.z),
                    ] {
                        t.insert(field.into(), Value::Float(v));
                    }
                    if let Some(tank) = c.tank {
                        t.insert("tank".into(), Value::String(tank.to_string()));
                    }
                    // One string where the four agree (as the files write it), else by field.
                    let given: Vec<(&str, &String)> = COMPONENT_FIELDS
                        .iter()
                        .filter_map(|(f, _)| {
                            self.provenance
                                .get(&format!("vehicle.{}.{f}", c.name))
                                .map(|p| (*f, p))
                        })
                        .collect();
                    if given.len() == COMPONENT_FIELDS.len()
                        && given.iter().all(|(_, p)| *p == given[0].1)
                    {
                        t.insert("provenance".into(), Value::String(given[0].1.clone()));
                    } else if !given.is_empty() {
                        let by_field: Table = given
                            .into_iter()
                            .map(|(f, p)| (f.to_string(), Value::String(p.clone())))
                            .collect();
                        t.insert("provenance".into(), Value::Table(by_field));
                    }
                    Value::Table(t)
                })
                .collect();
            let mut vehicle = Table::new();
            vehicle.insert("component".into(), Value::Array(lines));
            doc.insert("vehicle".into(), Value::Table(vehicle));
        }
        if !self.scenarios.is_empty() {
            let s: Table = self
                .scenarios
                .iter()
                .map(|(k, v)| (k.clone(), Value::Table(v.clone())))
                .collect();
            doc.insert("scenario".into(), Value::Table(s));
        }
        let body = toml::to_string(&doc).unwrap_or_default();
        format!("# {} (as used)\n{body}", self.source)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_written_and_read_back_is_the_same_set() {
        for p in [
            Params::notional().unwrap(),
            Params::demo_platform().unwrap(),
        ] {
            let mut q = p.clone();
            q.apply_override("actuator.nozzle_efficiency=0.1234567890123")
                .unwrap();
            q.apply_override("vehicle.keel.mass=0.0203").ok();
            let text = q.to_toml();
            let back = Params::parse(&text, "written").unwrap();
            assert_eq!(back.environment, q.environment);
            assert_eq!(back.actuator, q.actuator);
            assert_eq!(back.hull, q.hull);
            assert_eq!(back.components, q.components);
            assert_eq!(back.scenarios, q.scenarios);
            for (k, v) in &q.provenance {
                assert_eq!(back.provenance.get(k), Some(v), "{k}");
            }
            // Every value the first set gives, the same bits.
            for key in q.keys() {
                assert_eq!(
                    back.get(&key).unwrap().to_bits(),
                    q.get(&key).unwrap().to_bits(),
                    "{key}"
                );
            }
        }
    }
}
