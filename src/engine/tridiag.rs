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

/// `(negative eigenvalues, sign of det, ln |det|)` of the real symmetric tridiagonal
/// matrix with diagonal `d` and off-diagonal `e`, from its LDLᵀ pivots.
pub fn inertia(d: &[f64], e: &[f64]) -> (usize, f64, f64) {
    let mut count = 0;
    let mut sign = 1.0;
    let mut log = 0.0;
    // |det| as a running product, folded into `log` before it can leave the range of
    // doubles: one logarithm per ~1e150 instead of one per pivot.
    let mut product = 1.0f64;
    let mut pivot = 1.0;
    for i in 0..d.len() {
        let off = if i == 0 { 0.0 } else { e[i - 1] };
        pivot = d[i] - off * off / pivot;
        if pivot == 0.0 {
            pivot = -f64::EPSILON * (d[i].abs() + off.abs()).max(f64::MIN_POSITIVE);
        }
        if pivot < 0.0 {
            count += 1;
            sign = -sign;
        }
        let a = pivot.abs();
        if !(1e-150..=1e150).contains(&a) || !(1e-150..=1e150).contains(&product) {
            log += product.ln();
            product = 1.0;
            if !(1e-150..=1e150).contains(&a) {
                log += a.ln();
                continue;
            }
        }
        product *= a;
    }
    (count, sign, log + product.ln())
}

/// Number of negative eigenvalues of the real symmetric tridiagonal matrix with diagonal
/// `d` and off-diagonal `e` (`e[i]` couples i and i+1): the negative pivots of its LDLᵀ
/// factorisation (Sylvester's law of inertia).
pub fn negative_count(d: &[f64], e: &[f64]) -> usize {
    inertia(d, e).0
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{DMatrix, DVector};
    use rand::{Rng, SeedableRng, rngs::StdRng};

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
            let mut a = DMatrix::<C>::zeros(n, n);
            for i in 0..n {
                a[(i, i)] = d[i];
                if i + 1 < n {
                    a[(i + 1, i)] = dl[i];
                    a[(i, i + 1)] = du[i];
                }
            }
            let want = a.clone().lu().solve(&DVector::from_vec(b.clone())).unwrap();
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
    fn negative_count_matches_dense_eigenvalues() {
        let mut rng = StdRng::seed_from_u64(11);
        for n in [1usize, 4, 30] {
            let d: Vec<f64> = (0..n).map(|_| rng.random_range(-2.0..2.0)).collect();
            let e: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let mut a = DMatrix::<f64>::zeros(n, n);
            for i in 0..n {
                a[(i, i)] = d[i];
                if i + 1 < n {
                    a[(i + 1, i)] = e[i];
                    a[(i, i + 1)] = e[i];
                }
            }
            let want = a
                .symmetric_eigen()
                .eigenvalues
                .iter()
                .filter(|&&l| l < 0.0)
                .count();
            assert_eq!(negative_count(&d, &e), want, "n={n}");
        }
    }
}

/// A real banded matrix with `KL` sub- and `KU` super-diagonals (`W = 2 KL + KU + 1`
/// stored per row), factorised by Gaussian elimination with partial pivoting (LAPACK
/// `gbtf2`'s algorithm: the fill-in of row swaps widens the upper band to `KL + KU`).
pub struct Banded<const KL: usize, const KU: usize, const W: usize> {
    rows: Vec<[f64; W]>,
}

impl<const KL: usize, const KU: usize, const W: usize> Banded<KL, KU, W> {
    /// A zero n×n matrix.
    pub fn zeros(n: usize) -> Self {
        assert_eq!(W, 2 * KL + KU + 1, "W must be 2 KL + KU + 1");
        Banded {
            rows: vec![[0.0; W]; n],
        }
    }

