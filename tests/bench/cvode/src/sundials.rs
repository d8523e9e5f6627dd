//! SUNDIALS CVODE through `sundials-sys`: the one place of this crate that is `unsafe`, kept
//! thin. [`Cvode`] owns CVODE's memory, its state vector, the vector of absolute tolerances, a
//! dense matrix and the dense direct linear solver on it; a [`Dynamics`] system reaches CVODE
//! through three callbacks (right-hand side, Jacobian, event functions) that call the system's
//! own methods. Every callback catches panics and returns −1 (CVODE then stops with an error): no
//! panic crosses the C boundary.
//!
//! The system is handed to CVODE as its user data for the duration of one [`Cvode::advance`]
//! only (set again before each call, from a shared borrow that outlives the call), so CVODE
//! never holds a pointer that Rust may invalidate in between, when the caller changes the
//! system's modes and inputs at an event.
#![allow(unsafe_code)]

use std::ffi::{CStr, c_char, c_int, c_long, c_void};
use std::marker::PhantomData;
use std::panic::{AssertUnwindSafe, catch_unwind};
use sundials_sys as sun;
use vbs_model::ode::{Dynamics, Matrix, Vector};
use vbs_model::sim::MAX_STEPS;

/// CVODE's work counters, summed over every (re)initialisation of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counters {
    /// Accepted steps.
    pub steps: u64,
    /// Steps whose local error test failed.
    pub error_test_failures: u64,
    /// Newton iterations that did not converge (each costs a step attempt).
    pub convergence_failures: u64,
    /// Right-hand-side evaluations (none for the Jacobian: it is the model's analytic one).
    pub rhs_evaluations: u64,
    /// Jacobian evaluations.
    pub jacobians: u64,
    /// LU decompositions of the Newton matrix `I − γJ` (CVODE's linear solver setups).
    pub factorizations: u64,
    /// Newton iterations: one solve with the LU each.
    pub solves: u64,
    /// Evaluations of the event functions (all slots at once: CVODE's root function).
    pub event_evaluations: u64,
}

impl Counters {
    /// The work done since `earlier`, a reading of the same integrator.
    pub fn since(&self, earlier: &Self) -> Self {
        Self {
            steps: self.steps - earlier.steps,
            error_test_failures: self.error_test_failures - earlier.error_test_failures,
            convergence_failures: self.convergence_failures - earlier.convergence_failures,
            rhs_evaluations: self.rhs_evaluations - earlier.rhs_evaluations,
            jacobians: self.jacobians - earlier.jacobians,
            factorizations: self.factorizations - earlier.factorizations,
            solves: self.solves - earlier.solves,
            event_evaluations: self.event_evaluations - earlier.event_evaluations,
        }
    }

    fn add(&mut self, o: &Self) {
        self.steps += o.steps;
        self.error_test_failures += o.error_test_failures;
        self.convergence_failures += o.convergence_failures;
        self.rhs_evaluations += o.rhs_evaluations;
        self.jacobians += o.jacobians;
        self.factorizations += o.factorizations;
        self.solves += o.solves;
        self.event_evaluations += o.event_evaluations;
    }
}

/// Why CVODE could not go on: the function that failed, its return code, and CVODE's own
/// message (its error handler's last one), if it gave one.
#[derive(Debug, Clone, PartialEq)]
pub struct CvodeError {
    /// The SUNDIALS function.
    pub function: &'static str,
    /// Its return code (negative) or, for a constructor, 0 when it returned NULL.
    pub code: i32,
    /// CVODE's message.
    pub message: String,
}

impl std::fmt::Display for CvodeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} returned {}", self.function, self.code)?;
        if !self.message.is_empty() {
            write!(f, ": {}", self.message)?;
        }
        Ok(())
    }
}

impl std::error::Error for CvodeError {}

/// How a call of [`Cvode::advance`] ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Outcome {
    /// CVODE stands at the stop time asked for.
    Reached(f64),
    /// CVODE found a root of one or more event slots (falling through zero) at this time,
    /// and stands there; [`Cvode::roots`] tells which.
    Root(f64),
}

