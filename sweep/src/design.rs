//! The cases of a sweep: a full-factorial `[grid]` (the keys in the order written, the last
//! fastest) or a seeded `[random]` design (independent normal or uniform draws per key, and
//! the multivariate normal of a `vbs fit` result's values and covariance).
//!
//! Case `i`'s values depend on `i` alone, never on which thread or shard runs it: the grid by
//! mixed-radix counting, the random design by a ChaCha8 generator seeded with `seed` on stream
//! `i`.

use crate::error::{SweepError, bad};
use crate::value::{Value, value_of};
use nalgebra::{DMatrix, DVector};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal, StandardUniform};
use std::path::Path;

/// What a swept key sets.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// A parameter, by its `--set` key.
    Param(String),
    /// An analysis or simulation flag, by its long name (`depth-limit`).
    Arg(String),
}

/// A swept key.
#[derive(Debug, Clone)]
pub struct Key {
    /// As written in the spec (the column's name).
    pub written: String,
    /// What it sets.
    pub target: Target,
}

impl Key {
    fn new(written: String) -> Self {
        Key {
            target: Target::Param(written.clone()),
            written,
        }
    }
}

/// A random key's distribution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Dist {
    /// Normal with mean and standard deviation.
    Normal(f64, f64),
    /// Uniform on `[lo, hi)`.
    Uniform(f64, f64),
}

/// The multivariate normal of a fit: `mean + L z`, `L Lᵀ` the covariance.
#[derive(Debug, Clone)]
pub struct Mvn {
    keys: Vec<Key>,
    mean: DVector<f64>,
    factor: DMatrix<f64>,
}

/// The cases.
#[derive(Debug, Clone)]
pub enum Design {
    /// Full factorial: each key's values.
    Grid(Vec<(Key, Vec<Value>)>),
    /// `n` seeded draws.
    Random {
        /// Number of cases.
        n: usize,
        /// The seed.
        seed: u64,
        /// A fit's parameters, drawn jointly (first).
        fit: Option<Mvn>,
        /// Independent draws, in the order written.
        dists: Vec<(Key, Dist)>,
    },
}

/// The leaves of a design table in the order written: a table whose keys are a value's
/// (`from`/`to`/`steps`/`log`, `normal`/`uniform`) is a leaf, any other table a dotted key
/// written unquoted (`actuator.initial_fill = …` without quotes nests in TOML).
fn leaves(
    table: &toml::Table,
    order: Option<&toml::de::DeTable<'_>>,
    prefix: &str,
    is_leaf: &dyn Fn(&toml::Table) -> bool,
    out: &mut Vec<(usize, String, toml::Value)>,
) {
    for (k, v) in table {
        let name = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        let de = order.and_then(|o| o.iter().find(|(dk, _)| dk.get_ref().as_ref() == k.as_str()));
        let pos = de.map_or(usize::MAX, |(dk, _)| dk.span().start);
        match v {
            toml::Value::Table(t) if !is_leaf(t) => {
                let inner = de.and_then(|(_, dv)| match dv.get_ref() {
                    toml::de::DeValue::Table(t) => Some(t),
                    _ => None,
                });
                let mut sub = Vec::new();
                leaves(t, inner, &name, is_leaf, &mut sub);
                out.extend(sub);
            }
            _ => out.push((pos, name, v.clone())),
        }
    }
}

/// The entries of table `name` of the spec, flattened, in the order written.
fn ordered(
    text: &str,
    doc: &toml::Table,
    name: &str,
    is_leaf: &dyn Fn(&toml::Table) -> bool,
) -> Vec<(String, toml::Value)> {
    let Some(toml::Value::Table(t)) = doc.get(name) else {
        return Vec::new();
    };
    let de = toml::de::DeTable::parse(text).ok();
    let order = de.as_ref().and_then(|d| {
        d.get_ref()
            .iter()
            .find(|(k, _)| k.get_ref().as_ref() == name)
            .and_then(|(_, v)| match v.get_ref() {
                toml::de::DeValue::Table(t) => Some(t),
                _ => None,
            })
    });
    let mut out = Vec::new();
    leaves(t, order, "", is_leaf, &mut out);
    out.sort_by_key(|(pos, _, _)| *pos);
    out.into_iter().map(|(_, k, v)| (k, v)).collect()
}

