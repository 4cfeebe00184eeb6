//! Model 2, "wave": the paper's equation of motion (Eq. 4–5) solved exactly, section by
//! section, over the whole string: `EA U'' + (m ω² − i ω c(s)) U = 0` with
//! `c = c_viscous + 4 μ q_N / (π ω X)` (the Appendix's energy balance applied point by
//! point), jumps at the AOT and springs, masses at nodes, and the end conditions.
//!
//! Numerics: exact dynamic-stiffness elements assembled into a tridiagonal complex
//! system solved by LU with partial pivoting. Nothing grows like `e^{|Im κ| L}`, so a
//! 10 km string at μ = 0.6 stays finite (tested). Self-consistent damping is a fixed
//! point `X = max(|U|_elem, X_floor)`, solved by Newton's method on the
//! block-tridiagonal system (a handful of solves where plain relaxation needs ~50).
//! The answer's elements take the damping at their two Gauss points (a fourth-order
//! Magnus step, see [`BarElement::with_gradient`]); the coarse meshes that start it take
//! one mean amplitude per element.

use num_complex::Complex64 as C;

use super::case::{Case, DampingMode, End, WaveOptions};
use super::chain::{Chain, Link, ToolAs};
use super::element::{BarElement, Section};
use super::search::first_not;
use super::tridiag::{self, BlockTridiag};

/// The Newton system: real and imaginary parts of each unknown form a pair, so each
/// complex tridiagonal entry is a 2×2 real block.
type Jacobian = BlockTridiag;

/// Why a wave solve failed.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum WaveError {
    /// The dynamic stiffness is singular: the excitation sits on an undamped natural
    /// frequency.
    Singular,
}

impl std::fmt::Display for WaveError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WaveError::Singular => write!(
                f,
                "the dynamic stiffness is singular: the excitation is on an undamped natural frequency"
            ),
        }
    }
}

impl std::error::Error for WaveError {}

/// How the self-consistent iteration ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Convergence {
    /// Linear solves done.
    pub iterations: usize,
    /// Whether the residual fell below the tolerance.
    pub converged: bool,
    /// max |X_new − X| / δ at the last solve (0 when the problem is linear).
    pub residual: f64,
    /// Linear solves spent on the coarser meshes that gave the starting point.
    pub coarse_iterations: usize,
}

/// A solved wave case: node displacements and what is needed to evaluate any station.
#[derive(Debug, Clone)]
pub struct WaveSolution {
    /// The chain solved on.
    pub chain: Chain,
    /// Displacement phasor at every node, m.
    pub u: Vec<C>,
    /// The exact element of every link (None for springs and jumps).
    pub elements: Vec<Option<BarElement>>,
    /// Amplitudes X used in each link's Coulomb damping, m: `x[2i]` and `x[2i + 1]` at
    /// link i's two Gauss points (both its mean amplitude on a coarse starting mesh; δ
    /// for non-bar links).
    pub x: Vec<f64>,
    /// Iteration report.
    pub convergence: Convergence,
    /// ω, rad/s.
    pub omega: f64,
}

/// What a station on the chain holds.
#[derive(Debug, Clone, Copy)]
pub struct Probe {
    /// Displacement phasor, m.
    pub u: C,
    /// Axial force phasor (tension +), N.
    pub n: C,
}

impl WaveSolution {
    /// Evaluate U and N at distance `s` from the bit. At a jump, `above` picks the
    /// up-hole side.
    pub fn probe(&self, s: f64, above: bool) -> Probe {
        self.probe_from(s, above, None)
    }

    /// [`Self::probe`] at every `(s, above)` of `at`, in one pass over the nodes when
    /// `at` runs up the string (a profile's stations): each search starts where the one
    /// before ended instead of bisecting the whole chain (two per station).
    pub fn probe_all(&self, at: impl IntoIterator<Item = (f64, bool)>) -> Vec<Probe> {
        let mut hint = 0;
        let mut last = f64::NEG_INFINITY;
        at.into_iter()
            .map(|(s, above)| {
                if s < last {
                    // Out of order: the nodes before the hint may hold the answer.
                    hint = 0;
                }
                last = s;
                self.probe_from(s, above, Some(&mut hint))
            })
            .collect()
    }

    /// The probe, with `hint` a node index at or below every search's answer (see
    /// [`Self::probe_all`]), else bisection.
    fn probe_from(&self, s: f64, above: bool, hint: Option<&mut usize>) -> Probe {
        let nodes = &self.chain.nodes;
        let tol = 1e-9 * (1.0 + s.abs());
        let low = s - tol;
        let start = first_not(nodes, hint.as_deref().copied(), |n| n.s < low);
        // Every node below `start` is below s − tol, so below s: the walk for `idx`
        // starts there.
        let from = hint.is_some().then_some(start);
        let idx = if above {
            first_not(nodes, from, |n| n.s <= s)
        } else {
            first_not(nodes, from, |n| n.s < s)
        };
        if let Some(h) = hint {
            // s − tol grows with s: the next station's answers are all at or above it.
            *h = start;
        }
        if let Some(p) = self.probe_point(s, above, start) {
            return p;
        }
        let li = self.bar_at(idx);
        let el = self.elements[li].expect("located links are bars");
        let t = s - self.chain.nodes[li].s;
        let (u, n) = el.interpolate(self.u[li], self.u[li + 1], t);
        Probe { u, n }
    }

    /// At a zero-length link (a jump or a point spring) sitting at `s`, the node on the
    /// requested side: the first such link for below, the last for above. This also
    /// covers a jump at either end of the string, where there is no bar on one side.
    /// `start` is the first node at or above `s − 1e-9 (1 + |s|)`.
    fn probe_point(&self, s: f64, above: bool, start: usize) -> Option<Probe> {
        let nodes = &self.chain.nodes;
        let links = &self.chain.links;
        let tol = 1e-9 * (1.0 + s.abs());
        let at = |i: usize| !matches!(links[i], Link::Bar(_)) && (nodes[i].s - s).abs() <= tol;
        let mut found: Option<usize> = None;
        for (i, node) in nodes.iter().enumerate().take(links.len()).skip(start) {
            if node.s > s + tol {
                break;
            }
            if at(i) {
                found = Some(i);
                if !above {
                    break;
                }
            }
        }
        let i = found?;
        let node = if above { i + 1 } else { i };
        let through = match links[i] {
            Link::Spring { k, force, .. } => (self.u[i + 1] - self.u[i]) * k - force,
            _ => self.force_next_to(i),
        };
        // A lumped mass on the outer node sits beyond the link: N⁺ − N⁻ = −ω² M U.
        let w2 = self.omega * self.omega;
        let inertia = self.u[node] * (w2 * nodes[node].mass);
        let n = if above {
            through - inertia
        } else {
            through + inertia
        };
        Some(Probe { u: self.u[node], n })
    }

    /// The axial force carried through the zero-length link `i` (N is continuous across
    /// a jump): from the nearest bar on either side, 0 at a free end.
    fn force_next_to(&self, i: usize) -> C {
        let links = &self.chain.links;
        let nodes = &self.chain.nodes;
        let w2 = self.omega * self.omega;
        // Masses on the nodes between the link and the bar: N⁺ − N⁻ = −ω² M U at each.
        let inertia = |from: usize, to: usize| -> C {
            (from..=to).map(|k| self.u[k] * (w2 * nodes[k].mass)).sum()
        };
        if let Some(j) = (i + 1..links.len()).find(|&j| matches!(links[j], Link::Bar(_))) {
            let el = self.elements[j].expect("bar");
            return el.end_forces(self.u[j], self.u[j + 1]).0 + inertia(i + 1, j);
        }
        if let Some(j) = (0..i).rev().find(|&j| matches!(links[j], Link::Bar(_))) {
            let el = self.elements[j].expect("bar");
            return el.end_forces(self.u[j], self.u[j + 1]).1 - inertia(j + 1, i);
        }
        C::new(0.0, 0.0)
    }

    /// U at `s` interpolated linearly between nodes, one binary search per call: the
    /// reference [`Self::linear_at_nodes`] is tested against.
    #[cfg(test)]
    pub fn probe_linear(&self, s: f64, above: bool) -> C {
        let li = self.locate(s, above);
        let (a, b) = (self.chain.nodes[li].s, self.chain.nodes[li + 1].s);
        let t = ((s - a) / (b - a)).clamp(0.0, 1.0);
        self.u[li] * (1.0 - t) + self.u[li + 1] * t
    }

    /// U interpolated linearly at every node of `fine` (a chain of the same case), the
    /// up-hole side after each zero-length link: [`Self::probe_linear`] for all nodes in
    /// one ordered pass instead of a binary search per node.
    pub fn linear_at_nodes(&self, fine: &Chain) -> Vec<C> {
        let nodes = &self.chain.nodes;
        let links = &self.chain.links;
        let is_bar = |i: usize| matches!(links[i], Link::Bar(_));
        let first_bar = (0..links.len()).find(|&i| is_bar(i)).expect("a bar");
        let last_bar = (0..links.len()).rev().find(|&i| is_bar(i)).expect("a bar");
        // `le` = #nodes with s ≤ t, `lt` = #nodes with s < t: both grow with t.
        let (mut le, mut lt) = (0usize, 0usize);
        let mut out = Vec::with_capacity(fine.nodes.len());
        for (i, node) in fine.nodes.iter().enumerate() {
            let t = node.s;
            while le < nodes.len() && nodes[le].s <= t {
                le += 1;
            }
            while lt < nodes.len() && nodes[lt].s < t {
                lt += 1;
            }
            let above = i > 0 && !matches!(fine.links[i - 1], Link::Bar(_));
            let idx = if above { le } else { lt };
            let li = if idx == 0 {
                first_bar
            } else if idx >= nodes.len() {
                last_bar
            } else {
                idx - 1
            };
            let (a, b) = (nodes[li].s, nodes[li + 1].s);
            let f = ((t - a) / (b - a)).clamp(0.0, 1.0);
            out.push(self.u[li] * (1.0 - f) + self.u[li + 1] * f);
        }
        out
    }