/// CVODE (BDF, Newton iteration, the dense direct linear solver with the system's Jacobian, root
/// finding on its `M` event functions, each armed for falling crossings only) on a system `D`
/// of `N` states.
pub struct Cvode<D, const N: usize, const M: usize> {
    ctx: sun::SUNContext,
    mem: *mut c_void,
    y: sun::N_Vector,
    atol: sun::N_Vector,
    matrix: sun::SUNMatrix,
    solver: sun::SUNLinearSolver,
    /// CVODE's last error message: its error handler writes there during a CVODE call, Rust
    /// reads it after one (a box made in `new`, freed in `Drop`, only ever reached through this
    /// pointer, so that no Rust reference to it lives while CVODE writes).
    message: *mut String,
    /// The counters of earlier initialisations (CVODE resets its own at each).
    before: Counters,
    rootsfound: [c_int; M],
    _system: PhantomData<fn(&D)>,
}

/// A constructor's result, `Err` for NULL.
fn non_null<T>(function: &'static str, p: *mut T) -> Result<*mut T, CvodeError> {
    if p.is_null() {
        Err(CvodeError {
            function,
            code: 0,
            message: "returned NULL (out of memory?)".into(),
        })
    } else {
        Ok(p)
    }
}

impl<D: Dynamics<N, M>, const N: usize, const M: usize> Cvode<D, N, M> {
    /// CVODE standing at `(t0, y0)` with relative tolerance `rtol` and the absolute tolerance
    /// `atol[i]` for component `i` (CVODE's weights `1/(rtol |y_i| + atol_i)`).
    pub fn new(t0: f64, y0: &Vector<N>, rtol: f64, atol: &Vector<N>) -> Result<Self, CvodeError> {
        // `Drop` frees whatever was made when a step below fails (each free function only on
        // a non-NULL pointer).
        let mut me = Self {
            ctx: std::ptr::null_mut(),
            mem: std::ptr::null_mut(),
            y: std::ptr::null_mut(),
            atol: std::ptr::null_mut(),
            matrix: std::ptr::null_mut(),
            solver: std::ptr::null_mut(),
            message: Box::into_raw(Box::default()),
            before: Counters::default(),
            rootsfound: [0; M],
            _system: PhantomData,
        };
        // SAFETY: `me.ctx` is a valid out-pointer; no MPI communicator (NULL): a serial build.
        let code = unsafe { sun::SUNContext_Create(std::ptr::null_mut(), &mut me.ctx) };
        me.check("SUNContext_Create", code)?;
        let (n, ctx) = (N as sun::sunindextype, me.ctx);
        // SAFETY: `ctx` is the live context made above; each constructor returns an owned
        // object or NULL (checked), freed in `Drop`. The vectors are serial vectors of length
        // N, whose data arrays (`N_VGetArrayPointer`) hold N reals.
        unsafe {
            me.y = non_null("N_VNew_Serial", sun::N_VNew_Serial(n, ctx))?;
            me.atol = non_null("N_VNew_Serial", sun::N_VNew_Serial(n, ctx))?;
            write_vector(me.y, y0);
            write_vector(me.atol, atol);
            me.mem = non_null("CVodeCreate", sun::CVodeCreate(sun::CV_BDF, ctx))?;
            me.matrix = non_null("SUNDenseMatrix", sun::SUNDenseMatrix(n, n, ctx))?;
            me.solver = non_null(
                "SUNLinSol_Dense",
                sun::SUNLinSol_Dense(me.y, me.matrix, ctx),
            )?;
        }
        let mem = me.mem;
        // SAFETY: `mem` is the live CVODE memory; `y` and `atol` live vectors of length N; the
        // callbacks are the functions below for this `D`, `N` and `M`; the message box lives
        // as long as `mem`; `rootdir` is read during the call only.
        unsafe {
            let e = |f, c| me.check(f, c);
            e(
                "CVodeSetErrHandlerFn",
                sun::CVodeSetErrHandlerFn(mem, Some(on_error), me.message.cast()),
            )?;
            e(
                "CVodeInit",
                sun::CVodeInit(mem, Some(rhs::<D, N, M>), t0, me.y),
            )?;
            e(
                "CVodeSVtolerances",
                sun::CVodeSVtolerances(mem, rtol, me.atol),
            )?;
            e(
                "CVodeSetLinearSolver",
                sun::CVodeSetLinearSolver(mem, me.solver, me.matrix),
            )?;
            e(
                "CVodeSetJacFn",
                sun::CVodeSetJacFn(mem, Some(jacobian::<D, N, M>)),
            )?;
            // The steps of one call bounded as the hybrid driver bounds a drive (CVODE's
            // default is 500).
            e(
                "CVodeSetMaxNumSteps",
                sun::CVodeSetMaxNumSteps(mem, MAX_STEPS as c_long),
            )?;
            if M > 0 {
                e(
                    "CVodeRootInit",
                    sun::CVodeRootInit(mem, M as c_int, Some(roots::<D, N, M>)),
                )?;
                let mut rootdir = [-1 as c_int; M];
                e(
                    "CVodeSetRootDirection",
                    sun::CVodeSetRootDirection(mem, rootdir.as_mut_ptr()),
                )?;
                e(
                    "CVodeSetNoInactiveRootWarn",
                    sun::CVodeSetNoInactiveRootWarn(mem),
                )?;
            }
        }
        Ok(me)
    }

