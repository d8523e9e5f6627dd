//! The design analyses as `vbs analyze` runs them: each analysis' own flags (clap types, so
//! that `vbs analyze NAME --FLAG …` and a sweep's `args` parse alike: the same defaults,
//! ranges, required flags and conflicts), its evaluation on a parameter set into the JSON the
//! command prints and the row a sweep writes, and its plot around the point asked for.

use crate::error::SweepError as Error;
use clap::{Args, CommandFactory, Parser, Subcommand};
use vbs_figures::analysis as plots;
use vbs_figures::design::force_params;
use vbs_figures::plot::Figure;
use vbs_model::actuator::Actuator;
use vbs_model::analysis::{self, cabs, efficiency, force, size, vent};
use vbs_model::params::Params;

/// An analysis and its own flags (not the parameter set's, nor the output's).
#[derive(Debug, Clone, Subcommand)]
pub enum Analysis {
    /// Stall fill-fraction limit, eq. 14.
    FillLimit(FillLimit),
    /// Maximum bidirectional force, eq. 13 (Fig. 2).
    Force(Force),
    /// Venting time between two fills (Fig. 5).
    VentTime(VentTime),
    /// Efficiency along a fill at constant voltage, eqs. 15–16 (Figs. 6–7).
    Efficiency(Efficiency),
    /// Against a consumable compressed-air system, eqs. 19–21 (Figs. 8–9).
    Cabs(Cabs),
    /// Size the tank from two of V0,NB, Fmax, Vt: eq. 29 (Fig. 11).
    Size(Size),
}

/// Stall fill-fraction limit, eq. 14.
#[derive(Debug, Clone, Args)]
pub struct FillLimit {
    /// Motor voltage [V] (default: the params' nominal_voltage).
    #[arg(long, allow_negative_numbers = true)]
    pub voltage: Option<f64>,
    /// Depth of the tank [m].
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub depth: f64,
}

/// Maximum bidirectional force, eq. 13 (Fig. 2).
#[derive(Debug, Clone, Args)]
pub struct Force {
    /// Design depth limit Zmax [m]: sets the precharge by eq. 3.
    #[arg(long, allow_negative_numbers = true)]
    pub depth_limit: f64,
    /// Tank pressure limit Pg,f [Pa] (absolute).
    #[arg(long, allow_negative_numbers = true)]
    pub pressure_limit: f64,
    /// Safety factor of eq. 3 (default: the params' safety_factor).
    #[arg(long, allow_negative_numbers = true)]
    pub safety_factor: Option<f64>,
    /// Motor voltage [V] (default: the params' nominal_voltage).
    #[arg(long, allow_negative_numbers = true)]
    pub voltage: Option<f64>,
    /// Depth of the tank [m].
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub depth: f64,
}

/// Venting time between two fills (Fig. 5).
#[derive(Debug, Clone, Args)]
pub struct VentTime {
    /// Vent valve area ratio K = Av/At (0 < K < 1).
    #[arg(long, allow_negative_numbers = true)]
    pub vent_ratio: f64,
    /// Start fill fraction.
    #[arg(long, default_value_t = 0.8, allow_negative_numbers = true)]
    pub from_fill: f64,
    /// End fill fraction (0: until empty).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub to_fill: f64,
    /// Depth of the tank [m].
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub depth: f64,
    /// Relative tolerance of the integration.
    #[arg(long, default_value_t = 1e-8)]
    pub rtol: f64,
}

/// Efficiency along a fill at constant voltage, eqs. 15–16 (Figs. 6–7).
#[derive(Debug, Clone, Args)]
pub struct Efficiency {
    /// Motor voltage [V] (default: the params' nominal_voltage).
    #[arg(long, allow_negative_numbers = true)]
    pub voltage: Option<f64>,
    /// Pump displacement [m^3/rev] (default: the params' pump_displacement).
    #[arg(long, allow_negative_numbers = true)]
    pub displacement: Option<f64>,
    /// Points of the returned curve.
    #[arg(long, default_value_t = 101)]
    pub curve_points: usize,
    /// Relative tolerance of the integration.
    #[arg(long, default_value_t = 1e-8)]
    pub rtol: f64,
}

