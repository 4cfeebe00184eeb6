//! Tridiagonal solves: complex LU with partial pivoting (LAPACK `gtsv`'s algorithm) for
//! the response, and a real Sturm count for Wittrick–Williams.

use num_complex::Complex64 as C;

/// Solve `A x = b` for tridiagonal `A` (sub-diagonal `dl`, diagonal `d`, super-diagonal
/// `du`), overwriting `b` with x. Partial pivoting keeps it stable for the indefinite
/// dynamic stiffness between resonances. Returns false if A is singular.
pub fn solve_complex(dl: &mut [C], d: &mut [C], du: &mut [C], b: &mut [C]) -> bool {
    let mut du2 = Vec::new();
    solve_complex_with(dl, d, du, b, &mut du2)
}

/// Largest multiplier (1-norm ratio) the unpivoted [`solve_twisted`] accepts.
const MAX_MULTIPLIER: f64 = 16.0;

/// Solve `A x = b` like [`solve_complex_with`], eliminating from both ends towards the
/// middle row at once ("twisted" factorisation): the two recurrences are independent,
/// so the processor overlaps their latency (each row waits on a complex reciprocal of
/// the previous pivot). No pivoting: if an entry to eliminate exceeds
/// [`MAX_MULTIPLIER`] times its pivot (in 1-norm), it gives up and leaves the system
/// untouched, and the caller uses the pivoted solve. `work` is scratch space.
/// Returns None when it gave up, else whether the solution is finite (in `b`).
pub fn solve_twisted(dl: &[C], d: &[C], du: &[C], b: &mut [C], work: &mut Vec<C>) -> Option<bool> {
    let n = d.len();
    if n < 4 {
        return None;
    }
    let m = n / 2;
    // work: reciprocal pivots (n), then the eliminated right-hand side (n). Every entry
    // read below is written first, so what an earlier solve left there is harmless.
    if work.len() < 2 * n {
        work.resize(2 * n, C::new(0.0, 0.0));
    }
    let (inv, y) = work[..2 * n].split_at_mut(n);
    // Multipliers up to 16 bound the growth of the factors (|L| |U| ≤ 17 max |A| per
    // row), so the solve stays backward stable: a free end's first pivot is about the
    // size of its coupling, which is no reason to pivot.
    let fits = |pivot: C, entry: C| entry.l1_norm() <= MAX_MULTIPLIER * pivot.l1_norm();
    // Top rows 0..m downwards, bottom rows n−1..m+1 upwards.
    let mut r = d[0];
    y[0] = b[0];
    let mut s = d[n - 1];
    y[n - 1] = b[n - 1];
    let steps = (m - 1).max(n - 2 - m);
    for k in 1..=steps {
        if k < m {
            let i = k;
            if !fits(r, dl[i - 1]) {
                return None;
            }
            // r ← d − dl du / r as d − (dl du r̄) / |r|²: the product is formed while
            // 1/|r|² is, so the chain from pivot to pivot is one division deep.
            let scale = 1.0 / r.norm_sqr();
            let ri = r.conj() * scale;
            inv[i - 1] = ri;
            let f = dl[i - 1] * ri;
            let across = dl[i - 1] * du[i - 1] * r.conj();
            r = d[i] - across * scale;
            y[i] = b[i] - f * y[i - 1];
        }
        if k <= n - 2 - m {
            let i = n - 1 - k;
            if !fits(s, du[i]) {
                return None;
            }
            let scale = 1.0 / s.norm_sqr();
            let si = s.conj() * scale;
            inv[i + 1] = si;
            let g = du[i] * si;
            let across = du[i] * dl[i] * s.conj();
            s = d[i] - across * scale;
            y[i] = b[i] - g * y[i + 1];
        }
    }
    // The middle row m meets both eliminations.
    if !fits(r, dl[m - 1]) || !fits(s, du[m]) {
        return None;
    }
    let (ri, si) = (r.inv(), s.inv());
    inv[m - 1] = ri;
    inv[m + 1] = si;
    let (f, g) = (dl[m - 1] * ri, du[m] * si);
    let gamma = d[m] - f * du[m - 1] - g * dl[m];
    if gamma == C::new(0.0, 0.0) {
        return None;
    }
    b[m] = (b[m] - f * y[m - 1] - g * y[m + 1]) * gamma.inv();
    // Back substitution outwards from the middle, both halves at once: each is a chain
    // of dependent multiply-subtracts, and two independent chains overlap.
    for k in 1..=m.max(n - 1 - m) {
        if k <= m {
            let i = m - k;
            b[i] = (y[i] - du[i] * b[i + 1]) * inv[i];
        }
        if k < n - m {
            let i = m + k;
            b[i] = (y[i] - dl[i - 1] * b[i - 1]) * inv[i];
        }
    }
    Some(b.iter().all(|x| x.is_finite()))
}