    /// Start afresh at `(t, y)` (CVODE's `CVodeReInit`: order 1, a new initial step, a new
    /// Jacobian), after a discontinuity; the tolerances and solvers stay.
    pub fn reinit(&mut self, t: f64, y: &Vector<N>) -> Result<(), CvodeError> {
        let now = self.current()?;
        self.before.add(&now);
        // SAFETY: `self.y` is a live vector of length N; `self.mem` the live CVODE memory.
        let code = unsafe {
            write_vector(self.y, y);
            sun::CVodeReInit(self.mem, t, self.y)
        };
        self.check("CVodeReInit", code)?;
        Ok(())
    }

    /// `Ok` for a SUNDIALS return code ≥ 0, else the error with CVODE's last message.
    fn check(&self, function: &'static str, code: c_int) -> Result<c_int, CvodeError> {
        if code >= 0 {
            return Ok(code);
        }
        // SAFETY: the message box lives as long as `self`; no CVODE call is under way, so
        // nothing writes to it now.
        let message = unsafe { (*self.message).clone() };
        Err(CvodeError {
            function,
            code,
            message,
        })
    }

    /// Integrate `sys` until `t_stop` (never past it: CVODE's stop time) or the first root of
    /// an event slot, whichever comes first.
    pub fn advance(&mut self, sys: &D, t_stop: f64) -> Result<Outcome, CvodeError> {
        let mut t = 0.0;
        let data: *const D = sys;
        // SAFETY: `self.mem` is live; the user data points to `sys`, which the shared borrow
        // keeps alive and unchanged for the whole call (the callbacks only read it), and is
        // set afresh before every call; `self.y` is a live vector of length N (CVODE writes
        // the solution there) and `t` a valid out-pointer.
        let code = unsafe {
            let set = sun::CVodeSetUserData(self.mem, data.cast_mut().cast());
            self.check("CVodeSetUserData", set)?;
            let stop = sun::CVodeSetStopTime(self.mem, t_stop);
            self.check("CVodeSetStopTime", stop)?;
            sun::CVode(self.mem, t_stop, self.y, &mut t, sun::CV_NORMAL)
        };
        match self.check("CVode", code)? {
            sun::CV_ROOT_RETURN => {
                // SAFETY: `rootsfound` has room for the M slots CVodeRootInit was given.
                let info = unsafe { sun::CVodeGetRootInfo(self.mem, self.rootsfound.as_mut_ptr()) };
                self.check("CVodeGetRootInfo", info)?;
                Ok(Outcome::Root(t))
            }
            _ => Ok(Outcome::Reached(t)),
        }
    }