fn finite(spec: &Path, what: &str, v: Option<&toml::Value>) -> Result<f64, SweepError> {
    match v.and_then(value_of).and_then(|v| v.as_f64()) {
        Some(x) if x.is_finite() => Ok(x),
        _ => Err(bad(spec, format!("{what}: must be a finite number"))),
    }
}

impl Design {
    /// The design of the spec `doc` (its text `text`, at `path` in `dir`).
    pub fn load(
        path: &Path,
        dir: &Path,
        text: &str,
        doc: &toml::Table,
    ) -> Result<Design, SweepError> {
        match (doc.get("grid"), doc.get("random")) {
            (Some(_), Some(_)) => Err(bad(path, "both [grid] and [random]: give one design")),
            (None, None) => Err(bad(path, "no design: give a [grid] or a [random] table")),
            (Some(g), None) if g.is_table() => Self::grid(path, text, doc),
            (None, Some(r)) if r.is_table() => Self::random(path, dir, text, doc),
            _ => Err(bad(path, "grid/random: must be a table")),
        }
    }

    fn grid(path: &Path, text: &str, doc: &toml::Table) -> Result<Design, SweepError> {
        let is_range = |t: &toml::Table| {
            t.keys()
                .all(|k| ["from", "to", "steps", "log"].contains(&k.as_str()))
        };
        let mut axes = Vec::new();
        for (k, v) in ordered(text, doc, "grid", &is_range) {
            let finite = |v: &Value| v.as_f64().is_none_or(f64::is_finite);
            let values = match &v {
                toml::Value::Array(a) => a
                    .iter()
                    .map(|x| value_of(x).filter(finite))
                    .collect::<Option<Vec<_>>>()
                    .ok_or_else(|| {
                        bad(
                            path,
                            format!("[grid] {k}: each value must be a finite number or a string"),
                        )
                    })?,
                toml::Value::Table(t) => range(path, &k, t)?,
                other => {
                    return Err(bad(
                        path,
                        format!(
                            "[grid] {k} = {other}: give a list of values or {{from, to, steps}}"
                        ),
                    ));
                }
            };
            if values.is_empty() {
                return Err(bad(path, format!("[grid] {k}: empty (no values to sweep)")));
            }
            axes.push((Key::new(k), values));
        }
        if axes.is_empty() {
            return Err(bad(path, "[grid]: no keys to sweep"));
        }
        let total = axes
            .iter()
            .try_fold(1usize, |n, (_, v)| n.checked_mul(v.len()));
        if total.is_none_or(|n| n > 1 << 40) {
            return Err(bad(
                path,
                "[grid]: too many cases (the product of the value counts exceeds 2^40)",
            ));
        }
        Ok(Design::Grid(axes))
    }