/// [`solve_complex`] with the fill-in buffer supplied (reused between solves).
pub fn solve_complex_with(
    dl: &mut [C],
    d: &mut [C],
    du: &mut [C],
    b: &mut [C],
    du2: &mut Vec<C>,
) -> bool {
    let n = d.len();
    if n == 0 {
        return true;
    }
    // du2 holds the second super-diagonal created by row swaps (zero where none was);
    // d ends holding the reciprocals of the pivots, so each row costs one reciprocal,
    // not two complex divisions.
    du2.resize(n, C::new(0.0, 0.0));
    let zero = C::new(0.0, 0.0);
    for i in 0..n - 1 {
        if d[i].l1_norm() >= dl[i].l1_norm() {
            if d[i] == zero {
                return false;
            }
            let inv = d[i].inv();
            let f = dl[i] * inv;
            d[i] = inv;
            d[i + 1] -= f * du[i];
            b[i + 1] -= f * b[i];
            dl[i] = zero;
            du2[i] = zero;
        } else {
            let inv = dl[i].inv();
            let f = d[i] * inv;
            d[i] = inv;
            let t = d[i + 1];
            d[i + 1] = du[i] - f * t;
            if i + 1 < n - 1 {
                du2[i] = du[i + 1];
                du[i + 1] = -f * du2[i];
            } else {
                du2[i] = zero;
            }
            du[i] = t;
            let bt = b[i];
            b[i] = b[i + 1];
            b[i + 1] = bt - f * b[i + 1];
        }
    }
    if d[n - 1] == zero {
        return false;
    }
    b[n - 1] *= d[n - 1].inv();
    if n > 1 {
        b[n - 2] = (b[n - 2] - du[n - 2] * b[n - 1]) * d[n - 2];
    }
    for i in (0..n.saturating_sub(2)).rev() {
        b[i] = (b[i] - du[i] * b[i + 1] - du2[i] * b[i + 2]) * d[i];
    }
    b.iter().all(|x| x.is_finite())
}