    /// The slots whose root the last [`Outcome::Root`] found.
    pub fn roots(&self) -> impl Iterator<Item = usize> + '_ {
        self.rootsfound
            .iter()
            .enumerate()
            .filter(|(_, r)| **r != 0)
            .map(|(k, _)| k)
    }

    /// The solution where CVODE stands.
    pub fn state(&self) -> Vector<N> {
        // SAFETY: `self.y` is a live vector of length N.
        unsafe { read_vector(self.y) }
    }

    /// The work so far, over every initialisation.
    pub fn counters(&self) -> Result<Counters, CvodeError> {
        let mut c = self.before;
        c.add(&self.current()?);
        Ok(c)
    }

    /// CVODE's counters since its last initialisation.
    fn current(&self) -> Result<Counters, CvodeError> {
        let mem = self.mem;
        let get = |name: &'static str,
                   f: unsafe extern "C" fn(*mut c_void, *mut c_long) -> c_int| {
            let mut v: c_long = 0;
            // SAFETY: `mem` is the live CVODE memory (with its linear solver attached, which
            // the CVodeGetNumJacEvals and CVodeGetNumLinSolvSetups... getters need); `v` a
            // valid out-pointer.
            let code = unsafe { f(mem, &mut v) };
            self.check(name, code).map(|_| v.max(0) as u64)
        };
        Ok(Counters {
            steps: get("CVodeGetNumSteps", sun::CVodeGetNumSteps)?,
            error_test_failures: get("CVodeGetNumErrTestFails", sun::CVodeGetNumErrTestFails)?,
            convergence_failures: get(
                "CVodeGetNumNonlinSolvConvFails",
                sun::CVodeGetNumNonlinSolvConvFails,
            )?,
            rhs_evaluations: get("CVodeGetNumRhsEvals", sun::CVodeGetNumRhsEvals)?
                + get("CVodeGetNumLinRhsEvals", sun::CVodeGetNumLinRhsEvals)?,
            jacobians: get("CVodeGetNumJacEvals", sun::CVodeGetNumJacEvals)?,
            factorizations: get("CVodeGetNumLinSolvSetups", sun::CVodeGetNumLinSolvSetups)?,
            solves: get(
                "CVodeGetNumNonlinSolvIters",
                sun::CVodeGetNumNonlinSolvIters,
            )?,
            event_evaluations: get("CVodeGetNumGEvals", sun::CVodeGetNumGEvals)?,
        })
    }
}

impl<D, const N: usize, const M: usize> Drop for Cvode<D, N, M> {
    fn drop(&mut self) {
        // SAFETY: each pointer is NULL or an object made in `new` and owned here alone; each is
        // freed once, the solver memory first (it refers to the others), the context last;
        // the message box last of all (CVODE, which wrote to it, is gone).
        unsafe {
            if !self.mem.is_null() {
                sun::CVodeFree(&mut self.mem);
            }
            if !self.solver.is_null() {
                sun::SUNLinSolFree(self.solver);
            }
            if !self.matrix.is_null() {
                sun::SUNMatDestroy(self.matrix);
            }
            for v in [self.y, self.atol] {
                if !v.is_null() {
                    sun::N_VDestroy(v);
                }
            }
            if !self.ctx.is_null() {
                sun::SUNContext_Free(&mut self.ctx);
            }
            drop(Box::from_raw(self.message));
        }
    }
}

/// Copy `v` into the serial vector `x`.
///
/// # Safety
/// `x` is a live serial N_Vector of length `N`.
unsafe fn write_vector<const N: usize>(x: sun::N_Vector, v: &Vector<N>) {
    // SAFETY: by the contract the data array holds N reals, not aliased by `v`.
    let data = unsafe { std::slice::from_raw_parts_mut(sun::N_VGetArrayPointer(x), N) };
    data.copy_from_slice(v.as_slice());
}

/// The serial vector `x` as a `Vector`.
///
/// # Safety
/// `x` is a live serial N_Vector of length `N`.
unsafe fn read_vector<const N: usize>(x: sun::N_Vector) -> Vector<N> {
    // SAFETY: by the contract the data array holds N reals.
    let data = unsafe { std::slice::from_raw_parts(sun::N_VGetArrayPointer(x), N) };
    Vector::<N>::from_column_slice(data)
}

/// Run a callback's body: its return code, or −1 (CVODE: unrecoverable) if it panicked.
fn guarded(f: impl FnOnce() -> c_int) -> c_int {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(-1)
}