    /// The bar link holding `s`: the one that starts at or below s and ends above it
    /// (`above`), or starts below s and ends at or above it (below). Such a link has a
    /// positive length, so it is a bar; past the ends, the end bars.
    #[cfg(test)]
    fn locate(&self, s: f64, above: bool) -> usize {
        let nodes = &self.chain.nodes;
        let idx = if above {
            nodes.partition_point(|nd| nd.s <= s)
        } else {
            nodes.partition_point(|nd| nd.s < s)
        };
        self.bar_at(idx)
    }

    /// The bar holding a point with `idx` nodes below it (or at it, for the side
    /// above): link `idx − 1`, or past the ends the end bars.
    fn bar_at(&self, idx: usize) -> usize {
        let nodes = &self.chain.nodes;
        let links = &self.chain.links;
        let is_bar = |i: &usize| matches!(links[*i], Link::Bar(_));
        if idx == 0 {
            (0..links.len()).find(is_bar).expect("a bar")
        } else if idx >= nodes.len() {
            (0..links.len()).rev().find(is_bar).expect("a bar")
        } else {
            idx - 1
        }
    }

    /// Mean amplitude of each bar link, m.
    pub fn element_amplitudes(&self) -> Vec<f64> {
        (0..self.chain.links.len())
            .map(|i| 0.5 * (self.u[i].norm() + self.u[i + 1].norm()))
            .collect()
    }
}

/// `|v|` without `hypot`'s overflow guard: displacements are far from the range where
/// squaring over- or underflows matters (amplitudes below 1e-154 m sit under X_floor).
#[inline]
fn abs(v: C) -> f64 {
    (v.re * v.re + v.im * v.im).sqrt()
}

/// Reusable buffers of one solve.
struct System {
    dof: Vec<usize>,
    off: Vec<f64>,
    dl: Vec<C>,
    d: Vec<C>,
    du: Vec<C>,
    b: Vec<C>,
    /// Newton's real Jacobian and right-hand side, kept between steps (a 10 km string's
    /// Jacobian is ~1 MB: allocating it per step costs page faults).
    jac: Jacobian,
    rhs: Vec<[f64; 2]>,
    /// Fill-in of the tridiagonal LU.
    fill: Vec<C>,
}

impl System {
    fn new(chain: &Chain) -> Self {
        let mut dof = vec![0usize; chain.nodes.len()];
        let mut off = vec![0.0; chain.nodes.len()];
        for (i, link) in chain.links.iter().enumerate() {
            match link {
                // U = x + off: the node above a jump shares the unknown below it, offset
                // by δ; every other node is its own unknown with no offset, so the
                // right-hand side is zero away from the jumps and the forces.
                Link::Jump { delta, .. } => {
                    dof[i + 1] = dof[i];
                    off[i + 1] = off[i] + delta;
                }
                _ => dof[i + 1] = dof[i] + 1,
            }
        }
        let n = dof.last().copied().unwrap_or(0) + 1;
        let z = C::new(0.0, 0.0);
        System {
            dof,
            off,
            dl: vec![z; n],
            d: vec![z; n],
            du: vec![z; n],
            b: vec![z; n],
            jac: Jacobian::default(),
            rhs: Vec::new(),
            fill: Vec::new(),
        }
    }
}

/// Solve the wave model for `case` (its `aot` sets f and ΔP) with options `opts`.
/// `start` optionally gives the initial amplitude per link, or two per link as in
/// [`WaveSolution::x`] (a warm start, m).
pub fn solve(
    case: &Case,
    opts: &WaveOptions,
    start: Option<&[f64]>,
) -> Result<WaveSolution, WaveError> {
    solve_mesh(case, opts, start, Purpose::Answer)
}

/// What a solve is for: the answer, whose residual is checked on the whole chain, or a
/// coarser mesh's start for it, which the finer solve checks anyway.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Purpose {
    Answer,
    Start,
}

fn solve_mesh(
    case: &Case,
    opts: &WaveOptions,
    start: Option<&[f64]>,
    purpose: Purpose,
) -> Result<WaveSolution, WaveError> {
    let coarse_h = COARSENING * opts.element_length;
    let nonlinear = opts.damping == DampingMode::SelfConsistent && case.well.friction_factor > 0.0;
    // The graded mesh is cut from the coarse answer; the uniform one is built.
    let graded = opts.graded && purpose == Purpose::Answer;
    let build = || Chain::build(case, opts.element_length, opts.excitation, ToolAs::Source);
    let uniform = (!graded).then(build);
    if start.is_none()
        && nonlinear
        && uniform
            .as_ref()
            .is_none_or(|c| c.bar_count() > 2 * MIN_COARSE_ELEMENTS)
        && case.length() / coarse_h >= MIN_COARSE_ELEMENTS as f64
    {
        // Start from the converged answer on a mesh COARSENING times coarser (recursively):
        // it puts the front where the vibration dies close to its place, inside
        // Newton's basin. The graded mesh cuts that answer's elements where it varies.
        let coarse_opts = WaveOptions {
            element_length: coarse_h,
            tolerance: opts.tolerance.max(COARSE_TOLERANCE),
            graded: false,
            ..*opts
        };
        let coarse = solve_mesh(case, &coarse_opts, None, Purpose::Start)?;
        let chain = uniform.unwrap_or_else(|| {
            coarse
                .chain
                .subdivide(case, &grading(case, &coarse, opts.element_length))
        });
        let initial = coarse.linear_at_nodes(&chain);
        let mut sol = solve_chain(case, opts, chain, None, Some(&initial), purpose)?;
        sol.convergence.coarse_iterations =
            coarse.convergence.iterations + coarse.convergence.coarse_iterations;
        return Ok(sol);
    }
    let chain = uniform.unwrap_or_else(build);
    solve_chain(case, opts, chain, start, None, purpose)
}

/// How many pieces each link of a coarse answer is cut into for the graded mesh.
///
/// An exact element's only mesh error is its constant damping `coef / X` where the
/// amplitude varies over it. So a bar with Coulomb damping is cut to elements of `h` (as
/// the uniform mesh has them) where its amplitude (or normal force, as a relative
/// change times X) varies, over it or a neighbour, by more than [`GRADE_FULL`] of
/// `√(X δ)`, and to twice that where by more than [`GRADE_HALF`]; the rest keep the
/// coarse length. The scale `√(X δ)` sits between δ, which would let the decaying
/// string's small amplitudes lose digits relative to themselves, and X itself, which
/// would refine all of it: against a 0.375 m reference the graded mesh's errors stay
/// within those of the uniform one (tests below, README). Sensitive components always
/// get the finest elements: their peaks are taken over their nodes.
fn grading(case: &Case, coarse: &WaveSolution, h: f64) -> Vec<usize> {
    let chain = &coarse.chain;
    let delta = case.aot.delta();
    let varies: Vec<f64> = chain
        .links
        .iter()
        .enumerate()
        .map(|(i, link)| match link {
            Link::Bar(b) if b.q > 0.0 => {
                let (xa, xb) = (abs(coarse.u[i]), abs(coarse.u[i + 1]));
                let mean = 0.5 * (xa + xb);
                let mut change = (xa - xb).abs();
                if case.normal_force_varies(&case.components[b.comp]) {
                    let q = |j: usize| match chain.links.get(j) {
                        Some(Link::Bar(n)) if n.comp == b.comp => n.q,
                        _ => b.q,
                    };
                    let dq = (q(i + 1) - q(i.wrapping_sub(1))).abs();
                    change = change.max(mean * dq / (2.0 * b.q));
                }
                change / (mean.max(GRADE_FLOOR * delta) * delta).sqrt()
            }
            _ => 0.0,
        })
        .collect();
    let n = varies.len();
    chain
        .links
        .iter()
        .enumerate()
        .map(|(i, link)| match link {
            Link::Bar(b) => {
                let most = (b.h / h).ceil().max(1.0) as usize;
                // A bar without Coulomb damping is exact at any length.
                let eta = if b.q > 0.0 {
                    varies[i.saturating_sub(1)..(i + 2).min(n)]
                        .iter()
                        .fold(0.0f64, |a, &v| a.max(v))
                } else {
                    0.0
                };
                // A sensitive component's peak is taken over its nodes: always the finest.
                if case.components[b.comp].sensitive || eta > GRADE_FULL {
                    most
                } else if eta > GRADE_HALF {
                    most.div_ceil(2)
                } else {
                    1
                }
            }
            _ => 1,
        })
        .collect()
}

/// Amplitude change over a coarse element, as a fraction of `√(X δ)`, above which the
/// graded mesh cuts it to the finest elements. With the two-point elements and the 6 m
/// default, against a 0.375 m reference: the baseline at μ 0.2 has 338 elements (the
/// uniform 6 m mesh 679) and a largest error of 8.6e-5 of the peak, 7.0e-4 relative
/// where |U| exceeds 1 % of the peak; at μ 0.5 336 elements, 5.5e-5 and 3.8e-4; a
/// uniform 4 km string 241 elements, 4.0e-6 and 8.4e-5 (tests below). Half these
/// thresholds (the mean-amplitude elements' 3 m mesh had them) gave 384 elements on the
/// baseline for the same largest error.
const GRADE_FULL: f64 = 0.04;
/// Above this, to elements of twice the finest length.
const GRADE_HALF: f64 = 0.01;
/// Amplitude (fraction of δ) under which the scale stops shrinking: the floor's.
const GRADE_FLOOR: f64 = 1e-4;

