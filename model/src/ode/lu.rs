//! The step's linear algebra: the Jacobian in the system's elimination order, and its
//! sparse LU decomposition.
//!
//! Sparsity is kept as one bit mask per column (bit `i` set: row `i` may be nonzero), so that
//! the elimination and the substitutions visit the nonzero entries alone, in ascending row
//! order, without scanning zeros or branching on them.

use super::{Matrix, Vector, arr};

/// The set bits of a mask, lowest first.
#[derive(Clone, Copy)]
struct Bits(u64);

impl Iterator for Bits {
    type Item = usize;
    #[inline(always)]
    fn next(&mut self) -> Option<usize> {
        if self.0 == 0 {
            return None;
        }
        let i = self.0.trailing_zeros() as usize;
        self.0 &= self.0 - 1;
        Some(i)
    }
}

#[inline(always)]
fn bits(m: u64) -> Bits {
    Bits(m)
}

/// Calls `f` with each set bit of `mask` below `N`, lowest first: by the bits for a large
/// matrix, by every row for a small one (a loop the compiler unrolls, each row tested).
#[inline(always)]
fn each<const N: usize>(mask: u64, mut f: impl FnMut(usize)) {
    if N <= 4 {
        for i in 0..N {
            if mask & (1 << i) != 0 {
                f(i);
            }
        }
    } else {
        for i in bits(mask) {
            f(i);
        }
    }
}

/// Bits `lo..hi` set.
#[inline(always)]
fn range(lo: usize, hi: usize) -> u64 {
    let upto = |n: usize| if n >= 64 { u64::MAX } else { (1u64 << n) - 1 };
    upto(hi) & !upto(lo)
}

/// The identity order `0..N`.
fn identity<const N: usize>() -> [usize; N] {
    let mut ord = [0usize; N];
    for (i, o) in ord.iter_mut().enumerate() {
        *o = i;
    }
    ord
}

/// The negated matrix `−J`, by columns, with each column's nonzero rows and the order in
/// which its components are eliminated
/// ([`Dynamics::elimination_order`](super::Dynamics::elimination_order)): the Jacobian of a
/// step, prepared once and factored as `shift · I − J` at every step size tried. Nothing is
/// moved: the factorization visits rows and columns in the order through the masks, so the
/// copy is a straight one.
#[derive(Clone, Copy, Debug)]
pub struct Prepared<const N: usize> {
    /// `cols[j][i]` = −(entry `(i, j)` of the matrix).
    cols: [[f64; N]; N],
    /// Per column: the rows whose entry is not zero (NaN and infinities included).
    masks: [u64; N],
    /// The elimination order: a permutation of `0..nf`, then the identity.
    order: [usize; N],
    /// Every entry finite.
    finite: bool,
}

impl<const N: usize> Prepared<N> {
    /// `a`, to be eliminated in the order `order` (the identity where it is `None` or not a
    /// permutation of `0..nf` followed by `nf..N`).
    pub fn new(a: &Matrix<N>, nf: usize, order: Option<[usize; N]>) -> Self {
        const { assert!(N <= 64, "column patterns are 64-bit masks") };
        let nf = nf.min(N);
        let valid = |order: &[usize; N]| {
            let mut seen = 0u64;
            order.iter().enumerate().all(|(i, &o)| {
                let ok = o < N && seen & (1 << o) == 0 && (i < nf) == (o < nf);
                seen |= 1u64.checked_shl(o as u32).unwrap_or(0);
                ok
            })
        };
        let order = order.filter(valid).unwrap_or_else(identity);
        let a = &a.data.0;
        let mut cols = [[0.0; N]; N];
        let mut finite = true;
        for (col, src) in cols.iter_mut().zip(a) {
            for (v, &x) in col.iter_mut().zip(src) {
                *v = -x;
                finite &= x.is_finite();
            }
        }
        let mut masks = [0u64; N];
        for (mask, src) in masks.iter_mut().zip(a) {
            for (i, &x) in src.iter().enumerate() {
                *mask |= u64::from(x != 0.0) << i;
            }
        }
        Self {
            cols,
            masks,
            order,
            finite,
        }
    }
}

