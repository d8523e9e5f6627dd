//! The virtual vehicle's parameters as a ground station sees them through the MAVLink
//! parameter protocol: the model's physical parameters under MAVLink-legal names (at most 16
//! characters), and the few ArduSub parameters the recorder and a pool team touch
//! (`SERVOn_FUNCTION`, `BATT_MONITOR`, `BATT2_MONITOR`).
//!
//! Changing a physical parameter of a running model would make its state no solution of the
//! model any more (a tank volume, a mass, a motor constant are part of the equations being
//! integrated), so those are read-only. Two are safe live: the supply voltage and the vent
//! valve's full-open ratio only scale the inputs the outputs' pulse widths are turned into
//! (they are not in the equations of the state), and take effect at once. The ArduSub ones
//! are settable as on ArduSub.

use vbs_model::params::{Key, MAVLINK_NAME_LEN, ParamKey, Params};

/// The longest parameter name MAVLink carries.
pub const NAME_LEN: usize = MAVLINK_NAME_LEN;

/// The physical parameters that are safe to change while the model runs (see the module's
/// text).
pub const LIVE_KEYS: [ParamKey; 2] = [
    ParamKey::Table(Key::SupplyVoltage),
    ParamKey::Table(Key::VentRatioMax),
];

/// What a parameter is.
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    /// A physical parameter of the model: its params key; `live` when safe to change.
    Model {
        /// The params key (`section.key` or `vehicle.COMPONENT.FIELD`).
        key: ParamKey,
        /// Safe to change while the model runs.
        live: bool,
    },
    /// ArduSub's `SERVOn_FUNCTION` of output n.
    ServoFunction(u32),
    /// ArduSub's battery monitor type of instance k (0: `BATT_MONITOR`, 1: `BATT2_MONITOR`).
    BattMonitor(u8),
    /// ArduSub's battery capacity of monitor k [mAh] (0: unknown).
    BattCapacity(u8),
}

/// One parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Its MAVLink name.
    pub name: String,
    /// Its unit (the params' units; "" for ArduSub's enumerations).
    pub unit: &'static str,
    /// Its value.
    pub value: f32,
    /// What it is.
    pub kind: Kind,
}

impl Param {
    /// A ground station may change it.
    pub fn writable(&self) -> bool {
        !matches!(self.kind, Kind::Model { live: false, .. })
    }
}

/// The MAVLink name of a params key written as text (the parameter table's:
/// [`ParamKey::mavlink_name`]); a key that is no parameter, upper case and cut to
/// [`NAME_LEN`].
pub fn mavlink_name(key: &str) -> String {
    ParamKey::parse(key).map_or_else(
        || key.to_ascii_uppercase().chars().take(NAME_LEN).collect(),
        |k| k.mavlink_name(),
    )
}

/// The unit of a params key written as text ("" for a key that is no parameter).
pub fn unit_of(key: &str) -> &'static str {
    ParamKey::parse(key).map_or("", |k| k.unit())
}

/// ArduSub's `SERVOn_FUNCTION` on a Navigator board with `data/ardusub_vbs.parm` loaded:
/// outputs 1-8 the thrusters (Motor1-8, 33-40), 9-12 free (0, for DO_SET_SERVO), lights on 13
/// and 14 (181, 182), the camera mount's tilt on 16 (7).
pub const SERVO_FUNCTIONS: [(u32, u16); 16] = [
    (1, 33),
    (2, 34),
    (3, 35),
    (4, 36),
    (5, 37),
    (6, 38),
    (7, 39),
    (8, 40),
    (9, 0),
    (10, 0),
    (11, 0),
    (12, 0),
    (13, 181),
    (14, 182),
    (15, 0),
    (16, 7),
];

/// The battery monitor type ArduSub calls "analog voltage and current".
pub const MONITOR_VOLTAGE_AND_CURRENT: u16 = 4;
/// "Analog voltage only": the current is not measured.
pub const MONITOR_VOLTAGE_ONLY: u16 = 3;

