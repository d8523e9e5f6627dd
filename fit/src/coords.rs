//! The fit's coordinates: what each moves (a parameter, a run's start), in which runs (shared
//! by all, or one run's own), and the transform that keeps it inside its physical range.

use crate::error::{FitError, KeyList};
use crate::start::{Pose, StartCoordinates};
use vbs_model::params::{Channel, Key, ParamKey, Params, Rule};

/// How a free parameter is mapped to the unbounded coordinate the optimiser moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Transform {
    /// `x = ln p` (positive parameters).
    Log,
    /// `x = ln(p / (1 − p))` (fractions and efficiencies).
    Logit,
    /// `x = p / scale` (positions).
    Linear(f64),
}

impl Transform {
    /// The transform of a parameter, by its range: positive ones logarithmic, fractions
    /// logit, positions linear (a component's in 0.1 m, the table's in 1).
    pub(crate) fn of(key: &ParamKey) -> Self {
        match (key, key.rule()) {
            (_, Rule::Positive | Rule::NonNegative | Rule::AtLeastOne) => Transform::Log,
            (_, Rule::UnitInterval | Rule::Efficiency) => Transform::Logit,
            (ParamKey::Component { .. }, Rule::Finite) => Transform::Linear(0.1),
            (ParamKey::Table(_), Rule::Finite) => Transform::Linear(1.0),
        }
    }
    pub(crate) fn to_x(self, p: f64) -> f64 {
        match self {
            Transform::Log => p.max(1e-300).ln(),
            Transform::Logit => {
                let q = p.clamp(1e-12, 1.0 - 1e-12);
                (q / (1.0 - q)).ln()
            }
            Transform::Linear(s) => p / s,
        }
    }
    pub(crate) fn to_p(self, x: f64) -> f64 {
        match self {
            Transform::Log => x.exp(),
            Transform::Logit => 1.0 / (1.0 + (-x).exp()),
            Transform::Linear(s) => x * s,
        }
    }
    /// dp/dx at x.
    pub(crate) fn slope(self, x: f64) -> f64 {
        match self {
            Transform::Log => x.exp(),
            Transform::Logit => {
                let p = self.to_p(x);
                p * (1.0 - p)
            }
            Transform::Linear(s) => s,
        }
    }
}

/// What a coordinate of the fit moves.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// A parameter (`actuator.nozzle_efficiency`, `vehicle.enclosure.x`), its key parsed once.
    Param(ParamKey),
    /// The depth [m] the run starts at (a nuisance parameter: the logged first depth is noisy).
    StartDepth,
    /// The pitch [rad] the run starts at (likewise).
    StartPitch,
    /// A tank's fill at the start (0 fore, 1 aft): where nothing says what they were and the
    /// params' do not explain the log.
    StartFill(usize),
}

/// Which runs a coordinate acts in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scope {
    /// Every run (a parameter of the vehicle).
    Shared,
    /// One run (its index): a per-run parameter, its start.
    Run(usize),
}

impl Scope {
    /// Whether it acts in run `r`.
    pub fn acts_in(self, r: usize) -> bool {
        match self {
            Scope::Shared => true,
            Scope::Run(k) => k == r,
        }
    }
}

/// Names of the start coordinates, as the output reports them.
pub const START_DEPTH: &str = "start.depth_m";
/// See [`START_DEPTH`].
pub const START_PITCH: &str = "start.pitch_rad";
/// See [`START_DEPTH`]: the fills at the start, fore and aft.
pub const START_FILL: [&str; 2] = ["start.fill_fore", "start.fill_aft"];

/// A free coordinate of the fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Free {
    /// Its key: the params key, or [`START_DEPTH`], [`START_PITCH`], [`START_FILL`].
    pub key: String,
    /// Its name in messages: the key, and for a run's own coordinate in a fit of several
    /// runs, the run.
    pub name: String,
    /// What it moves.
    pub target: Target,
    /// Its transform.
    pub transform: Transform,
    /// Its initial value (the params file's, or the logged start).
    pub initial: f64,
    /// The runs it acts in.
    pub scope: Scope,
}

impl Free {
    /// The parameter `key` of `params` (`section.key` or `vehicle.COMPONENT.FIELD`), at its
    /// value there, shared by every run; a key the set does not have is refused, naming it
    /// and its list.
    pub fn param(params: &Params, key: &str, list: KeyList) -> Result<Self, FitError> {
        let unknown = |source| FitError::UnknownKey {
            list,
            key: key.to_string(),
            source: Box::new(source),
        };
        let param = params.key(key).map_err(unknown)?;
        if param == ParamKey::Table(Key::Topology) {
            return Err(FitError::NotANumber {
                list,
                key: key.to_string(),
            });
        }
        let initial = params.get(&param).map_err(unknown)?;
        Ok(Self {
            key: key.to_string(),
            name: key.to_string(),
            transform: Transform::of(&param),
            target: Target::Param(param),
            initial,
            scope: Scope::Shared,
        })
    }