/// Relative change of an element's amplitude below which it is not rebuilt (its
/// amplitude stays what it was built with, and the residual is measured against that).
const REBUILD_RELATIVE: f64 = 1e-9;
/// Relative change of an element's amplitude above which Newton's step rebuilds it for
/// the linearisation point; smaller changes enter through ∂K/∂X, whose error is second
/// order in them. Against rebuilding every element (instructions): baseline −6 %,
/// 18-case suite −7 %, uniform 1/2/4/16 km −5/−10/−8/−5 %. 1e-2 saved 1.5 % more on
/// the baseline but cost 1 km +24 % (one more step, its first fell short of the
/// tolerance); 1e-3 and 1e-4 saved less.
const NEWTON_REBUILD: f64 = 3e-3;
/// Ratio of element lengths between a mesh and the coarser one that starts it.
const COARSENING: f64 = 4.0;
/// Fewest elements a coarse starting mesh may have.
const MIN_COARSE_ELEMENTS: usize = 20;
/// Picard residual (fraction of δ) below which Newton steps are tried: farther out,
/// the front where the vibration dies moves too far per step for Newton's linearisation
/// (a Newton step that does not lower the residual is replaced by a Picard step, so
/// this only sets how many are wasted: 0.2 beat 0.05, 0.1 and 0.3 on the baseline).
const NEWTON_ZONE: f64 = 0.2;
/// Residual (fraction of δ) below which a Newton step is taken to be the last one, and
/// its trial is solved on the whole chain instead of the window (see
/// `Ctx::iterate`). Quadratic convergence takes the baseline's fine mesh from 5e-6 to
/// 8e-9; from 1e-4 a step would still end near 1e-8 δ. Should it not converge, the
/// iteration goes on on the whole chain: slower, the same answer.
const LAST_STEP: f64 = 1e-4;
/// Tolerance of the coarse starting solves, fraction of δ (their own mesh error is larger).
const COARSE_TOLERANCE: f64 = 1e-3;

/// Solve on a given chain (used by tests to compare meshes).
///
/// Self-consistent damping: at iterate `U_k` the amplitudes `X_k = X(U_k)` fix the
/// elements; the linear solve with them gives `U'` and the residual
/// `max |X(U') − X_k| / δ` (the Picard residual physics.md defines). Unless it is below
/// the tolerance, the next iterate is Newton's step on `K(X(U)) U = b` from `U_k`,
/// whose Jacobian keeps the band (each X_e depends on its own two nodes), or `U'` when
/// Newton made the residual worse. Converges quadratically near the fixed point; the
/// linearisation rebuilds only the elements whose amplitude moved by more than
/// NEWTON_REBUILD and corrects the rest through ∂K/∂X.
pub fn solve_on(
    case: &Case,
    opts: &WaveOptions,
    chain: Chain,
    start: Option<&[f64]>,
    initial: Option<&[C]>,
) -> Result<WaveSolution, WaveError> {
    solve_chain(case, opts, chain, start, initial, Purpose::Answer)
}

fn solve_chain(
    case: &Case,
    opts: &WaveOptions,
    chain: Chain,
    start: Option<&[f64]>,
    initial: Option<&[C]>,
    purpose: Purpose,
) -> Result<WaveSolution, WaveError> {
    let omega = case.aot.omega();
    let delta = case.aot.delta();
    let mu = case.well.friction_factor;
    let visc = case.well.viscous_damping;
    let mut sys = System::new(&chain);
    let nl = chain.links.len();
    let coef = coulomb_coefficients(&chain, mu, omega);
    let sections = sections(&chain, omega);
    let floor = opts.x_floor * delta;
    let coulomb_damped = coef.iter().any(|&c| c > 0.0);
    let self_consistent = opts.damping == DampingMode::SelfConsistent && coulomb_damped;
    // The answer's elements take the damping at two points each; a coarse starting
    // mesh keeps one mean amplitude per element (its own error is larger anyway, and it
    // needs only to start the finer mesh inside Newton's basin).
    let two_point = purpose == Purpose::Answer && coulomb_damped;
    #[cfg(test)]
    let two_point = two_point && !tests_hook::MEAN_ELEMENTS.with(|h| h.get());
    let gauss = if two_point {
        gauss_weights(&chain, omega)
    } else {
        Vec::new()
    };

    let mut x: Vec<f64> = match start {
        Some(s) if s.len() == nl => s.iter().flat_map(|&v| [v.max(floor); 2]).collect(),
        Some(s) if s.len() == 2 * nl => s.iter().map(|&v| v.max(floor)).collect(),
        _ => vec![delta; 2 * nl],
    };
    let mut elements = vec![None; nl];
    // The amplitudes each element was built with (NaN: not built).
    let mut built = vec![f64::NAN; 2 * nl];
    let mut u = vec![C::new(0.0, 0.0); chain.nodes.len()];
    let ctx = Ctx {
        case,
        chain: &chain,
        win: std::cell::Cell::new(Window::full(&chain)),
        coef: &coef,
        sections: &sections,
        visc,
        omega,
        floor,
        purpose,
        gauss: &gauss,
    };
    match initial {
        Some(u0) if self_consistent && u0.len() == u.len() => u.copy_from_slice(u0),
        _ => ctx.picard(&mut sys, &x, &mut built, &mut elements, &mut u)?,
    }
    let mut convergence = Convergence {
        iterations: 1,
        converged: true,
        residual: 0.0,
        coarse_iterations: 0,
    };
    if self_consistent {
        convergence = ctx.iterate(
            &mut sys,
            opts,
            delta,
            &mut x,
            (&mut built, &mut elements),
            &mut u,
        )?;
    }
    Ok(WaveSolution {
        chain,
        u,
        elements,
        x,
        convergence,
        omega,
    })
}

/// The Coulomb coefficient `4 μ q / (π ω)` of each link (0 but for bars): its damping
/// is `c = visc + coef / X`.
fn coulomb_coefficients(chain: &Chain, mu: f64, omega: f64) -> Vec<f64> {
    chain
        .links
        .iter()
        .map(|l| match l {
            Link::Bar(b) => 4.0 * mu * b.q / (std::f64::consts::PI * omega),
            _ => 0.0,
        })
        .collect()
}

/// `√3 / 12`: the Gauss-point difference of the damping enters the element's diagonal
/// as `∓g`, `g = (√3/12) iωh (c₂ − c₁)` (see [`BarElement::with_gradient`]).
const GAUSS_GRADIENT: f64 = 0.144_337_567_297_406_43;

/// Above this undamped `κ₀h`, the Gauss-point weights are the linear ones.
const GAUSS_SHAPE_LIMIT: f64 = 1.5;

/// Each link's weights `[P, Q]` for its Gauss points `t₁ = h (1/2 − √3/6)` and
/// `t₂ = h − t₁`: `X₁ = |P U_a + Q U_b|`, `X₂ = |Q U_a + P U_b|`, from the undamped
/// bar's shape `sin κ₀(h − t) / sin κ₀h`, `sin κ₀t / sin κ₀h` (exact for a bar that
/// does not decay, and the second-order interpolation of |U| everywhere, where the
/// linear one leaves an error of order (κh)² in X). Past κ₀h = 1.5 the linear weights.
/// A run of identical links takes its weights once.
fn gauss_weights(chain: &Chain, omega: f64) -> Vec<[f64; 2]> {
    let t1 = 0.5 - 3f64.sqrt() / 6.0;
    let linear = [1.0 - t1, t1];
    let mut last: Option<(u64, u64, u64, [f64; 2])> = None;
    chain
        .links
        .iter()
        .map(|l| match l {
            Link::Bar(b) => {
                let key = (b.ea.to_bits(), b.m.to_bits(), b.h.to_bits());
                if let Some((ea, m, h, w)) = last
                    && (ea, m, h) == key
                {
                    return w;
                }
                let z = omega * (b.m / b.ea).sqrt() * b.h;
                let w = if z > 1e-6 && z <= GAUSS_SHAPE_LIMIT {
                    let sz = libm::sin(z);
                    [libm::sin(z * (1.0 - t1)) / sz, libm::sin(z * t1) / sz]
                } else {
                    linear
                };
                last = Some((key.0, key.1, key.2, w));
                w
            }
            _ => linear,
        })
        .collect()
}

/// U at a link's two Gauss points from its weights `[P, Q]` and end displacements:
/// `[P U_a + Q U_b, Q U_a + P U_b]`.
#[inline]
fn gauss_points([p, q]: [f64; 2], ua: C, ub: C) -> [C; 2] {
    [ua * p + ub * q, ua * q + ub * p]
}

/// Mean damping `c̄` and Gauss-point difference `c₂ − c₁` of a link with Coulomb
/// coefficient `coef` and amplitudes `x1`, `x2` at its Gauss points. The exact
/// `coef / X_k` give `c̄ = (coef/X̄) / (1 − ε²)` and `c₂ − c₁ = −(2coef/X̄) ε / (1 − ε²)`,
/// `X̄ = (X₁ + X₂)/2`, `ε = (X₂ − X₁)/(X₁ + X₂)`; where the vibration dies (ε → ±1) they
/// blow up and the step's linearisation with them, so the series are cut to
/// `1 + ε² − ε⁴` and `ε (1 + ε² − 2ε⁴)`: exact to the order the element keeps, bounded.
#[inline]
fn coulomb(coef: f64, x1: f64, x2: f64) -> (f64, f64) {
    let (_, e, base) = coulomb_terms(coef, x1, x2);
    let e2 = e * e;
    (
        base * (1.0 + e2 - e2 * e2),
        -2.0 * base * e * (1.0 + e2 - 2.0 * e2 * e2),
    )
}

/// `(X₁ + X₂, ε, coef / X̄)` of [`coulomb`] and its gradient.
#[inline]
fn coulomb_terms(coef: f64, x1: f64, x2: f64) -> (f64, f64, f64) {
    let s = x1 + x2;
    (s, (x2 - x1) / s, 2.0 * coef / s)
}

/// The gradients `(∂c̄/∂X_k, ∂(c₂ − c₁)/∂X_k)`, k = 1, 2, of [`coulomb`].
#[inline]
fn coulomb_gradient(coef: f64, x1: f64, x2: f64) -> ([f64; 2], [f64; 2]) {
    let (s, e, base) = coulomb_terms(coef, x1, x2);
    let e2 = e * e;
    let f = 1.0 + e2 - e2 * e2;
    let df = 2.0 * e - 4.0 * e * e2;
    let q = e * (1.0 + e2 - 2.0 * e2 * e2);
    let dq = 1.0 + 3.0 * e2 - 10.0 * e2 * e2;
    // ∂base/∂X_k = −base/s; ∂ε/∂X₁ = −2X₂/s², ∂ε/∂X₂ = 2X₁/s².
    let db = -base / s;
    let de = [-2.0 * x2 / (s * s), 2.0 * x1 / (s * s)];
    let mean = [db * f + base * df * de[0], db * f + base * df * de[1]];
    let diff = [
        -2.0 * (db * q + base * dq * de[0]),
        -2.0 * (db * q + base * dq * de[1]),
    ];
    (mean, diff)
}

