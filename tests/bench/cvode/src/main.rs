//! `cvode-bench`: vbs (Rodas5P) against SUNDIALS CVODE (BDF) on the same vehicle, the same
//! right-hand side, analytic Jacobian and event functions, at equal accuracy, in one process
//! and one run (the two interleaved, so that the shared machine's load falls on both alike).
//!
//! For each of the five runs of the speed bench ([`runs::NAMES`]):
//! - the reference: vbs at rtol 1e-10, checked by vbs and by CVODE at rtol 1e-12;
//! - both integrators at every tolerance of the grid (1e-3 … 1e-10, four a decade): the error
//!   of the final state and of the event times against the reference (the SciPy comparison's
//!   measure, [`runs::Accuracy`]), the work counters, and the wall time of the whole
//!   integration (the median of `--n` runs; CVODE's memory made once per tolerance beforehand,
//!   as a user running many cases would, and restarted at t = 0 by each run);
//! - at each accuracy of `TARGETS`, each integrator at the loosest tolerance of the grid from
//!   which on every tighter one is that accurate, and the ratio of their times;
//! - the floor: the cost of one call of each part both integrators use (the right-hand side,
//!   the Jacobian, the event functions) and of each one's linear algebra (vbs: the Jacobian's
//!   preparation, the sparse LU of `W` and a solve; CVODE: the dense LU of `I − γJ` with its
//!   copy, and a solve), at 16 states along the run (each the least of 5 bursts of calls),
//!   averaged; times the counts of the run, it is what the integration cannot cost less than,
//!   against the time measured.
//!
//!     cvode-bench [--n N] [--run NAME] [--grid] [--json]
#![allow(clippy::expect_used)] // a benchmark whose built-in runs fail should stop loudly

use serde_json::{Value, json};
use std::hint::black_box;
use std::time::Instant;
use vbs_cvode_bench::runs::{self, Case, REFERENCE_RTOL, Solution, Work, choose, grid};
use vbs_cvode_bench::sundials::DenseSolver;
use vbs_model::maneuver::{FEEDBACK, SLOTS, STATES, Stepper, Vehicle};
use vbs_model::ode::{Dynamics, Lu, Matrix, Options, Prepared, Vector};

/// The accuracies compared (error of the final state and of the event times, relative): the
/// first is the headline, and the floor's.
const TARGETS: [f64; 2] = [1e-6, 1e-4];

/// The check of the reference: both integrators at this tolerance.
const CHECK_RTOL: f64 = 1e-12;

struct Args {
    n: usize,
    run: Option<String>,
    grid: bool,
    json: bool,
}

fn parse_args() -> Result<Args, String> {
    let mut args = Args {
        n: 11,
        run: None,
        grid: false,
        json: false,
    };
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--n" => {
                let v = it.next().ok_or("--n needs a number of runs (at least 1)")?;
                args.n = v
                    .parse()
                    .ok()
                    .filter(|n| *n >= 1)
                    .ok_or(format!("--n {v}: a number of runs, at least 1"))?;
            }
            "--run" => {
                let v = it.next().ok_or("--run needs a name")?;
                Case::named(&v)?;
                args.run = Some(v);
            }
            "--grid" => args.grid = true,
            "--json" => args.json = true,
            "-h" | "--help" => {
                println!("cvode-bench [--n N] [--run NAME] [--grid] [--json]");
                println!(
                    "  vbs against SUNDIALS CVODE at equal accuracy on the speed bench's runs"
                );
                println!(
                    "  ({}); --grid: every tolerance's row too",
                    runs::NAMES.join(", ")
                );
                std::process::exit(0);
            }
            other => {
                return Err(format!(
                    "unknown argument {other} (allowed: --n N, --run NAME, --grid, --json)"
                ));
            }
        }
    }
    Ok(args)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// One tolerance of the grid, one integrator.
struct Point {
    rtol: f64,
    /// The solution, or why it failed.
    solution: Result<Solution, String>,
    state_error: f64,
    event_error: f64,
    /// Median wall time [s].
    time: f64,
}

impl Point {
    fn error(&self) -> f64 {
        self.state_error.max(self.event_error)
    }

