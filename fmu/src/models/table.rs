//! How a model finds its variables: by name, once, when it is built. [`Table`] is the model's
//! view of the instance's variables at that moment; `group!` declares a group of inputs or
//! outputs whose value references are looked up by name then, so that a model reads and
//! writes them by field, never by position in the table.

use crate::vars::{Binding, Causality, Var};
use vbs_model::params::{Params, Tank};

/// The instance's variables as a model sees them when it is built: the table, the current
/// values (parameters and inputs) and which ones the master has set.
#[derive(Debug, Clone, Copy)]
pub struct Table<'a> {
    vars: &'a [Var],
    values: &'a [f64],
    set: &'a [bool],
}

impl<'a> Table<'a> {
    /// The view of `vars` with `values` (by value reference) and the `set` flags.
    pub fn new(vars: &'a [Var], values: &'a [f64], set: &'a [bool]) -> Self {
        Self { vars, values, set }
    }

    fn index(&self, name: &str) -> Result<usize, String> {
        self.vars
            .iter()
            .position(|v| v.name == name)
            .filter(|&i| i < self.values.len())
            .ok_or_else(|| format!("internal: no variable {name}"))
    }

    /// The value of the variable named `name`.
    pub fn value(&self, name: &str) -> Result<f64, String> {
        Ok(self.values[self.index(name)?])
    }

    /// The value of the Boolean variable named `name`.
    pub fn flag(&self, name: &str) -> Result<bool, String> {
        Ok(self.value(name)? != 0.0)
    }

    /// The value reference of the variable named `name`, which must have `causality`.
    pub fn vr(&self, name: &str, causality: Causality) -> Result<usize, String> {
        let i = self.index(name)?;
        if self.vars[i].causality != causality {
            return Err(format!(
                "internal: {name} is not an {} but an {}",
                causality.name(),
                self.vars[i].causality.name()
            ));
        }
        Ok(i)
    }

    /// All values, by value reference.
    pub fn values(&self) -> &'a [f64] {
        self.values
    }

    /// Whether the master has set the variable `vr`.
    pub fn is_set(&self, vr: usize) -> bool {
        self.set.get(vr).copied().unwrap_or(false)
    }

    /// The notional params with the values of the variables that stand for parameters
    /// ([`crate::vars::Binding`]): those of the whole vehicle and those of the actuator of
    /// `side` (None: VbsActuator's one), validated with the rules between values; a refusal
    /// names the FMU's side and, in the FMU's variable names, every parameter it involves.
    pub fn params(&self, side: Option<Tank>) -> Result<Params, String> {
        let mut p = notional()?;
        for (v, x) in self.vars.iter().zip(self.values) {
            if let Some(b) = self.binding(v, side) {
                p.set(&b.key, *x).map_err(|e| e.to_string())?;
            }
        }
        p.validate().map_err(|e| self.refusal(&e, side))?;
        Ok(p)
    }

    /// The rules of a start for the actuator of `side` whose params are `p`
    /// ([`Params::validate_start`]: its tank within its rating at the initial fill), the
    /// refusal in the words of [`Table::params`].
    pub fn check_start(&self, p: &Params, side: Option<Tank>) -> Result<(), String> {
        p.validate_start().map_err(|e| self.refusal(&e, side))
    }

    fn refusal(&self, e: &vbs_model::params::ParamError, side: Option<Tank>) -> String {
        let text = self.in_variable_names(&e.to_string(), side);
        match side {
            None => format!("parameters: {text}"),
            Some(t) => format!("{t} parameters: {text}"),
        }
    }

    /// The parameter `v` stands for, if it belongs to the actuator of `side` or to all.
    fn binding<'v>(&self, v: &'v Var, side: Option<Tank>) -> Option<&'v Binding> {
        v.param
            .as_ref()
            .filter(|b| b.side.is_none() || b.side == side)
    }

    /// `text` with every parameter key written as the variable that stands for it here
    /// (`actuator.precharge` as `fore.precharge`, `environment.p_atm` as `p_atm`).
    fn in_variable_names(&self, text: &str, side: Option<Tank>) -> String {
        let mut names: Vec<(String, &str)> = self
            .vars
            .iter()
            .filter_map(|v| Some((self.binding(v, side)?.key.to_string(), v.name.as_str())))
            .collect();
        // The longest first: no key is then replaced inside a longer one.
        names.sort_by_key(|(key, _)| std::cmp::Reverse(key.len()));
        let mut out = text.to_string();
        for (key, name) in names {
            if key != name {
                out = out.replace(&key, name);
            }
        }
        out
    }
}