/// CVODE's right-hand side: `ydot = f(y)` by [`Dynamics::rhs`]. A result that is not finite
/// returns 1 (recoverable: CVODE retries with a smaller step), as the Rodas5P integrator
/// rejects a step with a stage that is not finite.
///
/// # Safety
/// Called by CVODE with live serial vectors of length N and the user data set by
/// [`Cvode::advance`]: a `D` alive for the call.
unsafe extern "C" fn rhs<D: Dynamics<N, M>, const N: usize, const M: usize>(
    _t: f64,
    y: sun::N_Vector,
    ydot: sun::N_Vector,
    data: *mut c_void,
) -> c_int {
    guarded(|| {
        // SAFETY: by the contract.
        let (sys, y) = unsafe { (&*(data as *const D), read_vector::<N>(y)) };
        let mut dy = Vector::<N>::zeros();
        sys.rhs(&y, &mut dy);
        // SAFETY: by the contract.
        unsafe { write_vector(ydot, &dy) };
        if dy.iter().all(|v| v.is_finite()) {
            0
        } else {
            1
        }
    })
}

/// CVODE's Jacobian: the dense matrix `∂f/∂y` by [`Dynamics::jacobian`] (the model's analytic
/// one for the vehicle; `fy = f(y)`, as the model expects).
///
/// # Safety
/// Called by CVODE with live serial vectors of length N, the N × N dense matrix given to the
/// linear solver and the user data set by [`Cvode::advance`].
unsafe extern "C" fn jacobian<D: Dynamics<N, M>, const N: usize, const M: usize>(
    _t: f64,
    y: sun::N_Vector,
    fy: sun::N_Vector,
    jac: sun::SUNMatrix,
    data: *mut c_void,
    _tmp1: sun::N_Vector,
    _tmp2: sun::N_Vector,
    _tmp3: sun::N_Vector,
) -> c_int {
    guarded(|| {
        // SAFETY: by the contract.
        let (sys, y, fy) = unsafe {
            (
                &*(data as *const D),
                read_vector::<N>(y),
                read_vector::<N>(fy),
            )
        };
        let mut j = Matrix::<N>::zeros();
        sys.jacobian(&y, &fy, &mut j);
        // SAFETY: a SUNDenseMatrix stores its N × N entries by columns in one array, as
        // nalgebra's matrix does (`as_slice`: column-major).
        let out = unsafe { std::slice::from_raw_parts_mut(sun::SUNDenseMatrix_Data(jac), N * N) };
        out.copy_from_slice(j.as_slice());
        if j.iter().all(|v| v.is_finite()) {
            0
        } else {
            1
        }
    })
}

/// CVODE's root function: the system's `M` event functions ([`Dynamics::event_functions`]).
///
/// # Safety
/// Called by CVODE with a live serial vector of length N, room for M reals at `gout` and the
/// user data set by [`Cvode::advance`].
unsafe extern "C" fn roots<D: Dynamics<N, M>, const N: usize, const M: usize>(
    _t: f64,
    y: sun::N_Vector,
    gout: *mut f64,
    data: *mut c_void,
) -> c_int {
    guarded(|| {
        // SAFETY: by the contract.
        let (sys, y) = unsafe { (&*(data as *const D), read_vector::<N>(y)) };
        let mut g = [0.0; M];
        sys.event_functions(&y, &mut g);
        // SAFETY: by the contract.
        unsafe { std::slice::from_raw_parts_mut(gout, M) }.copy_from_slice(&g);
        0
    })
}

/// CVODE's error handler: keeps the message (for [`CvodeError`]) instead of printing it.
///
/// # Safety
/// Called by CVODE with a NUL-terminated message and the `String` given to
/// `CVodeSetErrHandlerFn`.
unsafe extern "C" fn on_error(
    _code: c_int,
    _module: *const c_char,
    function: *const c_char,
    msg: *mut c_char,
    data: *mut c_void,
) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: by the contract (NULLs are skipped).
        unsafe {
            let Some(out) = (data as *mut String).as_mut() else {
                return;
            };
            let text = |p: *const c_char| {
                if p.is_null() {
                    String::new()
                } else {
                    CStr::from_ptr(p).to_string_lossy().into_owned()
                }
            };
            *out = format!("{}: {}", text(function), text(msg));
        }
    }));
}