/// The negative eigenvalues of the real symmetric tridiagonal matrix with diagonal `d`
/// and off-diagonal `e` (`e[i]` couples i and i+1), counted as the negative pivots of
/// its twisted factorisation (Sylvester's law of inertia: eliminating from both ends
/// towards the middle row is a congruence too, and its pivots' product is the
/// determinant); and, when the entries depend on a parameter with derivatives
/// `(dd, de)`, the slope of `ln |det|` in it: each pivot's recurrence
/// `pᵢ = dᵢ − eᵢ₋₁²/pᵢ₋₁` (from the top; from the bottom with the coupling above)
/// differentiated, `d ln|det| = Σ pᵢ'/pᵢ`. The two recurrences are independent, so the
/// processor overlaps their divisions, the critical path of one.
pub fn inertia_slope(d: &[f64], e: &[f64], dd: &[f64], de: &[f64]) -> (usize, f64) {
    let n = d.len();
    if n == 0 {
        return (0, 0.0);
    }
    let m = n / 2;
    // A zero pivot is taken as a tiny negative one (the matrix just below singular).
    let nonzero = |pivot: f64, scale: f64| {
        if pivot == 0.0 {
            -f64::EPSILON * scale.max(f64::MIN_POSITIVE)
        } else {
            pivot
        }
    };
    let mut count = 0;
    let mut slope = 0.0;
    // Row i's pivot from `state`, the reciprocal and derivative of the pivot of the row
    // eliminated before it (zeros at an end), and its coupling `(off, doff)` to that
    // row; `state` becomes row i's.
    let mut pivot_row = |i: usize, (off, doff): (f64, f64), state: &mut (f64, f64)| {
        let (inv, dp) = *state;
        let ratio = off * inv;
        let dpivot = dd[i] - 2.0 * ratio * doff + ratio * ratio * dp;
        let pivot = nonzero(d[i] - off * off * inv, d[i].abs() + off.abs());
        count += usize::from(pivot < 0.0);
        *state = (1.0 / pivot, dpivot);
        slope += dpivot * state.0;
    };
    let (mut top, mut bottom) = ((0.0, 0.0), (0.0, 0.0));
    for k in 0..m.max(n - 1 - m) {
        if k < m {
            let coupling = if k == 0 {
                (0.0, 0.0)
            } else {
                (e[k - 1], de[k - 1])
            };
            pivot_row(k, coupling, &mut top);
        }
        if k < n - 1 - m {
            let i = n - 1 - k;
            let coupling = if k == 0 { (0.0, 0.0) } else { (e[i], de[i]) };
            pivot_row(i, coupling, &mut bottom);
        }
    }
    let ((top_inv, top_dp), (bottom_inv, bottom_dp)) = (top, bottom);
    // The middle row, with both eliminations' fill.
    let (below, dbelow) = if m > 0 {
        (e[m - 1], de[m - 1])
    } else {
        (0.0, 0.0)
    };
    let (above, dabove) = if m + 1 < n { (e[m], de[m]) } else { (0.0, 0.0) };
    let (rb, ra) = (below * top_inv, above * bottom_inv);
    let dpivot =
        dd[m] - 2.0 * rb * dbelow + rb * rb * top_dp - 2.0 * ra * dabove + ra * ra * bottom_dp;
    let pivot = nonzero(
        d[m] - below * below * top_inv - above * above * bottom_inv,
        d[m].abs() + below.abs() + above.abs(),
    );
    count += usize::from(pivot < 0.0);
    slope += dpivot / pivot;
    (count, slope)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};
    use rand::{Rng, SeedableRng, rngs::StdRng};

    /// The tridiagonal matrix with sub-, main and super-diagonal `dl`, `d`, `du` as a
    /// dense one.
    fn dense<T: nalgebra::ComplexField + Copy>(dl: &[T], d: &[T], du: &[T]) -> DMatrix<T> {
        let n = d.len();
        let mut a = DMatrix::<T>::zeros(n, n);
        for i in 0..n {
            a[(i, i)] = d[i];
            if i + 1 < n {
                a[(i + 1, i)] = dl[i];
                a[(i, i + 1)] = du[i];
            }
        }
        a
    }

    /// The tridiagonal system solved by nalgebra's dense LU.
    fn dense_solve(dl: &[C], d: &[C], du: &[C], b: &[C]) -> DVector<C> {
        dense(dl, d, du)
            .lu()
            .solve(&DVector::from_vec(b.to_vec()))
            .unwrap()
    }

    #[test]
    fn complex_solve_matches_dense_lu_on_random_systems() {
        let mut rng = StdRng::seed_from_u64(7);
        for n in [1usize, 2, 3, 10, 57] {
            let r =
                |rng: &mut StdRng| C::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            let dl: Vec<C> = (0..n).map(|_| r(&mut rng)).collect();
            let d: Vec<C> = (0..n).map(|_| r(&mut rng) * 0.1).collect(); // weak diagonal: pivots
            let du: Vec<C> = (0..n).map(|_| r(&mut rng)).collect();
            let b: Vec<C> = (0..n).map(|_| r(&mut rng)).collect();
            let want = dense_solve(&dl, &d, &du, &b);
            let (mut dl2, mut d2, mut du2, mut x) = (dl.clone(), d.clone(), du.clone(), b.clone());
            assert!(solve_complex(&mut dl2, &mut d2, &mut du2, &mut x));
            for i in 0..n {
                assert!(
                    (x[i] - want[i]).norm() < 1e-9 * (1.0 + want[i].norm()),
                    "n={n} i={i}"
                );
            }
        }
    }

    #[test]
    fn twisted_solve_matches_dense_lu_or_gives_up_untouched() {
        let mut rng = StdRng::seed_from_u64(17);
        let r = |rng: &mut StdRng| C::new(rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
        let (mut solved, mut refused) = (0, 0);
        for trial in 0..200 {
            let n = [4usize, 5, 6, 7, 10, 57, 300][trial % 7];
            // From strongly diagonal (always solved) to weak diagonals (often refused).
            let weight = [4.0, 2.0, 1.0, 0.1][trial % 4];
            let dl: Vec<C> = (0..n - 1).map(|_| r(&mut rng)).collect();
            let d: Vec<C> = (0..n)
                .map(|_| r(&mut rng) * weight + 2.0 * weight)
                .collect();
            let du: Vec<C> = (0..n - 1).map(|_| r(&mut rng)).collect();
            let b: Vec<C> = (0..n).map(|_| r(&mut rng)).collect();
            let want = dense_solve(&dl, &d, &du, &b);
            let mut x = b.clone();
            match solve_twisted(&dl, &d, &du, &mut x, &mut Vec::new()) {
                Some(finite) => {
                    assert!(finite);
                    solved += 1;
                    let scale = want.iter().map(|v| v.norm()).fold(1.0, f64::max);
                    for i in 0..n {
                        assert!(
                            (x[i] - want[i]).norm() < 1e-10 * scale,
                            "n={n} w={weight} i={i}: {} vs {}",
                            x[i],
                            want[i]
                        );
                    }
                }
                None => {
                    refused += 1;
                    assert_eq!(x, b, "a refused solve leaves b as it was");
                }
            }
        }
        assert!(
            solved > 100 && refused > 0,
            "solved {solved}, refused {refused}"
        );
        // A zero first pivot is refused.
        let (dl, du) = (vec![C::new(1.0, 0.0); 3], vec![C::new(1.0, 0.0); 3]);
        let mut d = vec![C::new(2.0, 0.0); 4];
        d[0] = C::new(0.0, 0.0);
        let mut b = vec![C::new(1.0, 0.0); 4];
        assert_eq!(solve_twisted(&dl, &d, &du, &mut b, &mut Vec::new()), None);
    }

    #[test]
    fn inertia_slope_is_the_derivative_of_the_log_determinant() {
        let mut rng = StdRng::seed_from_u64(11);
        for n in [1usize, 2, 3, 4, 5, 30, 31] {
            let v = |rng: &mut StdRng, k: usize| -> Vec<f64> {
                (0..k).map(|_| rng.random_range(-1.0..1.0)).collect()
            };
            let (d0, d1) = (v(&mut rng, n), v(&mut rng, n));
            let (e0, e1) = (v(&mut rng, n - 1), v(&mut rng, n - 1));
            let at = |t: f64| -> (Vec<f64>, Vec<f64>) {
                (
                    d0.iter().zip(&d1).map(|(a, b)| a + t * b).collect(),
                    e0.iter().zip(&e1).map(|(a, b)| a + t * b).collect(),
                )
            };
            let (d, e) = at(0.0);
            let slope = inertia_slope(&d, &e, &d1, &e1).1;
            let h = 1e-6;
            let ln = |t: f64| {
                let (d, e) = at(t);
                dense(&e, &d, &e).determinant().abs().ln()
            };
            let fd = (ln(h) - ln(-h)) / (2.0 * h);
            assert!(
                (slope - fd).abs() <= 1e-5 * (1.0 + fd.abs()),
                "n={n}: {slope} vs {fd}"
            );
        }
    }

    #[test]
    fn negative_count_matches_dense_eigenvalues() {
        let mut rng = StdRng::seed_from_u64(11);
        for n in [1usize, 2, 3, 4, 5, 30, 31] {
            let d: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
            let e: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let want = dense(&e, &d, &e)
                .symmetric_eigen()
                .eigenvalues
                .iter()
                .filter(|&&l| l < 0.0)
                .count();
            let zeros = vec![0.0; n];
            assert_eq!(inertia_slope(&d, &e, &zeros, &zeros).0, want, "n={n}");
        }
    }
}

