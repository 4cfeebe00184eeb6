//! Second-method checks: the production wave solver (`wave::solve`, `wave::solve_on`,
//! `WaveSolution::probe`) and the natural-frequency counter (`modes::ModeCounter`)
//! against independent methods, on seeded random strings. Every failure message names
//! the seed, the size of the string and what differed, so a failure can be replayed.
//!
//! The reference models are built from the [`CaseSpec`] itself (not from the validated
//! [`Case`]): the section properties, normal force, AOT position and end conditions are
//! resolved here from physics.md, so a mistake in validation or in the chain shows too.
//!
//! * `transfer_*`: a naive 2×2 transfer-matrix product (affine 3×3 with the sources),
//!   exact for piecewise-uniform strings with constant damping per section. Numerically
//!   fine for short, lightly damped strings (entries grow like `e^{Im κ L}`).
//! * `fe_*`: a plain dense linear finite-element assembly (consistent mass and damping,
//!   Lagrange multipliers for the displacement jump and fixed ends), solved by dense LU.
//! * `modes_*`: the dense generalized eigenproblem `K φ = ω² M φ` of the same FE model.

use nalgebra::{DMatrix, DVector};
use num_complex::Complex64 as C;
use rand::{Rng, SeedableRng, rngs::StdRng};

use super::case::samples;
use super::case::*;
use super::chain::{Chain, ToolAs};
use super::modes::ModeCounter;
use super::wave;

/// Steel, physics.md / paper Table 4 (restated here so the reference does not borrow
/// the engine's defaults).
const E_STEEL: f64 = 210e9;
const RHO_STEEL: f64 = 7861.0;
const GRAVITY: f64 = 9.806_65;

// ---------------------------------------------------------------------------------
// Random strings
// ---------------------------------------------------------------------------------

/// What the generator may build.
#[derive(Debug, Clone, Copy)]
struct Shape {
    /// Fewest and most components.
    count: (usize, usize),
    /// Shortest and longest body, m.
    length: (f64, f64),
    /// Excitation frequency range, Hz.
    frequency: (f64, f64),
}

fn end(kind: EndType, stiffness: Option<f64>, mass: Option<f64>) -> EndSpec {
    EndSpec {
        kind,
        stiffness,
        mass,
    }
}

fn random_end(rng: &mut StdRng) -> EndSpec {
    match rng.random_range(0..4) {
        0 => end(EndType::Free, None, None),
        1 => end(EndType::Fixed, None, None),
        2 => end(
            EndType::Spring,
            Some(10f64.powf(rng.random_range(5.0..9.0))),
            None,
        ),
        _ => end(
            EndType::MassSpring,
            Some(10f64.powf(rng.random_range(5.0..9.0))),
            Some(rng.random_range(10.0..3000.0)),
        ),
    }
}

fn random_body(rng: &mut StdRng, name: String, length: (f64, f64)) -> ComponentSpec {
    let od = rng.random_range(0.08..0.25);
    let id = od * rng.random_range(0.3..0.9);
    let mut c = ComponentSpec {
        name,
        od,
        id,
        length: rng.random_range(length.0..=length.1),
        ..Default::default()
    };
    if rng.random_bool(0.2) {
        c.youngs_modulus = Some(rng.random_range(70e9..220e9));
    }
    if rng.random_bool(0.2) {
        c.density = Some(rng.random_range(2700.0..8500.0));
    }
    if rng.random_bool(0.2) {
        let area = std::f64::consts::FRAC_PI_4 * (od * od - id * id);
        c.linear_mass = Some(c.density.unwrap_or(RHO_STEEL) * area * rng.random_range(1.0..1.3));
    }
    c
}

/// A random string with one AOT, springs and masses (zero-length ones only inside the
/// string), random ends and a random excitation; friction and damping are left to the
/// caller. The AOT position is the default (middle) or strictly inside the tool.
fn random_spec(rng: &mut StdRng, shape: Shape) -> CaseSpec {
    let n = rng.random_range(shape.count.0..=shape.count.1);
    let aot = rng.random_range(0..n);
    let mut string = Vec::with_capacity(n);
    for i in 0..n {
        let mut c = random_body(rng, format!("c{i}"), shape.length);
        let interior = i > 0 && i + 1 < n;
        if i == aot {
            c.kind = KindSpec::Aot;
        } else {
            match rng.random_range(0..6) {
                0 => {
                    c.kind = KindSpec::Spring;
                    c.stiffness = Some(10f64.powf(rng.random_range(6.0..9.5)));
                    if interior && rng.random_bool(0.5) {
                        c.length = 0.0;
                    }
                }
                1 => {
                    c.kind = KindSpec::Mass;
                    c.mass = Some(rng.random_range(20.0..2000.0));
                    if interior && rng.random_bool(0.5) {
                        c.length = 0.0;
                    }
                }
                _ => {}
            }
        }
        string.push(c);
    }
    let start: f64 = string[..aot].iter().map(|c| c.length).sum();
    let len = string[aot].length;
    let position = rng
        .random_bool(0.5)
        .then(|| start + len * rng.random_range(0.05..0.95));
    // δ between 2 and 15 mm from k_s, A_p and ΔP.
    let spring_rate = 10f64.powf(rng.random_range(6.3..7.3));
    let pump_open_area = rng.random_range(0.005..0.02);
    let delta = rng.random_range(0.002..0.015);
    CaseSpec {
        string,
        aot: AotSpec {
            spring_rate,
            pump_open_area,
            pressure_drop: delta * spring_rate / pump_open_area,
            frequency: rng.random_range(shape.frequency.0..shape.frequency.1),
            position,
        },
        bit: Some(random_end(rng)),
        top: Some(random_end(rng)),
        ..Default::default()
    }
}

/// Linear damping, picked at random: either the paper's Coulomb damping with X = δ
/// (constant per section, optionally plus viscous), or viscous damping alone (μ = 0,
/// self-consistent mode, which is then linear too).
fn random_linear_damping(rng: &mut StdRng, spec: &mut CaseSpec) -> &'static str {
    spec.model.excitation = Some(if rng.random_bool(0.5) {
        Excitation::Displacement
    } else {
        Excitation::Force
    });
    if rng.random_bool(0.5) {
        spec.model.damping = Some(DampingMode::Paper);
        spec.well.friction_factor = rng.random_range(0.05..0.6);
        spec.well.inclination = Some(rng.random_range(30.0..150.0));
        if rng.random_bool(0.5) {
            spec.well.mud_density = Some(rng.random_range(1000.0..1800.0));
        }
        if rng.random_bool(0.3) {
            spec.well.viscous_damping = Some(rng.random_range(10.0..500.0));
        }
        "paper"
    } else {
        spec.model.damping = Some(DampingMode::SelfConsistent);
        spec.well.friction_factor = 0.0;
        spec.well.viscous_damping = Some(rng.random_range(20.0..2000.0));
        "viscous"
    }
}

