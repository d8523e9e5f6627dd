//! The step's linear algebra: the Jacobian in the system's elimination order, and its
//! sparse LU decomposition.

use super::{Matrix, Vector, arr};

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