    fn random(
        path: &Path,
        dir: &Path,
        text: &str,
        doc: &toml::Table,
    ) -> Result<Design, SweepError> {
        let is_dist = |t: &toml::Table| {
            t.keys()
                .all(|k| ["normal", "uniform"].contains(&k.as_str()))
        };
        let mut n = None;
        let mut seed = 0u64;
        let mut fit_file = None;
        let mut dists = Vec::new();
        for (k, v) in ordered(text, doc, "random", &is_dist) {
            match k.as_str() {
                "n" => match v.as_integer() {
                    Some(i) if i >= 1 => n = Some(i as usize),
                    _ => {
                        return Err(bad(
                            path,
                            format!(
                                "[random] n = {v}: the number of cases must be an integer >= 1"
                            ),
                        ));
                    }
                },
                "seed" => match v.as_integer() {
                    Some(i) if i >= 0 => seed = i as u64,
                    _ => {
                        return Err(bad(
                            path,
                            format!("[random] seed = {v}: must be an integer >= 0"),
                        ));
                    }
                },
                "from_fit" => match v.as_str() {
                    Some(f) => fit_file = Some(dir.join(f)),
                    None => {
                        return Err(bad(
                            path,
                            format!(
                                "[random] from_fit = {v}: must be the name of a `vbs fit --json` output"
                            ),
                        ));
                    }
                },
                _ => {
                    let d = match v
                        .as_table()
                        .map(|t| (t.get("normal"), t.get("uniform"), t.len()))
                    {
                        Some((Some(a), None, 1)) => {
                            let (m, s) = pair(path, &k, "normal", a)?;
                            if s < 0.0 {
                                return Err(bad(
                                    path,
                                    format!("[random] {k}: normal = [mean, sd] with sd {s} < 0"),
                                ));
                            }
                            Dist::Normal(m, s)
                        }
                        Some((None, Some(a), 1)) => {
                            let (lo, hi) = pair(path, &k, "uniform", a)?;
                            if hi < lo {
                                return Err(bad(
                                    path,
                                    format!(
                                        "[random] {k}: uniform = [lo, hi] is an empty range ({lo} > {hi})"
                                    ),
                                ));
                            }
                            Dist::Uniform(lo, hi)
                        }
                        _ => {
                            return Err(bad(
                                path,
                                format!(
                                    "[random] {k} = {v}: give {{ normal = [mean, sd] }} or {{ uniform = [lo, hi] }} (or n, seed, from_fit)"
                                ),
                            ));
                        }
                    };
                    dists.push((Key::new(k), d));
                }
            }
        }
        let n = n.ok_or_else(|| bad(path, "[random]: no `n` (the number of cases)"))?;
        let own: Vec<&str> = dists.iter().map(|(k, _)| k.written.as_str()).collect();
        let fit = match fit_file {
            Some(f) => Some(Mvn::from_fit(path, &f, &own)?),
            None => None,
        };
        if fit.is_none() && dists.is_empty() {
            return Err(bad(path, "[random]: no keys to draw"));
        }
        Ok(Design::Random {
            n,
            seed,
            fit,
            dists,
        })
    }

    /// The swept keys, in column order.
    pub fn keys(&self) -> Vec<&Key> {
        match self {
            Design::Grid(axes) => axes.iter().map(|(k, _)| k).collect(),
            Design::Random { fit, dists, .. } => fit
                .iter()
                .flat_map(|m| m.keys.iter())
                .chain(dists.iter().map(|(k, _)| k))
                .collect(),
        }
    }

    /// The swept keys, to settle their targets.
    pub fn keys_mut(&mut self) -> Vec<&mut Key> {
        match self {
            Design::Grid(axes) => axes.iter_mut().map(|(k, _)| k).collect(),
            Design::Random { fit, dists, .. } => fit
                .iter_mut()
                .flat_map(|m| m.keys.iter_mut())
                .chain(dists.iter_mut().map(|(k, _)| k))
                .collect(),
        }
    }

    /// Number of cases.
    pub fn len(&self) -> usize {
        match self {
            Design::Grid(axes) => axes.iter().map(|(_, v)| v.len()).product(),
            Design::Random { n, .. } => *n,
        }
    }

    /// Whether there are no cases (a design as loaded always has some).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether this is a random design.
    pub fn is_random(&self) -> bool {
        matches!(self, Design::Random { .. })
    }