/// Against a consumable compressed-air system, eqs. 19–21 (Figs. 8–9).
#[derive(Debug, Clone, Args)]
pub struct Cabs {
    /// Cycle depth Z [m] (the precharge follows eq. 3 at this depth).
    #[arg(long, allow_negative_numbers = true)]
    pub depth: f64,
    /// VBS fill-fraction limit H (0 < H < 1).
    #[arg(long, allow_negative_numbers = true)]
    pub fill: f64,
    /// Compressed-air tank pressure limit [Pa].
    #[arg(long, allow_negative_numbers = true)]
    pub cabs_pressure: f64,
    /// Number of cycles N.
    #[arg(long, default_value_t = 20.0, allow_negative_numbers = true)]
    pub cycles: f64,
    /// Average VBS efficiency (default: the average efficiency of a fill at the nominal
    /// voltage, with the precharge of this depth).
    #[arg(long, allow_negative_numbers = true)]
    pub efficiency: Option<f64>,
    /// Water volume limit Vw,max [m^3] (results are per this volume).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub water_volume: f64,
    /// Safety factor of eq. 3 (default: the params' safety_factor, else 1.1).
    #[arg(long, allow_negative_numbers = true)]
    pub safety_factor: Option<f64>,
}

/// Size the tank from two of V0,NB, Fmax, Vt: eq. 29 (Fig. 11).
#[derive(Debug, Clone, Args)]
pub struct Size {
    /// Neutral-buoyancy water displacement V0,NB [m^3] (eq. 24).
    #[arg(long, allow_negative_numbers = true)]
    pub neutral_volume: Option<f64>,
    /// Maximum bidirectional force Fmax [N].
    #[arg(long, allow_negative_numbers = true)]
    pub max_force: Option<f64>,
    /// Tank volume Vt [m^3].
    #[arg(long, allow_negative_numbers = true)]
    pub tank_volume: Option<f64>,
    /// Motor voltage for the pump requirement [V] (default: nominal_voltage).
    #[arg(long, allow_negative_numbers = true)]
    pub voltage: Option<f64>,
}

impl Analysis {
    /// The analysis' name, as `vbs analyze` spells it.
    pub fn name(&self) -> &'static str {
        match self {
            Analysis::FillLimit(_) => "fill-limit",
            Analysis::Force(_) => "force",
            Analysis::VentTime(_) => "vent-time",
            Analysis::Efficiency(_) => "efficiency",
            Analysis::Cabs(_) => "cabs",
            Analysis::Size(_) => "size",
        }
    }
}

/// The analyses a sweep can run, by their `vbs analyze` subcommand names.
pub const ANALYSES: [&str; 6] = [
    "fill-limit",
    "efficiency",
    "force",
    "vent-time",
    "cabs",
    "size",
];

/// The numeric fields of each analysis' JSON, in the order `vbs analyze --json` prints them
/// (strings, booleans and curves are left out: a row holds numbers). A field the analysis
/// leaves out or null for a case (e.g. efficiency where the pump cannot start) is empty.
pub fn columns(name: &str) -> &'static [&'static str] {
    match name {
        "fill-limit" => &["fill_fraction_limit", "precharge_pa", "stall_pressure_pa"],
        "force" => &[
            "max_force_n",
            "precharge_pa",
            "pressure_fill_limit",
            "stall_fill_limit",
            "water_volume_max_m3",
        ],
        "vent-time" => &["equilibrium_fill", "vent_time_s"],
        "efficiency" => &[
            "average_efficiency",
            "average_efficiency_04_08",
            "displacement_m3_per_rev",
            "energy_j",
            "fill_fraction_limit",
            "fill_time_s",
            "pressure_fill_limit",
            "stall_fill_limit",
            "voltage_v",
        ],
        "cabs" => &[
            "air_mass_per_cycle_kg",
            "break_even_efficiency",
            "cabs_energy_per_cycle_j",
            "cabs_storage_volume_m3",
            "efficiency_used",
            "precharge_pa",
            "tank_volume_m3",
            "vbs_battery_energy_per_cycle_j",
            "vbs_energy_per_cycle_j",
            "vbs_gauge_energy_per_cycle_j",
            "vbs_storage_volume_m3",
            "water_volume_m3",
        ],
        "size" => &[
            "max_force_n",
            "neutral_volume_m3",
            "pressure_ratio",
            "pump_stall_pressure_pa",
            "required_pressure_limit_pa",
            "tank_volume_m3",
            "water_volume_max_m3",
        ],
        _ => &[],
    }
}

/// An analysis parsed alone (the subcommand and its flags), as a sweep hands it its args.
#[derive(Debug, Parser)]
#[command(name = "analyze", no_binary_name = false)]
struct AnalysisLine {
    #[command(subcommand)]
    a: Analysis,
}

