//! The thesis' figures, as data: each builder returns a [`Figure`] that [`crate::plot`]
//! renders to PNG, SVG and CSV. Builders compute with `vbs-model` and nothing else.

pub mod actuator;
pub mod analysis_plots;
pub mod cabs;
pub mod sizing;
pub mod vehicle;

use crate::error::CliError;
use crate::plot::Figure;
use vbs_model::actuator::Actuator;
use vbs_model::params::Params;

/// What a figure is computed from.
pub struct Ctx {
    /// The parameter set.
    pub params: Params,
    /// Its actuator.
    pub act: Actuator,
}

impl Ctx {
    /// The context of a parameter set.
    pub fn new(params: Params) -> Self {
        let act = Actuator::from_params(&params);
        Self { params, act }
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
    pub build: fn(&Ctx) -> Result<Figure, CliError>,
}

/// Every figure this model can make, in the thesis' order.
pub const ALL: [Spec; 10] = [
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
];

/// The voltages of Figs. 3, 4, 6, 7: 12–28 V in 4 V steps.
pub const VOLTAGES: [f64; 5] = [12.0, 16.0, 20.0, 24.0, 28.0];
