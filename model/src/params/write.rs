//! A parameter set written back as a parameter file: every value as used (the file's, and
//! those `--set` changed), with its unit and provenance, the components and the scenario
//! tables. Reading the text back gives the same set — for a log that must say exactly which
//! vehicle it was made with (a simulated log's metadata).

use super::schema::{FIELDS, KEYS, ParamKey, Section, VEHICLE};
use super::set::Params;
use toml::{Table, Value};

impl Params {
    /// The set as parameter-file TOML, read back by [`Params::parse`] to the same values.
    pub fn to_toml(&self) -> String {
        let mut doc = Table::new();
        let mut sections: Vec<(Section, Table)> =
            Section::ALL.iter().map(|s| (*s, Table::new())).collect();
        // The topology first (a plain string), then the numbers in the table's order.
        let (topology, numbers): (Vec<_>, Vec<_>) = KEYS.iter().partition(|k| !k.id.is_number());
        for spec in topology.into_iter().chain(numbers) {
            let value = if spec.id.is_number() {
                let Some(v) = spec.get(self) else { continue };
                let full = spec.full_key();
                let provenance = self.provenance.get(&full).cloned().unwrap_or_default();
                Value::Array(vec![
                    Value::Float(v),
                    Value::String(spec.unit.into()),
                    Value::String(provenance),
                ])
            } else {
                Value::String(self.actuator.topology.name().into())
            };
            if let Some((_, t)) = sections.iter_mut().find(|(s, _)| *s == spec.section) {
                t.insert(spec.key.into(), value);
            }
        }
        for (section, t) in sections {
            if !t.is_empty() {
                doc.insert(section.name().into(), Value::Table(t));
            }
        }
        if !self.components.is_empty() {
            let lines = self
                .components
                .iter()
                .map(|c| {
                    let mut t = Table::new();
                    t.insert("name".into(), Value::String(c.name.clone()));
                    for f in &FIELDS {
                        t.insert(f.name.into(), Value::Float(f.get(c)));
                    }
                    if let Some(tank) = c.tank {
                        t.insert("tank".into(), Value::String(tank.to_string()));
                    }
                    // One string where the four agree (as the files write it), else by field.
                    let given: Vec<(&str, &String)> = FIELDS
                        .iter()
                        .filter_map(|f| {
                            let key = ParamKey::Component {
                                name: c.name.clone(),
                                field: f.id,
                            };
                            self.provenance.get(&key.to_string()).map(|p| (f.name, p))
                        })
                        .collect();
                    if given.len() == FIELDS.len() && given.iter().all(|(_, p)| *p == given[0].1) {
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
            doc.insert(VEHICLE.into(), Value::Table(vehicle));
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