    fn work(&self) -> Work {
        self.solution.as_ref().map(|s| s.work).unwrap_or_default()
    }
}

/// The cost of one call of each part [s], averaged over the states sampled.
#[derive(Default, Clone, Copy)]
struct Parts {
    rhs: f64,
    jacobian: f64,
    events: f64,
    /// vbs: the Jacobian prepared for the sparse LU (once a step).
    prepare: f64,
    /// vbs: the sparse LU of `W`.
    lu: f64,
    /// vbs: one solve with it.
    solve: f64,
    /// CVODE: `I − γJ` from the saved Jacobian and its dense LU (its linear solver setup).
    dense_lu: f64,
    /// CVODE: one dense solve.
    dense_solve: f64,
}

impl Parts {
    fn vbs_floor(&self, w: &Work) -> f64 {
        w.rhs_evaluations as f64 * self.rhs
            + w.jacobians as f64 * (self.jacobian + self.prepare)
            + w.factorizations as f64 * self.lu
            + w.solves as f64 * self.solve
            + w.event_evaluations as f64 * self.events
    }

    fn cvode_floor(&self, w: &Work) -> f64 {
        w.rhs_evaluations as f64 * self.rhs
            + w.jacobians as f64 * self.jacobian
            + w.factorizations as f64 * self.dense_lu
            + w.solves as f64 * self.dense_solve
            + w.event_evaluations as f64 * self.events
    }

    fn json(&self) -> Value {
        let ns = |s: f64| (s * 1e10).round() / 10.0;
        json!({
            "rhs_ns": ns(self.rhs), "jacobian_ns": ns(self.jacobian),
            "event_functions_ns": ns(self.events), "vbs_prepare_ns": ns(self.prepare),
            "vbs_lu_ns": ns(self.lu), "vbs_solve_ns": ns(self.solve),
            "cvode_dense_lu_ns": ns(self.dense_lu), "cvode_dense_solve_ns": ns(self.dense_solve),
        })
    }
}