/// The battery's capacity the virtual vehicle assumes unless told otherwise [mAh]: the demo
/// platform's 3S Li-Po of 2100 mAh (thesis §8), full at boot.
pub const BATTERY_CAPACITY_MAH: f32 = 2100.0;

/// The table.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamTable {
    /// Every parameter, in index order.
    pub params: Vec<Param>,
}

impl ParamTable {
    /// The parameters of `p`, then the ArduSub ones: `SERVOn_FUNCTION` as `functions` says
    /// (servo, function) and both battery monitors measuring voltage and current of a battery
    /// of `capacity_mah` (0: unknown).
    pub fn new(p: &Params, functions: &[(u32, u16)], capacity_mah: f32) -> Self {
        let mut params: Vec<Param> = p
            .param_keys()
            .into_iter()
            .filter_map(|key| {
                let value = p.get(&key).ok()?;
                Some(Param {
                    name: key.mavlink_name(),
                    unit: key.unit(),
                    value: value as f32,
                    kind: Kind::Model {
                        live: LIVE_KEYS.contains(&key),
                        key,
                    },
                })
            })
            .collect();
        for &(n, f) in functions {
            params.push(Param {
                name: format!("SERVO{n}_FUNCTION"),
                unit: "",
                value: f32::from(f),
                kind: Kind::ServoFunction(n),
            });
        }
        for (k, prefix) in ["BATT", "BATT2"].into_iter().enumerate() {
            params.push(Param {
                name: format!("{prefix}_MONITOR"),
                unit: "",
                value: f32::from(MONITOR_VOLTAGE_AND_CURRENT),
                kind: Kind::BattMonitor(k as u8),
            });
            params.push(Param {
                name: format!("{prefix}_CAPACITY"),
                unit: "mAh",
                value: capacity_mah,
                kind: Kind::BattCapacity(k as u8),
            });
        }
        // Two keys shortened alike would be one name: number the later ones.
        for i in 0..params.len() {
            let mut k = 1;
            while params[..i].iter().any(|q| q.name == params[i].name) {
                k += 1;
                let suffix = k.to_string();
                let base: String = params[i]
                    .name
                    .chars()
                    .take(NAME_LEN - suffix.len())
                    .collect();
                params[i].name = format!("{base}{suffix}");
            }
        }
        Self { params }
    }

