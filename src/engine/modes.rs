//! Natural frequencies of the undamped string by the Wittrick–Williams algorithm
//! (Wittrick & Williams 1971, Q. J. Mech. Appl. Math. 24): with exact elements the
//! number of natural frequencies below ω is `J(ω) = Σ J₀(elements) + s{K(ω)}`, the
//! clamped–clamped modes of the elements plus the negative pivots of the dynamic
//! stiffness. Counting, not sign-change hunting, so no root is missed; each root is then
//! bisected to a relative width of 1e-12. One exact element per uniform piece is exact,
//! so the count costs O(components), whatever the length.

use super::case::{Case, End, Excitation};
use super::chain::{Chain, Link, ToolAs};
use super::element::undamped_entries_at;
use super::tridiag::{LogProduct, inertia};
use num_complex::Complex64 as C;

/// Relative width to which each natural frequency is bisected.
const ROOT_TOLERANCE: f64 = 1e-12;

/// Brent's method (zeroin) for a sign change of `f` on [a, b], to relative `tol`.
fn brent(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64, tol: f64) -> f64 {
    let (mut fa, mut fb) = (f(a), f(b));
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let t = 2.0 * f64::EPSILON * b.abs() + 0.5 * tol * b.abs();
        let m = 0.5 * (c - b);
        if m.abs() <= t || fb == 0.0 {
            return b;
        }
        if e.abs() >= t && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            // Secant step when only two points are known (a and c coincide).
            if (a - c).abs() <= f64::EPSILON * a.abs().max(c.abs()) {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (t * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > t { d } else { t.copysign(m) };
        fb = f(b);
    }
    b
}

/// Natural frequencies and, on request, mode shapes.
#[derive(Debug, Clone)]
pub struct Modes {
    /// Natural frequencies below the maximum, Hz, ascending; a rigid-body mode is 0 Hz.
    pub frequencies: Vec<f64>,
    /// Whether the first frequency is a rigid-body mode (neither end holds the string).
    pub rigid_body: bool,
}

/// The undamped chain of a case for counting.
pub struct ModeCounter {
    chain: Chain,
    bit: End,
    top: End,
    /// `h √(m/EA)` of each bar link (kh = ω × this), 0 for springs.
    transit: Vec<f64>,
    /// `EA/h` of each bar link, 0 for springs.
    stiffness: Vec<f64>,
    /// The last few evaluations: bracket ends are asked for their count, then their
    /// determinant, then again by Brent's method; each costs a sine per element.
    memo: std::cell::RefCell<Memo>,
}

/// A small ring of `(ω, inertia(ω))`.
#[derive(Default)]
struct Memo {
    entries: [(f64, (usize, f64, f64)); 6],
    next: usize,
}

impl ModeCounter {
    /// Build from a case: the AOT as its pipe body (plus k_s in series in force mode),
    /// one element per uniform piece.
    pub fn new(case: &Case, excitation: Excitation) -> Self {
        let chain = Chain::build(case, f64::INFINITY, excitation, ToolAs::Structure);
        let transit = chain
            .links
            .iter()
            .map(|l| match l {
                Link::Bar(b) => (b.m / b.ea).sqrt() * b.h,
                _ => 0.0,
            })
            .collect();
        let stiffness = chain
            .links
            .iter()
            .map(|l| match l {
                Link::Bar(b) => b.ea / b.h,
                _ => 0.0,
            })
            .collect();
        ModeCounter {
            chain,
            bit: case.bit,
            top: case.top,
            transit,
            stiffness,
            memo: std::cell::RefCell::new(Memo {
                entries: [(f64::NAN, (0, 0.0, 0.0)); 6],
                next: 0,
            }),
        }
    }

    /// Number of natural frequencies strictly below `omega` (rad/s, > 0).
    pub fn count_below(&self, omega: f64) -> usize {
        self.inertia(omega).0
    }

    /// `(J(ω), sign of D(ω), ln |D(ω)|)` of the reduced dynamic stiffness, with
    /// `D = det K × Π sin(k_e h_e)`: the determinant with its element poles removed.
    /// On an element's pole itself (entries infinite) the count is taken just below it,
    /// which counts the same roots "strictly below ω" unless one lies within 1e-9 of it.
    fn inertia(&self, omega: f64) -> (usize, f64, f64) {
        let bits = omega.to_bits();
        if let Some(&(_, hit)) = self
            .memo
            .borrow()
            .entries
            .iter()
            .find(|(w, _)| w.to_bits() == bits)
        {
            return hit;
        }
        let value = self.inertia_uncached(omega);
        let mut memo = self.memo.borrow_mut();
        let slot = memo.next;
        memo.entries[slot] = (omega, value);
        memo.next = (slot + 1) % memo.entries.len();
        value
    }

    fn inertia_uncached(&self, omega: f64) -> (usize, f64, f64) {
        // Just below a pole, the entries are large but finite (even should the point
        // land near another element's pole: it is not on it).
        self.inertia_at(omega, true)
            .or_else(|| self.inertia_at(omega * (1.0 - 1e-9), false))
            .expect("unguarded counts always answer")
    }

    /// The inertia at ω; with `guard`, None when ω is within 5e-10 of an element's pole.
    fn inertia_at(&self, omega: f64, guard: bool) -> Option<(usize, f64, f64)> {
        let nodes = &self.chain.nodes;
        let n = nodes.len();
        // Strings have a few dozen pieces: keep the matrix on the stack then.
        const STACK: usize = 64;
        let (mut d_stack, mut e_stack) = ([0.0; STACK], [0.0; STACK]);
        let (mut d_heap, mut e_heap) = (Vec::new(), Vec::new());
        let (d, e): (&mut [f64], &mut [f64]) = if n <= STACK {
            (&mut d_stack[..n], &mut e_stack[..n.saturating_sub(1)])
        } else {
            d_heap.resize(n, 0.0);
            e_heap.resize(n.saturating_sub(1), 0.0);
            (&mut d_heap, &mut e_heap)
        };
        let mut j0 = 0;
        let w2 = omega * omega;
        // Π sin(k_e h_e), as sign and log: det K carries a simple pole at each element's
        // clamped–clamped frequency, so det K × Π sin is smooth there (see `refine`).
        let (mut sin_sign, mut sin_abs) = (1.0f64, LogProduct::default());
        for (i, link) in self.chain.links.iter().enumerate() {
            let (k11, k12) = match *link {
                Link::Bar(_) => {
                    let z = omega * self.transit[i];
                    let (k11, k12, j, sin) = undamped_entries_at(self.stiffness[i], z);
                    // |sin z| = |z − jπ| to first order.
                    if guard && z > 0.5 && sin.abs() < 0.5e-9 * z {
                        return None;
                    }
                    j0 += j;
                    if sin < 0.0 {
                        sin_sign = -sin_sign;
                    }
                    sin_abs.push(sin.abs());
                    (k11, k12)
                }
                Link::Spring { k, .. } => (k, -k),
                Link::Jump { .. } => unreachable!("modes use the tool's body"),
            };
            d[i] += k11;
            d[i + 1] += k11;
            e[i] += k12;
        }
        for (i, node) in nodes.iter().enumerate() {
            d[i] -= w2 * node.mass;
        }
        let mut lo = 0;
        let mut hi = n;
        for (end, idx) in [(self.bit, 0), (self.top, n - 1)] {
            match end {
                End::Free => {}
                End::MassSpring { stiffness, mass } => d[idx] += stiffness - w2 * mass,
                End::Fixed => {
                    if idx == 0 {
                        lo = 1;
                    } else {
                        hi = n - 1;
                    }
                }
            }
        }
        let sin_log = sin_abs.ln();
        if lo >= hi {
            return Some((j0, sin_sign, sin_log));
        }
        let (neg, sign, log) = inertia(&d[lo..hi], &e[lo..hi.saturating_sub(1).max(lo)]);
        Some((j0 + neg, sign * sin_sign, log + sin_log))
    }

    /// Element clamped–clamped frequencies (the poles of det K) inside (lo, hi), rad/s.
    fn poles_between(&self, lo: f64, hi: f64) -> Vec<f64> {
        let mut out = Vec::new();
        for link in &self.chain.links {
            if let Link::Bar(b) = link {
                let step = std::f64::consts::PI * (b.ea / b.m).sqrt() / b.h;
                let mut j = (lo / step).floor() + 1.0;
                while j * step < hi {
                    out.push(j * step);
                    j += 1.0;
                }
            }
        }
        out.sort_by(f64::total_cmp);
        out
    }

    /// Refine the single natural frequency in (lo, hi) (J(lo) = n − 1, J(hi) = n):
    /// step over the poles of det K with counts, then Brent's method on
    /// `D = det K × Π sin(k_e h_e)`, which changes sign once on the pole-free bracket
    /// that is left and, unlike det K, stays smooth up to its ends (which may sit just
    /// above a pole): superlinear steps instead of bisection near the poles.
    fn refine(&self, n: usize, mut lo: f64, mut hi: f64) -> f64 {
        for p in self.poles_between(lo, hi) {
            if p <= lo || p >= hi {
                continue;
            }
            // Just above the pole, outside the zone `inertia` moves below it (where the
            // sign of D would be the one below the pole): is the root already passed?
            let q = p * (1.0 + 2e-9);
            if self.count_below(q) >= n {
                hi = p;
                break;
            }
            lo = q;
        }
        let det = |w: f64| {
            let (_, sign, log) = self.inertia(w);
            (sign, log)
        };
        let (s_lo, l_lo) = det(lo);
        let (s_hi, _) = det(hi);
        if s_lo.is_sign_positive() == s_hi.is_sign_positive() {
            // No sign change to chase (a root on a pole): bisect on counts instead.
            while hi - lo > ROOT_TOLERANCE * hi {
                let mid = 0.5 * (lo + hi);
                if self.count_below(mid) >= n {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return 0.5 * (lo + hi);
        }
        let f = |w: f64| {
            let (s, l) = det(w);
            s * (l - l_lo).clamp(-700.0, 700.0).exp()
        };
        brent(f, lo, hi, ROOT_TOLERANCE)
    }

    /// Whether neither end holds the string, so a rigid-body mode exists at 0 Hz.
    pub fn rigid_body(&self) -> bool {
        !self.bit.grounds() && !self.top.grounds()
    }

    /// Every natural frequency below `max_hz`, ascending.
    pub fn frequencies_below(&self, max_hz: f64) -> Modes {
        let two_pi = 2.0 * std::f64::consts::PI;
        let w_max = two_pi * max_hz;
        let rigid = self.rigid_body();
        let total = self.count_below(w_max);
        let mut out = Vec::with_capacity(total);
        if rigid && total > 0 {
            out.push(0.0);
        }
        let first = usize::from(rigid);
        // Brackets shared between roots: for root n (1-based), any ω with J(ω) < n is a
        // lower bound and any with J(ω) ≥ n an upper bound.
        let mut lower = vec![0.0f64; total + 1];
        let mut upper = vec![w_max; total + 1];
        // Count at ω and tighten every root's bracket the count informs.
        let probe = |w: f64, lower: &mut [f64], upper: &mut [f64]| {
            let j = self.count_below(w);
            for u in upper.iter_mut().take(j + 1).skip(1) {
                *u = u.min(w);
            }
            for l in lower.iter_mut().skip(j + 1) {
                if *l < w {
                    *l = w;
                } else {
                    break;
                }
            }
            j
        };
        for n in first + 1..=total {
            // Natural frequencies of a string are nearly evenly spaced: bracket the next
            // one tightly around the last spacing, so that Brent's method starts close.
            let found = &out[first..];
            if let [.., a, b] = found {
                let (prev, spacing) = (two_pi * b, two_pi * (b - a));
                for w in [prev + 0.93 * spacing, prev + 1.07 * spacing] {
                    if w > lower[n] && w < upper[n] {
                        probe(w, &mut lower, &mut upper);
                    }
                }
            }
            let (mut lo, mut hi) = (lower[n], upper[n]);
            // J at the bracket ends (J(0⁺) counts the rigid-body mode).
            let mut j_lo = if lo > 0.0 {
                self.count_below(lo)
            } else {
                usize::from(rigid)
            };
            let mut j_hi = self.count_below(hi);
            while hi - lo > ROOT_TOLERANCE * hi {
                // Isolated, away from the rigid-body zero of det K: finish with Brent.
                if j_lo == n - 1 && j_hi == n && lo > 0.0 {
                    lo = self.refine(n, lo, hi);
                    hi = lo;
                    break;
                }
                let mid = 0.5 * (lo + hi);
                let j = probe(mid, &mut lower, &mut upper);
                if j >= n {
                    hi = mid;
                    j_hi = j;
                } else {
                    lo = mid;
                    j_lo = j;
                }
            }
            out.push(0.5 * (lo + hi) / two_pi);
        }
        Modes {
            frequencies: out,
            rigid_body: rigid,
        }
    }

    /// The mode shape at natural frequency `hz` evaluated at `stations` (distance from
    /// the bit), normalised to a largest |U| of 1 (sign: positive at the top-most largest).
    pub fn shape(case: &Case, excitation: Excitation, hz: f64, stations: &[f64]) -> Vec<f64> {
        // A fine chain (kh ≤ 0.5 per element) keeps the shape functions well conditioned.
        let omega = 2.0 * std::f64::consts::PI * hz.max(1e-9);
        let slowest = case
            .components
            .iter()
            .map(|c| (c.linear_mass / c.ea()).sqrt())
            .fold(0.0, f64::max);
        let h = (0.5 / (omega * slowest)).min(50.0);
        let chain = Chain::build(case, h, excitation, ToolAs::Structure);
        // Inverse iteration: solve K(ω(1+ε)) x = b twice from a smooth b.
        let n = chain.nodes.len();
        let shift = omega * (1.0 + 1e-9);
        let w2 = shift * shift;
        let mut d = vec![C::new(0.0, 0.0); n];
        let mut e = vec![C::new(0.0, 0.0); n.saturating_sub(1)];
        let mut elements = Vec::with_capacity(chain.links.len());
        for (i, link) in chain.links.iter().enumerate() {
            let (k11, k12) = match *link {
                Link::Bar(b) => {
                    let el = super::element::BarElement::new(b.ea, b.m, 0.0, shift, b.h);
                    elements.push(Some(el));
                    (el.k11, el.k12)
                }
                Link::Spring { k, .. } => {
                    elements.push(None);
                    (C::new(k, 0.0), C::new(-k, 0.0))
                }
                Link::Jump { .. } => unreachable!("modes use the tool's body"),
            };
            d[i] += k11;
            d[i + 1] += k11;
            e[i] += k12;
        }
        for (i, node) in chain.nodes.iter().enumerate() {
            d[i] -= w2 * node.mass;
        }
        let mut fixed = [false, false];
        for (k, (end, idx)) in [(case.bit, 0), (case.top, n - 1)].into_iter().enumerate() {
            match end {
                End::Free => {}
                End::MassSpring { stiffness, mass } => d[idx] += stiffness - w2 * mass,
                End::Fixed => {
                    fixed[k] = true;
                    d[idx] = C::new(1.0, 0.0);
                    if idx == 0 {
                        e[0] = C::new(0.0, 0.0);
                    } else {
                        e[idx - 1] = C::new(0.0, 0.0);
                    }
                }
            }
        }
        let mut x: Vec<C> = (0..n)
            .map(|i| C::new(1.0 + (i as f64 * 0.37).sin() * 0.5, 0.0))
            .collect();
        for _ in 0..2 {
            if fixed[0] {
                x[0] = C::new(0.0, 0.0);
            }
            if fixed[1] {
                x[n - 1] = C::new(0.0, 0.0);
            }
            let (mut dl, mut dd, mut du) = (e.clone(), d.clone(), e.clone());
            if !super::tridiag::solve_complex(&mut dl, &mut dd, &mut du, &mut x) {
                break;
            }
            let scale = x.iter().map(|v| v.norm()).fold(0.0, f64::max);
            if scale > 0.0 {
                for v in &mut x {
                    *v /= scale;
                }
            }
        }
        let sol = super::wave::WaveSolution {
            chain,
            u: x,
            elements,
            x: Vec::new(),
            convergence: super::wave::Convergence {
                iterations: 0,
                converged: true,
                residual: 0.0,
                coarse_iterations: 0,
            },
            omega: shift,
        };
        let mut values: Vec<f64> = stations.iter().map(|&s| sol.probe(s, true).u.re).collect();
        let peak = values.iter().map(|v| v.abs()).fold(0.0, f64::max);
        if peak > 0.0 {
            let sign = values
                .iter()
                .rev()
                .find(|v| v.abs() > 0.5 * peak)
                .map_or(1.0, |v| v.signum());
            for v in &mut values {
                *v *= sign / peak;
            }
        }
        values
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::case::samples::baseline;

    /// Plain bisection on the count: slow, but obviously right.
    fn bisected(counter: &ModeCounter, max_hz: f64) -> Vec<f64> {
        let w_max = 2.0 * std::f64::consts::PI * max_hz;
        let total = counter.count_below(w_max);
        let first = usize::from(counter.rigid_body());
        (first + 1..=total)
            .map(|n| {
                let (mut lo, mut hi) = (0.0, w_max);
                while hi - lo > 1e-13 * hi {
                    let mid = 0.5 * (lo + hi);
                    if counter.count_below(mid) >= n {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                0.5 * (lo + hi) / (2.0 * std::f64::consts::PI)
            })
            .collect()
    }

    #[test]
    fn brent_refinement_agrees_with_plain_bisection() {
        for excitation in [Excitation::Displacement, Excitation::Force] {
            let case = baseline().validate().unwrap();
            let counter = ModeCounter::new(&case, excitation);
            let fast = counter.frequencies_below(50.0).frequencies;
            let slow = bisected(&counter, 50.0);
            assert_eq!(fast.len(), slow.len());
            for (i, (a, b)) in fast.iter().zip(&slow).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-10 * b,
                    "{excitation:?} mode {}: {a} vs {b}",
                    i + 1
                );
            }
        }
    }
}