/// Each bar link's section at ω (None for the other links).
fn sections(chain: &Chain, omega: f64) -> Vec<Option<Section>> {
    chain
        .links
        .iter()
        .map(|l| match l {
            Link::Bar(b) => Some(Section::new(b.ea, b.m, omega, b.h)),
            _ => None,
        })
        .collect()
}

/// Amplitude (fraction of δ) below which the string is cut from the iteration: where
/// the vibration has died to this, the string sticks (its elements sit at X_floor) and
/// what lies beyond couples back only through this amplitude, 8 orders of magnitude
/// under the rounding of the solution near the tool.
const CUT: f64 = 1e-24;

/// Nodes `lo..=hi` (links `lo..hi`) solved in an iteration. Outside, the string has
/// stuck: U there is frozen and the window's ends are held at their values (a
/// Dirichlet condition) unless they are the string's ends. The iteration ends with a
/// solve of the whole chain that checks the residual everywhere, so the window changes
/// the cost (it grows with the vibrating length, not the string length), not the answer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Window {
    lo: usize,
    hi: usize,
}

impl Window {
    fn full(chain: &Chain) -> Self {
        Window {
            lo: 0,
            hi: chain.nodes.len() - 1,
        }
    }

    /// The nodes from the first to the last with `|U| ≥ CUT δ`, plus one on each side.
    fn around(u: &[C], delta: f64) -> Self {
        let cut = CUT * delta;
        let last = u.len() - 1;
        #[cfg(test)]
        if tests_hook::NO_WINDOW.with(|w| w.get()) {
            return Window { lo: 0, hi: last };
        }
        match (
            u.iter().position(|v| abs(*v) >= cut),
            u.iter().rposition(|v| abs(*v) >= cut),
        ) {
            (Some(a), Some(b)) => Window {
                lo: a.saturating_sub(1),
                hi: (b + 1).min(last),
            },
            _ => Window { lo: 0, hi: last },
        }
    }

    fn links(self) -> std::ops::Range<usize> {
        self.lo..self.hi
    }
}

/// What every assembly needs.
struct Ctx<'a> {
    case: &'a Case,
    chain: &'a Chain,
    /// The nodes iterated on (see [`Window`]).
    win: std::cell::Cell<Window>,
    coef: &'a [f64],
    /// Each bar link's section at ω (None for the other links).
    sections: &'a [Option<Section>],
    visc: f64,
    omega: f64,
    floor: f64,
    purpose: Purpose,
    /// Each link's Gauss-point weights `[P, Q]` (see [`gauss_weights`]); empty when
    /// the elements take one mean amplitude.
    gauss: &'a [[f64; 2]],
}