/// A real block-tridiagonal matrix of 2×2 blocks (row-major `[a, b, c, d]`), solved by
/// block elimination without pivoting. Newton's Jacobian of the self-consistent damping
/// has this shape (a complex tridiagonal matrix in real form plus, per element, the
/// real-linear derivative of its amplitude); its steps are trials that the caller
/// accepts only when they lower the residual, so the speed of an unpivoted solve (a
/// third of a pivoting banded LU's work) is worth more than pivoting's insurance, and a
/// vanishing pivot block is reported as singular.
#[derive(Debug, Clone, Default)]
pub struct BlockTridiag {
    /// Block (p, p − 1); unused at p = 0.
    lower: Vec<[f64; 4]>,
    /// Block (p, p).
    diag: Vec<[f64; 4]>,
    /// Block (p, p + 1); unused at the last p.
    upper: Vec<[f64; 4]>,
}

fn mul(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    [
        a[0] * b[0] + a[1] * b[2],
        a[0] * b[1] + a[1] * b[3],
        a[2] * b[0] + a[3] * b[2],
        a[2] * b[1] + a[3] * b[3],
    ]
}

fn mul_vec(a: &[f64; 4], v: [f64; 2]) -> [f64; 2] {
    [a[0] * v[0] + a[1] * v[1], a[2] * v[0] + a[3] * v[1]]
}

