//! A stiff, error-controlled ODE integrator with dense output and state events.
//!
//! The method is Rodas5P (G. Steinebach, "Construction of Rosenbrock–Wanner method Rodas5P
//! and numerical benchmarks within the Julia Differential Equations package", BIT Numerical
//! Mathematics 63:27, 2023): a stiffly accurate, L-stable Rosenbrock–Wanner method of order 5
//! with 8 stages, an embedded order-4 error estimate and a continuous extension of order 4.
//! It is a refinement of Hairer & Wanner's RODAS (*Solving ODEs II*, §VI.4) in the same
//! W-transformed form. Rosenbrock methods need one LU decomposition per step and no Newton
//! iteration, which suits the small dense systems here: the actuator's electrical time constant
//! (L/R = 64 µs) is five orders of magnitude below a fill (seconds). Order 5 rather than
//! RODAS4's 4 halves the steps at the tolerances used here (1e-8), measured on a fill.
//!
//! Everything is fixed-size (`nalgebra` stack vectors and matrices): the integrator is `Copy`,
//! holds no pointers, and can be saved, restored and serialised bit for bit (the FMUs need that
//! for `fmi2GetFMUstate`/`fmi2SerializeFMUstate`).
//!
//! The systems integrated are autonomous between discontinuities: inputs are piecewise constant
//! and the caller stops the integrator exactly at every input change ([`Rodas::step`] never
//! steps past `t_stop`), so no time derivative of the right-hand side is needed.
//!
//! State events: a system exposes `M` event functions `g_k(y)`. Slot `k` fires when `g_k` goes
//! from `≥ 0` at the start of a step to `< 0` at its end; its root is found on the dense output
//! (Illinois method) and the step is redone to end exactly there, so that the state at the event
//! has the accuracy of a step, not of the interpolant.

mod lu;
mod rodas;
mod tableau;

pub use lu::{Lu, Prepared};
pub use rodas::{Dense, Rodas};

use crate::words::{Reader, Words};
use nalgebra::{SMatrix, SVector};

/// A state vector of `N` components.
pub type Vector<const N: usize> = SVector<f64, N>;
/// An `N × N` matrix.
pub type Matrix<const N: usize> = SMatrix<f64, N, N>;

/// The components of a vector, as an array (nalgebra stores a column vector as one).
#[inline(always)]
pub(crate) fn arr<const N: usize>(v: &Vector<N>) -> &[f64; N] {
    &v.data.0[0]
}

/// A system `dy/dt = f(y)` with optional event functions.
pub trait Dynamics<const N: usize, const M: usize> {
    /// The right-hand side: writes `f(y)` into `dy`. Must be pure.
    fn rhs(&self, y: &Vector<N>, dy: &mut Vector<N>);

    /// A characteristic magnitude of each component: the absolute tolerance of component `i`
    /// is `rtol × scales[i]`, and finite-difference perturbations are relative to it.
    fn scales(&self) -> Vector<N>;

    /// The event functions `g_k(y)`; slot `k` fires when `g_k` crosses from `≥ 0` to `< 0`.
    /// Slots that are not armed should write a positive constant.
    fn event_functions(&self, _y: &Vector<N>, g: &mut [f64; M]) {
        g.fill(1.0);
    }

    /// The number of leading components that the right-hand side depends on. The remaining
    /// components are quadratures (integrals that nothing feeds back from): their Jacobian
    /// columns are zero and cost no evaluations.
    fn feedback_states(&self) -> usize {
        N
    }

    /// The order in which the integrator's linear solves eliminate the feedback states (a
    /// permutation of `0..feedback_states()`, then the quadratures in place); `None`: the
    /// states' own order. An order that eliminates weakly coupled states first keeps the
    /// factors sparse ([`Lu`]); it changes the work, not the solution (partial pivoting
    /// still applies).
    fn elimination_order(&self) -> Option<[usize; N]> {
        None
    }

