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

use crate::words::{Reader, Words};
use nalgebra::{SMatrix, SVector};

/// A state vector of `N` components.
pub type Vector<const N: usize> = SVector<f64, N>;
/// An `N × N` matrix.
pub type Matrix<const N: usize> = SMatrix<f64, N, N>;

// Rodas5P coefficients (Steinebach 2023, Table 1 and the published tableau), W-transformed:
// (I/(γh) − J) k_i = f(Y_i) + Σ_j C_ij k_j / h, with Y_i = y + Σ_j A_ij k_j for i ≤ 6,
// Y_7 = Y_6 + k_6, Y_8 = Y_7 + k_7, y_new = Y_8 + k_8; the error estimate is k_8.
const GAMMA: f64 = 0.211_937_563_194_290_14;
const A21: f64 = 3.0;
const A31: f64 = 2.849_394_379_747_939;
const A32: f64 = 0.458_422_422_044_639_23;
const A41: f64 = -6.954_028_509_809_101;
const A42: f64 = 2.489_845_061_869_568;
const A43: f64 = -10.358_996_098_473_584;
const A51: f64 = 2.802_998_627_562_896_4;
const A52: f64 = 0.507_246_473_622_820_6;
const A53: f64 = -0.398_831_254_177_052_4;
const A54: f64 = -0.047_211_872_304_046_41;
const A61: f64 = -7.502_846_399_306_121;
const A62: f64 = 2.561_846_144_803_919;
const A63: f64 = -11.627_539_656_261_098;
const A64: f64 = -0.182_687_676_599_422_56;
const A65: f64 = 0.030_198_172_008_377_946;
const C21: f64 = -14.155_112_264_123_755;
const C31: f64 = -17.972_960_358_859_52;
const C32: f64 = -2.859_693_295_451_294;
const C41: f64 = 147.121_502_757_117_16;
const C42: f64 = -1.412_214_027_182_13;
const C43: f64 = 71.689_402_513_023_58;
const C51: f64 = 165.435_170_248_716_76;
const C52: f64 = -0.459_282_345_649_112_6;
const C53: f64 = 42.909_383_369_586_03;
const C54: f64 = -5.961_986_721_573_306;
const C61: f64 = 24.854_864_614_690_072;
const C62: f64 = -3.000_922_700_283_218_6;
const C63: f64 = 47.493_111_002_076_8;
const C64: f64 = 5.581_419_782_155_812_5;
const C65: f64 = -0.661_069_182_524_947_1;
const C71: f64 = 30.912_732_140_285_99;
const C72: f64 = -3.120_824_334_993_797_4;
const C73: f64 = 77.799_546_460_708_92;
const C74: f64 = 34.286_460_282_947_83;
const C75: f64 = -19.097_331_116_725_623;
const C76: f64 = -28.087_943_162_872_662;
const C81: f64 = 37.802_771_233_905_63;
const C82: f64 = -3.257_196_902_907_227_6;
const C83: f64 = 112.269_188_494_963_27;
const C84: f64 = 66.934_723_124_404_7;
const C85: f64 = -40.066_189_370_910_02;
const C86: f64 = -54.667_802_628_779_68;
const C87: f64 = -9.488_616_523_096_27;
// Dense output (order 4): y(s) = (1−s) y0 + s (y1 + (1−s)(H2·k + s (H3·k + s H4·k))).
const H2: [f64; 8] = [
    25.948_786_856_663_858,
    -2.557_972_484_584_623_5,
    10.433_815_404_888_879,
    -2.367_925_102_268_520_4,
    0.524_948_541_321_073,
    1.124_108_831_045_040_4,
    0.427_287_619_443_187_4,
    -0.172_022_210_701_554_93,
];
const H3: [f64; 8] = [
    -9.915_688_506_951_71,
    -0.968_994_459_411_515_4,
    3.043_803_724_297_845_3,
    -24.495_224_566_215_796,
    20.176_138_334_709_044,
    15.980_663_614_246_51,
    -6.789_040_303_419_874,
    -6.710_236_069_923_372,
];
const H4: [f64; 8] = [
    11.419_903_575_922_262,
    2.887_964_514_613_699_4,
    72.921_379_959_960_29,
    80.125_118_346_226_43,
    -52.072_871_366_152_654,
    -59.789_936_252_667_29,
    -0.155_826_842_827_519_13,
    4.883_087_185_713_722,
];
/// Order of the embedded error estimate plus one (the exponent of the controller).
const ERROR_ORDER: f64 = 5.0;

