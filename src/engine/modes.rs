//! Natural frequencies of the undamped string by the Wittrick–Williams algorithm
//! (Wittrick & Williams 1971, Q. J. Mech. Appl. Math. 24): with exact elements the
//! number of natural frequencies below ω is `J(ω) = Σ J₀(elements) + s{K(ω)}`, the
//! clamped–clamped modes of the elements plus the negative pivots of the dynamic
//! stiffness. Counting, not sign-change hunting, so no root is missed; each root is then
//! found by Newton's method on the pole-free determinant, every step counted, to about
//! 1e-11 relative (about four evaluations a root). One exact element per uniform piece
//! is exact, so the count costs O(components), whatever the length.

use super::case::{Case, End, Excitation};
use super::chain::{Chain, Link, ToolAs};
use super::element::{undamped_entries_at, undamped_slopes};
use super::tridiag::inertia_slope;
use num_complex::Complex64 as C;

/// Relative step (or bracket width) at which a natural frequency's search stops.
const ROOT_TOLERANCE: f64 = 1e-12;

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
    /// `h/EA` and `1/transit` of each bar link (0 for springs): the count's slopes
    /// multiply by them instead of dividing.
    compliance: Vec<f64>,
    slowness: Vec<f64>,
    /// The last few evaluations: a bracket end is asked for its count, then again by
    /// the refinement; each costs a sine per element.
    memo: std::cell::RefCell<Memo>,
    /// The matrix of an evaluation, kept between them.
    scratch: std::cell::RefCell<Vec<f64>>,
}

/// One evaluation of the count at ω, with the slope of `D = det K × Π sin(k_e h_e)`:
/// the reduced dynamic stiffness's determinant with its element poles removed, smooth
/// in ω, whose zeros are the natural frequencies.
#[derive(Debug, Clone, Copy)]
struct Count {
    /// J(ω): natural frequencies strictly below ω.
    below: usize,
    /// d ln|D| / dω = D'/D: Newton's step to the nearest root of D is −1/slope.
    slope: f64,
}

/// A small ring of `(ω, count at ω)`.
#[derive(Default)]
struct Memo {
    entries: [(f64, Option<Count>); 6],
    next: usize,
}

/// A bound on one root: ω and J(ω).
type Bound = (f64, usize);

/// Record that J(ω) = j: ω bounds every root above j from below, and roots 1..=j from
/// above.
fn tighten(w: f64, j: usize, lower: &mut [Bound], upper: &mut [Bound]) {
    // Both are non-decreasing in the root's index: only a run next to j changes.
    let last = j.min(upper.len() - 1);
    for u in upper[1.min(last + 1)..=last].iter_mut().rev() {
        if w < u.0 {
            *u = (w, j);
        } else {
            break;
        }
    }
    for l in lower.iter_mut().skip(j + 1) {
        if l.0 < w {
            *l = (w, j);
        } else {
            break;
        }
    }
}

impl ModeCounter {
    /// Build from a case: the AOT as its pipe body (plus k_s in series in force mode),
    /// one element per uniform piece.
    pub fn new(case: &Case, excitation: Excitation) -> Self {
        let chain = Chain::build(case, f64::INFINITY, excitation, ToolAs::Structure);
        let transit: Vec<f64> = chain
            .links
            .iter()
            .map(|l| match l {
                Link::Bar(b) => (b.m / b.ea).sqrt() * b.h,
                _ => 0.0,
            })
            .collect();
        let stiffness: Vec<f64> = chain
            .links
            .iter()
            .map(|l| match l {
                Link::Bar(b) => b.ea / b.h,
                _ => 0.0,
            })
            .collect();
        let recip = |v: &[f64]| -> Vec<f64> {
            v.iter()
                .map(|&x| if x > 0.0 { 1.0 / x } else { 0.0 })
                .collect()
        };
        ModeCounter {
            compliance: recip(&stiffness),
            slowness: recip(&transit),
            chain,
            bit: case.bit,
            top: case.top,
            transit,
            stiffness,
            memo: std::cell::RefCell::new(Memo::default()),
            scratch: std::cell::RefCell::new(Vec::new()),
        }
    }

    /// Number of natural frequencies strictly below `omega` (rad/s, > 0).
    pub fn count_below(&self, omega: f64) -> usize {
        self.inertia(omega).below
    }

    /// The count at ω and the slope of ln |D| (see [`Count`]). On an element's
    /// pole itself (entries infinite) the count is taken just below it, which counts
    /// the same roots "strictly below ω" unless one lies within 1e-9 of it.
    fn inertia(&self, omega: f64) -> Count {
        let bits = omega.to_bits();
        if let Some((_, Some(hit))) = self
            .memo
            .borrow()
            .entries
            .iter()
            .find(|(w, _)| w.to_bits() == bits)
        {
            return *hit;
        }
        let value = self.inertia_uncached(omega);
        let mut memo = self.memo.borrow_mut();
        let slot = memo.next;
        memo.entries[slot] = (omega, Some(value));
        memo.next = (slot + 1) % memo.entries.len();
        value
    }