impl Ctx<'_> {
    fn amplitudes(&self, u: &[C], x: &mut [f64]) {
        let links = self.win.get().links();
        if !self.gauss.is_empty() {
            for i in links {
                if self.coef[i] > 0.0 {
                    let [x1, x2] = self.gauss_amplitudes(i, u);
                    x[2 * i] = x1.max(self.floor);
                    x[2 * i + 1] = x2.max(self.floor);
                }
            }
            return;
        }
        // |U| once per node: each is the end of two links.
        let mut below = abs(u[links.start]);
        for i in links {
            let above = abs(u[i + 1]);
            if self.coef[i] > 0.0 {
                let v = (0.5 * (below + above)).max(self.floor);
                x[2 * i] = v;
                x[2 * i + 1] = v;
            }
            below = above;
        }
    }

    /// |U| at link i's two Gauss points from its end displacements (not floored).
    #[inline]
    fn gauss_amplitudes(&self, i: usize, u: &[C]) -> [f64; 2] {
        gauss_points(self.gauss[i], u[i], u[i + 1]).map(abs)
    }

    /// max |X(U) − built| / δ over the window, writing X(U) to `fresh` on the way (the
    /// next step's target: one pass instead of two).
    fn residual(&self, u: &[C], built: &[f64], delta: f64, fresh: &mut [f64]) -> f64 {
        let mut worst = 0.0f64;
        let links = self.win.get().links();
        if !self.gauss.is_empty() {
            for i in links {
                if self.coef[i] > 0.0 {
                    let [x1, x2] = self.gauss_amplitudes(i, u);
                    let (v1, v2) = (x1.max(self.floor), x2.max(self.floor));
                    fresh[2 * i] = v1;
                    fresh[2 * i + 1] = v2;
                    worst = worst
                        .max((v1 - built[2 * i]).abs())
                        .max((v2 - built[2 * i + 1]).abs());
                }
            }
            return worst / delta;
        }
        let mut below = abs(u[links.start]);
        for i in links {
            let above = abs(u[i + 1]);
            if self.coef[i] > 0.0 {
                let v = (0.5 * (below + above)).max(self.floor);
                fresh[2 * i] = v;
                fresh[2 * i + 1] = v;
                worst = worst.max((v - built[2 * i]).abs());
            }
            below = above;
        }
        worst / delta
    }

    /// Rebuild the elements whose amplitude changed since they were built.
    ///
    /// A run of identical elements (a uniform section at X_floor where the string
    /// sticks, or undamped) is built once: the element is a function of (EA, m, h, c).
    fn build(&self, x: &[f64], built: &mut [f64], elements: &mut [Option<BarElement>]) {
        self.build_within(x, built, elements, REBUILD_RELATIVE);
    }

    /// [`Self::build`] for the elements whose amplitude moved by more than `relative`.
    fn build_within(
        &self,
        x: &[f64],
        built: &mut [f64],
        elements: &mut [Option<BarElement>],
        relative: f64,
    ) {
        let win = self.win.get();
        for i in win.links() {
            let Link::Bar(b) = &self.chain.links[i] else {
                continue;
            };
            let (x1, x2) = (x[2 * i], x[2 * i + 1]);
            // Not built yet: `built` is NaN and the comparison fails.
            if (built[2 * i] - x1).abs() <= relative * x1
                && (built[2 * i + 1] - x2).abs() <= relative * x2
            {
                continue;
            }
            // The element is a function of (EA, m, h, c₁, c₂): a neighbour built at the
            // same amplitudes with the same section and coefficient is the same element.
            let bits = |a: f64, b: f64| a.to_bits() == b.to_bits();
            let same = i > win.lo
                && bits(built[2 * i - 2], x1)
                && bits(built[2 * i - 1], x2)
                && bits(self.coef[i - 1], self.coef[i])
                && matches!(&self.chain.links[i - 1],
                    Link::Bar(p) if bits(p.ea, b.ea) && bits(p.m, b.m) && bits(p.h, b.h));
            elements[i] = if same {
                elements[i - 1]
            } else {
                let section = self.sections[i].expect("a bar's section");
                if self.coef[i] <= 0.0 {
                    Some(section.element(self.visc))
                } else if self.gauss.is_empty() {
                    Some(section.element(self.visc + self.coef[i] / x1))
                } else {
                    let (mean, diff) = coulomb(self.coef[i], x1, x2);
                    let g = C::new(0.0, GAUSS_GRADIENT * self.omega * b.h * diff);
                    Some(section.element(self.visc + mean).with_gradient(g))
                }
            };
            built[2 * i] = x1;
            built[2 * i + 1] = x2;
        }
    }

    fn picard(
        &self,
        sys: &mut System,
        x: &[f64],
        built: &mut [f64],
        elements: &mut [Option<BarElement>],
        u: &mut [C],
    ) -> Result<(), WaveError> {
        self.build(x, built, elements);
        self.solve_linear(sys, elements, u)
    }

    /// Picard iterations `X ← X(U)`, `U ← K(X)⁻¹ b`, with Newton steps once the residual
    /// is small: each Newton trial is accepted only if the Picard residual at its
    /// amplitudes is lower than the current one, so the residual falls monotonically and
    /// the reported residual is always that of the returned profile.
    fn iterate(
        &self,
        sys: &mut System,
        opts: &WaveOptions,
        delta: f64,
        x: &mut [f64],
        (used, elements): (&mut Vec<f64>, &mut Vec<Option<BarElement>>),
        u: &mut [C],
    ) -> Result<Convergence, WaveError> {
        // State: amplitudes `used` (what the elements were built with) and U solving
        // K(used) U = b, with residual max |X(U) − used| / δ. Elements whose amplitude
        // did not change (e.g. at X_floor where the string sticks) are never rebuilt.
        let full = Window::full(self.chain);
        // Where the starting U (a first solve, or a coarser mesh's answer) has died out,
        // the string is held still from the start.
        self.win.set(full);
        self.amplitudes(u, x);
        self.build(x, used, elements);
        self.win.set(Window::around(u, delta));
        self.solve_linear(sys, elements, u)?;
        let mut iterations = 1;
        // X(U) of the current U: the target of Newton's step and of the plain one.
        let mut x_next = x.to_vec();
        let mut r = self.residual(u, used, delta, &mut x_next);
        let mut x_candidate = x_next.clone();
        let mut alt_used = used.clone();
        let mut alt_elements = elements.clone();
        let mut newton_trial = u.to_vec();
        let mut candidate = u.to_vec();
        while iterations < opts.max_iterations {
            if r < opts.tolerance {
                if self.win.get() == full || self.purpose == Purpose::Start {
                    break;
                }
                // Converged on the window: check the whole chain with one more solve.
                r = self.solve_whole(sys, elements, u, used, delta, &mut x_next)?;
                iterations += 1;
                candidate.copy_from_slice(u);
                newton_trial.copy_from_slice(u);
                continue;
            }
            let mut accepted = false;
            // Outside the window u, candidate and newton_trial agree: copy the window only.
            let nodes = self.win.get().lo..=self.win.get().hi;
            if r < NEWTON_ZONE {
                // Newton linearises at X(U): the elements whose amplitude moved by more
                // than NEWTON_REBUILD are rebuilt for it, the rest enter through ∂K/∂X
                // (see `newton_step`). The trial's elements are built in the other set.
                self.build_within(&x_next, used, elements, NEWTON_REBUILD);
                newton_trial[nodes.clone()].copy_from_slice(&u[nodes.clone()]);
                if self.newton_step(sys, used, &x_next, elements, &mut newton_trial) {
                    self.amplitudes(&newton_trial, x);
                    self.build(x, &mut alt_used, &mut alt_elements);
                    #[cfg(test)]
                    let last_step = !tests_hook::NO_LAST_STEP.with(|h| h.get());
                    #[cfg(not(test))]
                    let last_step = true;
                    if last_step && r < LAST_STEP && self.purpose == Purpose::Answer {
                        // Newton from here is all but certain to converge: solve its
                        // trial on the whole chain at once instead of on the window and
                        // then again on the whole chain (the same elements: the same U).
                        self.win.set(full);
                    }
                    self.solve_linear(sys, &alt_elements, &mut candidate)?;
                    iterations += 1;
                    let rn = self.residual(&candidate, &alt_used, delta, &mut x_candidate);
                    if rn < r {
                        r = rn;
                        accepted = true;
                    }
                }
            }
            if !accepted {
                self.build(&x_next, &mut alt_used, &mut alt_elements);
                self.solve_linear(sys, &alt_elements, &mut candidate)?;
                iterations += 1;
                r = self.residual(&candidate, &alt_used, delta, &mut x_candidate);
            }
            // The new elements become current; the old ones are rebuilt on demand. (The
            // window may have widened to the whole chain.)
            let nodes = self.win.get().lo..=self.win.get().hi;
            u[nodes.clone()].copy_from_slice(&candidate[nodes]);
            std::mem::swap(used, &mut alt_used);
            std::mem::swap(elements, &mut alt_elements);
            std::mem::swap(&mut x_next, &mut x_candidate);
        }
        if self.win.get() != full && self.purpose == Purpose::Answer {
            // Out of iterations on the window: report the residual of the whole chain.
            r = self.solve_whole(sys, elements, u, used, delta, &mut x_next)?;
        }
        x.copy_from_slice(used);
        Ok(Convergence {
            iterations,
            converged: r < opts.tolerance,
            residual: r,
            coarse_iterations: 0,
        })
    }

    /// Widen the window to the whole chain, solve it with the current elements (built
    /// with amplitudes `used`) and return its residual (X(U) in `fresh`).
    fn solve_whole(
        &self,
        sys: &mut System,
        elements: &[Option<BarElement>],
        u: &mut [C],
        used: &[f64],
        delta: f64,
        fresh: &mut [f64],
    ) -> Result<f64, WaveError> {
        self.win.set(Window::full(self.chain));
        self.solve_linear(sys, elements, u)?;
        Ok(self.residual(u, used, delta, fresh))
    }

    /// [`linear_solve`] on the current window.
    fn solve_linear(
        &self,
        sys: &mut System,
        elements: &[Option<BarElement>],
        u: &mut [C],
    ) -> Result<(), WaveError> {
        linear_solve(
            self.case,
            self.chain,
            sys,
            self.omega,
            elements,
            u,
            self.win.get(),
        )
    }

    /// One Newton step on the pair `K(X) U = b`, `X = X(U)` from `u`, with `elements`
    /// built at the amplitudes `used` and `target = X(u)`. Eliminating
    /// `ΔX = target − used + X'(u) ΔU` leaves the banded system
    /// `(K + B X') ΔU = −(K U − b) − B (target − used)`, `B = ∂(K(X) U)/∂X`: with
    /// `used = target` it is Newton's step on `K(X(U)) U = b`. `u` is updated in place;
    /// false if the Jacobian is singular.
    fn newton_step(
        &self,
        sys: &mut System,
        used: &[f64],
        target: &[f64],
        elements: &[Option<BarElement>],
        u: &mut [C],
    ) -> bool {
        let chain = self.chain;
        let win = self.win.get();
        let (dlo, dhi) = (sys.dof[win.lo], sys.dof[win.hi]);
        let n = dhi - dlo + 1;
        let mut jac = std::mem::take(&mut sys.jac);
        let mut r = std::mem::take(&mut sys.rhs);
        // Links run up the chain: each block and right-hand side entry is first written
        // by the link ending at it, then added to by the link starting at it (the first
        // unknown is zeroed). No zeroing pass.
        jac.resize_stale(n);
        jac.zero_diag(0);
        r.resize(n, [0.0; 2]);
        r[0] = [0.0; 2];
        let w2 = self.omega * self.omega;
        let put = |jac: &mut Jacobian, p: usize, q: usize, a: C| jac.add_complex(p, q, a);
        let add_r = |r: &mut [[f64; 2]], p: usize, v: C| {
            r[p][0] += v.re;
            r[p][1] += v.im;
        };
        // The real 2×2 form of multiplication by a complex number.
        let real = |a: C| [a.re, -a.im, a.im, a.re];
        for i in win.links() {
            let (p, q) = (sys.dof[i] - dlo, sys.dof[i + 1] - dlo);
            let (ua, ub) = (u[i], u[i + 1]);
            let (ka, kb, k12, mut ra, mut rb) = match chain.links[i] {
                Link::Bar(_) => {
                    let el = elements[i].expect("assembled");
                    let (ka, kb) = el.diagonal();
                    (ka, kb, el.k12, ka * ua + el.k12 * ub, el.k12 * ua + kb * ub)
                }
                Link::Spring { k, force, .. } => {
                    let kc = C::new(k, 0.0);
                    (kc, kc, -kc, kc * (ua - ub) + force, kc * (ub - ua) - force)
                }
                Link::Jump { .. } => continue,
            };
            debug_assert_eq!(q, p + 1, "links couple consecutive unknowns");
            let (mut pp, mut pq) = (real(ka), real(k12));
            let (mut qp, mut qq) = (pq, real(kb));
            let outer = |blk: &mut [f64; 4], g: C, w: [f64; 2]| {
                blk[0] += g.re * w[0];
                blk[1] += g.re * w[1];
                blk[2] += g.im * w[0];
                blk[3] += g.im * w[1];
            };
            let two_point = !self.gauss.is_empty() && self.coef[i] > 0.0;
            if let (Link::Bar(b), true) = (&chain.links[i], two_point) {
                let points = gauss_points(self.gauss[i], ua, ub);
                let mags = points.map(abs);
                let gap = [0, 1].map(|k| target[2 * i + k] - used[2 * i + k]);
                // A link stuck at X_floor on both points, at its build amplitudes, adds
                // nothing: skip its derivatives, as the mean-amplitude branch below does.
                let moves = mags.map(|m| m > self.floor);
                if moves.contains(&true) || gap.iter().any(|&g| g != 0.0) {
                    // B: ∂/∂X_k of K(X) U through c̄ and g (two Gauss points, k = 1, 2),
                    // and X' = ∂X_k/∂(Re U, Im U): X_k = |P U_a + Q U_b| (or Q, P).
                    let el = elements[i].expect("assembled");
                    let (x1, x2) = (used[2 * i], used[2 * i + 1]);
                    let (dmean, ddiff) = coulomb_gradient(self.coef[i], x1, x2);
                    let (d11, d12) = el.d_dc(self.omega);
                    let (fa, fb) = (d11 * ua + d12 * ub, d12 * ua + d11 * ub);
                    let gf = C::new(0.0, GAUSS_GRADIENT * self.omega * b.h);
                    let [wp, wq] = self.gauss[i];
                    for k in 0..2 {
                        let ga = fa * dmean[k] - ua * gf * ddiff[k];
                        let gb = fb * dmean[k] + ub * gf * ddiff[k];
                        ra += ga * gap[k];
                        rb += gb * gap[k];
                        let (pa, pb) = if k == 0 { (wp, wq) } else { (wq, wp) };
                        let (v, m) = (points[k], mags[k]);
                        if moves[k] {
                            let unit = [v.re / m, v.im / m];
                            outer(&mut pp, ga, [pa * unit[0], pa * unit[1]]);
                            outer(&mut pq, ga, [pb * unit[0], pb * unit[1]]);
                            outer(&mut qp, gb, [pa * unit[0], pa * unit[1]]);
                            outer(&mut qq, gb, [pb * unit[0], pb * unit[1]]);
                        }
                    }
                }
            } else if let Link::Bar(_) = chain.links[i] {
                let xa = 0.5 * (abs(ua) + abs(ub));
                let gap = target[2 * i] - used[2 * i];
                let moves = xa > self.floor;
                if self.coef[i] > 0.0 && (moves || gap != 0.0) {
                    // B: ∂/∂X of K(X) U through the element's damping c = coef / X.
                    let el = elements[i].expect("assembled");
                    let dcdx = -self.coef[i] / (used[2 * i] * used[2 * i]);
                    let (d11, d12) = el.d_dc(self.omega);
                    let gp = (d11 * ua + d12 * ub) * dcdx;
                    let gq = (d12 * ua + d11 * ub) * dcdx;
                    ra += gp * gap;
                    rb += gq * gap;
                    if moves {
                        // B X': ∂X/∂(Re U, Im U) at each end is U / (2|U|).
                        let unit = |v: C| {
                            let m = abs(v);
                            if m > 0.0 {
                                [0.5 * v.re / m, 0.5 * v.im / m]
                            } else {
                                [0.0, 0.0]
                            }
                        };
                        let (wa, wb) = (unit(ua), unit(ub));
                        outer(&mut pp, gp, wa);
                        outer(&mut pq, gp, wb);
                        outer(&mut qp, gq, wa);
                        outer(&mut qq, gq, wb);
                    }
                }
            }
            jac.link(p, pp, pq, qp, qq);
            add_r(&mut r, p, ra);
            r[q] = [rb.re, rb.im];
        }
        for (i, ui) in u.iter().enumerate().take(win.hi + 1).skip(win.lo) {
            let node = &chain.nodes[i];
            if node.mass > 0.0 {
                let p = sys.dof[i] - dlo;
                let m = C::new(-w2 * node.mass, 0.0);
                put(&mut jac, p, p, m);
                add_r(&mut r, p, m * *ui);
            }
        }
        let last = chain.nodes.len() - 1;
        for (end, node, cut) in [
            (self.case.bit, 0, win.lo > 0),
            (self.case.top, last, win.hi < last),
        ] {
            if cut {
                // A window end: U stays where it is (zero increment).
                let p = if node == 0 { 0 } else { n - 1 };
                jac.identity_row(p);
                r[p] = [0.0, 0.0];
                continue;
            }
            let p = sys.dof[node] - dlo;
            match end {
                End::Free => {}
                End::MassSpring { stiffness, mass } => {
                    let k = C::new(stiffness - w2 * mass, 0.0);
                    put(&mut jac, p, p, k);
                    add_r(&mut r, p, k * u[node]);
                }
                End::Fixed => {
                    jac.identity_row(p);
                    r[p] = [u[node].re, u[node].im];
                }
            }
        }
        for v in &mut r {
            *v = [-v[0], -v[1]];
        }
        let solved = jac.solve(&mut r);
        if solved {
            for (i, ui) in u.iter_mut().enumerate().take(win.hi + 1).skip(win.lo) {
                let p = sys.dof[i] - dlo;
                *ui += C::new(r[p][0], r[p][1]);
            }
        }
        sys.jac = jac;
        sys.rhs = r;
        solved
    }
}