/// SUNDIALS's dense direct solver alone, as CVODE's linear solver setup and solve use it:
/// for timing its parts beside the model's (the floor of docs/performance.md).
/// [`DenseSolver::factor`] is CVODE's setup with a Jacobian already at hand (`cvLsSetup`: the
/// saved Jacobian copied, `I − γJ` formed in place, then LU-factored); [`DenseSolver::solve`]
/// one solve with the factors.
pub struct DenseSolver<const N: usize> {
    ctx: sun::SUNContext,
    saved: sun::SUNMatrix,
    a: sun::SUNMatrix,
    solver: sun::SUNLinearSolver,
    x: sun::N_Vector,
    b: sun::N_Vector,
    /// `a` holds factors (and the solver its pivots) from a setup that succeeded.
    factored: bool,
}

impl<const N: usize> DenseSolver<N> {
    /// A solver for `N × N` matrices, holding the Jacobian `jac`.
    pub fn new(jac: &Matrix<N>) -> Result<Self, CvodeError> {
        let mut me = Self {
            ctx: std::ptr::null_mut(),
            saved: std::ptr::null_mut(),
            a: std::ptr::null_mut(),
            solver: std::ptr::null_mut(),
            x: std::ptr::null_mut(),
            b: std::ptr::null_mut(),
            factored: false,
        };
        let n = N as sun::sunindextype;
        // SAFETY: as in `Cvode::new`: each object owned by `me` (freed in `Drop`, NULLs
        // skipped); the matrices dense N × N, the vectors serial of length N.
        unsafe {
            let code = sun::SUNContext_Create(std::ptr::null_mut(), &mut me.ctx);
            if code < 0 {
                return Err(CvodeError {
                    function: "SUNContext_Create",
                    code,
                    message: String::new(),
                });
            }
            me.saved = non_null("SUNDenseMatrix", sun::SUNDenseMatrix(n, n, me.ctx))?;
            me.a = non_null("SUNDenseMatrix", sun::SUNDenseMatrix(n, n, me.ctx))?;
            me.x = non_null("N_VNew_Serial", sun::N_VNew_Serial(n, me.ctx))?;
            me.b = non_null("N_VNew_Serial", sun::N_VNew_Serial(n, me.ctx))?;
            me.solver = non_null("SUNLinSol_Dense", sun::SUNLinSol_Dense(me.x, me.a, me.ctx))?;
            std::slice::from_raw_parts_mut(sun::SUNDenseMatrix_Data(me.saved), N * N)
                .copy_from_slice(jac.as_slice());
        }
        Ok(me)
    }

    /// Factor `I − γJ`; `false` if it is singular.
    pub fn factor(&mut self, gamma: f64) -> bool {
        // SAFETY: live dense N × N matrices and the dense solver made on `a`.
        self.factored = unsafe {
            sun::SUNMatCopy(self.saved, self.a) == 0
                && sun::SUNMatScaleAddI(-gamma, self.a) == 0
                && sun::SUNLinSolSetup(self.solver, self.a) == 0
        };
        self.factored
    }

    /// Solve with the last factors; `None` without a factorization that succeeded.
    pub fn solve(&mut self, b: &Vector<N>) -> Option<Vector<N>> {
        if !self.factored {
            return None;
        }
        // SAFETY: live serial vectors of length N; `a` holds the factors and the solver the
        // pivots of a setup that succeeded (the solver reads both).
        unsafe {
            write_vector(self.b, b);
            let code = sun::SUNLinSolSolve(self.solver, self.a, self.x, self.b, 0.0);
            (code == 0).then(|| read_vector(self.x))
        }
    }
}