    /// Add `v` to entry (i, j); |i − j| must be within the bands.
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        debug_assert!(j + KL >= i && j <= i + KU, "({i},{j}) outside the band");
        self.rows[i][j + KL - i] += v;
    }

    /// Reset to the zero n×n matrix, keeping the allocation.
    pub fn reset(&mut self, n: usize) {
        self.rows.clear();
        self.rows.resize(n, [0.0; W]);
    }

    /// Zero row i and put 1 on its diagonal.
    pub fn identity_row(&mut self, i: usize) {
        self.rows[i] = [0.0; W];
        self.rows[i][KL] = 1.0;
    }

    /// Solve `A x = b` in place (b becomes x, A its LU factors); false if A is singular.
    pub fn solve(&mut self, b: &mut [f64]) -> bool {
        let n = self.rows.len();
        // Row i holds columns i − KL ..= i + KL + KU at offsets 0 ..= W − 1.
        for k in 0..n {
            let last = (k + KL).min(n - 1);
            let mut p = k;
            let mut best = self.rows[k][KL].abs();
            for i in k + 1..=last {
                let v = self.rows[i][k + KL - i].abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if best == 0.0 || !best.is_finite() {
                return false;
            }
            let width = (k + KL + KU).min(n - 1) - k; // columns k ..= k + width
            if p != k {
                let shift = p - k;
                for t in 0..=width {
                    let a = self.rows[k][KL + t];
                    self.rows[k][KL + t] = self.rows[p][KL + t - shift];
                    self.rows[p][KL + t - shift] = a;
                }
                b.swap(k, p);
            }
            let pivot_row = self.rows[k];
            let pivot = pivot_row[KL];
            let bk = b[k];
            for (shift, (row, bi)) in self.rows[k + 1..=last]
                .iter_mut()
                .zip(&mut b[k + 1..=last])
                .enumerate()
            {
                let shift = shift + 1;
                let l = row[KL - shift] / pivot;
                if l == 0.0 {
                    continue;
                }
                row[KL - shift] = 0.0;
                for t in 1..=width {
                    row[KL + t - shift] -= l * pivot_row[KL + t];
                }
                *bi -= l * bk;
            }
        }
        for k in (0..n).rev() {
            let width = (k + KL + KU).min(n - 1) - k;
            let row = &self.rows[k];
            let mut s = b[k];
            for t in 1..=width {
                s -= row[KL + t] * b[k + t];
            }
            b[k] = s / row[KL];
        }
        b.iter().all(|v| v.is_finite())
    }
}

/// A real block-tridiagonal matrix of 2×2 blocks (row-major `[a, b, c, d]`), solved by
/// block elimination without pivoting. Newton's Jacobian of the self-consistent damping
/// has this shape (a complex tridiagonal matrix in real form plus, per element, the
/// real-linear derivative of its amplitude); its steps are trials that the caller
/// accepts only when they lower the residual, so the speed of an unpivoted solve (a
/// third of the banded LU's work) is worth more than pivoting's insurance, and a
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
    /// Reset to the zero matrix of n × n blocks, keeping the allocations.
    pub fn reset(&mut self, n: usize) {
        for v in [&mut self.lower, &mut self.diag, &mut self.upper] {
            v.clear();
            v.resize(n, [0.0; 4]);
        }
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
    pub fn solve(&mut self, b: &mut [[f64; 2]]) -> bool {
        let n = self.diag.len();
        debug_assert_eq!(b.len(), n);
        for p in 0..n {
            if p > 0 {
                // upper[p − 1] holds G = D⁻¹U of the previous row, b[p − 1] its y.
                let l = self.lower[p];
                let g = mul(&l, &self.upper[p - 1]);
                let ly = mul_vec(&l, b[p - 1]);
                let d = &mut self.diag[p];
                for k in 0..4 {
                    d[k] -= g[k];
                }
                b[p][0] -= ly[0];
                b[p][1] -= ly[1];
            }
            let d = self.diag[p];
            let det = d[0] * d[3] - d[1] * d[2];
            if det == 0.0 || !det.is_finite() {
                return false;
            }
            let r = 1.0 / det;
            let inv = [d[3] * r, -d[1] * r, -d[2] * r, d[0] * r];
            self.upper[p] = mul(&inv, &self.upper[p]);
            b[p] = mul_vec(&inv, b[p]);
        }
        for p in (0..n.saturating_sub(1)).rev() {
            let gx = mul_vec(&self.upper[p], b[p + 1]);
            b[p][0] -= gx[0];
            b[p][1] -= gx[1];
        }
        b.iter().all(|v| v[0].is_finite() && v[1].is_finite())
    }
}

#[cfg(test)]
mod banded_tests {
    use super::*;

    #[test]
    fn block_solve_matches_dense_lu_on_random_systems() {
        let mut rng = StdRng::seed_from_u64(5);
        for n in [1usize, 2, 8, 40, 300] {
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
    use nalgebra::{DMatrix, DVector};
    use rand::{Rng, SeedableRng, rngs::StdRng};

    #[test]
    fn banded_solve_matches_dense_lu_on_random_systems() {
        let mut rng = StdRng::seed_from_u64(3);
        for n in [1usize, 2, 8, 40] {
            let (kl, ku) = (3, 3);
            let mut dense = DMatrix::<f64>::zeros(n, n);
            let mut band = Banded::<3, 3, 10>::zeros(n);
            for i in 0..n {
                for j in i.saturating_sub(kl)..=(i + ku).min(n - 1) {
                    // A weak diagonal forces row swaps.
                    let v = rng.random_range(-1.0..1.0) * if i == j { 0.01 } else { 1.0 };
                    dense[(i, j)] = v;
                    band.add(i, j, v);
                }
            }
            let b: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let want = dense.lu().solve(&DVector::from_vec(b.clone())).unwrap();
            let mut x = b.clone();
            assert!(band.solve(&mut x));
            for i in 0..n {
                assert!(
                    (x[i] - want[i]).abs() < 1e-8 * (1.0 + want[i].abs()),
                    "n={n} i={i}"
                );
            }
        }
    }
}