    /// The index of the parameter named `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.params.iter().position(|q| q.name == name)
    }

    /// The value of `SERVOn_FUNCTION` (0 when the vehicle has no such parameter).
    pub fn servo_function(&self, n: u32) -> u16 {
        self.params
            .iter()
            .find(|q| q.kind == Kind::ServoFunction(n))
            .map_or(0, |q| q.value as u16)
    }

    /// The type of battery monitor `k` (0: none).
    pub fn monitor(&self, k: u8) -> u16 {
        self.params
            .iter()
            .find(|q| q.kind == Kind::BattMonitor(k))
            .map_or(0, |q| q.value as u16)
    }

    /// The capacity of battery monitor `k` [mAh] (0: unknown).
    pub fn capacity(&self, k: u8) -> f32 {
        self.params
            .iter()
            .find(|q| q.kind == Kind::BattCapacity(k))
            .map_or(0.0, |q| q.value)
    }

    /// Why `value` cannot be given to parameter `i` now, if it cannot.
    pub fn refusal(&self, i: usize, value: f32) -> Option<String> {
        let q = &self.params[i];
        if !value.is_finite() {
            return Some(format!("{value} is not a number"));
        }
        match &q.kind {
            Kind::Model { live: false, .. } => Some(format!(
                "read-only: part of the running model (settable live: {})",
                LIVE_KEYS.map(|k| k.mavlink_name()).join(", ")
            )),
            Kind::Model { key, .. } => key
                .rule()
                .check(f64::from(value))
                .err()
                .map(|v| format!("{value} {} (allowed: {})", v.why, v.allowed)),
            Kind::ServoFunction(_) => (value.fract() != 0.0 || !(0.0..=200.0).contains(&value))
                .then(|| format!("{value}: not a servo function (allowed: whole numbers 0-200)")),
            Kind::BattMonitor(_) => {
                (![0.0, f32::from(MONITOR_VOLTAGE_ONLY), f32::from(MONITOR_VOLTAGE_AND_CURRENT)]
                    .contains(&value))
                .then(|| format!("{value}: not a monitor of this vehicle (allowed: 0 none, 3 voltage, 4 voltage and current)"))
            }
            Kind::BattCapacity(_) => (value < 0.0)
                .then(|| format!("{value}: a capacity is ≥ 0 mAh (0: unknown)")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_has_a_mavlink_legal_unique_name_and_its_unit() {
        for p in [
            Params::demo_platform().unwrap(),
            Params::notional().unwrap(),
        ] {
            let t = ParamTable::new(&p, &SERVO_FUNCTIONS, BATTERY_CAPACITY_MAH);
            let model = t
                .params
                .iter()
                .filter(|q| matches!(q.kind, Kind::Model { .. }))
                .count();
            assert_eq!(model, p.keys().len(), "every key is a parameter");
            for (i, q) in t.params.iter().enumerate() {
                assert!(q.name.len() <= NAME_LEN && !q.name.is_empty(), "{}", q.name);
                assert!(q.name.is_ascii(), "{}", q.name);
                assert_eq!(t.find(&q.name), Some(i), "{} is unique", q.name);
                if let Kind::Model { key, live } = &q.kind {
                    assert_eq!(q.value, p.get(key).unwrap() as f32, "{key}");
                    assert!(!q.unit.is_empty(), "{key} has a unit");
                    assert_eq!(*live, LIVE_KEYS.contains(key));
                }
            }
        }
        assert_eq!(mavlink_name("actuator.nozzle_efficiency"), "ACT_NOZZLE_EFF");
        assert_eq!(
            mavlink_name("vehicle.pump_valves.buoyancy"),
            "C_PUMP_VALVES_B"
        );
        assert_eq!(mavlink_name("vehicle.electronics.mass"), "C_ELECTRONICS_M");
        assert_eq!(
            mavlink_name("hull.crossflow_drag_coefficient"),
            "HULL_CD_CROSS"
        );
        assert_eq!(unit_of("actuator.pump_displacement"), "m^3/rev");
        assert_eq!(unit_of("vehicle.enclosure.buoyancy"), "N");
    }

    #[test]
    fn only_the_live_inputs_and_the_ardusub_settings_may_be_changed() {
        let p = Params::demo_platform().unwrap();
        let t = ParamTable::new(&p, &SERVO_FUNCTIONS, BATTERY_CAPACITY_MAH);
        let at = |n: &str| t.find(n).unwrap();
        assert!(
            t.refusal(at("ACT_TANK_VOL"), 3e-4)
                .unwrap()
                .contains("read-only")
        );
        assert_eq!(t.refusal(at("ACT_SUPPLY_V"), 10.5), None);
        assert!(
            t.refusal(at("ACT_SUPPLY_V"), -1.0)
                .unwrap()
                .contains("allowed")
        );
        assert_eq!(t.refusal(at("ACT_VENT_MAX"), 2e-4), None);
        assert_eq!(t.refusal(at("SERVO10_FUNCTION"), 7.0), None);
        assert!(t.refusal(at("SERVO10_FUNCTION"), 7.5).is_some());
        assert_eq!(t.refusal(at("BATT2_MONITOR"), 0.0), None);
        assert!(t.refusal(at("BATT2_MONITOR"), 9.0).is_some());
        assert_eq!((t.servo_function(16), t.servo_function(10)), (7, 0));
        assert_eq!((t.monitor(0), t.monitor(1)), (4, 4));
        let writable: Vec<&str> = t
            .params
            .iter()
            .filter(|q| matches!(q.kind, Kind::Model { .. }) && q.writable())
            .map(|q| q.name.as_str())
            .collect();
        assert_eq!(writable, vec!["ACT_VENT_MAX", "ACT_SUPPLY_V"]);
    }
}