impl BlockTridiag {
    /// Reset to the zero matrix of n × n blocks, keeping the allocations (the tests'
    /// way in; the solver assembles with [`Self::resize_stale`] and [`Self::link`]).
    #[cfg(test)]
    pub fn reset(&mut self, n: usize) {
        for v in [&mut self.lower, &mut self.diag, &mut self.upper] {
            v.clear();
            v.resize(n, [0.0; 4]);
        }
    }

    /// Size to n × n blocks, keeping the allocations and whatever the blocks hold: for
    /// assemblies that write every block with [`Self::link`] (and zero the first
    /// diagonal block) before adding to it.
    pub fn resize_stale(&mut self, n: usize) {
        for v in [&mut self.lower, &mut self.diag, &mut self.upper] {
            v.resize(n, [0.0; 4]);
        }
    }

    /// A coupling between unknowns p and p + 1, for assemblies that run up the band:
    /// adds `pp` to block (p, p), sets (p, p + 1) to `pq`, (p + 1, p) to `qp` and the
    /// diagonal block (p + 1, p + 1) to `qq` (the first write it gets).
    #[inline]
    pub fn link(&mut self, p: usize, pp: [f64; 4], pq: [f64; 4], qp: [f64; 4], qq: [f64; 4]) {
        let d = &mut self.diag[p];
        for k in 0..4 {
            d[k] += pp[k];
        }
        self.upper[p] = pq;
        self.lower[p + 1] = qp;
        self.diag[p + 1] = qq;
    }

    /// Set block (p, p) to zero.
    pub fn zero_diag(&mut self, p: usize) {
        self.diag[p] = [0.0; 4];
    }

    /// Add `v` at entry (i, j) of block (p, q), |p − q| ≤ 1.
    #[inline]
    pub fn add(&mut self, p: usize, q: usize, i: usize, j: usize, v: f64) {
        let block = if q == p {
            &mut self.diag[p]
        } else if q + 1 == p {
            &mut self.lower[p]
        } else {
            debug_assert_eq!(q, p + 1, "block ({p},{q}) outside the band");
            &mut self.upper[p]
        };
        block[2 * i + j] += v;
    }

    /// Add the real form `[[re, −im], [im, re]]` of the complex number `a` at block (p, q).
    #[inline]
    pub fn add_complex(&mut self, p: usize, q: usize, a: C) {
        self.add(p, q, 0, 0, a.re);
        self.add(p, q, 0, 1, -a.im);
        self.add(p, q, 1, 0, a.im);
        self.add(p, q, 1, 1, a.re);
    }

    /// Make block row p the identity (a prescribed unknown).
    pub fn identity_row(&mut self, p: usize) {
        self.lower[p] = [0.0; 4];
        self.upper[p] = [0.0; 4];
        self.diag[p] = [1.0, 0.0, 0.0, 1.0];
    }