    /// The Jacobian `∂f/∂y` at `y`, where `f0 = f(y)`. Returns the number of right-hand side
    /// evaluations it spent. The default uses forward differences over the feedback states.
    fn jacobian(&self, y: &Vector<N>, f0: &Vector<N>, jac: &mut Matrix<N>) -> u64 {
        finite_difference_jacobian(self, y, f0, jac)
    }
}

/// Forward-difference Jacobian over the feedback states of `sys`.
pub fn finite_difference_jacobian<const N: usize, const M: usize, D: Dynamics<N, M> + ?Sized>(
    sys: &D,
    y: &Vector<N>,
    f0: &Vector<N>,
    jac: &mut Matrix<N>,
) -> u64 {
    let scales = sys.scales();
    let nf = sys.feedback_states().min(N);
    let mut yp = *y;
    let mut fp = Vector::<N>::zeros();
    jac.fill(0.0);
    for j in 0..nf {
        let delta = f64::EPSILON.sqrt() * y[j].abs().max(scales[j]).max(f64::MIN_POSITIVE);
        let saved = yp[j];
        yp[j] = saved + delta;
        let step = yp[j] - saved; // the exactly representable perturbation
        sys.rhs(&yp, &mut fp);
        for i in 0..N {
            jac[(i, j)] = (fp[i] - f0[i]) / step;
        }
        yp[j] = saved;
    }
    nf as u64
}

/// The relative tolerances the integrator accepts.
pub const RTOL_RANGE: std::ops::RangeInclusive<f64> = 1e-14..=1e-2;

/// Integrator options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Relative tolerance; the absolute tolerance of component `i` is `rtol × scales[i]`.
    pub rtol: f64,
    /// Largest step allowed [s].
    pub h_max: f64,
    /// Smallest step before the integrator gives up [s], relative to `max(|t|, 1)`.
    pub h_min_relative: f64,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            rtol: 1e-8,
            h_max: f64::INFINITY,
            h_min_relative: 1e-14,
        }
    }
}

impl Options {
    /// Options with the given relative tolerance.
    pub fn with_rtol(rtol: f64) -> Self {
        Self {
            rtol,
            ..Self::default()
        }
    }
}

/// Work counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps (including steps redone to end at an event).
    pub steps: u64,
    /// Rejected step attempts.
    pub rejected: u64,
    /// Right-hand side evaluations, including those of finite-difference Jacobians.
    pub rhs_evaluations: u64,
    /// Jacobian evaluations.
    pub jacobians: u64,
    /// LU decompositions of the step's matrix `W = I/(γh) − J`: one per attempt (rejected
    /// and redone steps included); each attempt then solves with it 8 times.
    pub factorizations: u64,
    /// Evaluations of the event functions (all slots at once): at both ends of every step,
    /// and in the location of a root and its refining steps.
    pub event_evaluations: u64,
    /// Events located.
    pub events: u64,
}

/// What [`Rodas::step`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepResult {
    /// One step was accepted; the integrator is at `t < t_stop` or exactly at `t_stop`.
    Step,
    /// The step ended at a located event of this slot (earliest if several).
    Event(usize),
    /// The integrator already stood at `t_stop`; nothing was done.
    Reached,
}

/// Why the integrator stopped.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum OdeError {
    /// The step size fell below the minimum: the problem is too stiff, singular or not finite.
    #[error(
        "step size {h:e} s fell below the minimum at t = {t} s (right-hand side singular or not finite?)"
    )]
    StepSizeTooSmall {
        /// Time at which it happened.
        t: f64,
        /// The step size tried.
        h: f64,
    },
    /// The initial state holds a NaN or an infinity.
    #[error("the initial state is not finite at t = {t} s")]
    NotFinite {
        /// Time at which it happened.
        t: f64,
    },
    /// Invalid options.
    #[error("invalid integrator option: rtol = {rtol} (allowed: 1e-14 ≤ rtol ≤ 1e-2)")]
    BadTolerance {
        /// The value given.
        rtol: f64,
    },
}