    /// The values of case `i`, in key order.
    pub fn values(&self, i: usize) -> Vec<Value> {
        match self {
            Design::Grid(axes) => {
                let mut rest = i;
                let mut out = vec![Value::Num(f64::NAN); axes.len()];
                for (slot, (_, values)) in out.iter_mut().zip(axes).rev() {
                    *slot = values[rest % values.len()].clone();
                    rest /= values.len();
                }
                out
            }
            Design::Random {
                seed, fit, dists, ..
            } => {
                let mut rng = ChaCha8Rng::seed_from_u64(*seed);
                rng.set_stream(i as u64);
                let mut out = Vec::new();
                if let Some(m) = fit {
                    let z = DVector::from_fn(m.mean.len(), |_, _| StandardNormal.sample(&mut rng));
                    let x = &m.mean + &m.factor * z;
                    out.extend(x.iter().map(|v| Value::Num(*v)));
                }
                for (_, d) in dists {
                    out.push(Value::Num(match *d {
                        Dist::Normal(mean, sd) => {
                            let z: f64 = StandardNormal.sample(&mut rng);
                            mean + sd * z
                        }
                        Dist::Uniform(lo, hi) => {
                            let u: f64 = StandardUniform.sample(&mut rng);
                            lo + (hi - lo) * u
                        }
                    }));
                }
                out
            }
        }
    }
}

fn pair(path: &Path, key: &str, what: &str, v: &toml::Value) -> Result<(f64, f64), SweepError> {
    match v.as_array().map(Vec::as_slice) {
        Some([a, b]) => Ok((
            finite(path, &format!("[random] {key}: {what}[0]"), Some(a))?,
            finite(path, &format!("[random] {key}: {what}[1]"), Some(b))?,
        )),
        _ => Err(bad(
            path,
            format!("[random] {key}: {what} must be a pair [a, b]"),
        )),
    }
}

/// `{from, to, steps}` (evenly spaced, both ends included; `log = true`: geometrically).
fn range(path: &Path, key: &str, t: &toml::Table) -> Result<Vec<Value>, SweepError> {
    let what = |f: &str| format!("[grid] {key}: {f}");
    let from = finite(path, &what("from"), t.get("from"))?;
    let to = finite(path, &what("to"), t.get("to"))?;
    let steps = match t.get("steps").map(toml::Value::as_integer) {
        Some(Some(s)) if s >= 1 => s as usize,
        Some(Some(s)) if s <= 0 => {
            return Err(bad(
                path,
                format!("[grid] {key}: steps = {s}: an empty range (allowed: steps >= 1)"),
            ));
        }
        _ => return Err(bad(path, what("steps must be an integer >= 1"))),
    };
    let log = match t.get("log") {
        None => false,
        Some(toml::Value::Boolean(b)) => *b,
        Some(_) => return Err(bad(path, what("log must be true or false"))),
    };
    if log && !(from > 0.0 && to > 0.0) {
        return Err(bad(path, what("log = true needs from > 0 and to > 0")));
    }
    if steps > 1 << 32 {
        return Err(bad(path, what("steps: too many")));
    }
    Ok((0..steps)
        .map(|i| {
            let s = if steps == 1 {
                0.0
            } else {
                i as f64 / (steps - 1) as f64
            };
            let v = if i == 0 {
                from
            } else if i + 1 == steps {
                to
            } else if log {
                (from.ln() + (to.ln() - from.ln()) * s).exp()
            } else {
                from + (to - from) * s
            };
            Value::Num(v)
        })
        .collect())
}