fn describe(spec: &CaseSpec) -> String {
    let kinds: Vec<String> = spec
        .string
        .iter()
        .map(|c| {
            let k = match c.kind {
                KindSpec::Pipe => "pipe",
                KindSpec::Aot => "AOT",
                KindSpec::Spring => "spring",
                KindSpec::Mass => "mass",
            };
            format!("{k}:{:.2}m", c.length)
        })
        .collect();
    format!(
        "{} components [{}], L={:.2} m, f={:.3} Hz, bit {:?}, top {:?}, excitation {:?}, damping {:?}, μ={:.3}",
        spec.string.len(),
        kinds.join(" "),
        spec.string.iter().map(|c| c.length).sum::<f64>(),
        spec.aot.frequency,
        spec.bit.map(|e| e.kind),
        spec.top.map(|e| e.kind),
        spec.model.excitation.unwrap_or_default(),
        spec.model.damping.unwrap_or_default(),
        spec.well.friction_factor
    )
}

fn validated(seed: u64, spec: &CaseSpec) -> Case {
    spec.validate()
        .unwrap_or_else(|v| panic!("seed {seed}: the generated case is invalid: {v:?}"))
}

// ---------------------------------------------------------------------------------
// The reference description: pieces along s, resolved from the spec
// ---------------------------------------------------------------------------------

#[derive(Debug, Clone, Copy)]
enum Piece {
    /// A uniform bar with constant damping per length c.
    Bar { len: f64, ea: f64, m: f64, c: f64 },
    /// `N = k (U⁺ − U⁻) − force`.
    Spring { k: f64, force: f64 },
    /// `U⁺ − U⁻ = delta`, N continuous.
    Jump { delta: f64 },
    /// `N⁺ − N⁻ = −ω² M U`.
    Mass { mass: f64 },
}

#[derive(Debug, Clone, Copy)]
enum Bc {
    Free,
    Fixed,
    /// Spring k to ground with the mass M on the end.
    Ground {
        k: f64,
        mass: f64,
    },
}

fn bc(e: Option<EndSpec>, default: Bc) -> Bc {
    match e {
        None => default,
        Some(e) => match e.kind {
            EndType::Free => Bc::Free,
            EndType::Fixed => Bc::Fixed,
            EndType::Spring => Bc::Ground {
                k: e.stiffness.unwrap(),
                mass: 0.0,
            },
            EndType::MassSpring => Bc::Ground {
                k: e.stiffness.unwrap(),
                mass: e.mass.unwrap(),
            },
        },
    }
}

/// The string as pieces from the bit up, each with its start s.
#[derive(Debug, Clone)]
struct Reference {
    pieces: Vec<(f64, Piece)>,
    bit: Bc,
    top: Bc,
    omega: f64,
    length: f64,
}

impl Reference {
    /// `structure`: the AOT as its pipe body (plus k_s in series in force mode), undamped.
    fn new(spec: &CaseSpec, structure: bool) -> Reference {
        let a = &spec.aot;
        let omega = 2.0 * std::f64::consts::PI * a.frequency;
        let force = a.pressure_drop * a.pump_open_area;
        let delta = force / a.spring_rate;
        let w = &spec.well;
        let paper = spec.model.damping == Some(DampingMode::Paper);
        let excitation = spec.model.excitation.unwrap_or_default();
        let mut pieces = Vec::new();
        let mut s = 0.0;
        for c in &spec.string {
            let e = c.youngs_modulus.unwrap_or(E_STEEL);
            let rho = c.density.unwrap_or(RHO_STEEL);
            let area = std::f64::consts::FRAC_PI_4 * (c.od * c.od - c.id * c.id);
            let m = c.linear_mass.unwrap_or(rho * area);
            let theta = c.inclination.or(w.inclination).unwrap_or(90.0).to_radians();
            let buoyancy = (1.0 - w.mud_density.unwrap_or(0.0) / rho).max(0.0);
            let q = m * GRAVITY * buoyancy * theta.sin().abs();
            let coulomb = if paper && !structure {
                4.0 * w.friction_factor * q / (std::f64::consts::PI * omega * delta)
            } else {
                0.0
            };
            let damping = if structure {
                0.0
            } else {
                w.viscous_damping.unwrap_or(0.0) + coulomb
            };
            let bar = |len: f64| Piece::Bar {
                len,
                ea: e * area,
                m,
                c: damping,
            };
            let split = match c.kind {
                KindSpec::Pipe => None,
                KindSpec::Aot => {
                    let p = a.position.unwrap_or(s + 0.5 * c.length);
                    let point = match (excitation, structure) {
                        (Excitation::Displacement, false) => Some(Piece::Jump { delta }),
                        (Excitation::Displacement, true) => None,
                        (Excitation::Force, false) => Some(Piece::Spring {
                            k: a.spring_rate,
                            force,
                        }),
                        (Excitation::Force, true) => Some(Piece::Spring {
                            k: a.spring_rate,
                            force: 0.0,
                        }),
                    };
                    point.map(|pt| (p, pt))
                }
                KindSpec::Spring => Some((
                    s + 0.5 * c.length,
                    Piece::Spring {
                        k: c.stiffness.unwrap(),
                        force: 0.0,
                    },
                )),
                KindSpec::Mass => Some((
                    s + 0.5 * c.length,
                    Piece::Mass {
                        mass: c.mass.unwrap(),
                    },
                )),
            };
            let end = s + c.length;
            match split {
                None => pieces.push((s, bar(c.length))),
                Some((p, point)) => {
                    if p - s > 1e-12 {
                        pieces.push((s, bar(p - s)));
                    }
                    pieces.push((p, point));
                    if end - p > 1e-12 {
                        pieces.push((p, bar(end - p)));
                    }
                }
            }
            s = end;
        }
        Reference {
            pieces,
            bit: bc(spec.bit, Bc::Free),
            top: bc(spec.top, Bc::Fixed),
            omega,
            length: s,
        }
    }

    /// The distinct points where point pieces sit, with both sides, plus every bar's
    /// ends and midpoint: stations (s, above) at which to compare.
    fn stations(&self, rng: &mut StdRng, random: usize) -> Vec<(f64, bool)> {
        let mut out = vec![(0.0, false), (self.length, true)];
        for (i, &(s, p)) in self.pieces.iter().enumerate() {
            match p {
                Piece::Bar { len, .. } => {
                    // The end as the next piece's start (s + len may differ in the last bit).
                    let end = self.pieces.get(i + 1).map_or(self.length, |x| x.0);
                    out.push((s, true));
                    out.push((s + 0.5 * len, true));
                    out.push((end, false));
                }
                _ => {
                    out.push((s, false));
                    out.push((s, true));
                }
            }
        }
        for _ in 0..random {
            out.push((rng.random_range(0.0..=self.length), rng.random_bool(0.5)));
        }
        out
    }
}