/// Redone steps that refine an event's time beyond the interpolant's root
/// ([`Rodas::step`]'s event location).
const EVENT_REFINEMENTS: usize = 3;

// Step size controller (Hairer & Wanner's choices for RODAS, with Gustafsson's predictor).
const SAFETY: f64 = 0.9;
const MAX_GROWTH: f64 = 6.0;
const MAX_SHRINK: f64 = 0.2;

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

/// A matrix with its rows and columns in an elimination order ([`Dynamics::elimination_order`]),
/// by columns: the Jacobian of a step, permuted once and factored at every step size tried.
#[derive(Clone, Copy, Debug)]
pub struct Permuted<const N: usize> {
    /// `cols[j][i]` = entry `(order[i], order[j])` of the matrix.
    cols: [[f64; N]; N],
    /// The order: a permutation of `0..nf`, then the identity.
    order: [usize; N],
}

impl<const N: usize> Permuted<N> {
    /// `a` in the order `order` (the identity where it is `None` or not a permutation of
    /// `0..nf` followed by `nf..N`).
    pub fn new(a: &Matrix<N>, nf: usize, order: Option<[usize; N]>) -> Self {
        let nf = nf.min(N);
        let mut ord = [0usize; N];
        for (i, o) in ord.iter_mut().enumerate() {
            *o = i;
        }
        let a = &a.data.0;
        let Some(order) = order else {
            return Self {
                cols: *a,
                order: ord,
            };
        };
        let mut seen = [false; N];
        let valid = order.iter().enumerate().all(|(i, &o)| {
            let ok = o < N && !seen[o] && (i < nf) == (o < nf);
            if o < N {
                seen[o] = true;
            }
            ok
        });
        if !valid {
            return Self {
                cols: *a,
                order: ord,
            };
        }
        let mut cols = [[0.0; N]; N];
        for (col, &oj) in cols.iter_mut().zip(&order) {
            for (v, &oi) in col.iter_mut().zip(&order) {
                *v = a[oj][oi];
            }
        }
        Self { cols, order }
    }
}

/// An LU decomposition with partial pivoting of a small matrix (Doolittle, right-looking, in
/// place), that uses the matrix's zeros. With `nf` feedback components the matrix
/// `W = I/(γh) − J` has zero entries in its trailing columns off the diagonal (quadratures), so
/// only the leading `nf × nf` block is factored and the trailing rows are solved by
/// substitution. The leading block is factored in an elimination order the system chooses
/// ([`Dynamics::elimination_order`]: a symmetric permutation, pivoting still partial on top of
/// it); where the order keeps the factors sparse (the vehicle's fast actuator states first:
/// each couples to the body through a few entries only), elimination steps skip the zero
/// multipliers and zero pivot-row entries, and the substitutions run over each column's
/// nonzero entries alone. Skipping zeros is exact: the same products are formed, only those
/// that would subtract zero are not. Hand-written because nalgebra's generic `lu()` on
/// `Const<N>` needs type-level bounds that would leak into every signature here, and it uses
/// none of that structure.
#[derive(Clone, Copy, Debug)]
pub struct Lu<const N: usize> {
    /// `cols[j][i]` = entry (i, j) of the factors of the permuted matrix: L below the diagonal
    /// (unit diagonal implied), U on and above it with the diagonal holding reciprocals of the
    /// pivots; trailing rows hold the matrix's own entries (and the reciprocal of their
    /// diagonal).
    cols: [[f64; N]; N],
    /// Row `i` of the factored matrix is component `source[i]` of the right-hand side.
    source: [usize; N],
    /// Row and column `i` of the factored matrix is component `order[i]` of the solution.
    order: [usize; N],
    /// Per column `j`: the rows below the diagonal where L is nonzero.
    lower: [[u8; N]; N],
    lower_len: [u8; N],
    /// Per column `j`: the rows above the diagonal where U is nonzero, then the trailing rows
    /// whose entry in column `j` is nonzero.
    upper: [[u8; N]; N],
    upper_len: [u8; N],
    nf: usize,
}

impl<const N: usize> Lu<N> {
    /// Factor `a`; `None` if it is singular (a zero or non-finite pivot) or not finite.
    pub fn factor(a: Matrix<N>) -> Option<Self> {
        Self::factor_block(a, N)
    }