    /// Solve `A x = b` in place (`b` holds pairs, becomes x; A is overwritten); false if
    /// a pivot block is singular or the result is not finite.
    ///
    /// Block elimination from both ends towards the middle row at once, like
    /// [`solve_twisted`]: each row waits on the inverse of the pivot block before it, so
    /// one recurrence is a chain of latencies, and two independent ones overlap.
    pub fn solve(&mut self, b: &mut [[f64; 2]]) -> bool {
        let n = self.diag.len();
        debug_assert_eq!(b.len(), n);
        if n == 0 {
            return true;
        }
        let m = n / 2;
        // Rows 0..m downwards: upper[p] becomes G = D⁻¹U and b[p] its y. Rows n−1..m+1
        // upwards: lower[p] becomes H = D⁻¹L (the coupling below) and b[p] its z.
        let (top, bottom) = (m, n - 1 - m);
        // Each chain carries its last row's pivot as adj(D) F and 1/det D (see `Pivot`).
        let (mut above, mut below): (Option<Pivot>, Option<Pivot>) = (None, None);
        for k in 0..top.max(bottom) {
            if k < top {
                let p = k;
                let done = above.map(|prev| (&self.lower[p], prev));
                let Some(row) = pivot_row(self.diag[p], b[p], &self.upper[p], done) else {
                    return false;
                };
                (self.upper[p], b[p]) = (row.factor(), row.y);
                above = Some(row);
            }
            if k < bottom {
                let p = n - 1 - k;
                let done = below.map(|prev| (&self.upper[p], prev));
                let Some(row) = pivot_row(self.diag[p], b[p], &self.lower[p], done) else {
                    return false;
                };
                (self.lower[p], b[p]) = (row.factor(), row.y);
                below = Some(row);
            }
        }
        // The middle row meets both eliminations.
        let (mut d, mut r) = (self.diag[m], b[m]);
        if let Some(prev) = above {
            fold_in(&mut d, &mut r, &self.lower[m], prev);
        }
        if let Some(prev) = below {
            fold_in(&mut d, &mut r, &self.upper[m], prev);
        }
        let Some(inv) = inverse(&d) else {
            return false;
        };
        b[m] = mul_vec(&inv, r);
        // Outwards from the middle, both halves at once (two chains overlap).
        for k in 1..=m.max(n - 1 - m) {
            if k <= m {
                let p = m - k;
                let gx = mul_vec(&self.upper[p], b[p + 1]);
                b[p] = [b[p][0] - gx[0], b[p][1] - gx[1]];
            }
            if k < n - m {
                let p = m + k;
                let hx = mul_vec(&self.lower[p], b[p - 1]);
                b[p] = [b[p][0] - hx[0], b[p][1] - hx[1]];
            }
        }
        b.iter().all(|v| v[0].is_finite() && v[1].is_finite())
    }
}

/// An eliminated row's pivot block D and its factor `F = D⁻¹ X` (X its coupling to the
/// row not yet eliminated), kept as `adj(D) X` and `1/det D`: the next row's
/// `C F = (C adj(D) X) / det D` is then formed while the reciprocal is, and the chain
/// from pivot to pivot is one division deep instead of a division then two products.
#[derive(Clone, Copy)]
struct Pivot {
    adj_far: [f64; 4],
    rdet: f64,
    /// The row's eliminated right-hand side, `D⁻¹ r`.
    y: [f64; 2],
}

impl Pivot {
    /// `F = D⁻¹ X`, stored for the back substitution.
    fn factor(&self) -> [f64; 4] {
        self.adj_far.map(|v| v * self.rdet)
    }
}

/// A row of a block elimination: fold in its coupling to the row already eliminated
/// (`done`: the coupling and that row's pivot), then scale its
/// coupling to the row not yet eliminated (`far`) and its right-hand side by the inverse
/// of its pivot block. None if that block is singular. Forced inline: it runs once per
/// row of every Newton step, and as a call its blocks went by pointer through memory.
#[inline(always)]
fn pivot_row(
    mut d: [f64; 4],
    mut r: [f64; 2],
    far: &[f64; 4],
    done: Option<(&[f64; 4], Pivot)>,
) -> Option<Pivot> {
    if let Some((c, prev)) = done {
        fold_in(&mut d, &mut r, c, prev);
    }
    let (adj, rdet) = adjugate(&d)?;
    let ar = mul_vec(&adj, r);
    Some(Pivot {
        adj_far: mul(&adj, far),
        rdet,
        y: [ar[0] * rdet, ar[1] * rdet],
    })
}

