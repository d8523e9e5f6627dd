//! The Rodas5P integrator: steps, error control, dense output, event location.

use super::tableau::*;
use super::*;
use crate::words::{Reader, Words};

/// The Rodas5P integrator and its state: the solution point, the dense output of the last step,
/// the step-size controller and the work counters. `Copy`, pointer-free.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rodas<const N: usize> {
    t: f64,
    y: Vector<N>,
    /// Step size to try next; 0 means "estimate one".
    pub(super) h_next: f64,
    t_prev: f64,
    y_prev: Vector<N>,
    cont: [Vector<N>; 3],
    err_old: f64,
    h_old: f64,
    pub(super) fresh: bool,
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

/// The dense output of one step: the solution on `[t_prev, t]` (Rodas5P's interpolant, of
/// order 4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dense<const N: usize> {
    t_prev: f64,
    t: f64,
    y_prev: Vector<N>,
    y: Vector<N>,
    cont: [Vector<N>; 3],
}

impl<const N: usize> Dense<N> {
    /// The end of the step [s].
    pub fn t(&self) -> f64 {
        self.t
    }

    /// The solution at `t` in `[t_prev, t]` (clamped to it; the end state for a step of
    /// length zero).
    pub fn interpolate(&self, t: f64) -> Vector<N> {
        match fraction(self.t_prev, self.t, t) {
            Some(s) => self.interpolate_s(s),
            None => self.y,
        }
    }

    fn interpolate_s(&self, s: f64) -> Vector<N> {
        interpolant(&self.y_prev, &self.y, &self.cont, s)
    }
}

/// Where `t` lies in the step `[t_prev, t_end]`, as a fraction of it (clamped to `[0, 1]`);
/// `None` for a step of length zero.
#[inline]
fn fraction(t_prev: f64, t_end: f64, t: f64) -> Option<f64> {
    let h = t_end - t_prev;
    (h > 0.0).then(|| ((t - t_prev) / h).clamp(0.0, 1.0))
}

/// Rodas5P's interpolant at the fraction `s` of a step from `y_prev` to `y`.
#[inline]
fn interpolant<const N: usize>(
    y_prev: &Vector<N>,
    y: &Vector<N>,
    cont: &[Vector<N>; 3],
    s: f64,
) -> Vector<N> {
    let s1 = 1.0 - s;
    let [c2, c3, c4] = cont;
    y_prev * s1 + (y + (c2 + (c3 + c4 * s) * s) * s1) * s
}

/// What every attempt of one step shares: `f(y)`, the Jacobian, the error scales, and the
/// buffer its matrix is factored into at each step size tried.
struct StepData<const N: usize> {
    f0: Vector<N>,
    jac: Prepared<N>,
    scales: Vector<N>,
    lu: Lu<N>,
}

/// The stages of one attempted step.
struct Attempt<const N: usize> {
    y_new: Vector<N>,
    err: f64,
    k: [[f64; N]; 8],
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
    // By index: `zip(..).skip(1)` costs a call to `Zip::nth` a stage (measured: a tenth of a
    // 3-state system's step).
    for j in 1..S {
        let cj = c[j];
        for (o, kv) in sum.iter_mut().zip(&k[j]) {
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
        match fraction(self.t_prev, self.t, t) {
            Some(s) => self.interpolate_s(s),
            None => self.y,
        }
    }

    fn interpolate_s(&self, s: f64) -> Vector<N> {
        interpolant(&self.y_prev, &self.y, &self.cont, s)
    }

    /// The dense output of the last step alone, to be read after the integration has moved
    /// on (a batch run keeps one per step and samples its output grid afterwards).
    pub fn dense(&self) -> Dense<N> {
        Dense {
            t_prev: self.t_prev,
            t: self.t,
            y_prev: self.y_prev,
            y: self.y,
            cont: self.cont,
        }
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
        data: &mut StepData<N>,
    ) -> Option<Attempt<N>> {
        let StepData {
            f0,
            jac,
            scales,
            lu,
        } = data;
        let fac = 1.0 / (GAMMA * h);
        self.stats.factorizations += 1;
        if !lu.refactor_shifted(jac, fac, sys.feedback_states()) {
            return None;
        }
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
        let mut data = StepData {
            f0,
            jac: Prepared::new(&jac, sys.feedback_states(), sys.elimination_order()),
            scales,
            lu: Lu::empty(),
        };

        let mut g_start = [0.0; M];
        if M > 0 {
            sys.event_functions(&self.y, &mut g_start);
            self.stats.event_evaluations += 1;
        }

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
            match self.attempt(sys, h, &mut data) {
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
                    return Ok(self.locate_events(sys, &g_start, &y_start, &mut data));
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
        data: &mut StepData<N>,
    ) -> StepResult {
        if M == 0 {
            return StepResult::Step;
        }
        let mut g_end = [0.0; M];
        sys.event_functions(&self.y, &mut g_end);
        let mut evaluations = 1;
        let mut first: Option<(usize, f64)> = None;
        // The next root of another slot in this step: the event's step must not pass it.
        let mut second = 1.0_f64;
        for k in 0..M {
            if g_start[k] >= 0.0 && g_end[k] < 0.0 {
                let s = self.find_root(sys, k, g_start[k], g_end[k], 0.0, &mut evaluations);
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
        self.stats.event_evaluations += evaluations;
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
            let Some(a) = self.attempt(sys, h_event, data).filter(|a| a.err <= 1.0) else {
                break;
            };
            sys.event_functions(&a.y_new, &mut g);
            self.stats.event_evaluations += 1;
            let g_step = g[slot];
            done = Some((h_event, a));
            if iteration == EVENT_REFINEMENTS {
                break;
            }
            sys.event_functions(&full.interpolate_s(h_event / h_full), &mut g);
            self.stats.event_evaluations += 1;
            let e = g_step - g[slot];
            let (lo, hi) = (g_start[slot] + e, g_end[slot] + e);
            if !(lo >= 0.0 && hi < 0.0 && e.is_finite()) {
                break;
            }
            let mut evaluations = 0;
            let next = (full.find_root(sys, slot, lo, hi, e, &mut evaluations) * h_full)
                .min(second * h_full);
            self.stats.event_evaluations += evaluations;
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
    /// where the slot has fired (`g < 0`), to within a few ulps of `t`; `evaluations` counts
    /// the event-function sets evaluated.
    fn find_root<D: Dynamics<N, M>, const M: usize>(
        &self,
        sys: &D,
        k: usize,
        g_lo: f64,
        g_hi: f64,
        offset: f64,
        evaluations: &mut u64,
    ) -> f64 {
        let h = self.t - self.t_prev;
        let mut g = [0.0; M];
        let mut eval = |s: f64| -> f64 {
            *evaluations += 1;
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