    /// Factor `a` whose columns `nf..N` are zero off the diagonal.
    pub fn factor_block(a: Matrix<N>, nf: usize) -> Option<Self> {
        let mut order = [0usize; N];
        for (i, o) in order.iter_mut().enumerate() {
            *o = i;
        }
        Self::factor_ordered(a, nf, &order)
    }

    /// Factor `a` whose columns `nf..N` are zero off the diagonal, eliminating the leading
    /// components in the order `order` (a permutation of `0..nf` in its first `nf` entries and
    /// the identity after; anything else is taken as the identity).
    pub fn factor_ordered(a: Matrix<N>, nf: usize, order: &[usize; N]) -> Option<Self> {
        let p = Permuted::new(&a, nf, Some(*order));
        Self::factor_cols(p.cols, nf, p.order)
    }

    /// Factor `shift · I − J` (the integrator's `W`, with `shift = 1/(γh)`) for `J` permuted
    /// once per step ([`Permuted`]), its columns `nf..N` zero off the diagonal.
    #[inline]
    pub fn factor_shifted(jac: &Permuted<N>, shift: f64, nf: usize) -> Option<Self> {
        let mut cols = jac.cols;
        for (j, col) in cols.iter_mut().enumerate() {
            for v in col.iter_mut() {
                *v = -*v;
            }
            col[j] += shift;
        }
        Self::factor_cols(cols, nf, jac.order)
    }

    /// Factor the matrix whose columns are `cols`, rows and columns in the order `ord`.
    #[inline]
    fn factor_cols(mut cols: [[f64; N]; N], nf: usize, ord: [usize; N]) -> Option<Self> {
        const { assert!(N <= 256, "row indices are stored as u8") };
        let nf = nf.min(N);
        if !cols.iter().flatten().all(|v| v.is_finite()) {
            return None;
        }
        let mut perm = [0usize; N];
        for (i, p) in perm.iter_mut().enumerate() {
            *p = i;
        }
        let mut rows = [0usize; N];
        let mut mult = [0.0; N];
        for k in 0..nf {
            let mut p = k;
            let mut max = cols[k][k].abs();
            for (i, v) in cols[k].iter().enumerate().take(nf).skip(k + 1) {
                if v.abs() > max {
                    max = v.abs();
                    p = i;
                }
            }
            if max == 0.0 || !max.is_finite() {
                return None;
            }
            if p != k {
                for col in cols.iter_mut() {
                    col.swap(p, k);
                }
                perm.swap(p, k);
            }
            let inv_pivot = 1.0 / cols[k][k];
            cols[k][k] = inv_pivot;
            let mut nr = 0;
            for (i, c) in cols[k].iter_mut().enumerate().take(nf).skip(k + 1) {
                let v = *c;
                if v != 0.0 {
                    let m = v * inv_pivot;
                    *c = m;
                    rows[nr] = i;
                    mult[nr] = m;
                    nr += 1;
                }
            }
            if nr == 0 {
                continue;
            }
            for col in cols[k + 1..nf].iter_mut() {
                let u = col[k];
                if u != 0.0 {
                    for (&i, m) in rows[..nr].iter().zip(&mult[..nr]) {
                        col[i] -= m * u;
                    }
                }
            }
        }
        for (i, col) in cols.iter_mut().enumerate().skip(nf) {
            let d = col[i];
            if d == 0.0 || !d.is_finite() {
                return None;
            }
            col[i] = 1.0 / d;
        }
        let mut lower = [[0u8; N]; N];
        let mut lower_len = [0u8; N];
        let mut upper = [[0u8; N]; N];
        let mut upper_len = [0u8; N];
        for j in 0..nf {
            let col = &cols[j];
            let mut n = 0;
            for (i, v) in col.iter().enumerate().take(nf).skip(j + 1) {
                if *v != 0.0 {
                    lower[j][n] = i as u8;
                    n += 1;
                }
            }
            lower_len[j] = n as u8;
            let mut n = 0;
            for (i, v) in col.iter().enumerate() {
                if (i < j || i >= nf) && *v != 0.0 {
                    upper[j][n] = i as u8;
                    n += 1;
                }
            }
            upper_len[j] = n as u8;
        }
        let mut source = [0usize; N];
        for (i, s) in source.iter_mut().enumerate() {
            *s = ord[perm[i]];
        }
        Some(Self {
            cols,
            source,
            order: ord,
            lower,
            lower_len,
            upper,
            upper_len,
            nf,
        })
    }