impl<const N: usize> Drop for DenseSolver<N> {
    fn drop(&mut self) {
        // SAFETY: each pointer NULL or owned here alone, freed once, the context last.
        unsafe {
            if !self.solver.is_null() {
                sun::SUNLinSolFree(self.solver);
            }
            for m in [self.saved, self.a] {
                if !m.is_null() {
                    sun::SUNMatDestroy(m);
                }
            }
            for v in [self.x, self.b] {
                if !v.is_null() {
                    sun::N_VDestroy(v);
                }
            }
            if !self.ctx.is_null() {
                sun::SUNContext_Free(&mut self.ctx);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = −y from 1, with the event y = 0.01 (falling) at t = ln 100.
    struct Decay;
    impl Dynamics<1, 1> for Decay {
        fn rhs(&self, y: &Vector<1>, dy: &mut Vector<1>) {
            dy[0] = -y[0];
        }
        fn scales(&self) -> Vector<1> {
            Vector::<1>::new(1.0)
        }
        fn jacobian(&self, _y: &Vector<1>, _f0: &Vector<1>, jac: &mut Matrix<1>) -> u64 {
            jac[(0, 0)] = -1.0;
            0
        }
        fn event_functions(&self, y: &Vector<1>, g: &mut [f64; 1]) {
            g[0] = y[0] - 0.01;
        }
    }

    #[test]
    fn cvode_finds_the_root_and_the_solution_of_a_decay() {
        let rtol = 1e-10;
        let atol = Vector::<1>::new(rtol);
        let mut c = Cvode::<Decay, 1, 1>::new(0.0, &Vector::<1>::new(1.0), rtol, &atol).unwrap();
        let Outcome::Root(t) = c.advance(&Decay, 10.0).unwrap() else {
            panic!("the root at ln 100 comes before t = 10");
        };
        assert_eq!(c.roots().collect::<Vec<_>>(), [0]);
        // The global error of a few times rtol, over the rate |y'| = 0.01 there.
        assert!((t - 100f64.ln()).abs() < 1e-7, "root at {t}");
        assert!((c.state()[0] - 0.01).abs() < 1e-10);
        // Past the root the slot stays negative: no more roots, the stop time is met exactly.
        assert_eq!(c.advance(&Decay, 10.0).unwrap(), Outcome::Reached(10.0));
        let e = c.state()[0] - (-10f64).exp();
        assert!(e.abs() < 1e-9, "error {e:e} at t = 10");
        let n = c.counters().unwrap();
        assert!(n.steps > 10 && n.jacobians >= 1 && n.event_evaluations > n.steps);
        // A right-hand side per Newton iteration, and a few at the start (the initial step).
        assert!(
            (n.solves..n.solves + 5).contains(&n.rhs_evaluations),
            "{n:?}"
        );
        // A restart begins a fresh integration; the counters go on.
        c.reinit(0.0, &Vector::<1>::new(1.0)).unwrap();
        assert!(matches!(c.advance(&Decay, 10.0).unwrap(), Outcome::Root(_)));
        assert!(c.counters().unwrap().steps > n.steps);
    }

    /// A right-hand side that panics: the panic stays on the Rust side of the callback, and
    /// CVODE returns its error for a failed right-hand side (CV_RHSFUNC_FAIL, −8).
    struct Panics;
    impl Dynamics<1, 0> for Panics {
        fn rhs(&self, _y: &Vector<1>, _dy: &mut Vector<1>) {
            panic!("a right-hand side that fails");
        }
        fn scales(&self) -> Vector<1> {
            Vector::<1>::new(1.0)
        }
    }

    #[test]
    fn a_panic_in_a_callback_becomes_an_error() {
        let one = Vector::<1>::new(1.0);
        let mut c = Cvode::<Panics, 1, 0>::new(0.0, &one, 1e-6, &one).unwrap();
        let e = c.advance(&Panics, 1.0).unwrap_err();
        assert_eq!((e.function, e.code), ("CVode", sun::CV_RHSFUNC_FAIL));
        assert!(e.to_string().contains("CVode returned -8"), "{e}");
        assert!(!e.message.is_empty(), "CVODE's own message is kept");
    }

    #[test]
    fn the_dense_solver_solves_and_refuses_to_solve_unfactored() {
        // I − γJ with J = [[0, 1], [−4, 0]] and γ = 0.5: [[1, −0.5], [2, 1]].
        let jac = Matrix::<2>::new(0.0, 1.0, -4.0, 0.0);
        let mut d = DenseSolver::new(&jac).unwrap();
        assert!(d.solve(&Vector::<2>::new(1.0, 0.0)).is_none());
        assert!(d.factor(0.5));
        let x = d.solve(&Vector::<2>::new(0.0, 4.0)).unwrap();
        // [[1, −0.5], [2, 1]] x = (0, 4): x = (1, 2).
        assert!(
            (x[0] - 1.0).abs() < 1e-15 && (x[1] - 2.0).abs() < 1e-15,
            "{x}"
        );
    }
}