    fn inertia_uncached(&self, omega: f64) -> Count {
        // Just below a pole, the entries are large but finite (even should the point
        // land near another element's pole: it is not on it).
        self.inertia_at(omega, true)
            .or_else(|| self.inertia_at(omega * (1.0 - 1e-9), false))
            .expect("unguarded counts always answer")
    }

    /// The count at ω; with `guard`, None when ω is within 5e-10 of an element's pole.
    fn inertia_at(&self, omega: f64, guard: bool) -> Option<Count> {
        let nodes = &self.chain.nodes;
        let n = nodes.len();
        // The diagonal and off-diagonal, and their derivatives in ω.
        let mut scratch = self.scratch.borrow_mut();
        scratch.clear();
        scratch.resize(4 * n, 0.0);
        let (d, rest) = scratch.split_at_mut(n);
        let (e, rest) = rest.split_at_mut(n);
        let (dd, de) = rest.split_at_mut(n);
        let mut j0 = 0;
        let w2 = omega * omega;
        let inv_omega = 1.0 / omega;
        // Π sin(k_e h_e): det K carries a simple pole at each element's clamped–clamped
        // frequency, so det K × Π sin is smooth there (see `root`).
        let mut sin_slope = 0.0;
        for (i, link) in self.chain.links.iter().enumerate() {
            let (k11, k12, dk11, dk12) = match *link {
                Link::Bar(_) => {
                    let tau = self.transit[i];
                    let z = omega * tau;
                    let (k11, k12, j, sin) = undamped_entries_at(self.stiffness[i], z);
                    // |sin z| = |z − jπ| to first order.
                    if guard && z > 0.5 && sin.abs() < 0.5e-9 * z {
                        return None;
                    }
                    j0 += j;
                    let stiff = (self.stiffness[i], self.compliance[i]);
                    let (s11, s12, cot) =
                        undamped_slopes(stiff, (z, inv_omega * self.slowness[i]), k11, k12);
                    sin_slope += tau * cot;
                    (k11, k12, tau * s11, tau * s12)
                }
                Link::Spring { k, .. } => (k, -k, 0.0, 0.0),
                Link::Jump { .. } => unreachable!("modes use the tool's body"),
            };
            d[i] += k11;
            d[i + 1] += k11;
            e[i] += k12;
            dd[i] += dk11;
            dd[i + 1] += dk11;
            de[i] += dk12;
        }
        for (i, node) in nodes.iter().enumerate() {
            d[i] -= w2 * node.mass;
            dd[i] -= 2.0 * omega * node.mass;
        }
        let mut lo = 0;
        let mut hi = n;
        for (end, idx) in [(self.bit, 0), (self.top, n - 1)] {
            match end {
                End::Free => {}
                End::MassSpring { stiffness, mass } => {
                    d[idx] += stiffness - w2 * mass;
                    dd[idx] -= 2.0 * omega * mass;
                }
                End::Fixed => {
                    if idx == 0 {
                        lo = 1;
                    } else {
                        hi = n - 1;
                    }
                }
            }
        }
        if lo >= hi {
            return Some(Count {
                below: j0,
                slope: sin_slope,
            });
        }
        let off = hi.saturating_sub(1).max(lo);
        let (neg, slope) = inertia_slope(&d[lo..hi], &e[lo..off], &dd[lo..hi], &de[lo..off]);
        Some(Count {
            below: j0 + neg,
            slope: slope + sin_slope,
        })
    }