    /// Solve `A x = b`.
    #[inline]
    pub fn solve(&self, b: Vector<N>) -> Vector<N> {
        let nf = self.nf;
        let b = arr(&b);
        let mut z = [0.0; N];
        for (zi, &s) in z.iter_mut().zip(&self.source) {
            *zi = b[s];
        }
        for j in 0..nf {
            let zj = z[j];
            let col = &self.cols[j];
            for &i in &self.lower[j][..self.lower_len[j] as usize] {
                z[i as usize] -= col[i as usize] * zj;
            }
        }
        for j in (0..nf).rev() {
            let col = &self.cols[j];
            let zj = z[j] * col[j];
            z[j] = zj;
            for &i in &self.upper[j][..self.upper_len[j] as usize] {
                z[i as usize] -= col[i as usize] * zj;
            }
        }
        for (i, zi) in z.iter_mut().enumerate().skip(nf) {
            *zi *= self.cols[i][i];
        }
        let mut x = [0.0; N];
        for (zi, &o) in z.iter().zip(&self.order) {
            x[o] = *zi;
        }
        Vector::<N>::from(x)
    }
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
            events: r.count()?,
        })
    }
}

/// The Rodas5P integrator and its state: the solution point, the dense output of the last step,
/// the step-size controller and the work counters. `Copy`, pointer-free.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rodas<const N: usize> {
    t: f64,
    y: Vector<N>,
    /// Step size to try next; 0 means "estimate one".
    h_next: f64,
    t_prev: f64,
    y_prev: Vector<N>,
    cont: [Vector<N>; 3],
    err_old: f64,
    h_old: f64,
    fresh: bool,
    last_rejected: bool,
    opts: Options,
    /// Work counters since construction.
    pub stats: Stats,
}

impl<const N: usize> Words for Rodas<N> {
    fn put(&self, out: &mut Vec<f64>) {
        out.extend([self.t, self.h_next, self.t_prev, self.err_old, self.h_old]);
        self.y.put(out);
        self.y_prev.put(out);
        for c in &self.cont {
            c.put(out);
        }
        self.fresh.put(out);
        self.last_rejected.put(out);
        self.opts.put(out);
        self.stats.put(out);
    }

    fn take(r: &mut Reader<'_>) -> Option<Self> {
        let t = r.finite()?;
        let h_next = r.finite().filter(|h| *h >= 0.0)?;
        let t_prev = r.finite().filter(|tp| *tp <= t)?;
        let err_old = r.finite().filter(|e| *e > 0.0)?;
        let h_old = r.finite().filter(|h| *h >= 0.0)?;
        let y = Vector::<N>::take(r)?;
        let y_prev = Vector::<N>::take(r)?;
        let cont = [
            Vector::<N>::take(r)?,
            Vector::<N>::take(r)?,
            Vector::<N>::take(r)?,
        ];
        Some(Self {
            t,
            y,
            h_next,
            t_prev,
            y_prev,
            cont,
            err_old,
            h_old,
            fresh: r.bool()?,
            last_rejected: r.bool()?,
            opts: Options::take(r)?,
            stats: Stats::take(r)?,
        })
    }
}

/// The stages of one attempted step.
struct Attempt<const N: usize> {
    y_new: Vector<N>,
    err: f64,
    k: [[f64; N]; 8],
}

/// The components of a vector, as an array (nalgebra stores a column vector as one).
#[inline(always)]
fn arr<const N: usize>(v: &Vector<N>) -> &[f64; N] {
    &v.data.0[0]
}

/// `base + k_1 a_1 + k_2 a_2 + …`, summed left to right in each component (the loop over
/// the components innermost, where it vectorises).
#[inline(always)]
fn stage_state<const N: usize, const S: usize>(
    base: &[f64; N],
    k: &[[f64; N]; 8],
    a: [f64; S],
) -> Vector<N> {
    let mut out = *base;
    for (kj, aj) in k.iter().zip(&a) {
        for (o, kv) in out.iter_mut().zip(kj) {
            *o += kv * aj;
        }
    }
    Vector::<N>::from(out)
}

/// `f + (k_1 c_1 + k_2 c_2 + …) / h`, the sum left to right in each component.
#[inline(always)]
fn stage_load<const N: usize, const S: usize>(
    f: &Vector<N>,
    k: &[[f64; N]; 8],
    c: [f64; S],
    hi: f64,
) -> Vector<N> {
    let mut sum = [0.0; N];
    for (o, kv) in sum.iter_mut().zip(&k[0]) {
        *o = kv * c[0];
    }
    for (kj, cj) in k.iter().zip(&c).skip(1) {
        for (o, kv) in sum.iter_mut().zip(kj) {
            *o += kv * cj;
        }
    }
    let f = arr(f);
    for (o, fi) in sum.iter_mut().zip(f) {
        *o = fi + *o * hi;
    }
    Vector::<N>::from(sum)
}