/// The long names of analysis `name`'s own flags.
pub fn flags(name: &str) -> Vec<String> {
    let cmd = AnalysisLine::command();
    cmd.find_subcommand(name)
        .map(|s| {
            s.get_arguments()
                .filter_map(|a| a.get_long())
                .filter(|l| *l != "help")
                .map(str::to_string)
                .collect()
        })
        .unwrap_or_default()
}

/// Analysis `name` with flags `args` (`(long name, value as written)`), exactly as `vbs
/// analyze NAME --FLAG=VALUE …` parses it (defaults, ranges of integer flags, required flags
/// and conflicts); the error is clap's, on one line.
pub fn parse(name: &str, args: &[(String, String)]) -> Result<Analysis, String> {
    let mut argv = vec!["analyze".to_string(), name.to_string()];
    argv.extend(args.iter().map(|(f, v)| format!("--{f}={v}")));
    AnalysisLine::try_parse_from(argv)
        .map(|l| l.a)
        .map_err(|e| crate::error::one_line(&e.to_string()))
}

/// An analysis evaluated: the JSON `vbs analyze … --json` prints, and its plot (drawn on
/// demand).
pub struct Evaluation {
    /// The result, field for field as printed.
    pub json: serde_json::Value,
    /// Builds the analysis' figure around the point asked for.
    pub figure: Box<dyn FnOnce() -> Result<Figure, Error>>,
}

/// Evaluate analysis `a` on the parameter set `params`: what `vbs analyze` prints and what
/// `vbs sweep` writes in a row.
pub fn evaluate(a: &Analysis, params: &Params) -> Result<Evaluation, Error> {
    match a {
        Analysis::FillLimit(FillLimit { voltage, depth }) => {
            let (voltage, depth) = (*voltage, *depth);
            let act = Actuator::from_params(params);
            let v = voltage.unwrap_or(params.actuator.nominal_voltage);
            let r = analysis::fill_limit(&act, v, depth)?;
            done(&r, move || Ok(plots::fill_limit(&act, v, depth)?))
        }
        Analysis::Force(f) => {
            let Force {
                depth_limit,
                pressure_limit,
                safety_factor,
                voltage,
                depth,
            } = f.clone();
            let params = force_params(params, depth_limit, pressure_limit, safety_factor)?;
            let act = Actuator::from_params(&params);
            let v = voltage.unwrap_or(params.actuator.nominal_voltage);
            let r = force::max_force(&act, v, depth)?;
            done(&r, move || {
                Ok(plots::force(
                    &params,
                    v,
                    depth,
                    depth_limit,
                    pressure_limit,
                )?)
            })
        }
        Analysis::VentTime(VentTime {
            vent_ratio,
            from_fill,
            to_fill,
            depth,
            rtol,
        }) => {
            let (vent_ratio, from_fill, to_fill, depth) =
                (*vent_ratio, *from_fill, *to_fill, *depth);
            check_rtol(*rtol)?;
            let act = Actuator::from_params(params);
            let r = vent::vent_time(&act, vent_ratio, from_fill, to_fill, depth, *rtol)?;
            let json = to_json(&r)?;
            done_json(json, move || {
                Ok(plots::vent(&act, &r, vent_ratio, from_fill, to_fill, depth))
            })
        }
        Analysis::Efficiency(Efficiency {
            voltage,
            displacement,
            curve_points,
            rtol,
        }) => {
            check_rtol(*rtol)?;
            let mut params = params.clone();
            if let Some(d) = *displacement {
                params.actuator.pump_displacement = d;
                params
                    .provenance
                    .insert("actuator.pump_displacement".into(), "--displacement".into());
                params
                    .validate()
                    .map_err(|e| Error::BadInput(format!("--displacement {d}: {e}")))?;
            }
            let act = Actuator::from_params(&params);
            let v = voltage.unwrap_or(params.actuator.nominal_voltage);
            let r = efficiency::efficiency(&act, v, *rtol, *curve_points)?;
            let json = to_json(&r)?;
            done_json(json, move || Ok(plots::efficiency(&act, v, &r)))
        }
        Analysis::Cabs(c) => {
            let sigma = c.safety_factor.unwrap_or_else(|| params.safety_factor());
            let beta = match c.efficiency {
                Some(b) => b,
                None => default_efficiency(params, c.depth, sigma)?,
            };
            let input = cabs::CabsInput {
                depth: c.depth,
                fill: c.fill,
                cabs_pressure: c.cabs_pressure,
                cycles: c.cycles,
                efficiency: beta,
                water_volume: c.water_volume,
                safety_factor: sigma,
                energy_density: cabs::LIPO_ENERGY_DENSITY,
                r_air: cabs::R_AIR,
                temperature: cabs::T_AIR,
            };
            let env = params.environment;
            let r = cabs::compare(&env, &input)?;
            done(&r, move || Ok(plots::cabs(&env, &input)?))
        }
        Analysis::Size(s) => {
            let act = Actuator::from_params(params);
            let v = s.voltage.unwrap_or(params.actuator.nominal_voltage);
            let input = size::SizeInput {
                neutral_volume: s.neutral_volume,
                max_force: s.max_force,
                tank_volume: s.tank_volume,
            };
            let r = size::size(&act, v, &input)?;
            let json = to_json(&r)?;
            done_json(json, move || Ok(plots::size(&act, &r)))
        }
    }
}

