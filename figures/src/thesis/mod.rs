//! The thesis' figures, as data: each builder returns a [`Figure`] that [`crate::plot`]
//! renders to PNG, SVG and CSV. Builders compute with `vbs-model` and nothing else.

pub mod actuator;
pub mod cabs;
pub mod pool;
pub mod sizing;
pub mod vehicle;

use crate::FigureError;
use crate::plot::Figure;
use vbs_model::actuator::Actuator;
use vbs_model::params::Params;

/// What a figure is computed from.
pub struct Ctx {
    /// The parameter set.
    pub params: Params,
    /// Its actuator.
    pub act: Actuator,
    /// Whether the set is the thesis' (the built-in notional vehicle, value for value): its
    /// figures keep the thesis' fixed axes; another vehicle's axes follow its data.
    pub thesis: bool,
}

impl Ctx {
    /// The context of a parameter set.
    pub fn new(params: Params) -> Self {
        let act = Actuator::from_params(&params);
        let values = |p: &Params| {
            let mut p = p.clone();
            p.provenance.clear();
            p.source.clear();
            p
        };
        let thesis = Params::notional().is_ok_and(|n| values(&n) == values(&params));
        Self {
            params,
            act,
            thesis,
        }
    }

    /// The safety factor of eq. 3 (the params', else the model's default, the thesis' 1.1).
    pub fn sigma(&self) -> f64 {
        self.params.safety_factor()
    }

    /// The actuator precharged for design depth `zmax` by eq. 3.
    pub fn precharged_for(&self, zmax: f64) -> Actuator {
        let env = &self.params.environment;
        self.act
            .with_precharge(vbs_model::params::precharge_rule(self.sigma(), zmax, env))
    }
}

/// A figure of the thesis: its number, file stem and builder.
pub struct Spec {
    /// The thesis' figure number.
    pub number: u32,
    /// The file stem.
    pub name: &'static str,
    /// Builds it.
    pub build: fn(&Ctx) -> Result<Figure, FigureError>,
}

impl Spec {
    /// Build the figure on `ctx`: the thesis' axes for the thesis' vehicle; for another,
    /// each fixed range its data leave is dropped for one that fits them ([`fit_axes`]).
    pub fn make(&self, ctx: &Ctx) -> Result<Figure, FigureError> {
        let mut fig = (self.build)(ctx)?;
        if !ctx.thesis {
            fit_axes(&mut fig);
        }
        Ok(fig)
    }
}

/// Drop every fixed axis range that some of its panel's data leave (the range then follows
/// the data; a downward range stays downward): a range chosen for the thesis' vehicle cuts
/// another vehicle's curves off. Ranges that hold all their data are kept.
pub fn fit_axes(fig: &mut Figure) {
    let inside = |v: f64, (a, b): (f64, f64)| {
        let tol = 1e-9 * (b - a).abs();
        v >= a.min(b) - tol && v <= a.max(b) + tol
    };
    let drawable = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
    for p in &mut fig.panels {
        let points: Vec<(f64, f64)> = p
            .series
            .iter()
            .flat_map(|s| s.x.iter().copied().zip(s.y.iter().copied()))
            .filter(|&(x, y)| drawable(x, p.x_log) && drawable(y, p.y_log))
            .collect();
        if let Some(r) = p.x_range
            && points.iter().any(|&(x, _)| !inside(x, r))
        {
            p.x_range = None;
        }
        let x_range = p.x_range;
        if let Some(r) = p.y_range
            && points
                .iter()
                .filter(|&&(x, _)| x_range.is_none_or(|xr| inside(x, xr)))
                .any(|&(_, y)| !inside(y, r))
        {
            p.y_range = None;
            p.y_down |= r.0 > r.1;
        }
    }
}

/// Every figure this model can make, in the thesis' order.
pub const ALL: [Spec; 11] = [
    Spec {
        number: 2,
        name: "fig02_max_force",
        build: actuator::fig02,
    },
    Spec {
        number: 3,
        name: "fig03_fill_limit_vs_depth",
        build: actuator::fig03,
    },
    Spec {
        number: 4,
        name: "fig04_fill_vs_torque",
        build: actuator::fig04,
    },
    Spec {
        number: 5,
        name: "fig05_venting",
        build: actuator::fig05,
    },
    Spec {
        number: 6,
        name: "fig06_efficiency_along_fill",
        build: actuator::fig06,
    },
    Spec {
        number: 7,
        name: "fig07_average_efficiency",
        build: actuator::fig07,
    },
    Spec {
        number: 8,
        name: "fig08_energy_per_cycle",
        build: cabs::fig08,
    },
    Spec {
        number: 9,
        name: "fig09_storage_volume",
        build: cabs::fig09,
    },
    Spec {
        number: 11,
        name: "fig11_tank_sizing",
        build: sizing::fig11,
    },
    Spec {
        number: 14,
        name: "fig14_step_responses",
        build: vehicle::fig14,
    },
    Spec {
        number: 18,
        name: "fig18_pool_maneuvers",
        build: pool::fig18,
    },
];