/// An LU decomposition with partial pivoting of a small matrix (right-looking, in place, the
/// pivots' rows and columns found through index lists instead of moved), that uses the
/// matrix's zeros. With `nf` feedback components the matrix `W = I/(γh) − J` has zero entries
/// in its trailing columns off the diagonal (quadratures), so only the leading `nf × nf` block
/// is factored and the trailing rows are solved by substitution. The leading block's columns
/// are eliminated in an order the system chooses
/// ([`Dynamics::elimination_order`](super::Dynamics::elimination_order)), each on the largest
/// entry among the rows not yet used (partial pivoting, the diagonal kept on a tie); where
/// the order keeps the factors sparse (the vehicle's fast actuator states first: each couples
/// to the body through a few entries only), the elimination and the substitutions run over
/// each column's nonzero entries alone (its bit mask, with the fill-in added as it appears).
/// Skipping zeros is exact: the same products are formed, only those that would subtract
/// zero are not. A leading block of at most 4 states (`SMALL`; the actuator's 3) is relabelled
/// once factored and solved whole, its unknowns in registers: there the masks' bookkeeping
/// and the indirect, store-bound substitutions cost more than the few products they skip.
/// Hand-written because nalgebra's generic `lu()` on `Const<N>` needs type-level bounds that
/// would leak into every signature here, and it uses none of that structure.
#[derive(Clone, Copy, Debug)]
pub struct Lu<const N: usize> {
    /// `cols[j][i]` = entry (i, j) of the factors: the multipliers of L in the rows eliminated
    /// by column `j`'s pivot, U in its pivot row and the rows pivoted before, the reciprocal
    /// of the pivot at the pivot; trailing rows hold the matrix's own entries (and the
    /// reciprocal of their diagonal).
    cols: [[f64; N]; N],
    /// Step `k` eliminates column `order[k]` on row `pivot[k]`.
    order: [usize; N],
    pivot: [usize; N],
    /// Per step `k`: the rows its multipliers eliminate (L).
    lower: [u64; N],
    /// Per step `k`: the rows pivoted before it, and the trailing rows, whose entry in its
    /// column may be nonzero (U, and the trailing rows' substitution).
    upper: [u64; N],
    nf: usize,
    /// The leading block is small ([`SMALL`]) and stored relabelled
    /// ([`Lu::relabel_small`]): solved in registers, without the masks.
    small: bool,
}

/// The largest leading block solved in registers: a dense block this small is solved faster
/// whole than through its pattern (a fifth of a 3-state system's step, measured).
const SMALL: usize = 4;

impl<const N: usize> Lu<N> {
    /// Factor `a`; `None` if it is singular (a zero or non-finite pivot) or not finite.
    pub fn factor(a: Matrix<N>) -> Option<Self> {
        Self::factor_block(a, N)
    }

    /// Factor `a` whose columns `nf..N` are zero off the diagonal.
    pub fn factor_block(a: Matrix<N>, nf: usize) -> Option<Self> {
        Self::factor_ordered(a, nf, &identity())
    }

    /// Factor `a` whose columns `nf..N` are zero off the diagonal, eliminating the leading
    /// components in the order `order` (a permutation of `0..nf` in its first `nf` entries and
    /// the identity after; anything else is taken as the identity).
    pub fn factor_ordered(a: Matrix<N>, nf: usize, order: &[usize; N]) -> Option<Self> {
        // `a` = 0·I − (−a).
        Self::factor_shifted(&Prepared::new(&(-a), nf, Some(*order)), 0.0, nf)
    }

    /// Factor `shift · I − J` (the integrator's `W`, with `shift = 1/(γh)`) for `J` prepared
    /// once per step ([`Prepared`]), its columns `nf..N` zero off the diagonal.
    #[inline]
    pub fn factor_shifted(jac: &Prepared<N>, shift: f64, nf: usize) -> Option<Self> {
        let mut lu = Self::empty();
        lu.refactor_shifted(jac, shift, nf).then_some(lu)
    }

    /// A decomposition of nothing, to be filled by [`Lu::refactor_shifted`].
    pub fn empty() -> Self {
        Self {
            cols: [[0.0; N]; N],
            order: identity(),
            pivot: identity(),
            lower: [0; N],
            upper: [0; N],
            nf: 0,
            small: false,
        }
    }

    /// [`Lu::factor_shifted`] in place (the integrator refactors one buffer at every step size
    /// it tries); `false` if the matrix is singular or not finite, the buffer then unusable
    /// until refactored.
    #[inline]
    pub fn refactor_shifted(&mut self, jac: &Prepared<N>, shift: f64, nf: usize) -> bool {
        if !jac.finite || !shift.is_finite() {
            return false;
        }
        self.cols = jac.cols;
        let mut masks = jac.masks;
        for (j, (col, mask)) in self.cols.iter_mut().zip(&mut masks).enumerate() {
            col[j] += shift;
            *mask |= 1 << j;
        }
        self.order = jac.order;
        self.factor_in_place(masks, nf)
    }