/// Assemble the tridiagonal system of the window's links from built elements and
/// solve it for `u` there (window ends that are not string ends keep their U).
fn linear_solve(
    case: &Case,
    chain: &Chain,
    sys: &mut System,
    omega: f64,
    elements: &[Option<BarElement>],
    u: &mut [C],
    win: Window,
) -> Result<(), WaveError> {
    let z = C::new(0.0, 0.0);
    let (dlo, dhi) = (sys.dof[win.lo], sys.dof[win.hi]);
    // Links run up the chain, so each unknown's diagonal and right-hand side are first
    // written by the link ending at it (assigned) and then by the link starting at it
    // (added); its off-diagonals by the link starting at it alone. No zeroing pass.
    sys.d[dlo] = z;
    sys.b[dlo] = z;
    let w2 = omega * omega;
    for i in win.links() {
        let (p, q) = (sys.dof[i], sys.dof[i + 1]);
        let (oa, ob) = (sys.off[i], sys.off[i + 1]);
        let (ka, kb, k12, force) = match chain.links[i] {
            Link::Bar(_) => {
                let el = elements[i].expect("built");
                let (ka, kb) = el.diagonal();
                (ka, kb, el.k12, 0.0)
            }
            Link::Spring { k, force, .. } => {
                (C::new(k, 0.0), C::new(k, 0.0), C::new(-k, 0.0), force)
            }
            Link::Jump { .. } => continue,
        };
        sys.d[p] += ka;
        sys.d[q] = kb;
        sys.du[p] = k12;
        sys.dl[p] = k12;
        if oa == 0.0 && ob == 0.0 {
            sys.b[p] -= force;
            sys.b[q] = C::new(force, 0.0);
        } else {
            sys.b[p] -= ka * oa + k12 * ob + force;
            sys.b[q] = -(k12 * oa + kb * ob - force);
        }
    }
    for i in win.lo..=win.hi {
        let mass = chain.nodes[i].mass;
        if mass > 0.0 {
            let p = sys.dof[i];
            sys.d[p] -= w2 * mass;
            sys.b[p] += w2 * mass * sys.off[i];
        }
    }
    let last_node = chain.nodes.len() - 1;
    if win.lo == 0 {
        apply_end(sys, 0, case.bit, w2, true, (dlo, dhi));
    } else {
        let value = u[win.lo] - sys.off[win.lo];
        hold(sys, dlo, value, true, (dlo, dhi));
    }
    if win.hi == last_node {
        apply_end(sys, last_node, case.top, w2, false, (dlo, dhi));
    } else {
        let value = u[win.hi] - sys.off[win.hi];
        hold(sys, dhi, value, false, (dlo, dhi));
    }
    let solved = tridiag::solve_twisted(
        &sys.dl[dlo..dhi],
        &sys.d[dlo..=dhi],
        &sys.du[dlo..dhi],
        &mut sys.b[dlo..=dhi],
        &mut sys.fill,
    )
    .unwrap_or_else(|| {
        tridiag::solve_complex_with(
            &mut sys.dl[dlo..dhi],
            &mut sys.d[dlo..=dhi],
            &mut sys.du[dlo..dhi],
            &mut sys.b[dlo..=dhi],
            &mut sys.fill,
        )
    });
    if !solved {
        return Err(WaveError::Singular);
    }
    for (i, ui) in u.iter_mut().enumerate().take(win.hi + 1).skip(win.lo) {
        *ui = sys.b[sys.dof[i]] + sys.off[i];
    }
    Ok(())
}

/// Prescribe unknown `p` (x = value) in the system of dofs `range`, eliminating its
/// coupling to the neighbour inside (above it at the bottom, below it at the top).
fn hold(sys: &mut System, p: usize, value: C, bottom: bool, (dlo, dhi): (usize, usize)) {
    sys.d[p] = C::new(1.0, 0.0);
    sys.b[p] = value;
    if bottom {
        if p < dhi {
            let c = sys.dl[p];
            sys.b[p + 1] -= c * value;
            sys.dl[p] = C::new(0.0, 0.0);
            sys.du[p] = C::new(0.0, 0.0);
        }
    } else if p > dlo {
        let c = sys.du[p - 1];
        sys.b[p - 1] -= c * value;
        sys.du[p - 1] = C::new(0.0, 0.0);
        sys.dl[p - 1] = C::new(0.0, 0.0);
    }
}

fn apply_end(
    sys: &mut System,
    node: usize,
    end: End,
    w2: f64,
    bottom: bool,
    range: (usize, usize),
) {
    let p = sys.dof[node];
    let off = sys.off[node];
    match end {
        End::Free => {}
        End::MassSpring { stiffness, mass } => {
            let k = stiffness - w2 * mass;
            sys.d[p] += k;
            sys.b[p] -= k * off;
        }
        // U = x + off = 0: x = −off.
        End::Fixed => hold(sys, p, C::new(-off, 0.0), bottom, range),
    }
}
#[cfg(test)]
mod tests_hook {
    thread_local! {
        /// Iterate on the whole chain (to compare with the windowed iteration).
        pub static NO_WINDOW: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
        /// Solve the last Newton trial on the window and then check the whole chain
        /// with a second solve, as before `LAST_STEP`.
        pub static NO_LAST_STEP: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
        /// The answer's elements take one mean amplitude each, as a starting mesh's.
        pub static MEAN_ELEMENTS: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    }
}

#[cfg(test)]
mod window_tests {
    use super::*;
    use crate::engine::case::samples;

    /// 16 km of drill pipe with the tool `at` m above the bit, μ: the uniform sample
    /// with pipe added below its tool.
    fn long(at: f64, mu: f64) -> Case {
        samples::uniform_above(16_000.0, mu, at)
            .validate()
            .expect("valid")
    }

    #[test]
    fn the_last_step_on_the_whole_chain_saves_a_solve_not_a_digit() {
        let cases = [
            samples::baseline().validate().expect("valid"),
            long(30.0, 0.2),
            long(8_000.0, 0.6),
        ];
        for case in cases {
            // On the uniform mesh, where each case's last step starts below LAST_STEP
            // (the graded one reaches some of them in a step from farther out).
            let opts = WaveOptions {
                graded: false,
                ..case.wave_options()
            };
            let merged = solve(&case, &opts, None).expect("solves");
            tests_hook::NO_LAST_STEP.with(|h| h.set(true));
            let apart = solve(&case, &opts, None).expect("solves");
            tests_hook::NO_LAST_STEP.with(|h| h.set(false));
            assert!(merged.convergence.converged && apart.convergence.converged);
            // The same elements solved on the same whole chain: the same bits.
            assert_eq!(merged.u, apart.u);
            assert_eq!(
                merged.convergence.residual.to_bits(),
                apart.convergence.residual.to_bits()
            );
            assert_eq!(
                merged.convergence.iterations + 1,
                apart.convergence.iterations,
                "one solve fewer: {:?} {:?}",
                merged.convergence,
                apart.convergence
            );
        }
    }

    #[test]
    fn the_window_changes_the_cost_not_the_answer() {
        // Tool near the bit (cut above only) and mid-string (cut on both sides).
        for (at, mu) in [(30.0, 0.2), (8_000.0, 0.2), (8_000.0, 0.6)] {
            let case = long(at, mu);
            let opts = case.wave_options();
            let windowed = solve(&case, &opts, None).expect("solves");
            tests_hook::NO_WINDOW.with(|w| w.set(true));
            let whole = solve(&case, &opts, None).expect("solves");
            tests_hook::NO_WINDOW.with(|w| w.set(false));
            let delta = case.aot.delta();
            assert!(windowed.convergence.converged && whole.convergence.converged);
            let worst = windowed
                .u
                .iter()
                .zip(&whole.u)
                .map(|(a, b)| (a - b).norm() / delta)
                .fold(0.0, f64::max);
            // Both are converged to 1e-6 δ on the amplitudes: they agree to that order.
            assert!(worst < 2e-6, "tool at {at} m, μ {mu}: {worst:e}");
            // The windowed answer is a fixed point on the whole chain.
            let again = solve_on(
                &case,
                &WaveOptions {
                    damping: DampingMode::Paper,
                    ..opts
                },
                windowed.chain.clone(),
                Some(&windowed.x),
                None,
            )
            .expect("solves");
            let floor = opts.x_floor * delta;
            let gauss = gauss_weights(&windowed.chain, case.aot.omega());
            let residual = (0..windowed.chain.links.len())
                .filter(|&i| matches!(windowed.chain.links[i], Link::Bar(_)))
                .flat_map(|i| {
                    let [v1, v2] = gauss_points(gauss[i], again.u[i], again.u[i + 1]);
                    [(v1, 2 * i), (v2, 2 * i + 1)]
                })
                .map(|(v, k)| (v.norm().max(floor) - windowed.x[k]).abs() / delta)
                .fold(0.0, f64::max);
            assert!(residual < opts.tolerance, "residual {residual:e}");
            // The far end is still: the string stuck long before it.
            let far = if at < 1000.0 {
                *windowed.u.last().unwrap()
            } else {
                windowed.u[0]
            };
            assert!(far.norm() < 1e-20 * delta);
        }
    }
}