/// The voltages of Figs. 3, 4, 6, 7: 12–28 V in 4 V steps.
pub const VOLTAGES: [f64; 5] = [12.0, 16.0, 20.0, 24.0, 28.0];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::Dash;

    fn every_figure() -> Vec<Figure> {
        let ctx = Ctx::new(Params::notional().unwrap());
        ALL.iter().map(|s| (s.build)(&ctx).unwrap()).collect()
    }

    /// Every text of a figure: its title, and per panel the title, axis labels and legend.
    fn texts(fig: &Figure) -> Vec<String> {
        let mut out = vec![fig.title.clone()];
        for p in &fig.panels {
            out.extend([p.title.clone(), p.x_label.clone(), p.y_label.clone()]);
            out.extend(p.series.iter().map(|s| s.label.clone()));
        }
        out
    }

    #[test]
    fn figures_write_symbols_not_their_names() {
        // κ, ρ, σ, β, τ, m³, −, → as the thesis sets them; the names were placeholders.
        for fig in every_figure() {
            for text in texts(&fig) {
                let words: Vec<&str> = text
                    .split(|c: char| !c.is_alphanumeric() && c != '^')
                    .collect();
                for name in ["kappa", "rho", "sigma", "beta", "tau", "m^3"] {
                    assert!(
                        !words.contains(&name),
                        "{}: {text:?} spells {name}",
                        fig.name
                    );
                }
                assert!(!text.contains("->"), "{}: {text:?}", fig.name);
            }
        }
    }

    #[test]
    fn fig14_legends_show_fore_solid_and_aft_dashed_in_their_own_colours() {
        let fig = every_figure()
            .into_iter()
            .find(|f| f.name == "fig14_step_responses")
            .unwrap();
        for panel in &fig.panels[2..4] {
            assert!(
                panel.title.contains("fore solid, aft dashed"),
                "{}",
                panel.title
            );
            assert_eq!(panel.series.len(), 6, "{}", panel.title);
            for pair in panel.series.chunks(2) {
                let (fore, aft) = (&pair[0], &pair[1]);
                // Both in the legend, each as it is drawn.
                assert!(fore.label.ends_with("fore") && aft.label.ends_with("aft"));
                assert_eq!(
                    (fore.style.dash, aft.style.dash),
                    (Dash::Solid, Dash::Dashed)
                );
                // Distinct colours, the aft one narrower and drawn after (on top): where the
                // two curves coincide (maneuver 3) both stay visible.
                assert_ne!(fore.style.color, aft.style.color, "{}", fore.label);
                assert!(aft.style.width < fore.style.width, "{}", fore.label);
            }
            let colours: std::collections::BTreeSet<usize> =
                panel.series.iter().map(|s| s.style.color).collect();
            assert_eq!(colours.len(), 6, "{}", panel.title);
        }
        // Maneuver 3 fills both tanks alike: its two curves do coincide, so the above matters.
        let water = &fig.panels[2];
        let (fore, aft) = (&water.series[4], &water.series[5]);
        let most = fore
            .y
            .iter()
            .zip(&aft.y)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(most < 1.0, "fore and aft differ by {most} ml");
    }

    /// Issue 20 item 8: another vehicle's curves stay inside their panels (the axes follow
    /// its data where the thesis' fixed ones would cut them off), and the thesis' vehicle
    /// keeps the thesis' axes.
    #[test]
    fn another_vehicles_curves_stay_inside_their_axes() {
        let thesis = Ctx::new(Params::notional().unwrap());
        assert!(thesis.thesis);
        let fig14 = |ctx: &Ctx| {
            ALL.iter()
                .find(|s| s.number == 14)
                .unwrap()
                .make(ctx)
                .unwrap()
        };
        assert_eq!(fig14(&thesis).panels[2].y_range, Some((-6.0, 300.0)));
        // The same vehicle with tanks twice as large: 400 ml of water, beyond Fig. 14 (c)'s
        // 300 ml.
        let mut p = Params::notional().unwrap();
        p.actuator.tank_volume *= 2.0;
        let other = Ctx::new(p);
        assert!(!other.thesis);
        let water = &(ALL[9].build)(&other).unwrap().panels[2];
        let most = water
            .series
            .iter()
            .flat_map(|s| s.y.iter().copied())
            .fold(0.0, f64::max);
        assert!(
            most > 300.0,
            "the test vehicle must leave the thesis' axes: {most} ml"
        );
        for spec in &ALL {
            let fig = spec.make(&other).unwrap();
            for (
                panel,
                crate::plot::PanelAxes {
                    x: (x0, x1),
                    y: (y0, y1),
                },
            ) in fig.panels.iter().zip(crate::plot::axes(&fig).unwrap())
            {
                let drawable = |v: f64, log: bool| v.is_finite() && (!log || v > 0.0);
                let inside = |v: f64, a: f64, b: f64| {
                    let tol = 1e-9 * (b - a).abs();
                    v >= a.min(b) - tol && v <= a.max(b) + tol
                };
                for s in &panel.series {
                    for (&x, &y) in s.x.iter().zip(&s.y) {
                        if !(drawable(x, panel.x_log) && drawable(y, panel.y_log)) {
                            continue; // a gap
                        }
                        assert!(
                            inside(x, x0, x1) && inside(y, y0, y1),
                            "{} {:?}: {:?} at ({x}, {y}) outside x {x0}..{x1}, y {y0}..{y1}",
                            fig.name,
                            panel.title,
                            s.label
                        );
                    }
                }
            }
        }
        // The depth of Fig. 18 (a), a downward axis, stays downward.
        let pool = ALL
            .iter()
            .find(|s| s.number == 18)
            .unwrap()
            .make(&other)
            .unwrap();
        let depth = crate::plot::axes(&pool).unwrap()[0].y;
        assert!(depth.0 > depth.1, "{depth:?}");
    }
}