/// `d −= c F` and `r −= c y`: a row's pivot block and right-hand side after eliminating
/// its coupling `c` to the row of pivot `prev` (factor F, right-hand side y).
#[inline(always)]
fn fold_in(d: &mut [f64; 4], r: &mut [f64; 2], c: &[f64; 4], prev: Pivot) {
    let cf = mul(c, &prev.adj_far);
    for k in 0..4 {
        d[k] -= cf[k] * prev.rdet;
    }
    let cy = mul_vec(c, prev.y);
    *r = [r[0] - cy[0], r[1] - cy[1]];
}

/// The adjugate of a 2×2 block and the reciprocal of its determinant (their product is
/// the inverse), None if it is singular or not finite.
#[inline(always)]
fn adjugate(d: &[f64; 4]) -> Option<([f64; 4], f64)> {
    let det = d[0] * d[3] - d[1] * d[2];
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    Some(([d[3], -d[1], -d[2], d[0]], 1.0 / det))
}

/// The inverse of a 2×2 block, None if it is singular or not finite.
fn inverse(d: &[f64; 4]) -> Option<[f64; 4]> {
    let (adj, rdet) = adjugate(d)?;
    Some(adj.map(|v| v * rdet))
}

#[cfg(test)]
mod block_tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};
    use rand::{Rng, SeedableRng, rngs::StdRng};

    #[test]
    fn block_solve_matches_dense_lu_on_random_systems() {
        let mut rng = StdRng::seed_from_u64(5);
        for n in [1usize, 2, 3, 5, 8, 40, 300, 301] {
            let mut dense = DMatrix::<f64>::zeros(2 * n, 2 * n);
            let mut blocks = BlockTridiag::default();
            blocks.reset(n);
            for p in 0..n {
                for q in p.saturating_sub(1)..=(p + 1).min(n - 1) {
                    for i in 0..2 {
                        for j in 0..2 {
                            // Dynamic-stiffness-like: a strong diagonal block.
                            let scale = if p == q { 4.0 } else { 1.0 };
                            let v = rng.random_range(-1.0..1.0) * scale
                                + if p == q && i == j { 3.0 } else { 0.0 };
                            dense[(2 * p + i, 2 * q + j)] += v;
                            blocks.add(p, q, i, j, v);
                        }
                    }
                }
            }
            if n > 1 {
                blocks.identity_row(n - 1);
                for c in 0..2 * n {
                    dense[(2 * n - 2, c)] = 0.0;
                    dense[(2 * n - 1, c)] = 0.0;
                }
                dense[(2 * n - 2, 2 * n - 2)] = 1.0;
                dense[(2 * n - 1, 2 * n - 1)] = 1.0;
            }
            let b: Vec<f64> = (0..2 * n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let want = dense.lu().solve(&DVector::from_vec(b.clone())).unwrap();
            let mut x: Vec<[f64; 2]> = b.chunks(2).map(|c| [c[0], c[1]]).collect();
            assert!(blocks.solve(&mut x));
            for p in 0..n {
                for i in 0..2 {
                    let w = want[2 * p + i];
                    assert!((x[p][i] - w).abs() < 1e-9 * (1.0 + w.abs()), "n={n} p={p}");
                }
            }
        }
    }

    #[test]
    fn singular_block_pivot_is_reported() {
        let mut blocks = BlockTridiag::default();
        blocks.reset(2);
        blocks.add(0, 0, 0, 0, 1.0);
        blocks.add(1, 1, 0, 0, 1.0);
        blocks.add(1, 1, 1, 1, 1.0);
        let mut x = vec![[1.0, 1.0]; 2];
        assert!(!blocks.solve(&mut x));
    }
}