#[cfg(test)]
mod linear_at_nodes_tests {
    use super::*;
    use crate::engine::case::samples;

    #[test]
    fn probes_in_one_pass_equal_probes_one_by_one() {
        use crate::engine::case::KindSpec;
        use crate::engine::response::wave_stations;
        // The baseline, and with a spring ("Flex Joint") and a lumped mass ("UBHO").
        let mut points = samples::baseline();
        points.string[5].kind = KindSpec::Spring;
        points.string[5].stiffness = Some(1e9);
        points.string[3].kind = KindSpec::Mass;
        points.string[3].mass = Some(500.0);
        let cases = [samples::baseline(), points].map(|c| c.validate().expect("valid"));
        for case in cases {
            let sol = solve(&case, &case.wave_options(), None).expect("solves");
            let mut at: Vec<(f64, bool)> = wave_stations(&case)
                .iter()
                .map(|&(s, side, _)| (s, side == Some(crate::engine::response::Side::Above)))
                .collect();
            // Every node and the points just off it, both sides, then out of order.
            for nd in &sol.chain.nodes {
                for s in [nd.s - 1e-12, nd.s, nd.s + 1e-7] {
                    at.push((s, false));
                    at.push((s, true));
                }
            }
            at.sort_by(|a, b| a.0.total_cmp(&b.0));
            at.extend([
                (2000.0, true),
                (5.0, false),
                (case.aot.position, true),
                (-1.0, false),
            ]);
            let fast = sol.probe_all(at.iter().copied());
            for (&(s, above), p) in at.iter().zip(&fast) {
                let one = sol.probe(s, above);
                assert_eq!((p.u, p.n), (one.u, one.n), "s {s}, above {above}");
            }
        }
    }

    #[test]
    fn ordered_pass_equals_one_probe_per_node() {
        let case = samples::baseline().validate().expect("valid");
        let opts = case.wave_options();
        let coarse_opts = WaveOptions {
            element_length: 40.0,
            ..opts
        };
        let coarse = solve(&case, &coarse_opts, None).expect("solves");
        let fine = Chain::build(&case, 3.0, opts.excitation, ToolAs::Source);
        let fast = coarse.linear_at_nodes(&fine);
        for (i, got) in fast.iter().enumerate() {
            let above = i > 0 && !matches!(fine.links[i - 1], Link::Bar(_));
            let want = coarse.probe_linear(fine.nodes[i].s, above);
            assert!(
                (*got - want).norm() <= 1e-15 * want.norm().max(1e-12),
                "node {i}"
            );
        }
    }
}

#[cfg(test)]
mod two_point_tests {
    use super::*;
    use crate::engine::case::Excitation;

    #[test]
    fn the_damping_gradients_are_the_derivatives() {
        let coef = 3.7;
        for (x1, x2) in [(1.0, 1.0), (1.0, 1.3), (2.0, 0.5), (1e-3, 0.9), (0.7, 1e-4)] {
            let (dm, dd) = coulomb_gradient(coef, x1, x2);
            for k in 0..2 {
                let h = 1e-4 * if k == 0 { x1 } else { x2 };
                let at = |d: f64| {
                    if k == 0 {
                        coulomb(coef, x1 + d, x2)
                    } else {
                        coulomb(coef, x1, x2 + d)
                    }
                };
                let ((mp, dp), (mm, dmm)) = (at(h), at(-h));
                let (fm, fd) = ((mp - mm) / (2.0 * h), (dp - dmm) / (2.0 * h));
                // Central differences: truncation ~ (h/x)² = 1e-8, round-off ~ 1e-12.
                let scale = coef / (x1 * x1 + x2 * x2);
                let close = |f: f64, a: f64| (f - a).abs() <= 1e-6 * (a.abs() + scale);
                assert!(close(fm, dm[k]), "{x1} {x2} mean {k}: {fm} vs {}", dm[k]);
                assert!(close(fd, dd[k]), "{x1} {x2} diff {k}: {fd} vs {}", dd[k]);
            }
        }
    }

    #[test]
    fn equal_amplitudes_give_the_mean_element() {
        // ε = 0: c̄ = coef / X and no gradient, bit for bit what a starting mesh builds.
        for x in [1e-9, 0.3, 7.0] {
            let (mean, diff) = coulomb(2.5, x, x);
            assert_eq!(mean.to_bits(), (2.5 / x).to_bits());
            assert_eq!(diff.abs().to_bits(), 0);
        }
        // Steeper amplitudes damp the lower Gauss point more: c₁ > c₂ when X₁ < X₂.
        let (_, diff) = coulomb(1.0, 0.5, 1.5);
        assert!(diff < 0.0);
    }

    #[test]
    fn gauss_weights_interpolate_the_undamped_shape() {
        // A bar vibrating undamped as sin κ₀s: |U| at the Gauss points is exact.
        let case = crate::engine::case::samples::baseline()
            .validate()
            .expect("valid");
        let omega = case.aot.omega();
        let chain = Chain::build(&case, 40.0, Excitation::Displacement, ToolAs::Source);
        let gauss = gauss_weights(&chain, omega);
        let t1 = 0.5 - 3f64.sqrt() / 6.0;
        let mut checked = 0;
        for (i, link) in chain.links.iter().enumerate() {
            let Link::Bar(b) = link else { continue };
            let k0 = omega * (b.m / b.ea).sqrt();
            if k0 * b.h > GAUSS_SHAPE_LIMIT {
                assert_eq!(gauss[i].map(f64::to_bits), [1.0 - t1, t1].map(f64::to_bits));
                continue;
            }
            let (s0, [p, q]) = (chain.nodes[i].s, gauss[i]);
            let shape = |s: f64| (k0 * s + 0.3).sin();
            let (ua, ub) = (shape(s0), shape(s0 + b.h));
            let want = [shape(s0 + t1 * b.h), shape(s0 + (1.0 - t1) * b.h)];
            let got = [p * ua + q * ub, q * ua + p * ub];
            for k in 0..2 {
                assert!(
                    (got[k] - want[k]).abs() < 1e-12,
                    "link {i}: {got:?} vs {want:?}"
                );
            }
            checked += 1;
        }
        assert!(checked > 50);
    }
}

#[cfg(test)]
mod newton_tests {
    use super::*;
    use crate::engine::case::samples;

    /// Runs `f` with the assembly context of `sol`'s chain: two-point elements when
    /// `two_point`, else one mean amplitude per element.
    fn with_ctx<T>(
        case: &Case,
        sol: &WaveSolution,
        two_point: bool,
        f: impl FnOnce(&Ctx<'_>) -> T,
    ) -> T {
        let opts = case.wave_options();
        let (omega, delta) = (case.aot.omega(), case.aot.delta());
        let coef = coulomb_coefficients(&sol.chain, case.well.friction_factor, omega);
        let sections = sections(&sol.chain, omega);
        let gauss = if two_point {
            gauss_weights(&sol.chain, omega)
        } else {
            Vec::new()
        };
        let ctx = Ctx {
            case,
            chain: &sol.chain,
            win: std::cell::Cell::new(Window::full(&sol.chain)),
            coef: &coef,
            sections: &sections,
            visc: case.well.viscous_damping,
            omega,
            floor: opts.x_floor * delta,
            purpose: Purpose::Answer,
            gauss: &gauss,
        };
        f(&ctx)
    }

    /// One Newton step on the whole chain of `sol` from `u0`, with the elements built at
    /// `used` and the target amplitudes `target`.
    fn step(
        case: &Case,
        sol: &WaveSolution,
        two_point: bool,
        u0: &[C],
        (used, target): (&[f64], &[f64]),
    ) -> Vec<C> {
        with_ctx(case, sol, two_point, |ctx| {
            let mut built = vec![f64::NAN; used.len()];
            let mut elements = vec![None; sol.chain.links.len()];
            ctx.build(used, &mut built, &mut elements);
            let mut sys = System::new(&sol.chain);
            let mut u = u0.to_vec();
            assert!(ctx.newton_step(&mut sys, &built, target, &elements, &mut u));
            u
        })
    }

    fn amplitudes(case: &Case, sol: &WaveSolution, two_point: bool, u: &[C]) -> Vec<f64> {
        let mut x = vec![case.aot.delta(); 2 * sol.chain.links.len()];
        with_ctx(case, sol, two_point, |ctx| ctx.amplitudes(u, &mut x));
        x
    }

    fn worst(a: &[C], b: &[C], delta: f64) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).norm() / delta)
            .fold(0.0, f64::max)
    }

    #[test]
    fn newton_steps_are_quadratic_and_stale_elements_enter_to_second_order() {
        for two_point in [true, false] {
            newton_is_quadratic(two_point);
        }
    }

    /// The test above for two-point elements (an answer's) or mean-amplitude ones (a
    /// starting mesh's).
    fn newton_is_quadratic(two_point: bool) {
        let case = samples::baseline().validate().expect("valid");
        let opts = WaveOptions {
            element_length: 12.0,
            tolerance: 1e-12,
            graded: false,
            ..case.wave_options()
        };
        let purpose = if two_point {
            Purpose::Answer
        } else {
            Purpose::Start
        };
        let sol = solve_mesh(&case, &opts, None, purpose).expect("solves");
        assert!(
            sol.convergence.converged,
            "{two_point} {:?}",
            sol.convergence
        );
        let delta = case.aot.delta();
        let floor = opts.x_floor * delta;
        // A smooth perturbation of relative size eps where the string vibrates, the same
        // on both nodes of a jump (they share an unknown).
        let perturbed = |eps: f64| -> Vec<C> {
            let mut p = C::new(0.0, 0.0);
            (0..sol.u.len())
                .map(|i| {
                    if i == 0 || !matches!(sol.chain.links[i - 1], Link::Jump { .. }) {
                        p = C::from_polar(eps * sol.u[i].norm(), sol.chain.nodes[i].s / 97.0);
                    }
                    sol.u[i] + p
                })
                .collect()
        };
        let mut errors = Vec::new();
        for eps in [1e-3, 1e-4] {
            let u0 = perturbed(eps);
            let target = amplitudes(&case, &sol, two_point, &u0);
            let consistent = step(&case, &sol, two_point, &u0, (&target, &target));
            let before = worst(&u0, &sol.u, delta);
            let after = worst(&consistent, &sol.u, delta);
            errors.push((before, after));
            // Elements built at amplitudes off by a relative 1e-3 (as the partial rebuild
            // leaves them): the step moves by far less than their first-order effect.
            let stale: Vec<f64> = target
                .iter()
                .enumerate()
                .map(|(i, x)| (x * (1.0 + 1e-3 * (i as f64 / 7.0).cos())).max(floor))
                .collect();
            let linearised = step(&case, &sol, two_point, &u0, (&stale, &target));
            let gap = worst(&linearised, &consistent, delta);
            assert!(
                gap < 1e-2 * before,
                "two-point {two_point}, eps {eps}: stale {gap:e}, step {before:e}"
            );
        }
        // Quadratic: ten times closer before the step, about a hundred times after.
        let (r1, r2) = (errors[0].1 / errors[0].0, errors[1].1 / errors[1].0);
        assert!(errors[0].1 < 0.1 * errors[0].0, "{two_point} {errors:?}");
        assert!(
            r2 < 0.3 * r1,
            "two-point {two_point}: not quadratic: {errors:?}"
        );
        eprintln!("two-point {two_point}: {errors:?}");
    }
}