impl<const N: usize> Rodas<N> {
    /// An integrator standing at `(t0, y0)`.
    pub fn new(t0: f64, y0: Vector<N>, opts: Options) -> Result<Self, OdeError> {
        if !RTOL_RANGE.contains(&opts.rtol) {
            return Err(OdeError::BadTolerance { rtol: opts.rtol });
        }
        if !y0.iter().all(|v| v.is_finite()) || !t0.is_finite() {
            return Err(OdeError::NotFinite { t: t0 });
        }
        Ok(Self {
            t: t0,
            y: y0,
            h_next: 0.0,
            t_prev: t0,
            y_prev: y0,
            cont: [Vector::zeros(); 3],
            err_old: 1.0,
            h_old: 0.0,
            fresh: true,
            last_rejected: false,
            opts,
            stats: Stats::default(),
        })
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current state.
    pub fn y(&self) -> &Vector<N> {
        &self.y
    }

    /// Start of the last step (the dense output is valid on `[t_prev, t]`).
    pub fn t_prev(&self) -> f64 {
        self.t_prev
    }

    /// The options in use.
    pub fn options(&self) -> &Options {
        &self.opts
    }

    /// Restart at the current time with a (possibly modified) state, after a discontinuity:
    /// an event's state change, a mode switch or an input change. Keeps the step-size proposal
    /// (bounded afresh on the next step) and the counters, forgets the dense output.
    pub fn restart(&mut self, y: Vector<N>) {
        self.y = y;
        self.t_prev = self.t;
        self.y_prev = y;
        self.cont = [Vector::zeros(); 3];
        self.fresh = true;
        self.last_rejected = false;
        self.err_old = 1.0;
    }

    /// Go back to time `t` (inside the last step) with state `y` and restart there: for a
    /// caller that integrated past a point where an input then changed.
    pub fn rewind(&mut self, t: f64, y: Vector<N>) {
        self.t = t;
        self.restart(y);
    }

    /// The dense output at `t` in `[t_prev, t]` (clamped to it).
    pub fn interpolate(&self, t: f64) -> Vector<N> {
        let h = self.t - self.t_prev;
        if h <= 0.0 {
            return self.y;
        }
        let s = ((t - self.t_prev) / h).clamp(0.0, 1.0);
        self.interpolate_s(s)
    }

    fn interpolate_s(&self, s: f64) -> Vector<N> {
        let s1 = 1.0 - s;
        let [c2, c3, c4] = &self.cont;
        self.y_prev * s1 + (self.y + (c2 + (c3 + c4 * s) * s) * s1) * s
    }

    fn error_norm(&self, scales: &Vector<N>, y0: &[f64; N], y1: &[f64; N], e: &[f64; N]) -> f64 {
        let rtol = self.opts.rtol;
        let scales = arr(scales);
        let mut sum = 0.0;
        for i in 0..N {
            let sk = rtol * scales[i] + rtol * y0[i].abs().max(y1[i].abs());
            let r = e[i] / sk;
            sum += r * r;
        }
        (sum / N as f64).sqrt()
    }

    /// Hairer & Wanner's starting step estimate, bounded by `h_max`.
    fn initial_step<D: Dynamics<N, M>, const M: usize>(&mut self, sys: &D, f0: &Vector<N>) -> f64 {
        let scales = sys.scales();
        let rtol = self.opts.rtol;
        let norm = |v: &Vector<N>, y: &Vector<N>| -> f64 {
            let mut s = 0.0;
            for i in 0..N {
                let sk = rtol * scales[i] + rtol * y[i].abs();
                s += (v[i] / sk).powi(2);
            }
            (s / N as f64).sqrt()
        };
        let d0 = norm(&self.y, &self.y);
        let d1 = norm(f0, &self.y);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let y1 = self.y + f0 * h0;
        let mut f1 = Vector::zeros();
        sys.rhs(&y1, &mut f1);
        self.stats.rhs_evaluations += 1;
        let d2 = norm(&(f1 - f0), &self.y) / h0;
        let dm = d1.max(d2);
        let h1 = if dm <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / dm).powf(1.0 / (ERROR_ORDER + 1.0))
        };
        let h = (100.0 * h0).min(h1).min(self.opts.h_max);
        if h.is_finite() && h > 0.0 { h } else { 1e-6 }
    }

    /// One Rodas5P step of size `h` from `(t, y)` with Jacobian `jac` and `f0 = f(y)`.
    /// Returns `None` when the matrix is singular or a stage is not finite.
    fn attempt<D: Dynamics<N, M>, const M: usize>(
        &mut self,
        sys: &D,
        h: f64,
        f0: &Vector<N>,
        jac: &Permuted<N>,
        scales: &Vector<N>,
    ) -> Option<Attempt<N>> {
        let fac = 1.0 / (GAMMA * h);
        let lu = Lu::factor_shifted(jac, fac, sys.feedback_states())?;
        let y = *arr(&self.y);
        let mut f = Vector::<N>::zeros();
        let mut k = [[0.0; N]; 8];
        let hi = 1.0 / h;
        // Each stage: k_i = W⁻¹ (f(Y_i) + Σ_j C_ij k_j / h), Y_i = y + Σ_j A_ij k_j.
        k[0] = lu.solve(*f0).data.0[0];
        sys.rhs(&stage_state(&y, &k, [A21]), &mut f);
        let f_k1 = arr(&f);
        let mut b = [0.0; N];
        for i in 0..N {
            b[i] = f_k1[i] + k[0][i] * (C21 * hi);
        }
        k[1] = lu.solve(Vector::<N>::from(b)).data.0[0];
        sys.rhs(&stage_state(&y, &k, [A31, A32]), &mut f);
        k[2] = lu.solve(stage_load(&f, &k, [C31, C32], hi)).data.0[0];
        sys.rhs(&stage_state(&y, &k, [A41, A42, A43]), &mut f);
        k[3] = lu.solve(stage_load(&f, &k, [C41, C42, C43], hi)).data.0[0];
        sys.rhs(&stage_state(&y, &k, [A51, A52, A53, A54]), &mut f);
        k[4] = lu
            .solve(stage_load(&f, &k, [C51, C52, C53, C54], hi))
            .data
            .0[0];
        let y6 = stage_state(&y, &k, [A61, A62, A63, A64, A65]);
        sys.rhs(&y6, &mut f);
        k[5] = lu
            .solve(stage_load(&f, &k, [C61, C62, C63, C64, C65], hi))
            .data
            .0[0];
        let mut y7 = *arr(&y6);
        for (v, kv) in y7.iter_mut().zip(&k[5]) {
            *v += kv;
        }
        sys.rhs(&Vector::<N>::from(y7), &mut f);
        k[6] = lu
            .solve(stage_load(&f, &k, [C71, C72, C73, C74, C75, C76], hi))
            .data
            .0[0];
        let mut y8 = y7;
        for (v, kv) in y8.iter_mut().zip(&k[6]) {
            *v += kv;
        }
        sys.rhs(&Vector::<N>::from(y8), &mut f);
        k[7] = lu
            .solve(stage_load(&f, &k, [C81, C82, C83, C84, C85, C86, C87], hi))
            .data
            .0[0];
        self.stats.rhs_evaluations += 7;
        let mut y_new = y8;
        for (v, kv) in y_new.iter_mut().zip(&k[7]) {
            *v += kv;
        }
        if !y_new.iter().all(|x| x.is_finite()) {
            return None;
        }
        let err = self.error_norm(scales, &y, &y_new, &k[7]);
        if !err.is_finite() {
            return None;
        }
        Some(Attempt {
            y_new: Vector::<N>::from(y_new),
            err,
            k,
        })
    }
    fn accept(&mut self, h: f64, a: &Attempt<N>) {
        self.t_prev = self.t;
        self.y_prev = self.y;
        for (c, coef) in self.cont.iter_mut().zip([&H2, &H3, &H4]) {
            let mut out = [0.0; N];
            for (kj, w) in a.k.iter().zip(coef) {
                for (o, kv) in out.iter_mut().zip(kj) {
                    *o += kv * w;
                }
            }
            *c = Vector::<N>::from(out);
        }
        self.y = a.y_new;
        self.t += h;
        self.stats.steps += 1;
    }

    /// Take one accepted step towards `t_stop`, never past it. If an event slot of `sys` fires
    /// inside the step, the step ends exactly at the earliest root and `Event(slot)` is
    /// returned; the caller handles it (mode switch, state change) and calls [`Rodas::restart`].
    pub fn step<D: Dynamics<N, M>, const M: usize>(
        &mut self,
        sys: &D,
        t_stop: f64,
    ) -> Result<StepResult, OdeError> {
        let remaining = t_stop - self.t;
        if remaining <= 0.0 {
            return Ok(StepResult::Reached);
        }
        let scales = sys.scales();
        let mut f0 = Vector::<N>::zeros();
        sys.rhs(&self.y, &mut f0);
        self.stats.rhs_evaluations += 1;
        if !f0.iter().all(|v| v.is_finite()) {
            return Err(OdeError::NotFinite { t: self.t });
        }
        let mut jac = Matrix::<N>::zeros();
        self.stats.rhs_evaluations += sys.jacobian(&self.y, &f0, &mut jac);
        self.stats.jacobians += 1;
        let jac = Permuted::new(&jac, sys.feedback_states(), sys.elimination_order());

        let mut g_start = [0.0; M];
        sys.event_functions(&self.y, &mut g_start);

        if self.fresh || self.h_next <= 0.0 {
            let h0 = self.initial_step(sys, &f0);
            self.h_next = if self.h_next > 0.0 {
                self.h_next.min(h0)
            } else {
                h0
            };
        }
        let h_min = self.opts.h_min_relative * self.t.abs().max(1.0);
        let mut h_proposal = self.h_next.min(self.opts.h_max);
        loop {
            // Land exactly on t_stop when it is within reach (or nearly so).
            let truncated = h_proposal * 1.0001 >= remaining;
            let h = if truncated { remaining } else { h_proposal };
            if h < h_min && !truncated {
                return Err(OdeError::StepSizeTooSmall { t: self.t, h });
            }
            match self.attempt(sys, h, &f0, &jac, &scales) {
                Some(a) if a.err <= 1.0 => {
                    // Controller: next step proposal.
                    let err = a.err.max(1e-10);
                    let mut fac = (err.powf(1.0 / ERROR_ORDER) / SAFETY)
                        .clamp(1.0 / MAX_GROWTH, 1.0 / MAX_SHRINK);
                    if !self.fresh && self.h_old > 0.0 {
                        let pred = (self.h_old / h)
                            * (err * err / self.err_old).powf(1.0 / ERROR_ORDER)
                            / SAFETY;
                        fac = fac.max(pred.clamp(1.0 / MAX_GROWTH, 1.0 / MAX_SHRINK));
                    }
                    let mut h_new = h / fac;
                    if self.last_rejected {
                        h_new = h_new.min(h);
                    }
                    if truncated && h < h_proposal {
                        // A step shortened to land on t_stop says little about the step size
                        // the solution allows: keep the earlier proposal.
                        h_new = h_new.max(h_proposal);
                    }
                    self.h_old = h;
                    self.err_old = err.max(1e-2);
                    self.fresh = false;
                    self.last_rejected = false;
                    self.h_next = h_new.min(self.opts.h_max);
                    let y_start = self.y;
                    self.accept(h, &a);
                    return Ok(self.locate_events(sys, &g_start, &y_start, &f0, &jac, &scales));
                }
                Some(a) => {
                    self.stats.rejected += 1;
                    let fac = (a.err.powf(1.0 / ERROR_ORDER) / SAFETY).clamp(1.0, 1.0 / MAX_SHRINK);
                    h_proposal = h / fac;
                    self.last_rejected = true;
                }
                None => {
                    self.stats.rejected += 1;
                    h_proposal = h * 0.25;
                    self.last_rejected = true;
                }
            }
            if h_proposal < h_min {
                return Err(OdeError::StepSizeTooSmall {
                    t: self.t,
                    h: h_proposal,
                });
            }
        }
    }

    /// After an accepted step from `(t_prev, y_start)`: look for slots that fired, locate the
    /// earliest root on the dense output and redo the step to end there.
    fn locate_events<D: Dynamics<N, M>, const M: usize>(
        &mut self,
        sys: &D,
        g_start: &[f64; M],
        y_start: &Vector<N>,
        f0: &Vector<N>,
        jac: &Permuted<N>,
        scales: &Vector<N>,
    ) -> StepResult {
        if M == 0 {
            return StepResult::Step;
        }
        let mut g_end = [0.0; M];
        sys.event_functions(&self.y, &mut g_end);
        let mut first: Option<(usize, f64)> = None;
        // The next root of another slot in this step: the event's step must not pass it.
        let mut second = 1.0_f64;
        for k in 0..M {
            if g_start[k] >= 0.0 && g_end[k] < 0.0 {
                let s = self.find_root(sys, k, g_start[k], g_end[k], 0.0);
                match first {
                    Some((_, s0)) if s >= s0 => second = second.min(s),
                    Some((_, s0)) => {
                        second = second.min(s0);
                        first = Some((k, s));
                    }
                    None => first = Some((k, s)),
                }
            }
        }
        let Some((slot, s)) = first else {
            return StepResult::Step;
        };
        self.stats.events += 1;
        // The accepted step, whose dense output covers it.
        let full = *self;
        let t0 = self.t_prev;
        let h_full = self.t - t0;
        let mut h_event = s * h_full;
        // Undo the step, then redo it to end at the event.
        self.t = t0;
        self.y = *y_start;
        self.stats.steps -= 1;
        if h_event <= 0.0 {
            self.restart(*y_start);
            return StepResult::Event(slot);
        }
        // The root on the dense output is as good as the interpolant, whose error no error
        // estimate bounds: where the event function moves slowly (a pump's speed easing down to
        // its stall threshold) the event time is off by that error over the function's rate,
        // and everything after the event inherits it. So the root is refined on redone steps,
        // whose ends have the step's accuracy: with e = g(step end) − g(interpolant) there,
        // taken as constant nearby, the next guess is the interpolant's root of g + e. Two or
        // three steps pin the time to the solution's accuracy.
        let mut g = [0.0; M];
        let mut done: Option<(f64, Attempt<N>)> = None;
        for iteration in 0..=EVENT_REFINEMENTS {
            let Some(a) = self
                .attempt(sys, h_event, f0, jac, scales)
                .filter(|a| a.err <= 1.0)
            else {
                break;
            };
            sys.event_functions(&a.y_new, &mut g);
            let g_step = g[slot];
            done = Some((h_event, a));
            if iteration == EVENT_REFINEMENTS {
                break;
            }
            sys.event_functions(&full.interpolate_s(h_event / h_full), &mut g);
            let e = g_step - g[slot];
            let (lo, hi) = (g_start[slot] + e, g_end[slot] + e);
            if !(lo >= 0.0 && hi < 0.0 && e.is_finite()) {
                break;
            }
            let next = (full.find_root(sys, slot, lo, hi, e) * h_full).min(second * h_full);
            if next <= 0.0 || (next - h_event).abs() <= 4.0 * f64::EPSILON * t0.abs().max(h_full) {
                break;
            }
            h_event = next;
        }
        match done {
            Some((h, a)) => self.accept(h, &a),
            None => {
                // Not expected for a step shorter than an accepted one, barring round-off:
                // fall back to the interpolant of the accepted step.
                self.t = t0 + h_event;
                self.restart(full.interpolate_s(h_event / h_full));
                self.stats.steps += 1;
            }
        }
        StepResult::Event(slot)
    }

    /// Root of slot `k` (its function plus `offset`, `g_lo` and `g_hi` at the step's ends) on
    /// the dense output of the last step, as a fraction `s` of the step, returned on the side
    /// where the slot has fired (`g < 0`), to within a few ulps of `t`.
    fn find_root<D: Dynamics<N, M>, const M: usize>(
        &self,
        sys: &D,
        k: usize,
        g_lo: f64,
        g_hi: f64,
        offset: f64,
    ) -> f64 {
        let h = self.t - self.t_prev;
        let mut g = [0.0; M];
        let mut eval = |s: f64| -> f64 {
            sys.event_functions(&self.interpolate_s(s), &mut g);
            g[k] + offset
        };
        let (mut a, mut fa) = (0.0_f64, g_lo);
        let (mut b, mut fb) = (1.0_f64, g_hi);
        if fa == 0.0 {
            // Already at the root at the start of the step: fire at once if it goes negative
            // immediately after.
            return 0.0;
        }
        let tol = 2.0 * f64::EPSILON * self.t.abs().max(h) / h.max(f64::MIN_POSITIVE);
        let mut side = 0i8;
        for _ in 0..200 {
            if b - a <= tol {
                break;
            }
            // Illinois: regula falsi with halving of the stagnant end's value.
            let mut s = (a * fb - b * fa) / (fb - fa);
            if !(s > a && s < b) {
                s = 0.5 * (a + b);
            }
            let fs = eval(s);
            if fs < 0.0 {
                b = s;
                fb = fs;
                if side == -1 {
                    fa *= 0.5;
                }
                side = -1;
            } else {
                a = s;
                fa = fs;
                if side == 1 {
                    fb *= 0.5;
                }
                side = 1;
            }
        }
        b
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