// ---------------------------------------------------------------------------------
// Method A: the naive transfer-matrix product
// ---------------------------------------------------------------------------------

/// State (U, N) at a point.
type State = (C, C);

/// The transfer matrix of a uniform bar over length t applied to a state.
fn bar_transfer(ea: f64, m: f64, c: f64, omega: f64, t: f64, (u, n): State) -> State {
    let kappa = (C::new(m * omega * omega, -omega * c) / ea).sqrt();
    let (sn, cs) = ((kappa * t).sin(), (kappa * t).cos());
    let eak = kappa * ea;
    (cs * u + sn / eak * n, -eak * sn * u + cs * n)
}

/// A point piece applied to a state; `affine` includes the sources.
fn point_transfer(piece: Piece, omega: f64, (u, n): State, affine: bool) -> State {
    let on = if affine { 1.0 } else { 0.0 };
    match piece {
        Piece::Spring { k, force } => (u + (n + force * on) / k, n),
        Piece::Jump { delta } => (u + delta * on, n),
        Piece::Mass { mass } => (u, n - omega * omega * mass * u),
        Piece::Bar { .. } => unreachable!(),
    }
}

/// The transfer-matrix solution: the bit state is fixed by the top condition.
struct Transfer<'a> {
    r: &'a Reference,
    start: State,
}