/// Declares a group of variables of one causality, read or written by name:
/// `group!(Values, Refs, Causality::Output; a, b, c)` makes `Values { a, b, c: f64 }` and
/// `Refs`, whose `resolve(table, prefix)` looks the variables `PREFIXa`, `PREFIXb`, `PREFIXc`
/// up once (an error names one that the table lacks or that has another causality); `read`
/// and `write` then move the values by reference. Booleans are 0/1 (see [`bit`]).
macro_rules! group {
    ($(#[$doc:meta])* $values:ident, $refs:ident, $causality:expr; $($field:ident),+ $(,)?) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy, Default, PartialEq)]
        pub struct $values {
            $(
                #[doc = concat!("`", stringify!($field), "` (after the prefix).")]
                pub $field: f64,
            )+
        }

        #[doc = concat!("The value references of a [`", stringify!($values), "`] group.")]
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub struct $refs {
            $($field: usize,)+
            /// The first value reference, when the group's follow each other in field order
            /// (then the group is written as one slice).
            contiguous_from: Option<usize>,
        }

        impl $refs {
            /// Look the group's variables up by name, each prefixed with `prefix`.
            pub fn resolve(
                table: &$crate::models::table::Table<'_>,
                prefix: &str,
            ) -> Result<Self, String> {
                let vrs = [$(table.vr(&format!("{prefix}{}", stringify!($field)), $causality)?),+];
                let [$($field),+] = vrs;
                let contiguous = vrs.windows(2).all(|w| w[1] == w[0] + 1);
                Ok(Self {
                    $($field,)+
                    contiguous_from: contiguous.then_some(vrs[0]),
                })
            }

            /// Look the group's variables up by their full names (`names[i]` for the i-th
            /// field: names a field cannot spell, such as `fore.voltage` for `fore_voltage`).
            #[allow(dead_code)] // not every group needs it
            pub fn from_names(
                table: &$crate::models::table::Table<'_>,
                names: &[&str],
            ) -> Result<Self, String> {
                let fields = [$(stringify!($field)),+];
                if names.len() != fields.len() {
                    return Err(format!("internal: {} names for the fields {fields:?}", names.len()));
                }
                let mut vrs = [0usize; [$(stringify!($field)),+].len()];
                for (vr, name) in vrs.iter_mut().zip(names) {
                    *vr = table.vr(name, $causality)?;
                }
                let [$($field),+] = vrs;
                let contiguous = vrs.windows(2).all(|w| w[1] == w[0] + 1);
                Ok(Self {
                    $($field,)+
                    contiguous_from: contiguous.then_some(vrs[0]),
                })
            }

            /// The group's values.
            #[inline]
            pub fn read(&self, values: &[f64]) -> $values {
                $values {
                    $($field: values[self.$field],)+
                }
            }

            /// Write the group's values.
            #[inline]
            pub fn write(&self, v: &$values, values: &mut [f64]) {
                let all = [$(v.$field),+];
                if let Some(first) = self.contiguous_from
                    && let Some(to) = values.get_mut(first..first + all.len())
                {
                    to.copy_from_slice(&all);
                } else {
                    $(values[self.$field] = v.$field;)+
                }
            }
        }
    };
}
pub(crate) use group;

/// The built-in notional vehicle (its file ships in the binary and is tested to load).
pub fn notional() -> Result<Params, String> {
    Params::notional().map_err(|e| e.to_string())
}

/// A Boolean as the 0/1 of a value.
#[inline]
pub fn bit(b: bool) -> f64 {
    if b { 1.0 } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    group!(
        /// Test group.
        Pair, PairRefs, Causality::Input; voltage, vent_ratio
    );

    /// Forward, the group's references follow each other (written as one slice); backward,
    /// they do not (written one by one): both land by name.
    #[test]
    fn a_group_is_found_by_name_whatever_the_order_of_the_table() {
        let forward = vec![
            Var::input("fore.voltage", Some("V"), "v"),
            Var::input("fore.vent_ratio", None, "k"),
            Var::output("fore.depth", Some("m"), "d"),
        ];
        let mut backward = forward.clone();
        backward.reverse();
        for vars in [forward, backward] {
            let values: Vec<f64> = vars
                .iter()
                .map(|v| {
                    if v.name.ends_with("voltage") {
                        18.0
                    } else {
                        0.5
                    }
                })
                .collect();
            let set = vec![false; vars.len()];
            let t = Table::new(&vars, &values, &set);
            let refs = PairRefs::resolve(&t, "fore.").unwrap();
            let p = refs.read(&values);
            assert_eq!((p.voltage, p.vent_ratio), (18.0, 0.5));
            let mut out = vec![0.0; vars.len()];
            refs.write(
                &Pair {
                    voltage: 1.0,
                    vent_ratio: 2.0,
                },
                &mut out,
            );
            for (v, x) in vars.iter().zip(&out) {
                let want = match v.name.as_str() {
                    "fore.voltage" => 1.0,
                    "fore.vent_ratio" => 2.0,
                    _ => 0.0,
                };
                assert_eq!(*x, want, "{}", v.name);
            }
        }
    }

    #[test]
    fn a_missing_name_or_a_wrong_causality_is_an_error_naming_it() {
        let vars = vec![
            Var::input("fore.voltage", Some("V"), "v"),
            Var::output("fore.vent_ratio", None, "k"),
        ];
        let values = vec![0.0; 2];
        let set = vec![false; 2];
        let t = Table::new(&vars, &values, &set);
        let e = PairRefs::resolve(&t, "fore.").unwrap_err();
        assert!(e.contains("fore.vent_ratio is not an input"), "{e}");
        let e = PairRefs::resolve(&t, "aft.").unwrap_err();
        assert!(e.contains("no variable aft.voltage"), "{e}");
    }
}