    /// Natural frequency `n` (1-based, rad/s) by Newton's method on D from `start`,
    /// safeguarded by the counts: every evaluation counts the roots below it, which
    /// tightens the bracket of this root and of the later ones (`lower`, `upper`: each
    /// root's best bounds with their counts). A Newton step that leaves the bracket, or
    /// is not under half the step before the last, gives way to a step of `gap` (the
    /// expected spacing, doubling) from the side it was on, or to bisection once the
    /// bracket is narrower. D is smooth across the element poles and its zeros are the
    /// natural frequencies, so a converged step inside a bracket that holds this root
    /// alone (counts n − 1 and n at its ends) is this root; else the counts on both
    /// sides of it decide.
    fn root(
        &self,
        n: usize,
        start: f64,
        mut gap: f64,
        lower: &mut [Bound],
        upper: &mut [Bound],
    ) -> f64 {
        let tol = ROOT_TOLERANCE;
        let rigid = self.rigid_body();
        let count = |w: f64, lower: &mut [Bound], upper: &mut [Bound]| {
            let c = self.inertia(w);
            tighten(w, c.below, lower, upper);
            c
        };
        let mut w = start;
        // The last two Newton steps: one that is not under half the one before the
        // last means Newton is not converging here.
        let mut steps = [f64::INFINITY; 2];
        for _ in 0..400 {
            if !(w > lower[n].0 && w < upper[n].0) {
                w = 0.5 * (lower[n].0 + upper[n].0);
                steps = [f64::INFINITY; 2];
            }
            let c = count(w, lower, upper);
            let ((lo, j_lo), (hi, j_hi)) = (lower[n], upper[n]);
            if hi - lo <= tol * hi {
                return 0.5 * (lo + hi);
            }
            let newton = w - 1.0 / c.slope;
            let step = newton - w;
            // (Near 0, D of a string free at both ends has the rigid-body zero.)
            let usable =
                (lo > 0.0 || !rigid) && newton > lo && newton < hi && step.abs() <= 0.5 * steps[0];
            if !usable {
                let half = 0.5 * (hi - lo);
                w = if c.below < n {
                    lo + gap.min(half)
                } else {
                    hi - gap.min(half)
                };
                gap *= 2.0;
                steps = [f64::INFINITY; 2];
                continue;
            }
            // Newton's error after this step is about K step², with K from the last
            // two steps (step ≈ K × previous step²), or is taken as the step itself.
            let k = step.abs() / (steps[1] * steps[1]);
            let after = if steps[1].is_finite() {
                k * step * step
            } else {
                step.abs()
            };
            steps = [steps[1], step.abs()];
            if after <= 0.1 * tol * newton || step.abs() <= tol * newton {
                if j_lo + 1 == n && j_hi == n {
                    return newton;
                }
                // A root, but which? Count just below and just above it.
                let below = count(newton * (1.0 - tol), lower, upper).below;
                let above = count(newton * (1.0 + tol), lower, upper).below;
                if below + 1 == n && above == n {
                    return newton;
                }
                w = 0.5 * (lower[n].0 + upper[n].0);
                steps = [f64::INFINITY; 2];
                continue;
            }
            // Where the bracket is not yet closed on the side Newton moves to, aim a
            // little past the root, so that the next count closes it.
            let open = if step > 0.0 { j_hi != n } else { j_lo + 1 != n };
            w = if open { newton + 0.05 * step } else { newton };
        }
        0.5 * (lower[n].0 + upper[n].0)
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
        // Bounds shared between roots: for root n (1-based), any ω with J(ω) < n is a
        // lower bound and any with J(ω) ≥ n an upper one. J(0⁺) counts the rigid mode.
        let mut lower = vec![(0.0f64, first); total + 1];
        let mut upper = vec![(w_max, total); total + 1];
        for n in first + 1..=total {
            // Natural frequencies of a string are nearly evenly spaced: start one
            // spacing above the last.
            let (start, gap) = match &out[first..] {
                [.., a, b] => (two_pi * (2.0 * b - a), two_pi * (b - a)),
                // Between a fixed–free (3×) and a fixed–fixed or free–free (2×) string.
                [b] => (2.5 * two_pi * b, two_pi * b),
                // As if evenly spaced from 0 to ω_max.
                [] => {
                    let gap = w_max / total as f64;
                    ((n as f64 - 0.5) * gap, gap)
                }
            };
            let w = self.root(n, start, gap, &mut lower, &mut upper);
            out.push(w / two_pi);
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
impl ModeCounter {
    /// The natural frequencies below `max_hz` (Hz, the rigid-body mode left out) by
    /// plain bisection on the count to 1e-13: slow, but it trusts only Sylvester's law.
    pub(crate) fn bisected(&self, max_hz: f64) -> Vec<f64> {
        let w_max = 2.0 * std::f64::consts::PI * max_hz;
        let total = self.count_below(w_max);
        let first = usize::from(self.rigid_body());
        (first + 1..=total)
            .map(|n| {
                let (mut lo, mut hi) = (0.0, w_max);
                while hi - lo > 1e-13 * hi {
                    let mid = 0.5 * (lo + hi);
                    if self.count_below(mid) >= n {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                0.5 * (lo + hi) / (2.0 * std::f64::consts::PI)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::case::samples::baseline;

    #[test]
    fn newton_refinement_agrees_with_plain_bisection() {
        for excitation in [Excitation::Displacement, Excitation::Force] {
            let case = baseline().validate().unwrap();
            let counter = ModeCounter::new(&case, excitation);
            let fast = counter.frequencies_below(50.0).frequencies;
            let slow = counter.bisected(50.0);
            assert_eq!(fast.len(), slow.len());
            for (i, (a, b)) in fast.iter().zip(&slow).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-11 * b,
                    "{excitation:?} mode {}: {a} vs {b}",
                    i + 1
                );
            }
        }
    }
}