impl Mvn {
    /// The fitted values and covariance (`std_error`s and the correlation matrix) of the
    /// parameters of a `vbs fit --json` output, but those in `own` (drawn by their own
    /// distributions: the marginal of the rest is the sub-matrix).
    fn from_fit(spec: &Path, file: &Path, own: &[&str]) -> Result<Mvn, SweepError> {
        let text = std::fs::read_to_string(file).map_err(|e| {
            bad(
                spec,
                format!("from_fit: cannot read {}: {e}", file.display()),
            )
        })?;
        let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
            bad(
                spec,
                format!("from_fit: {} is not JSON: {e}", file.display()),
            )
        })?;
        let fb = |what: String| bad(spec, format!("from_fit {}: {what}", file.display()));
        let names: Vec<String> = v["correlation"]["names"]
            .as_array()
            .ok_or_else(|| fb("no correlation.names (not a `vbs fit --json` output?)".into()))?
            .iter()
            .map(|n| n.as_str().map(str::to_string))
            .collect::<Option<_>>()
            .ok_or_else(|| fb("correlation.names: not a list of names".into()))?;
        let matrix = &v["correlation"]["matrix"];
        let mut keys = Vec::new();
        let mut index = Vec::new();
        let mut mean = Vec::new();
        let mut sd = Vec::new();
        for (i, name) in names.iter().enumerate() {
            if own.contains(&name.as_str()) {
                continue;
            }
            let p = &v["parameters"][name];
            let value = p["value"]
                .as_f64()
                .ok_or_else(|| fb(format!("parameters.{name}.value: not a number")))?;
            let Some(se) = p["std_error"].as_f64() else {
                return Err(fb(format!(
                    "{name} has no standard error (the log did not determine it): give it a distribution of its own in [random], e.g. \"{name}\" = {{ uniform = [lo, hi] }}"
                )));
            };
            keys.push(Key::new(name.clone()));
            index.push(i);
            mean.push(value);
            sd.push(se);
        }
        if keys.is_empty() {
            return Err(fb("no parameters left to draw".into()));
        }
        let k = keys.len();
        let mut cov = DMatrix::zeros(k, k);
        for a in 0..k {
            for b in 0..k {
                let r = if a == b {
                    1.0
                } else {
                    matrix[index[a]][index[b]].as_f64().ok_or_else(|| {
                        fb(format!(
                            "correlation.matrix[{}][{}] ({}, {}): not a number",
                            index[a], index[b], names[index[a]], names[index[b]]
                        ))
                    })?
                };
                cov[(a, b)] = sd[a] * sd[b] * r;
            }
        }
        Ok(Mvn {
            keys,
            mean: DVector::from_vec(mean),
            factor: factor(&cov)
                .ok_or_else(|| fb("the covariance is not positive semi-definite".into()))?,
        })
    }
}