/// Seconds a call of `f`: the least over 5 bursts of `n / 5` calls each (a burst that the
/// shared machine interrupted counts for nothing).
fn per_call(n: u32, mut f: impl FnMut()) -> f64 {
    let burst = (n / 5).max(1);
    (0..5)
        .map(|_| {
            let t0 = Instant::now();
            for _ in 0..burst {
                f();
            }
            t0.elapsed().as_secs_f64() / f64::from(burst)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The parts' costs at 16 states spread over the run (each step's end, every k-th, with the
/// modes and inputs of that step).
fn parts(case: &Case) -> Parts {
    let mut st = Stepper::new(
        case.vehicle.clone(),
        case.plan.start,
        case.plan.initial,
        Options::with_rtol(1e-6),
    )
    .expect("the start is valid");
    let mut states: Vec<(Vehicle, Vector<STATES>)> = Vec::new();
    st.run_plan(
        case.plan.changes.iter().map(|c| (c.t, c.inputs)),
        case.plan.duration,
        |integ, v| states.push((v.clone(), *integ.y())),
    )
    .expect("the run integrates");
    let k = (states.len() / 16).max(1);
    let sampled: Vec<_> = states.into_iter().step_by(k).collect();
    let n = 2000;
    let mut sum = Parts::default();
    for (v, y) in &sampled {
        let mut f = Vector::<STATES>::zeros();
        v.rhs(y, &mut f);
        let mut jac = Matrix::<STATES>::zeros();
        v.jacobian(y, &f, &mut jac);
        let mut g = [0.0; SLOTS];
        let order = v.elimination_order();
        let prepared = Prepared::new(&jac, FEEDBACK, order);
        // A step of 0.1 s: the shift changes the values, not the work.
        let shift = 1.0 / (0.2 * 0.1);
        let mut lu = Lu::empty();
        let mut dense = DenseSolver::new(&jac).expect("SUNDIALS makes a dense solver");
        let mut p = Parts {
            rhs: per_call(n, || v.rhs(black_box(y), black_box(&mut f))),
            jacobian: per_call(n, || {
                v.jacobian(black_box(y), &f, black_box(&mut jac));
            }),
            events: per_call(n, || v.event_functions(black_box(y), black_box(&mut g))),
            prepare: per_call(n, || {
                black_box(Prepared::new(black_box(&jac), FEEDBACK, order));
            }),
            lu: per_call(n, || {
                black_box(lu.refactor_shifted(black_box(&prepared), shift, FEEDBACK));
            }),
            ..Parts::default()
        };
        p.solve = per_call(n, || {
            black_box(lu.solve(black_box(f)));
        });
        p.dense_lu = per_call(n, || {
            black_box(dense.factor(black_box(0.02)));
        });
        p.dense_solve = per_call(n, || {
            black_box(dense.solve(black_box(&f)));
        });
        for (s, x) in [
            (&mut sum.rhs, p.rhs),
            (&mut sum.jacobian, p.jacobian),
            (&mut sum.events, p.events),
            (&mut sum.prepare, p.prepare),
            (&mut sum.lu, p.lu),
            (&mut sum.solve, p.solve),
            (&mut sum.dense_lu, p.dense_lu),
            (&mut sum.dense_solve, p.dense_solve),
        ] {
            *s += x / sampled.len() as f64;
        }
    }
    sum
}

/// Everything measured on one run.
struct Measured {
    case: Case,
    reference: Solution,
    /// vbs and CVODE at CHECK_RTOL against the reference.
    check: [f64; 2],
    vbs: Vec<Point>,
    cvode: Vec<Point>,
    parts: Parts,
}

fn point(
    case: &Case,
    rtol: f64,
    solution: Result<Solution, String>,
    reference: &Solution,
) -> Point {
    let (state_error, event_error) = match &solution {
        Ok(s) => {
            let a = case.accuracy(s, reference);
            (a.state, a.events)
        }
        Err(_) => (f64::INFINITY, f64::INFINITY),
    };
    Point {
        rtol,
        solution,
        state_error,
        event_error,
        time: f64::NAN,
    }
}

fn measure(case: Case, n: usize) -> Measured {
    let reference = case.vbs(REFERENCE_RTOL).expect("the reference integrates");
    let check_error = |s: Result<Solution, String>| {
        s.map_or(f64::INFINITY, |s| case.accuracy(&s, &reference).error())
    };
    let check = [
        check_error(case.vbs(CHECK_RTOL)),
        check_error(
            case.cvode_solver(CHECK_RTOL)
                .map_err(|e| e.to_string())
                .and_then(|mut c| case.cvode(&mut c)),
        ),
    ];
    let mut vbs = Vec::new();
    let mut cvode = Vec::new();
    for rtol in grid() {
        let mut solver = case.cvode_solver(rtol).map_err(|e| e.to_string());
        let run_cvode = |solver: &mut Result<_, String>| match solver {
            Ok(s) => case.cvode(s),
            Err(e) => Err(e.clone()),
        };
        let mut v = point(&case, rtol, case.vbs(rtol), &reference);
        let mut c = point(&case, rtol, run_cvode(&mut solver), &reference);
        let (mut tv, mut tc) = (Vec::new(), Vec::new());
        for _ in 0..n {
            let t0 = Instant::now();
            black_box(case.vbs(rtol).ok());
            tv.push(t0.elapsed().as_secs_f64());
            if c.solution.is_ok() {
                let t0 = Instant::now();
                black_box(run_cvode(&mut solver).ok());
                tc.push(t0.elapsed().as_secs_f64());
            }
        }
        v.time = median(tv);
        if !tc.is_empty() {
            c.time = median(tc);
        }
        vbs.push(v);
        cvode.push(c);
    }
    let parts = parts(&case);
    Measured {
        case,
        reference,
        check,
        vbs,
        cvode,
        parts,
    }
}

/// The chosen point of each integrator for `target`.
fn chosen<'a>(m: &'a Measured, target: f64) -> (Option<&'a Point>, Option<&'a Point>) {
    let pick = |pts: &'a [Point]| {
        let errors: Vec<f64> = pts.iter().map(Point::error).collect();
        choose(&errors, target).map(|i| &pts[i])
    };
    (pick(&m.vbs), pick(&m.cvode))
}

fn work_json(w: &Work) -> Value {
    json!({
        "steps": w.steps, "failed_attempts": w.failed, "rhs_evaluations": w.rhs_evaluations,
        "jacobians": w.jacobians, "factorizations": w.factorizations, "solves": w.solves,
        "event_evaluations": w.event_evaluations, "events_located": w.events_located,
    })
}

fn point_json(p: &Point) -> Value {
    let finite = |x: f64| if x.is_finite() { json!(x) } else { Value::Null };
    let mut v = json!({
        "rtol": p.rtol, "wall_time_s": finite(p.time), "state_error": finite(p.state_error),
        "event_error": finite(p.event_error), "error": finite(p.error()),
    });
    match &p.solution {
        Ok(s) => v["work"] = work_json(&s.work),
        Err(e) => v["failed"] = json!(e),
    }
    v
}

fn report_json(all: &[Measured], n: usize) -> Value {
    let runs: Vec<Value> = all
        .iter()
        .map(|m| {
            let equal: Vec<Value> = TARGETS
                .iter()
                .map(|&target| {
                    let (v, c) = chosen(m, target);
                    let mut e = json!({
                        "target": target,
                        "vbs": v.map(point_json), "cvode": c.map(point_json),
                    });
                    if let (Some(v), Some(c)) = (v, c) {
                        e["ratio"] = json!(c.time / v.time);
                        e["vbs"]["floor_s"] = json!(m.parts.vbs_floor(&v.work()));
                        e["cvode"]["floor_s"] = json!(m.parts.cvode_floor(&c.work()));
                    }
                    e
                })
                .collect();
            json!({
                "name": m.case.name,
                "duration_s": m.case.plan.duration,
                "events": m.reference.events.len(),
                "events_located": m.reference.work.events_located,
                "reference_rtol": REFERENCE_RTOL,
                "reference_check": {"rtol": CHECK_RTOL, "vbs_error": m.check[0], "cvode_error": m.check[1]},
                "parts": m.parts.json(),
                "grid": m.vbs.iter().zip(&m.cvode)
                    .map(|(v, c)| json!({"rtol": v.rtol, "vbs": point_json(v), "cvode": point_json(c)}))
                    .collect::<Vec<_>>(),
                "equal_accuracy": equal,
            })
        })
        .collect();
    json!({
        "runs_per_time": n,
        "targets": TARGETS,
        "cvode": "SUNDIALS CVODE 6.4.1 (Debian), BDF, Newton, dense direct solver with the model's Jacobian, root finding, defaults otherwise",
        "runs": runs,
    })
}

fn print_text(all: &[Measured], n: usize, with_grid: bool) {
    let ms = |s: f64| s * 1e3;
    for m in all {
        println!(
            "\n{}: {} s, {} events reported, {} located; reference vbs at rtol {REFERENCE_RTOL:.0e} (at rtol {CHECK_RTOL:.0e} vbs is {:.1e} from it, CVODE {:.1e})",
            m.case.name,
            m.case.plan.duration,
            m.reference.events.len(),
            m.reference.work.events_located,
            m.check[0],
            m.check[1],
        );
        if with_grid {
            println!(
                "  {:>8} | {:>8} {:>8} {:>8} {:>6} | {:>8} {:>8} {:>8} {:>6}",
                "rtol",
                "vbs ms",
                "state",
                "events",
                "steps",
                "CVODE ms",
                "state",
                "events",
                "steps"
            );
            for (v, c) in m.vbs.iter().zip(&m.cvode) {
                println!(
                    "  {:8.1e} | {:8.3} {:8.1e} {:8.1e} {:6} | {:8.3} {:8.1e} {:8.1e} {:6}",
                    v.rtol,
                    ms(v.time),
                    v.state_error,
                    v.event_error,
                    v.work().steps,
                    ms(c.time),
                    c.state_error,
                    c.event_error,
                    c.work().steps,
                );
            }
        }
    }
    for &target in &TARGETS {
        println!(
            "\nequal accuracy {target:.0e} (final state and event times against the reference; each at the loosest rtol of the grid from which on every tighter one is as accurate; median of {n} runs)"
        );
        println!(
            "  {:12} {:6} {:>8} {:>8} {:>8} {:>6} {:>6} {:>6} {:>5} {:>5} {:>6} {:>7} {:>6} {:>7}",
            "run",
            "",
            "rtol",
            "error",
            "ms",
            "steps",
            "failed",
            "rhs",
            "jac",
            "LU",
            "solves",
            "g evals",
            "events",
            "ratio"
        );
        for m in all {
            let (v, c) = chosen(m, target);
            for (label, p) in [("vbs", v), ("CVODE", c)] {
                let name = if label == "vbs" { m.case.name } else { "" };
                let Some(p) = p else {
                    println!("  {name:12} {label:6} not as accurate anywhere on the grid");
                    continue;
                };
                let w = p.work();
                let ratio = match (label, v, c) {
                    ("CVODE", Some(v), Some(c)) => format!("{:6.1}x", c.time / v.time),
                    _ => String::new(),
                };
                println!(
                    "  {name:12} {label:6} {:8.1e} {:8.1e} {:8.3} {:6} {:6} {:6} {:5} {:5} {:6} {:7} {:6} {ratio:>7}",
                    p.rtol,
                    p.error(),
                    ms(p.time),
                    w.steps,
                    w.failed,
                    w.rhs_evaluations,
                    w.jacobians,
                    w.factorizations,
                    w.solves,
                    w.event_evaluations,
                    w.events_located,
                );
            }
        }
    }
    let target = TARGETS[0];
    println!(
        "\nthe floor at equal accuracy {target:.0e}: the counts above times the cost of one call of each part (ns, the least of 5 bursts at each of 16 states along the run, averaged), against the time measured"
    );
    println!(
        "  {:12} {:>5} {:>5} {:>5} | {:>5} {:>5} {:>5} | {:>6} {:>6} | {:6} {:>8} {:>8} {:>9} {:>9}",
        "run",
        "rhs",
        "jac",
        "g",
        "prep",
        "LU",
        "solve",
        "dLU",
        "dsolve",
        "",
        "floor ms",
        "measured",
        "floor/st",
        "meas/st"
    );
    for m in all {
        let p = &m.parts;
        let ns = |s: f64| s * 1e9;
        let (v, c) = chosen(m, target);
        for (k, (label, point)) in [("vbs", v), ("CVODE", c)].into_iter().enumerate() {
            let head = if k == 0 {
                format!(
                    "  {:12} {:5.0} {:5.0} {:5.0} | {:5.0} {:5.0} {:5.0} | {:6.0} {:6.0} |",
                    m.case.name,
                    ns(p.rhs),
                    ns(p.jacobian),
                    ns(p.events),
                    ns(p.prepare),
                    ns(p.lu),
                    ns(p.solve),
                    ns(p.dense_lu),
                    ns(p.dense_solve)
                )
            } else {
                format!("  {:12} {:17} | {:17} | {:13} |", "", "", "", "")
            };
            let Some(point) = point else {
                println!("{head} {label:6} (no tolerance of the grid is as accurate)");
                continue;
            };
            let w = point.work();
            let floor = if k == 0 {
                p.vbs_floor(&w)
            } else {
                p.cvode_floor(&w)
            };
            let steps = w.steps.max(1) as f64;
            println!(
                "{head} {label:6} {:8.3} {:8.3} {:7.2} µs {:6.2} µs ({:.0} % of the time)",
                ms(floor),
                ms(point.time),
                floor / steps * 1e6,
                point.time / steps * 1e6,
                floor / point.time * 100.0
            );
        }
    }
}

fn main() {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("cvode-bench: {e}");
            std::process::exit(2);
        }
    };
    let cases = match &args.run {
        Some(name) => vec![Case::named(name)],
        None => runs::NAMES.iter().map(|n| Case::named(n)).collect(),
    };
    let mut all = Vec::new();
    for case in cases {
        let case = case.expect("the built-in runs load");
        eprintln!("cvode-bench: {} ...", case.name);
        all.push(measure(case, args.n));
    }
    if args.json {
        println!("{}", report_json(&all, args.n));
    } else {
        print_text(&all, args.n, args.grid);
    }
}