    /// Factor `self.cols` (nonzero rows `masks`) in place, eliminating its leading columns in
    /// the order `self.order`.
    #[inline]
    fn factor_in_place(&mut self, mut masks: [u64; N], nf: usize) -> bool {
        let nf = nf.min(N);
        self.nf = nf;
        let order = self.order;
        let cols = &mut self.cols;
        let leading = range(0, nf);
        let mut free = leading;
        let pivot = &mut self.pivot;
        let lower = &mut self.lower;
        let upper = &mut self.upper;
        for k in 0..nf {
            let c = order[k];
            let cand = masks[c] & free;
            // Partial pivoting: the largest entry among the free rows, the diagonal on a tie
            // (then the first in the rows' order).
            let (mut r, mut max) = if cand & (1 << c) != 0 {
                (c, cols[c][c].abs())
            } else {
                (c, 0.0)
            };
            each::<N>(cand, |i| {
                let v = cols[c][i].abs();
                if v > max {
                    max = v;
                    r = i;
                }
            });
            if max == 0.0 || !max.is_finite() {
                return false;
            }
            upper[k] = masks[c] & !free;
            free &= !(1 << r);
            pivot[k] = r;
            let inv_pivot = 1.0 / cols[c][r];
            cols[c][r] = inv_pivot;
            let below = cand & !(1 << r);
            lower[k] = below;
            if below == 0 {
                continue;
            }
            // The multipliers, also kept aside (reading them back from the column just
            // written would stall on the stores).
            let mut mult = [0.0; N];
            each::<N>(below, |i| {
                let m = cols[c][i] * inv_pivot;
                cols[c][i] = m;
                mult[i] = m;
            });
            for &c2 in &order[k + 1..nf] {
                let col = &mut cols[c2];
                let u = col[r];
                if u != 0.0 {
                    each::<N>(below, |i| col[i] -= mult[i] * u);
                    masks[c2] |= below;
                }
            }
        }
        for (i, col) in cols.iter_mut().enumerate().skip(nf) {
            let d = col[i];
            if d == 0.0 || !d.is_finite() {
                return false;
            }
            col[i] = 1.0 / d;
        }
        self.small = nf <= SMALL;
        if self.small {
            self.relabel_small();
        }
        true
    }

    /// Relabel the factors of a small leading block for [`Lu::solve_small`]: the pivot row of
    /// step `m` becomes row `m` and the column eliminated at step `j` column `j`, so that
    /// `cols[j][m]` holds L (`j < m`), the reciprocal pivot (`j = m`) and U (`j > m`) of the
    /// block, and `cols[j][i]` for a trailing row `i` its entry in that column. The solve then
    /// forms the same products in the same order as the masked one, and also the products with
    /// the block's zeros, which change no value (at most the sign of a zero).
    fn relabel_small(&mut self) {
        let nf = self.nf;
        let old = self.cols;
        for j in 0..nf {
            let src = &old[self.order[j]];
            let dst = &mut self.cols[j];
            for m in 0..nf {
                dst[m] = src[self.pivot[m]];
            }
            dst[nf..].copy_from_slice(&src[nf..]);
        }
    }

    /// [`Lu::solve`] for a small leading block (relabelled): its unknowns in registers, loops
    /// of constant length.
    #[inline(always)]
    fn solve_small(&self, b: &[f64; N]) -> Vector<N> {
        let nf = self.nf;
        let c = &self.cols;
        let mut y = [0.0; SMALL];
        for m in 0..SMALL.min(N) {
            if m < nf {
                let mut s = b[self.pivot[m]];
                for j in 0..m {
                    s -= c[j][m] * y[j];
                }
                y[m] = s;
            }
        }
        for m in (0..SMALL.min(N)).rev() {
            if m < nf {
                let mut s = y[m];
                for j in (m + 1..SMALL.min(N)).rev() {
                    if j < nf {
                        s -= c[j][m] * y[j];
                    }
                }
                y[m] = s * c[m][m];
            }
        }
        let mut x = [0.0; N];
        for m in 0..SMALL.min(N) {
            if m < nf {
                x[self.order[m]] = y[m];
            }
        }
        for i in nf..N {
            let mut s = b[i];
            for j in (0..SMALL.min(N)).rev() {
                if j < nf {
                    s -= c[j][i] * y[j];
                }
            }
            x[i] = s * c[i][i];
        }
        Vector::<N>::from(x)
    }

    /// Solve `A x = b`.
    #[inline(always)]
    pub fn solve(&self, b: Vector<N>) -> Vector<N> {
        if self.small {
            return self.solve_small(arr(&b));
        }
        let nf = self.nf;
        // z: by rows, the right-hand side as it is eliminated.
        let mut z = *arr(&b);
        for k in 0..nf {
            let col = &self.cols[self.order[k]];
            let zr = z[self.pivot[k]];
            each::<N>(self.lower[k], |i| z[i] -= col[i] * zr);
        }
        let mut x = [0.0; N];
        for k in (0..nf).rev() {
            let c = self.order[k];
            let col = &self.cols[c];
            let xc = z[self.pivot[k]] * col[self.pivot[k]];
            x[c] = xc;
            each::<N>(self.upper[k], |i| z[i] -= col[i] * xc);
        }
        for i in nf..N {
            x[i] = z[i] * self.cols[i][i];
        }
        Vector::<N>::from(x)
    }
}