    /// A start coordinate of run `run`.
    fn start(key: &str, target: Target, transform: Transform, initial: f64, run: usize) -> Self {
        Self {
            key: key.into(),
            name: key.into(),
            target,
            transform,
            initial,
            scope: Scope::Run(run),
        }
    }

    /// The logged signal it shows in (None: a start coordinate).
    pub fn channel(&self) -> Option<Channel> {
        match &self.target {
            Target::Param(k) => Some(k.channel()),
            Target::StartDepth | Target::StartPitch | Target::StartFill(_) => None,
        }
    }

    /// Whether it is a parameter (not a start coordinate).
    pub fn is_param(&self) -> bool {
        matches!(self.target, Target::Param(_))
    }

    /// Its value at coordinate `x`.
    pub fn value(&self, x: f64) -> f64 {
        self.transform.to_p(x)
    }
}

/// Check a list of keys: each a numeric parameter of `params`, named once.
pub fn check_keys(params: &Params, keys: &[String], list: KeyList) -> Result<(), FitError> {
    for (k, key) in keys.iter().enumerate() {
        if keys[..k].contains(key) {
            return Err(FitError::NamedTwice {
                list,
                key: key.clone(),
            });
        }
        Free::param(params, key, list)?;
    }
    Ok(())
}

/// What the coordinates of one run need: its name, its logged start, whether the start is
/// given (or floating: then it has no start coordinates) and the fills to fit, if any.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct RunCoordinates {
    pub label: String,
    pub logged: Pose,
    pub fixed_start: bool,
    pub fills: Option<[f64; 2]>,
}

/// The free coordinates: for one run, the keys in the order asked for, then its start unless
/// it is given, then its fills if they are fitted (the single-log fit as it always was); for
/// several, the shared keys, then each run's own keys, start and fills.
pub(crate) fn coordinates(
    params: &Params,
    shared: &[String],
    per_run: &[String],
    runs: &[RunCoordinates],
) -> Result<Vec<Free>, FitError> {
    check_keys(params, shared, KeyList::Free)?;
    check_keys(params, per_run, KeyList::PerRun)?;
    if let Some(key) = per_run.iter().find(|k| shared.contains(k)) {
        return Err(FitError::NamedTwice {
            list: KeyList::PerRun,
            key: key.clone(),
        });
    }
    let mut free = Vec::new();
    let single = runs.len() == 1;
    if single {
        for key in shared.iter().chain(per_run) {
            free.push(Free::param(params, key, KeyList::Free)?);
        }
    } else {
        for key in shared {
            free.push(Free::param(params, key, KeyList::Free)?);
        }
    }
    if free.is_empty() && (single || per_run.is_empty()) {
        return Err(FitError::NothingToFit);
    }
    for (r, run) in runs.iter().enumerate() {
        let own = |mut f: Free| {
            if !single {
                f.name = format!("{} ({})", f.key, run.label);
            }
            f.scope = Scope::Run(r);
            f
        };
        if !single {
            for key in per_run {
                free.push(own(Free::param(params, key, KeyList::PerRun)?));
            }
        }
        if !run.fixed_start {
            let depth = Free::start(
                START_DEPTH,
                Target::StartDepth,
                Transform::Linear(0.01),
                run.logged.depth,
                r,
            );
            let pitch = Free::start(
                START_PITCH,
                Target::StartPitch,
                Transform::Linear(0.01),
                run.logged.pitch,
                r,
            );
            free.push(own(depth));
            free.push(own(pitch));
        }
        if let Some(fills) = run.fills {
            for (k, name) in START_FILL.iter().enumerate() {
                let f = Free::start(name, Target::StartFill(k), Transform::Logit, fills[k], r);
                free.push(own(f));
            }
        }
    }
    Ok(free)
}

/// The start coordinates of run `r` at the full coordinates `x`.
pub(crate) fn start_coordinates(free: &[Free], x: &[f64], r: usize) -> StartCoordinates {
    let mut c = StartCoordinates::default();
    for (f, xi) in free.iter().zip(x) {
        if !f.scope.acts_in(r) {
            continue;
        }
        match f.target {
            Target::StartDepth => c.depth = Some(f.value(*xi)),
            Target::StartPitch => c.pitch = Some(f.value(*xi)),
            Target::StartFill(k) => c.fill[k] = Some(f.value(*xi)),
            Target::Param(_) => {}
        }
    }
    c
}