fn to_json<T: serde::Serialize>(result: &T) -> Result<serde_json::Value, Error> {
    serde_json::to_value(result)
        .map_err(|e| Error::Failed(format!("cannot encode the result: {e}")))
}

fn done<T: serde::Serialize>(
    result: &T,
    figure: impl FnOnce() -> Result<Figure, Error> + 'static,
) -> Result<Evaluation, Error> {
    done_json(to_json(result)?, figure)
}

fn done_json(
    json: serde_json::Value,
    figure: impl FnOnce() -> Result<Figure, Error> + 'static,
) -> Result<Evaluation, Error> {
    Ok(Evaluation {
        json,
        figure: Box::new(figure),
    })
}

fn check_rtol(rtol: f64) -> Result<(), Error> {
    if (1e-14..=1e-2).contains(&rtol) {
        Ok(())
    } else {
        Err(Error::BadInput(format!(
            "--rtol {rtol}: outside what the integrator accepts (allowed: 1e-14 <= rtol <= 1e-2)"
        )))
    }
}

/// β̄ at the nominal voltage of a VBS whose precharge follows eq. 3 at the cycle depth.
fn default_efficiency(params: &Params, depth: f64, sigma: f64) -> Result<f64, Error> {
    if !depth.is_finite() || depth < 0.0 {
        return Err(Error::BadInput(format!(
            "--depth {depth}: the cycle depth must be a finite number of metres (allowed: >= 0)"
        )));
    }
    let p = params.with_depth_limit(depth, Some(sigma))?;
    let act = Actuator::from_params(&p);
    let e = efficiency::efficiency(&act, p.actuator.nominal_voltage, 1e-8, 0)?;
    e.average_efficiency.ok_or_else(|| {
        Error::BadInput(format!(
            "at {} V the pump cannot fill a tank precharged for {depth} m, so there is no \
             average efficiency to use: give --efficiency",
            p.actuator.nominal_voltage
        ))
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// The columns of each analysis are exactly the numeric (or null) fields of its JSON, in
    /// the printed order: a field added to an analysis fails here until it has its column.
    #[test]
    fn analysis_columns_are_the_numeric_fields_of_each_analysis() {
        let p = vbs_model::params::Params::notional().unwrap();
        let cases: [(&str, Vec<(&str, &str)>); 6] = [
            ("fill-limit", vec![]),
            (
                "force",
                vec![("depth-limit", "30"), ("pressure-limit", "9e5")],
            ),
            ("vent-time", vec![("vent-ratio", "1e-4")]),
            ("efficiency", vec![("curve-points", "3")]),
            (
                "cabs",
                vec![("depth", "30"), ("fill", "0.8"), ("cabs-pressure", "3.5e7")],
            ),
            (
                "size",
                vec![("neutral-volume", "2e-4"), ("tank-volume", "2.5e-4")],
            ),
        ];
        for (name, args) in cases {
            let args: Vec<(String, String)> = args
                .into_iter()
                .map(|(f, v)| (f.to_string(), v.to_string()))
                .collect();
            let a = parse(name, &args).unwrap();
            assert_eq!(a.name(), name);
            let json = evaluate(&a, &p).unwrap().json;
            let numeric: Vec<&str> = json
                .as_object()
                .unwrap()
                .iter()
                .filter(|(_, v)| v.is_number() || v.is_null())
                .map(|(k, _)| k.as_str())
                .collect();
            assert_eq!(numeric, columns(name), "{name}: {json}");
        }
        // Every analysis a spec can name is one clap knows, with its own flags.
        for name in ANALYSES {
            assert!(!flags(name).is_empty() || name == "fill-limit", "{name}");
        }
        assert!(flags("fill-limit").contains(&"voltage".to_string()));
    }
}