impl<'a> Transfer<'a> {
    fn solve(r: &'a Reference) -> Transfer<'a> {
        let w2 = r.omega * r.omega;
        // The bit state up to the free parameter p: (U, N)(0) = p · v0.
        let v0: State = match r.bit {
            Bc::Free => (C::new(1.0, 0.0), C::new(0.0, 0.0)),
            Bc::Fixed => (C::new(0.0, 0.0), C::new(1.0, 0.0)),
            Bc::Ground { k, mass } => (C::new(1.0, 0.0), C::new(k - w2 * mass, 0.0)),
        };
        let zero = (C::new(0.0, 0.0), C::new(0.0, 0.0));
        let (mut v, mut w) = (v0, zero);
        for &(_, p) in &r.pieces {
            match p {
                Piece::Bar { len, ea, m, c } => {
                    v = bar_transfer(ea, m, c, r.omega, len, v);
                    w = bar_transfer(ea, m, c, r.omega, len, w);
                }
                _ => {
                    v = point_transfer(p, r.omega, v, false);
                    w = point_transfer(p, r.omega, w, true);
                }
            }
        }
        // The top condition g(state) = 0, linear.
        let g = |(u, n): State| match r.top {
            Bc::Free => n,
            Bc::Fixed => u,
            Bc::Ground { k, mass } => n + (k - w2 * mass) * u,
        };
        let p = -g(w) / g(v);
        Transfer {
            r,
            start: (v0.0 * p, v0.1 * p),
        }
    }

    /// (U, N) at s; at a point piece `above` picks the up-hole side of all pieces there.
    fn probe(&self, s: f64, above: bool) -> State {
        const TOL: f64 = 1e-9;
        let mut st = self.start;
        for &(s0, p) in &self.r.pieces {
            match p {
                Piece::Bar { len, ea, m, c } => {
                    let inside = if above {
                        s < s0 + len - TOL
                    } else {
                        s <= s0 + len + TOL
                    };
                    if inside {
                        let t = (s - s0).clamp(0.0, len);
                        return bar_transfer(ea, m, c, self.r.omega, t, st);
                    }
                    st = bar_transfer(ea, m, c, self.r.omega, len, st);
                }
                _ => {
                    if !above && (s - s0).abs() <= TOL {
                        return st;
                    }
                    st = point_transfer(p, self.r.omega, st, true);
                }
            }
        }
        st
    }
}

/// Largest differences of U and N between the engine and a reference at `stations`,
/// each relative to the largest |U| (|N|) of the reference there, with the worst station.
struct Agreement {
    u: f64,
    n: f64,
    worst: String,
}

fn compare(
    sol: &wave::WaveSolution,
    stations: &[(f64, bool)],
    reference: impl Fn(f64, bool) -> State,
) -> Agreement {
    let refs: Vec<State> = stations.iter().map(|&(s, a)| reference(s, a)).collect();
    let su = refs.iter().map(|x| x.0.norm()).fold(0.0, f64::max);
    let sn = refs.iter().map(|x| x.1.norm()).fold(0.0, f64::max);
    let mut out = Agreement {
        u: 0.0,
        n: 0.0,
        worst: String::new(),
    };
    let mut worst = -1.0;
    for (&(s, above), want) in stations.iter().zip(&refs) {
        let got = sol.probe(s, above);
        let du = (got.u - want.0).norm() / su;
        let dn = (got.n - want.1).norm() / sn.max(f64::MIN_POSITIVE);
        out.u = out.u.max(du);
        out.n = out.n.max(dn);
        if du.max(dn) > worst {
            worst = du.max(dn);
            out.worst = format!(
                "s={s:.6} m ({}): engine U={:.9e}, N={:.6e}; reference U={:.9e}, N={:.6e}",
                if above { "above" } else { "below" },
                got.u,
                got.n,
                want.0,
                want.1
            );
        }
    }
    out
}

/// Agreement required with the transfer-matrix product (both are exact; this is
/// round-off in the product, which is short and lightly damped here).
const TRANSFER_TOLERANCE: f64 = 1e-8;

#[test]
fn transfer_matrix_agrees_with_the_wave_solver_on_random_strings() {
    let shape = Shape {
        count: (1, 8),
        length: (1.0, 60.0),
        frequency: (5.0, 30.0),
    };
    let (mut max_u, mut max_n) = (0.0f64, 0.0f64);
    let mut ends = std::collections::HashSet::new();
    let mut seen = std::collections::BTreeMap::new();
    for seed in 0..200u64 {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut spec = random_spec(&mut rng, shape);
        let damping = random_linear_damping(&mut rng, &mut spec);
        spec.model.element_length = Some(10f64.powf(rng.random_range(-0.3..1.7)));
        let case = validated(seed, &spec);
        ends.insert((
            format!("{:?}", spec.bit.map(|e| e.kind)),
            format!("{:?}", spec.top.map(|e| e.kind)),
        ));
        let r = Reference::new(&spec, false);
        for &(_, p) in &r.pieces {
            let kind = match p {
                Piece::Bar { .. } => "bar",
                Piece::Spring { force, .. } if force != 0.0 => "force-mode AOT",
                Piece::Spring { .. } => "spring",
                Piece::Jump { .. } => "displacement AOT",
                Piece::Mass { .. } => "mass",
            };
            *seen.entry(kind).or_insert(0usize) += 1;
        }
        *seen.entry(damping).or_insert(0usize) += 1;
        let tm = Transfer::solve(&r);
        let stations = r.stations(&mut rng, 20);
        let opts = case.wave_options();
        let sol = wave::solve(&case, &opts, None)
            .unwrap_or_else(|e| panic!("seed {seed}: {}: solve failed: {e}", describe(&spec)));
        let a = compare(&sol, &stations, |s, above| tm.probe(s, above));
        assert!(
            a.u <= TRANSFER_TOLERANCE && a.n <= TRANSFER_TOLERANCE,
            "seed {seed}: {} ({damping} damping, h={:.3} m, {} elements): wave::solve differs from the transfer-matrix product: max rel ΔU={:.3e}, ΔN={:.3e}; worst at {}",
            describe(&spec),
            opts.element_length,
            sol.chain.bar_count(),
            a.u,
            a.n,
            a.worst
        );
        // The same case on a chain of one exact element per uniform piece.
        let chain = Chain::build(&case, f64::INFINITY, opts.excitation, ToolAs::Source);
        let coarse = wave::solve_on(&case, &opts, chain, None, None)
            .unwrap_or_else(|e| panic!("seed {seed}: solve_on failed: {e}"));
        let b = compare(&coarse, &stations, |s, above| tm.probe(s, above));
        assert!(
            b.u <= TRANSFER_TOLERANCE && b.n <= TRANSFER_TOLERANCE,
            "seed {seed}: {}: wave::solve_on with one element per piece differs from the transfer-matrix product: ΔU={:.3e}, ΔN={:.3e}; worst at {}",
            describe(&spec),
            b.u,
            b.n,
            b.worst
        );
        max_u = max_u.max(a.u).max(b.u);
        max_n = max_n.max(a.n).max(b.n);
    }
    eprintln!(
        "transfer matrix vs wave solver, 200 strings ({seen:?}): max rel ΔU = {max_u:.3e}, ΔN = {max_n:.3e}"
    );
    assert_eq!(
        ends.len(),
        16,
        "every pair of end conditions must be exercised"
    );
    for kind in [
        "spring",
        "mass",
        "force-mode AOT",
        "displacement AOT",
        "paper",
        "viscous",
    ] {
        assert!(
            seen.get(kind).copied().unwrap_or(0) >= 20,
            "too few {kind}: {seen:?}"
        );
    }
}

/// A per-component `inclination` must set that component's own normal force. The same
/// random strings as above, paper damping, each component with its own inclination.
#[test]
fn transfer_matrix_agrees_with_per_component_inclinations() {
    let shape = Shape {
        count: (2, 6),
        length: (1.0, 80.0),
        frequency: (5.0, 30.0),
    };
    for seed in 1000..1100u64 {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut spec = random_spec(&mut rng, shape);
        random_linear_damping(&mut rng, &mut spec);
        spec.model.damping = Some(DampingMode::Paper);
        spec.well.friction_factor = rng.random_range(0.1..0.6);
        spec.well.inclination = Some(rng.random_range(30.0..150.0));
        for c in &mut spec.string {
            if rng.random_bool(0.6) {
                c.inclination = Some(rng.random_range(0.0..180.0));
            }
        }
        let case = validated(seed, &spec);
        let r = Reference::new(&spec, false);
        let tm = Transfer::solve(&r);
        let stations = r.stations(&mut rng, 10);
        let sol = wave::solve(&case, &case.wave_options(), None)
            .unwrap_or_else(|e| panic!("seed {seed}: solve failed: {e}"));
        let a = compare(&sol, &stations, |s, above| tm.probe(s, above));
        let incl: Vec<Option<f64>> = spec.string.iter().map(|c| c.inclination).collect();
        assert!(
            a.u <= TRANSFER_TOLERANCE && a.n <= TRANSFER_TOLERANCE,
            "seed {seed}: {} with component inclinations {incl:?} (well {:?}): ΔU={:.3e}, ΔN={:.3e}; worst at {}",
            describe(&spec),
            spec.well.inclination,
            a.u,
            a.n,
            a.worst
        );
    }
}

/// The smallest reproducer of the inclination bug: a horizontal AOT joint below a
/// vertical pipe. The pipe lies in a vertical hole (its own `inclination` 0°), so it has
/// no normal force and no Coulomb damping; the engine gives it the AOT's (90°).
#[test]
fn component_inclination_applies_to_its_own_component() {
    let mut spec = samples::uniform(400.0, 0.5);
    spec.string[1].inclination = Some(0.0);
    spec.model.damping = Some(DampingMode::Paper);
    let case = spec.validate().unwrap();
    let chain = Chain::build(&case, 3.0, Excitation::Displacement, ToolAs::Source);
    let q_pipe: Vec<f64> = chain
        .links
        .iter()
        .filter_map(|l| match l {
            super::chain::Link::Bar(b) if b.comp == 1 => Some(b.q),
            _ => None,
        })
        .collect();
    let q_want = case.normal_force(&case.components[1], 200.0);
    assert!(q_want.abs() < 1e-9, "q at the pipe's middle is {q_want}");
    assert!(
        q_pipe.iter().all(|q| q.abs() < 1e-9),
        "the vertical pipe's bars carry q = {} N/m (the horizontal AOT's m g), not 0",
        q_pipe[0]
    );
}

/// The displacement jump must show across the tool wherever it sits, also at the ends
/// of the string: an AOT at the bit (`aot.position` 0, the closed-form case of
/// physics.md in displacement mode) and an AOT at the top.
#[test]
fn jump_at_the_ends_of_the_string_is_reported_on_both_sides() {
    use super::response::{self, Side};
    let mut failures = Vec::new();
    for (at_bit, bit, top) in [
        (true, EndType::Fixed, EndType::Free),
        (true, EndType::Free, EndType::Fixed),
        (false, EndType::Free, EndType::Free),
    ] {
        let mut spec = samples::uniform(300.0, 0.0);
        spec.well.viscous_damping = Some(200.0);
        spec.bit = Some(end(bit, None, None));
        spec.top = Some(end(top, None, None));
        if at_bit {
            spec.aot.position = Some(0.0);
        } else {
            spec.string.reverse();
            spec.aot.position = Some(300.0);
        }
        let case = spec.validate().unwrap();
        let p = response::solve(&case).unwrap();
        let side = |want: Side| {
            p.stations
                .iter()
                .find(|s| s.side == Some(want) && s.component == Some(case.aot_index))
                .unwrap()
        };
        let (below, above) = (side(Side::Below), side(Side::Above));
        let jump = above.u - below.u;
        // The reference: the transfer-matrix product of the same string.
        let r = Reference::new(&spec, false);
        let tm = Transfer::solve(&r);
        let s = case.aot.position;
        let (want_below, want_above) = (tm.probe(s, false).0, tm.probe(s, true).0);
        if (jump - case.aot.delta()).norm() > 1e-9 * case.aot.delta() {
            failures.push(format!(
                "AOT at s={s} (bit {bit:?}, top {top:?}): U above − U below = {jump:.6e}, want δ = {:.6e}; below: engine {:.6e}, reference {want_below:.6e}; above: engine {:.6e}, reference {want_above:.6e}",
                case.aot.delta(),
                below.u,
                above.u
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

// ---------------------------------------------------------------------------------
// Method B: plain dense linear finite elements
// ---------------------------------------------------------------------------------

/// A linear-element mesh of a [`Reference`]: every bar cut into `ceil(len / h)` equal
/// elements; springs and jumps join two nodes at the same s; masses sit on nodes.
struct Mesh {
    s: Vec<f64>,
    /// The node follows a point piece (it is on its up-hole side).
    after_point: Vec<bool>,
    /// The node precedes a point piece (it is on its down-hole side).
    before_point: Vec<bool>,
    /// (first node, length, EA, m, c) of each element.
    bars: Vec<(usize, f64, f64, f64, f64)>,
    /// (first node, k, force) of each spring.
    springs: Vec<(usize, f64, f64)>,
    /// (first node, δ) of each jump.
    jumps: Vec<(usize, f64)>,
    /// (node, M) of each lumped mass.
    masses: Vec<(usize, f64)>,
}

impl Mesh {
    fn new(r: &Reference, h: f64, refine: usize) -> Mesh {
        let mut m = Mesh {
            s: vec![0.0],
            after_point: vec![false],
            before_point: vec![false],
            bars: Vec::new(),
            springs: Vec::new(),
            jumps: Vec::new(),
            masses: Vec::new(),
        };
        for (i, &(s0, p)) in r.pieces.iter().enumerate() {
            let here = m.s.len() - 1;
            match p {
                Piece::Bar {
                    len,
                    ea,
                    m: mass,
                    c,
                } => {
                    let n = (len / h).ceil().max(1.0) as usize * refine;
                    let he = len / n as f64;
                    let end = r.pieces.get(i + 1).map_or(r.length, |x| x.0);
                    for k in 0..n {
                        m.bars.push((m.s.len() - 1, he, ea, mass, c));
                        m.s.push(if k + 1 == n {
                            end
                        } else {
                            s0 + he * (k + 1) as f64
                        });
                        m.after_point.push(false);
                        m.before_point.push(false);
                    }
                }
                Piece::Mass { mass } => {
                    m.masses.push((here, mass));
                }
                Piece::Spring { k, force } => {
                    m.springs.push((here, k, force));
                    m.push_point(s0);
                }
                Piece::Jump { delta } => {
                    m.jumps.push((here, delta));
                    m.push_point(s0);
                }
            }
        }
        m
    }

    fn push_point(&mut self, s: f64) {
        let here = self.s.len() - 1;
        self.before_point[here] = true;
        self.s.push(s);
        self.after_point.push(true);
        self.before_point.push(false);
    }

    /// Solve the harmonic response by dense LU on `[Z Bᵀ; B 0] [u; λ] = [f; g]`, the
    /// constraints B being the jumps and fixed ends (Lagrange multipliers).
    fn respond(&self, r: &Reference) -> Vec<C> {
        let w = r.omega;
        let w2 = w * w;
        let nn = self.s.len();
        let fixed: Vec<usize> = [(r.bit, 0), (r.top, nn - 1)]
            .iter()
            .filter(|(b, _)| matches!(b, Bc::Fixed))
            .map(|&(_, i)| i)
            .collect();
        let size = nn + self.jumps.len() + fixed.len();
        let mut z = DMatrix::<C>::zeros(size, size);
        let mut f = DVector::<C>::zeros(size);
        for &(i, h, ea, m, c) in &self.bars {
            let k = ea / h;
            let diag = C::new(k - w2 * m * h / 3.0, w * c * h / 3.0);
            let off = C::new(-k - w2 * m * h / 6.0, w * c * h / 6.0);
            z[(i, i)] += diag;
            z[(i + 1, i + 1)] += diag;
            z[(i, i + 1)] += off;
            z[(i + 1, i)] += off;
        }
        for &(i, k, force) in &self.springs {
            z[(i, i)] += k;
            z[(i + 1, i + 1)] += k;
            z[(i, i + 1)] -= k;
            z[(i + 1, i)] -= k;
            f[i] -= force;
            f[i + 1] += force;
        }
        for &(i, m) in &self.masses {
            z[(i, i)] -= w2 * m;
        }
        for (b, i) in [(r.bit, 0), (r.top, nn - 1)] {
            if let Bc::Ground { k, mass } = b {
                z[(i, i)] += k - w2 * mass;
            }
        }
        let mut row = nn;
        for &(i, delta) in &self.jumps {
            for (node, sign) in [(i, -1.0), (i + 1, 1.0)] {
                z[(row, node)] += sign;
                z[(node, row)] += sign;
            }
            f[row] = C::new(delta, 0.0);
            row += 1;
        }
        for &i in &fixed {
            z[(row, i)] = C::new(1.0, 0.0);
            z[(i, row)] = C::new(1.0, 0.0);
            row += 1;
        }
        let x = z.lu().solve(&f).expect("the FE system is regular");
        x.iter().take(nn).copied().collect()
    }

    /// Stations where the engine can be compared: (node, above); nodes between two
    /// point pieces at the same s are skipped (the engine reports only the outer sides).
    fn comparable(&self) -> Vec<(usize, bool)> {
        (0..self.s.len())
            .filter(|&i| !(self.after_point[i] && self.before_point[i]))
            .map(|i| (i, self.after_point[i]))
            .collect()
    }
}

/// The largest wavenumber |κ| over the bars at the reference's ω, 1/m.
fn largest_wavenumber(r: &Reference) -> f64 {
    r.pieces
        .iter()
        .filter_map(|&(_, p)| match p {
            Piece::Bar { ea, m, c, .. } => Some(
                (C::new(m * r.omega * r.omega, -r.omega * c) / ea)
                    .sqrt()
                    .norm(),
            ),
            _ => None,
        })
        .fold(0.0, f64::max)
}

/// physics.md's equation solved by linear FE converges like h²: the consistent-mass
/// element's wavenumber error is `(κh)²/24` relative, so the nodal error on a string of
/// length L is about `A (κh)² (1 + κL) / 24`, A the dynamic amplification. Checked here:
/// the error at h = 0.2 m is below that bound with A ≤ 20 (the damping ratio is kept
/// ≥ 1 %, so the FE's shifted resonances stay inside the half-power band), halving h
/// divides it by 4 ± 8 %, and Richardson's extrapolation `(4 U_{h/2} − U_h)/3`
/// removes at least 95 % of what is left. The axial force at element midpoints (where
/// the linear element's `EA Δu/h` is second-order too) obeys the same bound.
#[test]
fn dense_linear_fe_converges_to_the_wave_solver_like_h_squared() {
    let shape = Shape {
        count: (1, 5),
        length: (0.5, 8.0),
        frequency: (20.0, 400.0),
    };
    let h = 0.2;
    let (mut worst_bound, mut ratios, mut worst_richardson) = (0.0f64, Vec::new(), 0.0f64);
    let mut max_err = 0.0f64;
    let mut max_err_n = 0.0f64;
    for seed in 2000..2048u64 {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut spec = random_spec(&mut rng, shape);
        let label = random_linear_damping(&mut rng, &mut spec);
        // At least 1 % of critical damping from viscous damping (see above).
        let omega = 2.0 * std::f64::consts::PI * spec.aot.frequency;
        let m_max = spec
            .string
            .iter()
            .map(|c| {
                let a = std::f64::consts::FRAC_PI_4 * (c.od * c.od - c.id * c.id);
                c.linear_mass.unwrap_or(c.density.unwrap_or(RHO_STEEL) * a)
            })
            .fold(0.0, f64::max);
        spec.well.viscous_damping = Some(rng.random_range(0.01..0.1) * 2.0 * m_max * omega);
        let case = validated(seed, &spec);
        let sol = wave::solve(&case, &case.wave_options(), None)
            .unwrap_or_else(|e| panic!("seed {seed}: solve failed: {e}"));
        let r = Reference::new(&spec, false);
        let coarse = Mesh::new(&r, h, 1);
        let fine = Mesh::new(&r, h, 2);
        let (uc, uf) = (coarse.respond(&r), fine.respond(&r));
        // Coarse node i is fine node map[i] (each bar's elements are halved).
        let mut map = Vec::with_capacity(coarse.s.len());
        let mut j = 0;
        for i in 0..coarse.s.len() {
            while !((fine.s[j] - coarse.s[i]).abs() <= 1e-12 * r.length
                && fine.after_point[j] == coarse.after_point[i])
            {
                j += 1;
            }
            map.push(j);
        }
        let stations = coarse.comparable();
        let exact: Vec<C> = stations
            .iter()
            .map(|&(i, above)| sol.probe(coarse.s[i], above).u)
            .collect();
        let scale = exact.iter().map(|u| u.norm()).fold(0.0, f64::max);
        let err = |f: &dyn Fn(usize) -> C| {
            stations
                .iter()
                .zip(&exact)
                .map(|(&(i, _), e)| (f(i) - e).norm())
                .fold(0.0, f64::max)
                / scale
        };
        let e_coarse = err(&|i| uc[i]);
        let e_fine = err(&|i| uf[map[i]]);
        let e_rich = err(&|i| (uf[map[i]] * 4.0 - uc[i]) / 3.0);
        let kappa = largest_wavenumber(&r);
        let bound = 20.0 * (kappa * h).powi(2) * (1.0 + kappa * r.length) / 24.0;
        let ctx = format!(
            "seed {seed}: {} ({label} + viscous damping, {} / {} FE nodes, κ_max h = {:.3e})",
            describe(&spec),
            coarse.s.len(),
            fine.s.len(),
            kappa * h
        );
        assert!(
            e_coarse <= bound,
            "{ctx}: FE error {e_coarse:.3e} at h = {h} m exceeds the h² bound {bound:.3e}"
        );
        // The ratio is only meaningful well above round-off.
        if e_coarse > 1e-9 {
            let ratio = e_coarse / e_fine;
            assert!(
                (3.7..=4.3).contains(&ratio),
                "{ctx}: halving h divided the FE error by {ratio:.3} (errors {e_coarse:.3e}, {e_fine:.3e}), not ≈ 4"
            );
            assert!(
                e_rich <= 0.05 * e_fine,
                "{ctx}: Richardson's extrapolation left {e_rich:.3e} (h/2 error {e_fine:.3e})"
            );
            ratios.push(ratio);
            worst_richardson = worst_richardson.max(e_rich / e_fine);
        }
        // N at the coarse elements' midpoints.
        let mids: Vec<(f64, C)> = coarse
            .bars
            .iter()
            .map(|&(i, he, ea, _, _)| (coarse.s[i] + 0.5 * he, (uc[i + 1] - uc[i]) * (ea / he)))
            .collect();
        let n_exact: Vec<C> = mids.iter().map(|&(s, _)| sol.probe(s, true).n).collect();
        let n_scale = n_exact.iter().map(|n| n.norm()).fold(0.0, f64::max);
        let e_n = mids
            .iter()
            .zip(&n_exact)
            .map(|((_, n), e)| (n - e).norm())
            .fold(0.0, f64::max)
            / n_scale;
        assert!(
            e_n <= bound,
            "{ctx}: FE axial-force error {e_n:.3e} at element midpoints exceeds the h² bound {bound:.3e}"
        );
        max_err_n = max_err_n.max(e_n);
        worst_bound = worst_bound.max(e_coarse / bound).max(e_n / bound);
        max_err = max_err.max(e_coarse);
    }
    eprintln!(
        "dense FE vs wave solver, 48 strings: max rel error at h = {h} m: U {max_err:.3e}, N {max_err_n:.3e} (≤ {:.2} of the bound), error ratios h/(h/2) in [{:.3}, {:.3}], Richardson residual ≤ {:.3} of the h/2 error",
        worst_bound,
        ratios.iter().copied().fold(f64::INFINITY, f64::min),
        ratios.iter().copied().fold(0.0, f64::max),
        worst_richardson
    );
}

// ---------------------------------------------------------------------------------
// Method C: natural frequencies from the dense generalized eigenproblem
// ---------------------------------------------------------------------------------

impl Mesh {
    /// Natural frequencies (Hz, ascending) of the undamped mesh: `K φ = ω² M φ` with the
    /// fixed ends' rows and columns removed, reduced by the Cholesky factor of M.
    fn frequencies(&self, r: &Reference) -> Vec<f64> {
        let nn = self.s.len();
        let mut k = DMatrix::<f64>::zeros(nn, nn);
        let mut m = DMatrix::<f64>::zeros(nn, nn);
        for &(i, h, ea, mass, _) in &self.bars {
            let (kd, md, mo) = (ea / h, mass * h / 3.0, mass * h / 6.0);
            k[(i, i)] += kd;
            k[(i + 1, i + 1)] += kd;
            k[(i, i + 1)] -= kd;
            k[(i + 1, i)] -= kd;
            m[(i, i)] += md;
            m[(i + 1, i + 1)] += md;
            m[(i, i + 1)] += mo;
            m[(i + 1, i)] += mo;
        }
        for &(i, ks, _) in &self.springs {
            k[(i, i)] += ks;
            k[(i + 1, i + 1)] += ks;
            k[(i, i + 1)] -= ks;
            k[(i + 1, i)] -= ks;
        }
        for &(i, mass) in &self.masses {
            m[(i, i)] += mass;
        }
        let mut keep: Vec<usize> = (0..nn).collect();
        for (b, i) in [(r.bit, 0), (r.top, nn - 1)] {
            match b {
                Bc::Free => {}
                Bc::Fixed => keep.retain(|&j| j != i),
                Bc::Ground { k: kb, mass } => {
                    k[(i, i)] += kb;
                    m[(i, i)] += mass;
                }
            }
        }
        // Massless nodes (between two zero-length springs) are condensed out statically,
        // which is exact for them: K ← K_mm − K_ms K_ss⁻¹ K_sm.
        let (heavy, light): (Vec<usize>, Vec<usize>) = keep.iter().partition(|&&i| m[(i, i)] > 0.0);
        let mut k_mm = k.select_rows(&heavy).select_columns(&heavy);
        if !light.is_empty() {
            let k_ms = k.select_rows(&heavy).select_columns(&light);
            let k_ss = k.select_rows(&light).select_columns(&light);
            let x = k_ss
                .lu()
                .solve(&k_ms.transpose())
                .expect("springs between massless nodes are regular");
            k_mm -= &k_ms * x;
        }
        let k = k_mm;
        let m = m.select_rows(&heavy).select_columns(&heavy);
        let l = m
            .cholesky()
            .expect("the mass matrix is positive definite")
            .l();
        // A = L⁻¹ K L⁻ᵀ = L⁻¹ (L⁻¹ K)ᵀ since K is symmetric.
        let lk = l.solve_lower_triangular(&k).expect("L is regular");
        let mut a = l
            .solve_lower_triangular(&lk.transpose())
            .expect("L is regular");
        a = (&a + a.transpose()) * 0.5;
        let mut f: Vec<f64> = a
            .symmetric_eigen()
            .eigenvalues
            .iter()
            .map(|&lambda| lambda.max(0.0).sqrt() / (2.0 * std::f64::consts::PI))
            .collect();
        f.sort_by(f64::total_cmp);
        f
    }
}

/// ModeCounter's exact (Wittrick–Williams) frequencies against the fine linear-FE
/// eigenproblem. The consistent-mass FE model is a conforming Rayleigh–Ritz model, so
/// each FE frequency is an upper bound of the exact one, above it by about
/// `(κ h)²/24` relative (κ the wavenumber at that frequency; for a string the
/// energy-weighted mean over sections, at most the largest). Checked: every exact
/// frequency f_n ≤ f_n^FE ≤ f_n (1 + (κ_max h)²/16) (plus the eigensolver's round-off
/// `100 ε (f_top/f_n)²`, f_top the highest FE frequency), and below a random maximum the
/// counts agree (the exact count lies between the FE counts below f_max and below
/// f_max (1 + tolerance), equal where no FE frequency falls between): no root missed,
/// none invented. Both excitation modes (force mode: k_s in series), rigid-body modes.
#[test]
fn natural_frequencies_match_the_dense_fe_eigenproblem() {
    let shape = Shape {
        count: (1, 6),
        length: (0.5, 30.0),
        frequency: (5.0, 30.0),
    };
    let h = 0.25;
    let (mut worst, mut modes_checked, mut rigid_cases, mut strings) = (0.0f64, 0, 0, 0);
    for seed in 3000..3040u64 {
        let mut rng = StdRng::seed_from_u64(seed);
        let mut spec = random_spec(&mut rng, shape);
        let excitation = if rng.random_bool(0.5) {
            Excitation::Displacement
        } else {
            Excitation::Force
        };
        spec.model.excitation = Some(excitation);
        let length: f64 = spec.string.iter().map(|c| c.length).sum();
        if length / h > 700.0 {
            continue;
        }
        strings += 1;
        let case = validated(seed, &spec);
        let r = Reference::new(&spec, true);
        let mesh = Mesh::new(&r, h, 1);
        let fe = mesh.frequencies(&r);
        // A maximum frequency with 5–30 modes below it.
        let target = rng.random_range(5..30).min(fe.len() - 2);
        let f_max = fe[target] * rng.random_range(0.9..1.1);
        let counter = ModeCounter::new(&case, excitation);
        let modes = counter.frequencies_below(f_max);
        let exact = &modes.frequencies;
        let slowest = r
            .pieces
            .iter()
            .filter_map(|&(_, p)| match p {
                Piece::Bar { ea, m, .. } => Some((m / ea).sqrt()),
                _ => None,
            })
            .fold(0.0, f64::max);
        // Discretisation, plus the dense eigensolver's round-off ε‖A‖ on λ = ω², which
        // matters for the lowest modes (‖A‖ is the top FE eigenvalue).
        let top = fe.last().copied().unwrap_or(0.0);
        let tol_at = |f: f64| {
            let kh = 2.0 * std::f64::consts::PI * f * slowest * h;
            kh * kh / 16.0 + 100.0 * f64::EPSILON * (top / f).powi(2)
        };
        let ctx = format!(
            "seed {seed}: {} ({excitation:?} mode, {} FE nodes, f_max = {f_max:.4} Hz)",
            describe(&spec),
            mesh.s.len()
        );
        if modes.rigid_body {
            rigid_cases += 1;
            assert!(
                fe[0] < 1e-3 && exact.first() == Some(&0.0),
                "{ctx}: rigid-body mode: FE {:.3e} Hz, engine {:?}",
                fe[0],
                exact.first()
            );
        }
        let below_lo = fe.iter().filter(|&&f| f < f_max).count();
        let below_hi = fe
            .iter()
            .filter(|&&f| f < f_max * (1.0 + tol_at(f_max)))
            .count();
        assert!(
            (below_lo..=below_hi).contains(&exact.len()),
            "{ctx}: the engine finds {} natural frequencies below f_max, the FE model {below_lo} (up to {below_hi} within its error); engine {exact:?}, FE {:?}",
            exact.len(),
            &fe[..below_hi.min(fe.len())]
        );
        for (n, (&fx, &ff)) in exact.iter().zip(&fe).enumerate() {
            if fx == 0.0 {
                continue;
            }
            let rel = (ff - fx) / fx;
            assert!(
                rel >= -100.0 * f64::EPSILON * (top / fx).powi(2) && rel <= tol_at(fx),
                "{ctx}: mode {}: engine {fx:.9} Hz, FE {ff:.9} Hz (rel {rel:.3e}, allowed [0, {:.3e}]): a root was missed, invented or misplaced",
                n + 1,
                tol_at(fx)
            );
            worst = worst.max(rel / tol_at(fx));
            modes_checked += 1;
        }
    }
    eprintln!(
        "natural frequencies vs dense FE eigenproblem: {strings} strings, {modes_checked} modes ({rigid_cases} with a rigid-body mode), FE − exact ≤ {worst:.2} of the (κh)²/16 allowance"
    );
}

/// Natural frequencies that sit exactly on element poles (clamped–clamped frequencies
/// of the exact elements, where `det K` is infinite) must still be found once each, and
/// the list below f_max must not depend on f_max. Two strings where this happens by
/// symmetry: (a) a free–free pipe made of two identical halves, `f_n = n B / (2L)`
/// exactly, the even ones on the halves' poles; (b) the proptest-shrunk case: one
/// free–free AOT body with k_s in series at its middle (force mode), whose even modes
/// (N = 0 at the middle) are the free–free ones, again on the halves' poles; checked
/// against the dense FE eigenproblem. (Roots on poles are only resolved to ~3e-9
/// relative, not the 1e-12 of `ROOT_TOLERANCE`; (a) allows 1e-8, which is harmless for
/// the resonance check's 5e-7.)
#[test]
fn natural_frequencies_on_element_poles_are_found_once() {
    let mut failures = Vec::new();
    let mut check = |what: &str, counter: &ModeCounter, want: &[f64], tol: f64| {
        // Many maxima (the bisection path, hence the brackets handed to the root
        // refinement, depend on f_max), and the one the resonance check of a case at
        // 26.899176650074462 Hz uses (2f).
        let maxima = (0..120)
            .map(|k| 10.0 + 0.6 * f64::from(k))
            .chain([2.0 * 26.899_176_650_074_462]);
        for f_max in maxima {
            let got = counter.frequencies_below(f_max).frequencies;
            // The roots well below f_max must match one to one; the whole count only
            // where no reference root is within its error of f_max (an FE frequency
            // just above f_max may be an exact one just below it).
            let cut = f_max * (1.0 - 2.0 * tol);
            let near = want.iter().any(|&f| f >= cut && f <= f_max * (1.0 + tol));
            let low = |v: &[f64]| -> Vec<f64> { v.iter().copied().filter(|&f| f < cut).collect() };
            let (got_low, want_low) = (low(&got), low(want));
            let expect: Vec<f64> = want.iter().copied().filter(|&f| f < f_max).collect();
            let same = got_low.len() == want_low.len()
                && got_low
                    .iter()
                    .zip(&want_low)
                    .all(|(a, b)| (a - b).abs() <= tol * b.max(1.0))
                && (near || got.len() == expect.len());
            if !same {
                failures.push(format!(
                    "{what}, f_max = {f_max} Hz: engine {got:?}, expected {expect:?}"
                ));
            }
        }
    };
    // (a) Two identical halves, free–free, displacement mode (the AOT is its body).
    let mut spec = samples::uniform(800.0, 0.0);
    spec.string[0].length = 400.0;
    spec.string[1].length = 400.0;
    spec.top = Some(end(EndType::Free, None, None));
    let case = spec.validate().unwrap();
    let c = &case.components[1];
    let b = (c.ea() / c.linear_mass).sqrt();
    let exact: Vec<f64> = (0..40).map(|n| n as f64 * b / 1600.0).collect();
    check(
        "(a) free–free pipe of two identical halves",
        &ModeCounter::new(&case, Excitation::Displacement),
        &exact,
        1e-8,
    );
    // (b) The shrunk proptest case, against the FE eigenproblem (h = 0.5 m: FE error
    // ≤ (κh)²/16 ≈ 1e-4 at 80 Hz, far below the spacing of the modes).
    let aot = ComponentSpec {
        name: "AOT".into(),
        kind: KindSpec::Aot,
        od: 0.223_872_931_500_014_9,
        id: 0.108_319_076_502_905_93,
        length: 384.292_365_873_045_7,
        ..Default::default()
    };
    let spec = CaseSpec {
        string: vec![aot],
        aot: AotSpec {
            spring_rate: 18_806_131.340_475_9,
            pump_open_area: 0.005,
            pressure_drop: 1e6,
            frequency: 5.0,
            position: None,
        },
        top: Some(end(EndType::Free, None, None)),
        model: ModelSpec {
            excitation: Some(Excitation::Force),
            ..Default::default()
        },
        ..Default::default()
    };
    let case = spec.validate().unwrap();
    let r = Reference::new(&spec, true);
    let fe = Mesh::new(&r, 0.5, 1).frequencies(&r);
    check(
        "(b) free–free AOT body with k_s at its middle (force mode)",
        &ModeCounter::new(&case, Excitation::Force),
        &fe,
        2e-4,
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The Newton refinement of the natural frequencies against plain bisection on the
/// count (slow, but it only trusts Sylvester's law) on random strings with random ends
/// and both excitation modes, 30 modes or more each: the same roots, none missed or
/// found twice, to 1e-10 relative.
#[test]
fn newton_natural_frequencies_agree_with_count_bisection_on_random_strings() {
    let shape = Shape {
        count: (1, 8),
        length: (0.3, 900.0),
        frequency: (5.0, 30.0),
    };
    let mut checked = 0;
    for seed in 4000..4040u64 {
        let mut rng = StdRng::seed_from_u64(seed);
        let spec = random_spec(&mut rng, shape);
        let case = validated(seed, &spec);
        let excitation = if rng.random_bool(0.5) {
            Excitation::Displacement
        } else {
            Excitation::Force
        };
        let counter = ModeCounter::new(&case, excitation);
        let got = counter.frequencies_below(40.0).frequencies;
        let first = usize::from(counter.rigid_body());
        let want = counter.bisected(40.0);
        assert_eq!(got.len(), first + want.len(), "seed {seed}: {got:?}");
        for (n, (f, w)) in got[first..].iter().zip(&want).enumerate() {
            assert!(
                (f - w).abs() <= 1e-10 * w,
                "seed {seed}, mode {}: Newton {f} Hz, bisection {w} Hz",
                first + n + 1
            );
            checked += 1;
        }
    }
    eprintln!("{checked} modes checked against count bisection");
    assert!(checked > 1000, "only {checked} modes checked");
}