/// `L` with `L Lᵀ = cov`: the Cholesky factor, or where rounding left a correlation of ±1
/// singular, `V √Λ` of the symmetric eigen-decomposition (tiny negative eigenvalues as 0).
fn factor(cov: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    if let Some(c) = cov.clone().cholesky() {
        return Some(c.l());
    }
    let e = cov.clone().symmetric_eigen();
    let top = e.eigenvalues.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if e.eigenvalues.iter().any(|l| *l < -1e-9 * top) {
        return None;
    }
    let root = DMatrix::from_diagonal(&e.eigenvalues.map(|l| l.max(0.0).sqrt()));
    Some(&e.eigenvectors * root)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn grid(text: &str) -> Design {
        let doc: toml::Table = text.parse().unwrap();
        Design::load(Path::new("s.toml"), Path::new("."), text, &doc).unwrap()
    }

    #[test]
    fn grid_is_full_factorial_in_written_order_last_fastest() {
        // Written b before a: b is the slow key though it sorts after a.
        let d = grid("[grid]\nb = [1, 2]\n\"a.x\" = { from = 10.0, to = 30.0, steps = 3 }\n");
        let names: Vec<_> = d.keys().iter().map(|k| k.written.clone()).collect();
        assert_eq!(names, ["b", "a.x"]);
        assert_eq!(d.len(), 6);
        let rows: Vec<Vec<f64>> = (0..6)
            .map(|i| d.values(i).iter().map(|v| v.as_f64().unwrap()).collect())
            .collect();
        assert_eq!(
            rows,
            [
                [1.0, 10.0],
                [1.0, 20.0],
                [1.0, 30.0],
                [2.0, 10.0],
                [2.0, 20.0],
                [2.0, 30.0]
            ]
        );
    }

    #[test]
    fn unquoted_dotted_keys_and_log_ranges() {
        let d = grid(
            "[grid]\nz = [0]\nactuator.pump_displacement = { from = 1e-8, to = 1e-6, steps = 3, log = true }\n",
        );
        assert_eq!(d.keys()[1].written, "actuator.pump_displacement");
        // Geometric: the middle value is the geometric mean, 1e-7 (to rounding).
        let Value::Num(mid) = d.values(1)[1] else {
            panic!()
        };
        assert!((mid / 1e-7 - 1.0).abs() < 1e-12, "{mid}");
        assert_eq!(d.values(2)[1], Value::Num(1e-6));
    }

    #[test]
    fn random_draws_depend_on_the_case_alone_and_follow_their_distributions() {
        let text = "[random]\nn = 20000\nseed = 7\nu = { uniform = [2.0, 4.0] }\nz = { normal = [1.0, 0.5] }\n";
        let d = grid(text);
        let again = grid(text);
        assert_eq!(d.values(12345), again.values(12345));
        assert_ne!(d.values(1), d.values(2));
        let (mut su, mut sz, mut szz) = (0.0, 0.0, 0.0);
        let n = 20000.0;
        for i in 0..20000 {
            let v = d.values(i);
            let (Value::Num(u), Value::Num(z)) = (&v[0], &v[1]) else {
                panic!()
            };
            assert!((2.0..4.0).contains(u));
            su += u;
            sz += z;
            szz += z * z;
        }
        // Means to 5 standard errors: uniform sd 2/sqrt(12) = 0.577, normal 0.5.
        assert!((su / n - 3.0).abs() < 5.0 * 0.577 / n.sqrt(), "{}", su / n);
        assert!((sz / n - 1.0).abs() < 5.0 * 0.5 / n.sqrt(), "{}", sz / n);
        let var = szz / n - (sz / n).powi(2);
        // The variance's standard error is sd^2 sqrt(2/n) = 0.0025.
        assert!((var - 0.25).abs() < 5.0 * 0.0025, "{var}");
    }

    #[test]
    fn a_fits_covariance_is_reproduced() {
        let dir = std::env::temp_dir().join(format!("vbs-sweep-mvn-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fit = r#"{"parameters": {"a": {"value": 1.0, "std_error": 0.1}, "b": {"value": -2.0, "std_error": 0.3}},
                      "correlation": {"names": ["a", "b"], "matrix": [[1.0, 0.8], [0.8, 1.0]]}}"#;
        std::fs::write(dir.join("fit.json"), fit).unwrap();
        let text = "[random]\nn = 1\nseed = 3\nfrom_fit = \"fit.json\"\n";
        let doc: toml::Table = text.parse().unwrap();
        let d = Design::load(&dir.join("s.toml"), &dir, text, &doc).unwrap();
        let n = 40000;
        let xs: Vec<(f64, f64)> = (0..n)
            .map(|i| match d.values(i).as_slice() {
                [Value::Num(a), Value::Num(b)] => (*a, *b),
                _ => panic!(),
            })
            .collect();
        let nf = n as f64;
        let (ma, mb) = (
            xs.iter().map(|x| x.0).sum::<f64>() / nf,
            xs.iter().map(|x| x.1).sum::<f64>() / nf,
        );
        let cab = xs.iter().map(|x| (x.0 - ma) * (x.1 - mb)).sum::<f64>() / (nf - 1.0);
        let va = xs.iter().map(|x| (x.0 - ma).powi(2)).sum::<f64>() / (nf - 1.0);
        assert!((ma - 1.0).abs() < 5.0 * 0.1 / nf.sqrt(), "{ma}");
        assert!((mb + 2.0).abs() < 5.0 * 0.3 / nf.sqrt(), "{mb}");
        assert!((va / 0.01 - 1.0).abs() < 5.0 * (2.0 / nf).sqrt(), "{va}");
        // Covariance 0.8 * 0.1 * 0.3 = 0.024; its standard error is below 0.0003 at this n.
        assert!((cab - 0.024).abs() < 0.0015, "{cab}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_singular_covariance_still_factors() {
        let cov = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        let l = factor(&cov).unwrap();
        assert!((&l * l.transpose() - &cov).amax() < 1e-12);
        let not = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(factor(&not).is_none());
    }
}