#[cfg(test)]
mod graded_tests {
    use super::*;
    use crate::engine::case::{Excitation, samples};

    /// |U| at 81 points along the string.
    fn profile(case: &Case, h: f64, graded: bool) -> (Vec<f64>, usize) {
        let opts = WaveOptions {
            element_length: h,
            graded,
            ..case.wave_options()
        };
        let sol = solve(case, &opts, None).expect("solves");
        assert!(sol.convergence.converged, "{:?}", sol.convergence);
        let len = case.length();
        let amps = (0..=80)
            .map(|k| abs(sol.probe(k as f64 * len / 80.0, true).u))
            .collect();
        (amps, sol.chain.bar_count())
    }

    /// (largest error / peak, largest relative error where |U| > 1 % of the peak).
    fn errors(a: &[f64], reference: &[f64]) -> (f64, f64) {
        let peak = reference.iter().copied().fold(0.0, f64::max);
        let worst = a
            .iter()
            .zip(reference)
            .map(|(x, r)| (x - r).abs())
            .fold(0.0, f64::max);
        let local = a
            .iter()
            .zip(reference)
            .filter(|(_, r)| **r > 0.01 * peak)
            .map(|(x, r)| (x - r).abs() / r)
            .fold(0.0, f64::max);
        (worst / peak, local)
    }

    /// The baseline at μ 0.2 and 0.5 and a uniform 4 km string.
    fn accuracy_cases() -> Vec<(String, Case)> {
        let mut cases = Vec::new();
        for mu in [0.2, 0.5] {
            let mut spec = samples::baseline();
            spec.well.friction_factor = mu;
            cases.push((format!("baseline μ {mu}"), spec.validate().expect("valid")));
        }
        cases.push((
            "4 km".into(),
            samples::uniform_above(4_000.0, 0.2, 30.0)
                .validate()
                .expect("valid"),
        ));
        cases
    }

    #[test]
    fn the_graded_mesh_is_as_accurate_as_the_uniform_one_with_fewer_elements() {
        let cases = accuracy_cases();
        let h = crate::engine::case::DEFAULT_ELEMENT_LENGTH;
        for (name, case) in cases {
            let (reference, _) = profile(&case, 0.75, false);
            let (uniform, n_uniform) = profile(&case, h, false);
            let (graded, n_graded) = profile(&case, h, true);
            let (eu, lu) = errors(&uniform, &reference);
            let (eg, lg) = errors(&graded, &reference);
            eprintln!(
                "{name}: uniform {n_uniform} {eu:.3e} {lu:.3e}, graded {n_graded} {eg:.3e} {lg:.3e}"
            );
            // Against 0.75 m, whose own error is 1/64 of 6 m's (fourth order). The
            // graded mesh's coarse elements sit where |U| varies little, but in the
            // decay its local error may reach twice the uniform mesh's.
            assert!(eg <= 1.1 * eu + 2e-5, "{name}: {eg:.3e} vs {eu:.3e}");
            assert!(lg <= 2.5 * lu + 2e-5, "{name}: {lg:.3e} vs {lu:.3e}");
            assert!(eg < 2e-4, "{name}: within 0.02 % of the peak");
            assert!(
                lg < 1e-3,
                "{name}: within 0.1 % where |U| > 1 % of the peak"
            );
            assert!(
                5 * n_graded < 3 * n_uniform,
                "{name}: {n_graded} elements against {n_uniform}"
            );
        }
    }

    /// Errors of the uniform and graded meshes, mean-amplitude and two-point elements,
    /// against a 0.375 m two-point reference (a probe: prints, asserts nothing).
    #[test]
    #[ignore]
    fn two_point_errors() {
        let cases = accuracy_cases();
        for (name, case) in cases {
            let (reference, _) = profile(&case, 0.375, false);
            for mean in [true, false] {
                tests_hook::MEAN_ELEMENTS.with(|h| h.set(mean));
                for h in [3.0, 6.0] {
                    for graded in [false, true] {
                        let (p, n) = profile(&case, h, graded);
                        let (e, l) = errors(&p, &reference);
                        eprintln!(
                            "{name}: mean {mean} h {h} graded {graded}: {n} elements, {e:.2e}, {l:.2e}"
                        );
                    }
                }
            }
            tests_hook::MEAN_ELEMENTS.with(|h| h.set(false));
        }
    }

    /// The default mesh of the baseline (runs of equal element lengths) and the errors
    /// of the default graded and uniform meshes on the README's cases (a probe).
    #[test]
    #[ignore]
    fn mesh_report() {
        let case = samples::baseline().validate().expect("valid");
        let sol = solve(&case, &case.wave_options(), None).expect("solves");
        eprintln!(
            "baseline: {} elements, {:?}",
            sol.chain.bar_count(),
            sol.convergence
        );
        // Runs of elements of the same class: ≤ 6 m, ≤ 12 m, longer.
        let mut runs: Vec<(f64, u8, usize)> = Vec::new();
        for (i, l) in sol.chain.links.iter().enumerate() {
            if let Link::Bar(b) = l {
                let class = if b.h <= 6.001 {
                    6
                } else if b.h <= 12.001 {
                    12
                } else {
                    24
                };
                match runs.last_mut() {
                    Some(r) if r.1 == class => r.2 += 1,
                    _ => runs.push((sol.chain.nodes[i].s, class, 1)),
                }
            }
        }
        for (s, class, n) in runs {
            eprintln!("  from {s:8.1} m: {n:4} elements of class {class} m");
        }
        let mut cases = Vec::new();
        for mu in [0.05, 0.2, 0.5, 1.0] {
            let mut spec = samples::baseline();
            spec.well.friction_factor = mu;
            cases.push((format!("baseline μ {mu}"), spec.validate().expect("valid")));
        }
        for len in [2_000.0, 4_000.0, 8_000.0] {
            cases.push((
                format!("{len} m"),
                samples::uniform_above(len, 0.2, 30.0)
                    .validate()
                    .expect("valid"),
            ));
        }
        for (name, case) in cases {
            let (reference, _) = profile(&case, 0.375, false);
            let mut line = format!("{name}:");
            for (h, graded) in [(6.0, true), (6.0, false), (10.0, false), (12.0, false)] {
                let (p, n) = profile(&case, h, graded);
                let (e, l) = errors(&p, &reference);
                line += &format!(" | h {h} graded {graded}: {n}, {e:.2e}, {l:.2e}");
            }
            eprintln!("{line}");
        }
    }

    #[test]
    fn a_string_without_coulomb_damping_keeps_the_coarse_elements() {
        // μ = 0: the elements are exact, nothing to grade (and no iteration to start).
        let mut spec = samples::baseline();
        spec.well.friction_factor = 0.0;
        spec.well.viscous_damping = Some(200.0);
        let case = spec.validate().expect("valid");
        let (graded, _) = profile(&case, 3.0, true);
        let (uniform, _) = profile(&case, 3.0, false);
        assert_eq!(graded, uniform, "the same uniform mesh: nothing is graded");
    }

    #[test]
    fn subdividing_keeps_the_string_its_points_and_its_ends() {
        let case = samples::baseline().validate().expect("valid");
        let coarse = Chain::build(&case, 12.0, Excitation::Displacement, ToolAs::Source);
        let parts: Vec<usize> = (0..coarse.links.len()).map(|i| 1 + i % 4).collect();
        let fine = coarse.subdivide(&case, &parts);
        let bars = |c: &Chain| -> f64 {
            c.links
                .iter()
                .map(|l| match l {
                    Link::Bar(b) => b.h,
                    _ => 0.0,
                })
                .sum()
        };
        assert!((bars(&fine) - bars(&coarse)).abs() < 1e-9);
        assert!((bars(&fine) - case.length()).abs() < 1e-9);
        let expected: usize = coarse
            .links
            .iter()
            .zip(&parts)
            .map(|(l, &k)| if matches!(l, Link::Bar(_)) { k } else { 1 })
            .sum();
        assert_eq!(fine.links.len(), expected);
        assert_eq!(fine.nodes.len(), fine.links.len() + 1);
        // Nodes climb (a jump's two nodes share s), every coarse node is a fine one.
        assert!(fine.nodes.windows(2).all(|w| w[1].s >= w[0].s));
        for node in &coarse.nodes {
            assert!(fine.nodes.iter().any(|f| f.s.to_bits() == node.s.to_bits()));
        }
        let jumps = |c: &Chain| {
            c.links
                .iter()
                .filter(|l| matches!(l, Link::Jump { .. }))
                .count()
        };
        assert_eq!(jumps(&fine), jumps(&coarse));
        let mass = |c: &Chain| c.nodes.iter().map(|n| n.mass).sum::<f64>();
        assert_eq!(mass(&fine).to_bits(), mass(&coarse).to_bits());
    }
}