impl<const N: usize> Words for Vector<N> {
    fn put(&self, out: &mut Vec<f64>) {
        out.extend(self.iter());
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        let mut v = Vector::<N>::zeros();
        for x in v.iter_mut() {
            *x = r.finite()?;
        }
        Some(v)
    }
}

impl Words for Options {
    fn put(&self, out: &mut Vec<f64>) {
        out.extend([self.rtol, self.h_max, self.h_min_relative]);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        let rtol = r.finite().filter(|x| RTOL_RANGE.contains(x))?;
        let h_max = r.raw().filter(|x| *x > 0.0)?;
        let h_min_relative = r.finite().filter(|x| *x > 0.0)?;
        Some(Self {
            rtol,
            h_max,
            h_min_relative,
        })
    }
}

impl Words for Stats {
    fn put(&self, out: &mut Vec<f64>) {
        for n in [
            self.steps,
            self.rejected,
            self.rhs_evaluations,
            self.jacobians,
            self.factorizations,
            self.event_evaluations,
            self.events,
        ] {
            out.push(n as f64);
        }
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        Some(Self {
            steps: r.count()?,
            rejected: r.count()?,
            rhs_evaluations: r.count()?,
            jacobians: r.count()?,
            factorizations: r.count()?,
            event_evaluations: r.count()?,
            events: r.count()?,
        })
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn options_round_trip_as_words_and_bad_tolerances_are_refused() {
        let mut out = Vec::new();
        Options::default().put(&mut out);
        let mut r = Reader::new(&out);
        assert_eq!(Options::take(&mut r), Some(Options::default()));
        assert!(r.done());
        let mut r = Reader::new(&[1e-1, 1.0, 1e-14]);
        assert_eq!(
            Options::take(&mut r),
            None,
            "rtol 0.1 is outside RTOL_RANGE"
        );
    }

    use super::*;
    use approx::assert_relative_eq;

    /// y' = λ y.
    struct Decay(f64);
    impl Dynamics<1, 0> for Decay {
        fn rhs(&self, y: &Vector<1>, dy: &mut Vector<1>) {
            dy[0] = self.0 * y[0];
        }
        fn scales(&self) -> Vector<1> {
            Vector::<1>::new(1.0)
        }
    }

    fn run_to<const N: usize, const M: usize, D: Dynamics<N, M>>(
        sys: &D,
        integ: &mut Rodas<N>,
        t_end: f64,
    ) {
        while let Ok(r) = integ.step(sys, t_end) {
            if r == StepResult::Reached {
                break;
            }
        }
    }

    #[test]
    fn decay_matches_exponential_to_tolerance() {
        for rtol in [1e-6, 1e-8, 1e-10] {
            let sys = Decay(-1.0);
            let mut integ =
                Rodas::new(0.0, Vector::<1>::new(1.0), Options::with_rtol(rtol)).unwrap();
            run_to(&sys, &mut integ, 5.0);
            assert_eq!(integ.t(), 5.0, "must land exactly on t_stop");
            let exact = (-5.0f64).exp();
            let err = (integ.y()[0] - exact).abs();
            // Global error of an error-per-step controller: a small multiple of rtol.
            assert!(err < 50.0 * rtol, "rtol {rtol}: error {err}");
        }
    }

    /// A stiff linear system with known solution:
    /// y1' = −1e5 (y1 − y2), y2' = −y2  ⇒ y2 = e^{−t}, y1 = (1e5/(1e5−1)) e^{−t} + c e^{−1e5 t}.
    struct StiffLinear;
    impl Dynamics<2, 0> for StiffLinear {
        fn rhs(&self, y: &Vector<2>, dy: &mut Vector<2>) {
            dy[0] = -1e5 * (y[0] - y[1]);
            dy[1] = -y[1];
        }
        fn scales(&self) -> Vector<2> {
            Vector::<2>::new(1.0, 1.0)
        }
    }

    #[test]
    fn stiff_linear_system_is_cheap_and_accurate() {
        let sys = StiffLinear;
        let mut integ =
            Rodas::new(0.0, Vector::<2>::new(0.0, 1.0), Options::with_rtol(1e-8)).unwrap();
        run_to(&sys, &mut integ, 10.0);
        let lam = 1e5;
        let exact1 = lam / (lam - 1.0) * (-10.0f64).exp();
        // Both components have scale 1, so the absolute tolerance is 1e-8: the global error is
        // a small multiple of it.
        assert!((integ.y()[1] - (-10.0f64).exp()).abs() < 2e-8 * 50.0);
        assert!((integ.y()[0] - exact1).abs() < 2e-8 * 50.0);
        // An explicit method would need ~1e5·10/2.8 ≈ 3.6e5 steps for stability alone.
        assert!(integ.stats.steps < 400, "steps: {}", integ.stats.steps);
    }

    /// y' = y² from y(0) = 0.5: y = 1/(2 − t). Nonlinear, so a linear problem's
    /// superconvergence (the stability function is more accurate than the method) cannot
    /// hide a wrong coefficient.
    struct Riccati;
    impl Dynamics<1, 0> for Riccati {
        fn rhs(&self, y: &Vector<1>, dy: &mut Vector<1>) {
            dy[0] = y[0] * y[0];
        }
        fn scales(&self) -> Vector<1> {
            Vector::<1>::new(1.0)
        }
    }

    /// Harmonic oscillator y'' = −y.
    struct Oscillator;
    impl Dynamics<2, 0> for Oscillator {
        fn rhs(&self, y: &Vector<2>, dy: &mut Vector<2>) {
            dy[0] = y[1];
            dy[1] = -y[0];
        }
        fn scales(&self) -> Vector<2> {
            Vector::<2>::new(1.0, 1.0)
        }
    }

    /// Order check: with the step size held by h_max, halving it divides the global error by
    /// about 2^5 for an order-5 method.
    #[test]
    fn convergence_order_is_five() {
        let err_at = |h: f64| {
            let opts = Options {
                rtol: 1e-2,
                h_max: h,
                h_min_relative: 1e-14,
            };
            let mut integ = Rodas::new(0.0, Vector::<1>::new(0.5), opts).unwrap();
            integ.h_next = h;
            integ.fresh = false;
            run_to(&Riccati, &mut integ, 1.5);
            (integ.y()[0] - 2.0).abs()
        };
        let e1 = err_at(0.1);
        let e2 = err_at(0.05);
        let order = (e1 / e2).log2();
        assert!(
            (4.6..5.6).contains(&order),
            "observed order {order} (errors {e1:e}, {e2:e})"
        );
    }

    #[test]
    fn dense_output_is_fourth_order_accurate_inside_a_step() {
        // The worst interpolation error inside one step of size h from t = 0.
        let worst_at = |h: f64| {
            let opts = Options {
                rtol: 1e-2,
                h_max: h,
                h_min_relative: 1e-14,
            };
            let mut integ = Rodas::new(0.0, Vector::<2>::new(1.0, 0.0), opts).unwrap();
            integ.h_next = h; // one step of exactly h
            integ.fresh = false;
            let _ = integ.step(&Oscillator, 10.0).unwrap();
            assert_eq!(integ.t(), h);
            let mut worst: f64 = 0.0;
            for i in 1..20 {
                let t = h * i as f64 / 20.0;
                let y = integ.interpolate(t);
                worst = worst
                    .max((y[0] - t.cos()).abs())
                    .max((y[1] + t.sin()).abs());
            }
            worst
        };
        // A continuous extension of order 4 has a local error O(h^5): halving h divides it
        // by about 32.
        let (e1, e2) = (worst_at(0.4), worst_at(0.2));
        let ratio = e1 / e2;
        assert!(
            (20.0..50.0).contains(&ratio),
            "ratio {ratio} ({e1:e}, {e2:e})"
        );
    }

    /// Falling at constant speed: y' = −1 from y = 1; the event y = 0 is at t = 1 exactly.
    struct Fall;
    impl Dynamics<1, 1> for Fall {
        fn rhs(&self, _y: &Vector<1>, dy: &mut Vector<1>) {
            dy[0] = -1.0;
        }
        fn scales(&self) -> Vector<1> {
            Vector::<1>::new(1.0)
        }
        fn event_functions(&self, y: &Vector<1>, g: &mut [f64; 1]) {
            g[0] = y[0];
        }
    }

    #[test]
    fn event_is_located_to_rounding() {
        let mut integ = Rodas::new(0.0, Vector::<1>::new(1.0), Options::default()).unwrap();
        let mut hit = None;
        for _ in 0..1000 {
            match integ.step(&Fall, 10.0).unwrap() {
                StepResult::Event(k) => {
                    hit = Some((k, integ.t()));
                    break;
                }
                StepResult::Reached => break,
                StepResult::Step => {}
            }
        }
        let (k, t) = hit.expect("event must fire");
        assert_eq!(k, 0);
        assert!((t - 1.0).abs() < 1e-12, "event at {t}");
        assert!(integ.y()[0].abs() < 1e-12);
    }

    /// Free fall with a nonlinear event: z'' = −g from z = 1, event z = 0 at t = sqrt(2/g).
    struct Drop;
    impl Dynamics<2, 1> for Drop {
        fn rhs(&self, y: &Vector<2>, dy: &mut Vector<2>) {
            dy[0] = y[1];
            dy[1] = -9.81;
        }
        fn scales(&self) -> Vector<2> {
            Vector::<2>::new(1.0, 1.0)
        }
        fn event_functions(&self, y: &Vector<2>, g: &mut [f64; 1]) {
            g[0] = y[0];
        }
    }

    #[test]
    fn quadratic_event_time_is_exact() {
        let mut integ = Rodas::new(0.0, Vector::<2>::new(1.0, 0.0), Options::default()).unwrap();
        let t_hit = loop {
            if let StepResult::Event(_) = integ.step(&Drop, 10.0).unwrap() {
                break integ.t();
            }
        };
        assert_relative_eq!(t_hit, (2.0f64 / 9.81).sqrt(), max_relative = 1e-12);
        assert_relative_eq!(integ.y()[1], -(2.0f64 * 9.81).sqrt(), max_relative = 1e-10);
    }

    /// Decay y' = −y from 1 with an event where y falls through 1 %: at t = ln 100.
    struct Threshold;
    impl Dynamics<1, 1> for Threshold {
        fn rhs(&self, y: &Vector<1>, dy: &mut Vector<1>) {
            dy[0] = -y[0];
        }
        fn scales(&self) -> Vector<1> {
            Vector::<1>::new(1.0)
        }
        fn event_functions(&self, y: &Vector<1>, g: &mut [f64; 1]) {
            g[0] = (y[0] - 0.01) / 0.01;
        }
    }

    /// With loose tolerances the steps are long and the dense output between them is off by
    /// more than the step's own error (the interpolant's error is not controlled): an event
    /// placed at the interpolant's root lands where the solution itself is elsewhere (here
    /// g = −3.2e-3 at rtol 1e-3 when the step is redone once to the interpolant's root). The
    /// refining steps put the event where the step's end crosses (|g| ≤ 2.3e-9 measured).
    #[test]
    fn an_event_ends_its_step_on_the_root_of_the_solution() {
        for rtol in [1e-3, 1e-4, 1e-6] {
            let mut integ =
                Rodas::new(0.0, Vector::<1>::new(1.0), Options::with_rtol(rtol)).unwrap();
            let t = loop {
                if let StepResult::Event(0) = integ.step(&Threshold, 10.0).unwrap() {
                    break integ.t();
                }
            };
            let mut g = [0.0];
            Threshold.event_functions(integ.y(), &mut g);
            assert!(
                g[0].abs() < 1e-8,
                "rtol {rtol}: g = {:e} at the event",
                g[0]
            );
            // The event's time is as good as the solution: its error over the rate |y'| = 0.01.
            assert!(
                (t - 100f64.ln()).abs() < 50.0 * rtol,
                "rtol {rtol}: event at {t} (exact {})",
                100f64.ln()
            );
        }
    }

    #[test]
    fn integrator_state_round_trips_through_words_bit_for_bit() {
        use crate::words::{Reader, Words};
        let mut integ = Rodas::new(0.0, Vector::<2>::new(1.0, 0.0), Options::default()).unwrap();
        for _ in 0..5 {
            integ.step(&Oscillator, 10.0).unwrap();
        }
        let mut w = Vec::new();
        integ.put(&mut w);
        let mut r = Reader::new(&w);
        let mut back = Rodas::<2>::take(&mut r).unwrap();
        assert!(r.done());
        assert_eq!(back, integ);
        // Continuing gives bit-identical results.
        integ.step(&Oscillator, 10.0).unwrap();
        back.step(&Oscillator, 10.0).unwrap();
        assert_eq!(back.y().as_slice(), integ.y().as_slice());
        // Truncated or corrupted words are refused.
        assert!(Rodas::<2>::take(&mut Reader::new(&w[..w.len() - 1])).is_none());
        let mut bad = w.clone();
        bad[0] = f64::NAN;
        assert!(Rodas::<2>::take(&mut Reader::new(&bad)).is_none());
    }

    #[test]
    fn lu_solves_a_pivoting_system() {
        // Needs a row swap (zero leading pivot).
        let a = Matrix::<3>::new(0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 2.0, 1.0, 3.0);
        let x = Vector::<3>::new(1.0, -2.0, 3.0);
        let lu = Lu::factor(a).unwrap();
        let got = lu.solve(a * x);
        assert_relative_eq!(got, x, epsilon = 1e-14);
        let singular = Matrix::<2>::new(1.0, 2.0, 2.0, 4.0);
        assert!(Lu::factor(singular).is_none());
        // Block form: the last two columns are zero off the diagonal (quadratures).
        let b = Matrix::<4>::new(
            0.0, 3.0, 0.0, 0.0, //
            2.0, 1.0, 0.0, 0.0, //
            5.0, -1.0, 4.0, 0.0, //
            -2.0, 7.0, 0.0, 0.5,
        );
        let x4 = Vector::<4>::new(1.0, 2.0, -3.0, 4.0);
        let got = Lu::factor_block(b, 2).unwrap().solve(b * x4);
        assert_relative_eq!(got, x4, epsilon = 1e-13);
        assert_relative_eq!(Lu::factor(b).unwrap().solve(b * x4), x4, epsilon = 1e-13);
        // Any elimination order of the leading block gives the same solution (pivoting still
        // partial); an order that is not a permutation of the leading block is ignored.
        for order in [[1, 0, 2, 3], [0, 1, 2, 3], [3, 0, 2, 1]] {
            let got = Lu::factor_ordered(b, 2, &order).unwrap().solve(b * x4);
            assert_relative_eq!(got, x4, epsilon = 1e-13);
        }
    }

    /// A sparse 7 × 7 with two trailing quadratures, the pattern of a motor coupled to a body
    /// (and entries of very different sizes, so pivoting swaps rows), solved in every
    /// elimination order of a few: the same solution as the dense natural order, to rounding.
    #[test]
    fn lu_in_an_elimination_order_solves_sparse_systems() {
        let mut a = Matrix::<7>::zeros();
        for (i, j, v) in [
            (0, 0, 2.0),
            (0, 1, 1e-3),
            (1, 1, 3.0),
            (1, 2, 5e3),
            (2, 0, -4.0),
            (2, 2, 1e-2),
            (2, 4, 7.0),
            (3, 3, 1.5),
            (3, 4, -2.0),
            (4, 3, 8e4),
            (4, 4, 1.0),
            (4, 0, 0.5),
            (5, 1, 2.0),
            (5, 5, 4.0),
            (6, 3, -1.0),
            (6, 6, 0.25),
        ] {
            a[(i, j)] = v;
        }
        let x = Vector::<7>::from([1.0, -2.0, 0.5, 3.0, -1.5, 2.5, -0.75]);
        let b = a * x;
        let dense = Lu::factor_block(a, 5).unwrap().solve(b);
        assert_relative_eq!(dense, x, max_relative = 1e-12);
        for order in [
            [3, 4, 0, 1, 2, 5, 6],
            [4, 3, 2, 1, 0, 5, 6],
            [1, 3, 0, 4, 2, 5, 6],
        ] {
            let got = Lu::factor_ordered(a, 5, &order).unwrap().solve(b);
            assert_relative_eq!(got, x, max_relative = 1e-12);
        }
        // Not finite: refused, as a singular matrix is.
        let mut bad = a;
        bad[(3, 0)] = f64::INFINITY;
        assert!(Lu::factor_block(bad, 5).is_none());
    }

    /// Random sparse `N × N` matrices with `N − nf` trailing quadratures (entries spread over
    /// four decades, so that pivoting picks off-diagonal rows, zero diagonals among them), each
    /// in a random elimination order of its leading block: the same solution as nalgebra's
    /// dense LU with partial pivoting, to rounding; and the decomposition refactored in place
    /// at several shifts (as the integrator does) solves `shift · I − J` as a fresh one does.
    /// Returns how many of `trials` were compared (the singular and the ill-conditioned are
    /// skipped).
    fn compare_with_dense_lu<const N: usize>(nf: usize, trials: usize, mut seed: u64) -> usize {
        let mut next = move || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut solved = 0;
        let mut buffer = Lu::<N>::empty();
        for _ in 0..trials {
            let mut a = Matrix::<N>::zeros();
            for j in 0..N {
                for i in 0..N {
                    let structural = if j < nf { next() < 0.45 } else { i == j };
                    if structural || (i == j && next() < 0.8) {
                        let v = (next() - 0.5) * 10f64.powf(4.0 * next() - 2.0);
                        a[(i, j)] = v;
                    }
                }
            }
            let mut order = [0; N];
            for (i, o) in order.iter_mut().enumerate() {
                *o = i;
            }
            for k in (1..nf).rev() {
                order.swap(k, (next() * (k + 1) as f64) as usize % (k + 1));
            }
            let x = Vector::<N>::from_fn(|i, _| (i as f64 - 3.5) * 0.7 + next());
            let b = a * x;
            // nalgebra's LU on the dynamic copy (its fixed-size `lu()` is not generic in N).
            let dense = |m: &Matrix<N>| -> (Option<Vector<N>>, f64) {
                let d = nalgebra::DMatrix::from_column_slice(N, N, m.as_slice());
                let rhs = nalgebra::DVector::from_column_slice(b.as_slice());
                let x = d
                    .clone()
                    .lu()
                    .solve(&rhs)
                    .map(|x| Vector::<N>::from_column_slice(x.as_slice()));
                let cond = d.norm() * d.try_inverse().map_or(f64::INFINITY, |i| i.norm());
                (x, cond)
            };
            let (Some(want), cond) = dense(&a) else {
                // Singular: an exactly singular matrix may leave a pivot of rounding size in
                // one elimination order and an exact zero in another, so either answer is
                // right; only regular ones are compared.
                continue;
            };
            if cond > 1e8 {
                continue; // too ill-conditioned for a comparison to rounding
            }
            let got = Lu::factor_ordered(a, nf, &order)
                .expect("a regular matrix factors")
                .solve(b);
            assert_relative_eq!(got, want, epsilon = 1e-9, max_relative = 1e-7);
            let jac = Prepared::new(&a, nf, Some(order));
            for shift in [0.0, 1.0, 1e3] {
                let w = Matrix::<N>::identity() * shift - a;
                let fresh = Lu::factor_shifted(&jac, shift, nf).map(|lu| lu.solve(b));
                let again = buffer
                    .refactor_shifted(&jac, shift, nf)
                    .then(|| buffer.solve(b));
                assert_eq!(
                    fresh, again,
                    "refactoring in place is a fresh factorization"
                );
                let (want, cond) = dense(&w);
                if let (Some(got), Some(want), true) = (fresh, want, cond < 1e8) {
                    assert_relative_eq!(got, want, epsilon = 1e-9, max_relative = 1e-7);
                }
            }
            solved += 1;
        }
        solved
    }

    /// The sparse path (a leading block of 6 in a 9 × 9).
    #[test]
    fn sparse_lu_agrees_with_a_dense_lu_on_random_systems() {
        let solved = compare_with_dense_lu::<9>(6, 400, 0x9e37_79b9_7f4a_7c15);
        assert!(solved > 200, "only {solved} of 400 random systems compared");
    }

    /// The path of small leading blocks (1 to 4 states, solved in registers after relabelling
    /// the factors; the actuator's 3), alone and with trailing quadratures.
    #[test]
    fn small_blocks_solve_as_a_dense_lu_does() {
        for nf in 1..=4 {
            let alone = match nf {
                1 => compare_with_dense_lu::<1>(1, 100, 7),
                2 => compare_with_dense_lu::<2>(2, 200, 7),
                3 => compare_with_dense_lu::<3>(3, 200, 7),
                _ => compare_with_dense_lu::<4>(4, 200, 7),
            };
            let with_quadratures = compare_with_dense_lu::<8>(nf, 200, 11 + nf as u64);
            assert!(
                alone > 50 && with_quadratures > 100,
                "leading block {nf}: only {alone} and {with_quadratures} systems compared"
            );
        }
    }

    #[test]
    fn bad_options_and_states_are_refused() {
        assert!(matches!(
            Rodas::new(0.0, Vector::<1>::new(1.0), Options::with_rtol(0.0)),
            Err(OdeError::BadTolerance { .. })
        ));
        assert!(matches!(
            Rodas::new(0.0, Vector::<1>::new(f64::NAN), Options::default()),
            Err(OdeError::NotFinite { .. })
        ));
    }

    /// A right-hand side that blows up past y = 2 (like Pg → ∞ as Vw → Vt): steps that try
    /// to cross are rejected and the integrator approaches the asymptote.
    struct Blowup;
    impl Dynamics<1, 0> for Blowup {
        fn rhs(&self, y: &Vector<1>, dy: &mut Vector<1>) {
            dy[0] = if y[0] < 2.0 {
                (2.0 - y[0]).sqrt()
            } else {
                f64::NAN
            };
        }
        fn scales(&self) -> Vector<1> {
            Vector::<1>::new(1.0)
        }
    }

    #[test]
    fn non_finite_stages_are_rejected_not_propagated() {
        let mut integ = Rodas::new(0.0, Vector::<1>::new(0.0), Options::default()).unwrap();
        // The exact solution reaches y = 2 at t = 2·sqrt(2) and stays.
        let mut outcome = Ok(StepResult::Step);
        for _ in 0..100_000 {
            outcome = integ.step(&Blowup, 2.0);
            if !matches!(outcome, Ok(StepResult::Step)) {
                break;
            }
        }
        assert!(integ.y()[0].is_finite());
        assert!(integ.y()[0] <= 2.0 + 1e-9);
        // Either it reached t = 2 (before the asymptote) or stopped with a clear error.
        match outcome {
            Ok(_) | Err(OdeError::StepSizeTooSmall { .. }) => {}
            Err(e) => panic!("unexpected {e}"),
        }
    }
}
