//! Time-domain solver with true Coulomb friction: how far to trust the wave model's
//! equivalent viscous damping.
//!
//! The wave model replaces the friction `μ q_N sgn(v)` of the paper's Eq. 4 by the
//! damper `c_eq = 4 μ q_N / (π ω X)`. This module integrates Eq. 4 itself, from rest, until
//! the periodic steady state is *detected*, and reports the first harmonic at the wave
//! model's stations so the two can be compared station by station ([`compare`]).
//!
//! # Discretisation
//! - Space: the wave model's chain ([`Chain::build`] with [`ToolAs::Source`]: the same
//!   components, ends, point springs, lumped masses and AOT excitation), with linear bar
//!   elements and **lumped** masses. Bars shorter than [`MERGE_FRACTION`] × h (a 0.26 m
//!   bit, a 0.9 m sub) are merged with a neighbour into one element with the series
//!   compliance and the summed mass, friction and damping (shared in proportion to the
//!   position of each piece), so they do not set the time step.
//! - Time: explicit central difference (leapfrog), `Δt = cfl × 2/ω_max` with ω_max bounded
//!   by Gershgorin's theorem on `M⁻¹K` (exactly `h/B` for a uniform mesh), rounded down so
//!   a period holds a whole multiple of [`SAMPLES_PER_PERIOD`] steps. Why explicit: lumped
//!   mass and central difference have opposite dispersion errors, the relative wavenumber
//!   error is `(kh)²(1 − C²)/24` (C the Courant number) — 2e-5 at h = 1 m, 19 Hz — while
//!   Newmark's average acceleration adds a period error `(ωΔt)²/12` that needs steps as
//!   small as the CFL limit anyway on a 15-wavelength string; and friction enters an
//!   explicit step as a bounded impulse, one node at a time, with no nonlinear solve.
//! - Viscous damping (`well.viscous_damping` per length, lumped) is centred:
//!   `C (v⁻ + v⁺)/2`.
//! - Coulomb friction, per node `F_c = μ q_N × tributary length` (q_N from
//!   `case.normal_force` per element, as `Chain` fills `Bar::q`), as a bounded impulse with
//!   stick: the trial velocity `v*` is computed without friction; if the impulse `Δt F_c`
//!   can stop the node (`|v*| ≤ Δt F_c / M'`), it sticks (`v⁺ = 0`, the friction is
//!   whatever holds it, up to F_c); else the full kinetic friction opposes the motion
//!   (`v⁺ = v* − sgn(v*) Δt F_c / M'`). This is backward Euler on the set-valued
//!   `Sgn(v⁺)`, not a smoothed sign. The two nodes of the displacement jump form one
//!   degree of freedom whose two contacts slide at different velocities (`v` and
//!   `v + ḋ`); its inclusion is solved exactly (it is monotone in v).
//! - Excitation, displacement mode: `U⁺ − U⁻ = δ cos ωt` prescribed between the two nodes
//!   of the jump; force mode: the spring k_s carries `F_p cos ωt`. Both are switched on
//!   from rest with a smooth ramp over [`RAMP_PERIODS`] periods (it spares the lightly
//!   damped low modes a step load; the steady state does not depend on it).
//! - Ends: free, fixed (prescribed), spring and mass–spring ([`End`]).
//! - Nodes without mass (a point spring at a free end, two point springs in a row) are
//!   condensed statically at every step.
//!
//! # Steady state
//! From the end of the ramp on, the first harmonic and the mean of every node are taken
//! over each period (from [`SAMPLES_PER_PERIOD`] samples) and compared with the previous
//! period: `change = max_nodes max(|ΔU|, |Δmean|) / δ`. The steady state is declared when
//! that change is below `steady_tolerance` for two consecutive periods *and* the
//! geometric extrapolation of the remaining drift, `change · r/(1 − r)` with r the larger
//! of the last two ratios of successive changes, is too (a slowly decaying transient has
//! a small change per period but a large remaining distance). The raw state (u, v at
//! phase 0) is not used: while a node slides, Coulomb friction does not damp small
//! perturbations, so grid-scale ringing excited at each stick or reversal survives at
//! ~1e-4 δω in the velocity near the tool without touching the harmonic (whose change
//! settles to ~3e-7 δ on the baseline). One more period is then recorded: first
//! harmonic `U = (2/N) Σ u(t_n) e^{−iωt_n}` over all N steps (the wave model's convention
//! `u = Re[U e^{iωt}]`, phase relative to `δ cos ωt`), mean, half peak-to-peak,
//! histories and the energy balance.
//!
//! # Energy balance (last period)
//! Excitation work — displacement mode `W = −∮ N_tool d(δ cos ωt)` (N_tool the tension
//! the tool carries, from the balance of the node above it), force mode
//! `W = ∮ F_p cos ωt d(U⁺ − U⁻)` — against friction `Σ F_c |Δu|` (sliding steps only) plus
//! viscous `Σ C v̄² Δt`. In a periodic state the stored energy returns to its value, so
//! the two agree up to the O(Δt²) mismatch of the discrete sums (tested: < 0.2 % on
//! every case, ~5e-5 on the baseline).
//!
//! # Headline: the wave model against true Coulomb friction (paper baseline)
//! The paper's Table 3 string with AOT-3 at 19 Hz (4 km, bit free, top fixed,
//! displacement mode), the wave model self-consistent, this solver at its defaults;
//! `(|U|_time − |U|_wave)/δ` (test `headline_baseline_wave_versus_time_domain`):
//!
//! | μ   | tool (above) | bit     | 500 m above | 1000 m above | largest               |
//! |-----|--------------|---------|-------------|--------------|-----------------------|
//! | 0.2 | −0.30 %      | −0.09 % | −0.21 %     | +0.38 %      | +3.9 % (1765 m above) |
//! | 0.5 | +0.48 %      | +1.99 % | +1.36 %     | +2.49 %      | +5.7 % (875 m above)  |
//!
//! Near the tool the linearisation holds to ≈ 0.5 % δ; it errs where the vibration dies:
//! true Coulomb friction carries it farther (≥ 1 % δ over 2055 m above the tool against
//! the wave model's 1725 m at μ = 0.2; 1065 m against 855 m at μ = 0.5).

use num_complex::Complex64 as C;

use super::case::{Case, End, MAX_ELEMENTS, Violation, too_many_elements};
use super::chain::{Chain, Link, ToolAs};
use super::response::{self, Side};
use super::units::{Quantity, UnitSystem};
use super::wave::WaveSolution;

/// Default longest element, m. Linear elements with lumped mass. Without friction the
/// error is O(h²): 1.9e-4 δ against the exact wave model on the baseline. With friction
/// it is first-order-like (switching at reversals and stick fronts): on the baseline at
/// μ = 0.2 halving h changes the answer by 0.23 % δ (2 → 1 m) and 0.15 % δ (1 → 0.5 m),
/// so 1 m is ≈ 0.3–0.4 % δ from the converged answer, inside the 1 % budget (tested).
/// It leaves ≥ 100 elements per wavelength up to ~50 Hz.
pub const DEFAULT_ELEMENT_LENGTH: f64 = 1.0;
/// Default fraction of the explicit stability limit used as time step.
pub const DEFAULT_CFL: f64 = 0.9;
/// Default budget of periods (including the ramp and the recorded period). The baseline
/// reaches its steady state in 90–130 periods at 19 Hz (34 at 10 Hz, 156 at 30 Hz).
pub const DEFAULT_MAX_PERIODS: usize = 400;
/// Default steady-state tolerance: change of the state over one period, fraction of δ.
pub const DEFAULT_STEADY_TOLERANCE: f64 = 1e-4;
/// Samples per period of the time histories; the steps per period are a multiple of it.
pub const SAMPLES_PER_PERIOD: usize = 64;
/// Fewest time steps per period (accuracy of the time integration at high frequency:
/// phase error `(ωΔt)²/24` ≤ 1e-4).
pub const MIN_STEPS_PER_PERIOD: usize = 128;
/// Periods over which the excitation is ramped up from zero (`½(1 − cos πt/T_r)`).
pub const RAMP_PERIODS: usize = 4;
/// Bars shorter than this fraction of the element length are merged with a neighbour.
pub const MERGE_FRACTION: f64 = 0.5;
/// Most element-steps one solve may be allowed (elements × steps per period ×
/// max_periods): ≈ 3.5 s of one core at the measured 1.6–1.9 ns per element-step, so one
/// request cannot run for minutes. With the default options it admits strings up to
/// ≈ 11 km at 19 Hz and ≈ 6 km at 10 Hz (steps per period grow as 1/f); beyond, lower
/// `max_periods` or coarsen the mesh (the violation says by how much).
pub const MAX_ELEMENT_STEPS: f64 = 2e9;
/// Most history stations.
pub const MAX_HISTORY_STATIONS: usize = 100;
/// Fewest elements per wavelength of the slowest wave at the excitation frequency.
pub const MIN_ELEMENTS_PER_WAVELENGTH: f64 = 20.0;

/// Settings of the time-domain solver (all with documented defaults and limits; see
/// [`TimeOptions::validate`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TimeOptions {
    /// Longest element, m, in [0.01, 1000] and at most λ/20 (λ the shortest wavelength at
    /// the excitation frequency), at most `MAX_ELEMENTS` elements. Default 1 m.
    pub element_length: f64,
    /// Fraction of the explicit stability limit used as time step, in (0, 1]. Default 0.9.
    pub cfl: f64,
    /// Budget of periods, 1 to 100 000 (ramp and recorded period included). Default 400.
    pub max_periods: usize,
    /// Steady-state tolerance, fraction of δ, in (0, 0.1]. Default 1e-4.
    pub steady_tolerance: f64,
    /// Distances from the bit (m, in [0, L]) where the time history of the last period is
    /// returned; at most 100. At a jump or point spring the up-hole side is taken (the
    /// paper's "0 ft from the AOT"). Default none.
    pub history_at: Vec<f64>,
}

impl Default for TimeOptions {
    fn default() -> Self {
        TimeOptions {
            element_length: DEFAULT_ELEMENT_LENGTH,
            cfl: DEFAULT_CFL,
            max_periods: DEFAULT_MAX_PERIODS,
            steady_tolerance: DEFAULT_STEADY_TOLERANCE,
            history_at: Vec::new(),
        }
    }
}

impl TimeOptions {
    /// Check every option against `case`; all violations at once, with pointers under
    /// `/time`. Besides the ranges above, the work bound: elements × steps per period ×
    /// max_periods must not exceed [`MAX_ELEMENT_STEPS`].
    pub fn validate(&self, case: &Case) -> Vec<Violation> {
        self.validate_in(case, UnitSystem::Si)
    }

    /// [`Self::validate`] for a request made in `units`: lengths in the messages are
    /// quoted in them.
    pub fn validate_in(&self, case: &Case, units: UnitSystem) -> Vec<Violation> {
        let len = |v: f64| units.show(Quantity::Length, v);
        let mut out = Vec::new();
        let mut fail = |p: &str, m: String| {
            out.push(Violation {
                pointer: p.into(),
                message: m,
            })
        };
        let length = case.length();
        let h = self.element_length;
        let mut mesh_ok = true;
        if !h.is_finite() || !(0.01..=1000.0).contains(&h) {
            fail(
                "/time/element_length",
                format!(
                    "element_length must be a finite number in [{}, {}], got {}",
                    len(0.01),
                    len(1000.0),
                    len(h)
                ),
            );
            mesh_ok = false;
        } else {
            if length / h > MAX_ELEMENTS as f64 {
                fail("/time/element_length", too_many_elements(units, h, length));
                mesh_ok = false;
            }
            let lambda = shortest_wavelength(case);
            if h > lambda / MIN_ELEMENTS_PER_WAVELENGTH {
                fail(
                    "/time/element_length",
                    format!(
                        "element_length must be at most λ/{MIN_ELEMENTS_PER_WAVELENGTH} = {} at {} Hz (shortest wavelength λ = {}; linear elements need that many per wavelength), got {}",
                        len(lambda / MIN_ELEMENTS_PER_WAVELENGTH),
                        case.aot.frequency,
                        len(lambda),
                        len(h)
                    ),
                );
                mesh_ok = false;
            }
        }
        let cfl = self.cfl;
        if !cfl.is_finite() || cfl <= 0.0 || cfl > 1.0 {
            fail(
                "/time/cfl",
                format!("cfl must be > 0 and ≤ 1 (fraction of the stability limit), got {cfl}"),
            );
            mesh_ok = false;
        }
        let periods_ok = (1..=100_000).contains(&self.max_periods);
        if !periods_ok {
            fail(
                "/time/max_periods",
                format!(
                    "max_periods must be between 1 and 100000, got {}",
                    self.max_periods
                ),
            );
        }
        let tol = self.steady_tolerance;
        if !tol.is_finite() || tol <= 0.0 || tol > 0.1 {
            fail(
                "/time/steady_tolerance",
                format!("steady_tolerance must be > 0 and ≤ 0.1 (fraction of δ), got {tol}"),
            );
        }
        if self.history_at.len() > MAX_HISTORY_STATIONS {
            fail(
                "/time/history_at",
                format!(
                    "at most {MAX_HISTORY_STATIONS} history stations are allowed, got {}",
                    self.history_at.len()
                ),
            );
        } else {
            for (i, &s) in self.history_at.iter().enumerate() {
                if !s.is_finite() || s < 0.0 || s > length + 1e-9 {
                    fail(
                        &format!("/time/history_at/{i}"),
                        format!(
                            "history stations must lie on the string, in [0, {}] from the bit, got {}",
                            len(length),
                            len(s)
                        ),
                    );
                }
            }
        }
        if mesh_ok && periods_ok {
            let mesh = Mesh::build(case, h);
            let (_, steps) = time_step(&mesh, case.aot.omega(), cfl);
            let work = mesh.bars as f64 * steps as f64 * self.max_periods as f64;
            if work > MAX_ELEMENT_STEPS {
                let fit = (MAX_ELEMENT_STEPS / (mesh.bars as f64 * steps as f64)).floor();
                fail(
                    "/time/max_periods",
                    format!(
                        "the solve could take {work:.3e} element-steps ({} elements × {steps} steps per period × {} periods); at most {MAX_ELEMENT_STEPS:.0e} are allowed: lower max_periods to at most {fit:.0} or raise element_length",
                        mesh.bars, self.max_periods
                    ),
                );
            }
        }
        out
    }
}

/// Why a time-domain solve failed.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum TimeError {
    /// The options violate their limits (pointers under `/time`).
    InvalidOptions(Vec<Violation>),
    /// No damping at all (μ = 0 or no normal force, and no viscous damping): a transient
    /// started from rest never dies out, so there is no periodic steady state to reach.
    Undamped,
    /// The integration produced a non-finite number (a defect; never returned as data).
    NonFinite {
        /// Period in which it happened.
        period: usize,
    },
    /// The caller's cancel flag turned true (checked once per period).
    Cancelled {
        /// Periods integrated when it stopped.
        period: usize,
    },
}

impl std::fmt::Display for TimeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TimeError::InvalidOptions(v) => {
                write!(f, "invalid time-domain options:")?;
                for x in v {
                    write!(f, " {}: {};", x.pointer, x.message)?;
                }
                Ok(())
            }
            TimeError::Undamped => write!(
                f,
                "the string has no damping (friction factor 0 or no normal force, and no viscous damping): a transient started from rest never decays, so the time-domain solver cannot reach a periodic steady state"
            ),
            TimeError::NonFinite { period } => write!(
                f,
                "the time integration produced a non-finite value in period {period}"
            ),
            TimeError::Cancelled { period } => {
                write!(
                    f,
                    "the time integration was cancelled after {period} periods"
                )
            }
        }
    }
}

impl std::error::Error for TimeError {}

/// The steady response at one station (the wave model's stations).
#[derive(Debug, Clone, PartialEq)]
pub struct TimeStation {
    /// Distance from the bit, m.
    pub distance_from_bit: f64,
    /// Side of a jump or point spring.
    pub side: Option<Side>,
    /// Index of the component.
    pub component: usize,
    /// First-harmonic phasor, m: `u ≈ Re[U e^{iωt}]`, phase relative to `δ cos ωt`
    /// (comparable with the wave model's U).
    pub u: C,
    /// Half the peak-to-peak displacement over the last period, m.
    pub half_peak_to_peak: f64,
    /// Mean displacement over the last period, m (static offsets locked in by friction).
    pub mean: f64,
    /// Largest |velocity| over the last period, m/s (velocities at the half steps of
    /// the central-difference scheme).
    pub peak_velocity: f64,
    /// First-harmonic axial force phasor, N, tension + (see [`TimeSolution::probe_force`]).
    pub n: C,
}

/// Displacement over the last period at one requested station.
#[derive(Debug, Clone, PartialEq)]
pub struct History {
    /// Distance from the bit, m.
    pub distance_from_bit: f64,
    /// Side, when the station sits on a jump or point spring (the up-hole side is taken).
    pub side: Option<Side>,
    /// Time within the period, s, from phase 0 of the excitation (`δ cos ωt` at its
    /// maximum); [`SAMPLES_PER_PERIOD`] samples.
    pub time: Vec<f64>,
    /// Displacement, m.
    pub u: Vec<f64>,
}

/// Energy over the last period, J.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergyBalance {
    /// Work of the excitation: `−∮ N_tool d(δ cos ωt)` (displacement mode) or
    /// `∮ F_p cos ωt d(U⁺ − U⁻)` (force mode), J.
    pub excitation_work: f64,
    /// Work dissipated by Coulomb friction, J.
    pub friction_dissipation: f64,
    /// Work dissipated by viscous damping, J.
    pub viscous_dissipation: f64,
    /// `(W − friction − viscous) / max(|W|, friction + viscous)`; 0 when every term is
    /// below 1e-12 `F_p δ` (nothing moves).
    pub relative_difference: f64,
}

/// A solved time-domain case.
#[derive(Debug, Clone)]
pub struct TimeSolution {
    /// ω, rad/s.
    pub omega: f64,
    /// δ = F_p/k_s, m.
    pub delta: f64,
    /// Time step, s.
    pub dt: f64,
    /// Time steps per period.
    pub steps_per_period: usize,
    /// Bar elements (after merging short ones).
    pub elements: usize,
    /// Periods integrated (ramp and recorded period included).
    pub periods: usize,
    /// Whether the periodic steady state was detected within the budget.
    pub converged: bool,
    /// The last period-to-period change (max over nodes of |ΔU| and |Δmean|), fraction
    /// of δ; `f64::MAX` when the budget ended before two periods after the ramp.
    pub change: f64,
    /// First harmonic, mean and half peak-to-peak at the wave model's stations
    /// ([`response::wave_stations`]).
    pub stations: Vec<TimeStation>,
    /// Histories at `history_at`.
    pub histories: Vec<History>,
    /// Energy balance of the last period.
    pub energy: EnergyBalance,
    /// Node positions, m from the bit.
    pub node_s: Vec<f64>,
    /// First-harmonic phasor at every node, m.
    pub node_u: Vec<C>,
    /// Stiffness of every link (nodes i, i+1), N/m, and whether it carries the string's
    /// tension as `k (u_{i+1} − u_i)` (bars and passive point springs; not the tool).
    link_k: Vec<(f64, bool)>,
    /// Bar mass (kg) and viscous damping (N·s/m) of every link.
    link_inertia: Vec<(f64, f64)>,
    /// End conditions (bit, top) as (stiffness N/m, mass kg) of the support; None when
    /// fixed. A free end is (0, 0).
    ends: [Option<(f64, f64)>; 2],
}

impl TimeSolution {
    /// First-harmonic phasor at `s` (linear between nodes; at a jump or point spring,
    /// `above` picks the up-hole side).
    pub fn probe(&self, s: f64, above: bool) -> C {
        let (i, j, w) = locate(&self.node_s, &self.point_links(), s, above);
        self.node_u[i] * (1.0 - w) + self.node_u[j] * w
    }

    /// First-harmonic axial force phasor at `s`, N, tension +: `k (U_j − U_i)` of the
    /// link holding `s`; at a node, the mean over its tension-carrying links (the bars on
    /// either side; a point spring's own force at its place); at the bit and the top, the
    /// end condition's force (`(k_b − ω² M_b) U` at the bit, `−(k_t − ω² M_t) U` at the
    /// top, 0 at a free end), except at a fixed end (the adjacent element's force).
    /// Each link's force is carried from its middle to the node through the half
    /// element's inertia and damping (see `link_force`), and interpolated linearly inside
    /// an element.
    pub fn probe_force(&self, s: f64, above: bool) -> C {
        let (i, j, w) = locate(&self.node_s, &self.point_links(), s, above);
        let last = self.node_s.len() - 1;
        if i == j && (i == 0 || i == last) {
            let (side, sign) = if i == 0 { (0, 1.0) } else { (1, -1.0) };
            if let Some((k, m)) = self.ends[side] {
                return self.node_u[i] * (sign * (k - self.omega * self.omega * m));
            }
        }
        if i != j {
            return match (self.link_force(i, i), self.link_force(i, j)) {
                (Some(a), Some(b)) => a * (1.0 - w) + b * w,
                _ => C::new(0.0, 0.0),
            };
        }
        let near: Vec<C> = [
            i.checked_sub(1).map(|l| (l, i)),
            (i < self.link_k.len()).then_some((i, i)),
        ]
        .into_iter()
        .flatten()
        .filter_map(|(l, node)| self.link_force(l, node))
        .collect();
        if near.is_empty() {
            C::new(0.0, 0.0)
        } else {
            near.iter().sum::<C>() / near.len() as f64
        }
    }

    /// The force of link `l` carried to its end node `node`: the element force
    /// `k (U_{l+1} − U_l)` (its value at the element's middle) corrected by the inertia
    /// and viscous damping of the half element between (`N' = m ü + c u̇`; the friction's
    /// share, μ q_N h/2 at most, is left out). None when the link does not carry the
    /// string's tension (the tool).
    fn link_force(&self, l: usize, node: usize) -> Option<C> {
        let (k, carries) = self.link_k[l];
        if !carries {
            return None;
        }
        let t = (self.node_u[l + 1] - self.node_u[l]) * k;
        let (m, c) = self.link_inertia[l];
        let w = self.omega;
        // ½ ∫ (m ü + c u̇) over the half element, phasor: ½ (−ω² m + iω c) U_node.
        let half = self.node_u[node] * C::new(-w * w * m, w * c) * 0.5;
        Some(if node == l { t - half } else { t + half })
    }

    /// Indices of the zero-length links (pairs of coincident nodes).
    fn point_links(&self) -> Vec<usize> {
        (0..self.node_s.len().saturating_sub(1))
            .filter(|&i| self.node_s[i + 1] - self.node_s[i] <= 1e-12)
            .collect()
    }
}

/// The wave model against the time domain at one station.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StationDifference {
    /// Distance from the bit, m.
    pub distance_from_bit: f64,
    /// Signed distance from the tool, m (+ up-hole).
    pub distance_from_tool: f64,
    /// Side of a jump or point spring.
    pub side: Option<Side>,
    /// Wave model |U|, m.
    pub wave: f64,
    /// Time-domain first-harmonic amplitude |U|, m.
    pub time: f64,
    /// Time-domain half peak-to-peak, m.
    pub half_peak_to_peak: f64,
    /// `time − wave`, m.
    pub difference: f64,
    /// `(time − wave) / δ`.
    pub relative_to_delta: f64,
    /// `arg U_time − arg U_wave`, degrees in (−180, 180].
    pub phase_difference_deg: f64,
}

/// The difference per station between the wave model's |U| and the time-domain
/// first-harmonic amplitude (absolute and relative to δ): where the linearisation errs.
pub fn compare(case: &Case, wave: &WaveSolution, td: &TimeSolution) -> Vec<StationDifference> {
    let delta = case.aot.delta();
    td.stations
        .iter()
        .map(|st| {
            let uw = wave
                .probe(st.distance_from_bit, st.side == Some(Side::Above))
                .u;
            let (a, b) = (uw.norm(), st.u.norm());
            let phase = if a > 0.0 && b > 0.0 {
                (st.u * uw.conj()).arg().to_degrees()
            } else {
                0.0
            };
            StationDifference {
                distance_from_bit: st.distance_from_bit,
                distance_from_tool: st.distance_from_bit - case.aot.position,
                side: st.side,
                wave: a,
                time: b,
                half_peak_to_peak: st.half_peak_to_peak,
                difference: b - a,
                relative_to_delta: (b - a) / delta,
                phase_difference_deg: phase,
            }
        })
        .collect()
}

/// Solve `case` in the time domain with true Coulomb friction until the periodic steady
/// state (see the module documentation).
pub fn solve(case: &Case, opts: &TimeOptions) -> Result<TimeSolution, TimeError> {
    solve_with(case, opts, None)
}

/// [`solve`], stopping with [`TimeError::Cancelled`] at the end of a period once
/// `cancel` turns true (the client went away).
pub fn solve_with(
    case: &Case,
    opts: &TimeOptions,
    cancel: Option<&std::sync::atomic::AtomicBool>,
) -> Result<TimeSolution, TimeError> {
    let violations = opts.validate(case);
    if !violations.is_empty() {
        return Err(TimeError::InvalidOptions(violations));
    }
    if !case.is_damped() {
        return Err(TimeError::Undamped);
    }
    let mesh = Mesh::build(case, opts.element_length);
    let omega = case.aot.omega();
    let delta = case.aot.delta();
    let (dt, steps) = time_step(&mesh, omega, opts.cfl);
    let stations_at = response::wave_stations(case);
    let points = mesh.point_links();
    let station_weights: Vec<(usize, usize, f64)> = stations_at
        .iter()
        .map(|&(s, side, _)| locate(&mesh.s, &points, s, side == Some(Side::Above)))
        .collect();
    let history_weights: Vec<(usize, usize, f64)> = opts
        .history_at
        .iter()
        .map(|&s| locate(&mesh.s, &points, s, true))
        .collect();
    let run = run(
        &mesh,
        &RunParams {
            delta,
            energy_scale: case.aot.force() * delta,
            dt,
            steps,
            max_periods: opts.max_periods,
            tolerance: opts.steady_tolerance,
        },
        &station_weights,
        &history_weights,
        cancel,
    )?;
    let link_k: Vec<(f64, bool)> = mesh
        .k
        .iter()
        .enumerate()
        .map(|(l, &k)| {
            let tool = matches!(mesh.jump, Some((a, _)) if a == l)
                || matches!(mesh.spring, Some((a, _)) if a == l);
            (k, k > 0.0 && !tool)
        })
        .collect();
    let mut sol = TimeSolution {
        omega,
        delta,
        dt,
        steps_per_period: steps,
        elements: mesh.bars,
        periods: run.periods,
        converged: run.converged,
        change: run.change,
        stations: Vec::new(),
        histories: Vec::new(),
        energy: run.energy,
        node_s: mesh.s.clone(),
        node_u: run.node_u,
        link_k,
        link_inertia: mesh.link_inertia.clone(),
        ends: [case.bit, case.top].map(|e| match e {
            End::Free => Some((0.0, 0.0)),
            End::Fixed => None,
            End::MassSpring { stiffness, mass } => Some((stiffness, mass)),
        }),
    };
    sol.stations = stations_at
        .iter()
        .zip(&run.stations)
        .map(|(&(s, side, comp), r)| TimeStation {
            distance_from_bit: s,
            side,
            component: comp.unwrap_or_else(|| case.component_at(s)),
            u: r.u,
            half_peak_to_peak: r.half_peak_to_peak,
            mean: r.mean,
            peak_velocity: r.peak_velocity,
            n: sol.probe_force(s, side == Some(Side::Above)),
        })
        .collect();
    sol.histories = opts
        .history_at
        .iter()
        .zip(run.histories)
        .map(|(&s, u)| History {
            distance_from_bit: s,
            side: at_point(&mesh.s, &points, s).then_some(Side::Above),
            time: (0..SAMPLES_PER_PERIOD)
                .map(|j| j as f64 * (steps / SAMPLES_PER_PERIOD) as f64 * dt)
                .collect(),
            u,
        })
        .collect();
    Ok(sol)
}

/// Shortest wavelength at the excitation frequency over the components, m.
fn shortest_wavelength(case: &Case) -> f64 {
    let b = case
        .components
        .iter()
        .map(|c| (c.ea() / c.linear_mass).sqrt())
        .fold(f64::INFINITY, f64::min);
    b / case.aot.frequency
}

// ---------------------------------------------------------------------------------------
// The lumped mesh.

/// The discretised string: nodes from the bit up and the links between them.
#[derive(Debug, Clone)]
struct Mesh {
    /// Node positions, m from the bit (coincident for zero-length links).
    s: Vec<f64>,
    /// Lumped mass, kg (bars, point masses, end masses).
    mass: Vec<f64>,
    /// Lumped viscous damping, N·s/m.
    damp: Vec<f64>,
    /// Coulomb friction capacity μ q_N × tributary length, N.
    fric: Vec<f64>,
    /// Stiffness of link i (nodes i, i+1), N/m; 0 for the jump.
    k: Vec<f64>,
    /// Bar elements.
    bars: usize,
    /// Mass (kg) and viscous damping (N·s/m) of the bars in link i (0 for point links),
    /// for the axial force next to a node.
    link_inertia: Vec<(f64, f64)>,
    /// The force-mode tool: link index and F_p, N.
    spring: Option<(usize, f64)>,
    /// The displacement-mode tool: link index a (nodes a, a+1) and δ, m.
    jump: Option<(usize, f64)>,
    /// End spring stiffness at the bit and the top, N/m.
    end_k: [f64; 2],
    /// Fixed ends (bit, top).
    fixed: [bool; 2],
}

impl Mesh {
    /// Build from the case's chain with elements no longer than `h`, merging short bars.
    fn build(case: &Case, h: f64) -> Mesh {
        let excitation = case.wave_options().excitation;
        let chain = Chain::build(case, h, excitation, ToolAs::Source);
        let visc = case.well.viscous_damping;
        let mu = case.well.friction_factor;
        let nn = chain.nodes.len();
        let is_bar = |i: usize| matches!(chain.links[i], Link::Bar(_));
        // Interior nodes between two bars, without a lumped mass, may be removed.
        let removable: Vec<bool> = (0..nn)
            .map(|j| {
                j > 0 && j + 1 < nn && is_bar(j - 1) && is_bar(j) && chain.nodes[j].mass <= 0.0
            })
            .collect();
        let mut keep = vec![true; nn];
        let threshold = MERGE_FRACTION * h;
        // Passes until nothing changes; within a pass, an element next to a removal is
        // left for the next pass (its neighbours' lengths changed).
        loop {
            let kept: Vec<usize> = (0..nn).filter(|&j| keep[j]).collect();
            let mut changed = false;
            let mut w = 0;
            while w + 1 < kept.len() {
                let (a, b) = (kept[w], kept[w + 1]);
                let len = chain.nodes[b].s - chain.nodes[a].s;
                if !(b > a + 1 || is_bar(a)) || len >= threshold {
                    w += 1;
                    continue;
                }
                // Remove the end whose other neighbouring element is shorter.
                let left = (w > 0 && removable[a] && keep[kept[w - 1]])
                    .then(|| chain.nodes[a].s - chain.nodes[kept[w - 1]].s);
                let right = (w + 2 < kept.len() && removable[b])
                    .then(|| chain.nodes[kept[w + 2]].s - chain.nodes[b].s);
                let drop = match (left, right) {
                    (Some(l), Some(r)) => Some(if l <= r { a } else { b }),
                    (Some(_), None) => Some(a),
                    (None, Some(_)) => Some(b),
                    (None, None) => None,
                };
                if let Some(d) = drop {
                    keep[d] = false;
                    changed = true;
                    w += 3;
                } else {
                    w += 1;
                }
            }
            if !changed {
                break;
            }
        }
        let kept: Vec<usize> = (0..nn).filter(|&j| keep[j]).collect();
        let n = kept.len();
        let mut mesh = Mesh {
            s: kept.iter().map(|&j| chain.nodes[j].s).collect(),
            mass: kept.iter().map(|&j| chain.nodes[j].mass).collect(),
            damp: vec![0.0; n],
            fric: vec![0.0; n],
            k: vec![0.0; n - 1],
            link_inertia: vec![(0.0, 0.0); n - 1],
            bars: 0,
            spring: None,
            jump: None,
            end_k: [0.0; 2],
            fixed: [false; 2],
        };
        for w in 0..n - 1 {
            let (a, b) = (kept[w], kept[w + 1]);
            match chain.links[a] {
                Link::Spring { k, force, .. } if b == a + 1 => {
                    mesh.k[w] = k;
                    if force.abs() > 0.0 {
                        mesh.spring = Some((w, force));
                    }
                }
                Link::Jump { delta, .. } if b == a + 1 => {
                    mesh.jump = Some((w, delta));
                }
                _ => {
                    let (sa, sb) = (chain.nodes[a].s, chain.nodes[b].s);
                    let span = sb - sa;
                    let mut compliance = 0.0;
                    for li in a..b {
                        let Link::Bar(bar) = chain.links[li] else {
                            unreachable!("merged spans hold bars only")
                        };
                        compliance += bar.h / bar.ea;
                        mesh.link_inertia[w].0 += bar.m * bar.h;
                        mesh.link_inertia[w].1 += visc * bar.h;
                        let mid = chain.nodes[li].s + 0.5 * bar.h;
                        let wb = if span > 0.0 {
                            ((mid - sa) / span).clamp(0.0, 1.0)
                        } else {
                            0.5
                        };
                        for (node, share) in [(w, 1.0 - wb), (w + 1, wb)] {
                            mesh.mass[node] += share * bar.m * bar.h;
                            mesh.damp[node] += share * visc * bar.h;
                            mesh.fric[node] += share * mu * bar.q * bar.h;
                        }
                    }
                    mesh.k[w] = 1.0 / compliance;
                    mesh.bars += 1;
                }
            }
        }
        for (end, node, side) in [(case.bit, 0, 0), (case.top, n - 1, 1)] {
            match end {
                End::Free => {}
                End::Fixed => mesh.fixed[side] = true,
                End::MassSpring { stiffness, mass } => {
                    mesh.end_k[side] = stiffness;
                    mesh.mass[node] += mass;
                }
            }
        }
        mesh
    }

    /// Indices of the zero-length links.
    fn point_links(&self) -> Vec<usize> {
        (0..self.s.len() - 1)
            .filter(|&i| self.s[i + 1] - self.s[i] <= 1e-12)
            .collect()
    }

    /// Whether node i is the upper node of the jump.
    fn is_jump_upper(&self, i: usize) -> bool {
        matches!(self.jump, Some((a, _)) if i == a + 1)
    }

    /// The nodes of the degree of freedom starting at node `i` (two for the jump).
    fn dof_nodes(&self, i: usize) -> (usize, usize) {
        match self.jump {
            Some((a, _)) if a == i => (a, a + 1),
            _ => (i, i),
        }
    }
}

/// Time step and steps per period: `Δt ≤ cfl · 2/ω_max`, with the Gershgorin bound
/// `ω_max² ≤ max_p (K_pp + Σ_q |K_pq|)/M_p` over the degrees of freedom with mass, and a
/// whole multiple of [`SAMPLES_PER_PERIOD`] (at least [`MIN_STEPS_PER_PERIOD`]) steps per
/// period.
fn time_step(mesh: &Mesh, omega: f64, cfl: f64) -> (f64, usize) {
    let n = mesh.s.len();
    let mut lambda: f64 = 0.0;
    let mut i = 0;
    while i < n {
        let (lo, hi) = mesh.dof_nodes(i);
        let m: f64 = (lo..=hi).map(|j| mesh.mass[j]).sum();
        let mut row = 0.0;
        if lo > 0 {
            row += 2.0 * mesh.k[lo - 1];
        } else {
            row += mesh.end_k[0];
        }
        if hi + 1 < n {
            row += 2.0 * mesh.k[hi];
        } else {
            row += mesh.end_k[1];
        }
        if m > 0.0 {
            lambda = lambda.max(row / m);
        }
        i = hi + 1;
    }
    let period = 2.0 * std::f64::consts::PI / omega;
    let dt_max = if lambda > 0.0 {
        cfl * 2.0 / lambda.sqrt()
    } else {
        period
    };
    let blocks = (period / (SAMPLES_PER_PERIOD as f64 * dt_max))
        .ceil()
        .max(1.0) as usize;
    let steps = (blocks * SAMPLES_PER_PERIOD).max(MIN_STEPS_PER_PERIOD);
    (period / steps as f64, steps)
}

/// Whether `s` sits on a zero-length link.
fn at_point(s_nodes: &[f64], points: &[usize], s: f64) -> bool {
    let tol = 1e-9 * (1.0 + s.abs());
    points.iter().any(|&i| (s_nodes[i] - s).abs() <= tol)
}

/// Interpolation of station `s`: nodes (i, j) and weight w of j. On zero-length links at
/// s, the first link's lower node (below) or the last link's upper node (above), as the
/// wave model's probe does.
fn locate(s_nodes: &[f64], points: &[usize], s: f64, above: bool) -> (usize, usize, f64) {
    let n = s_nodes.len();
    let tol = 1e-9 * (1.0 + s.abs());
    let here: Vec<usize> = points
        .iter()
        .copied()
        .filter(|&i| (s_nodes[i] - s).abs() <= tol)
        .collect();
    if let (Some(&first), Some(&last)) = (here.first(), here.last()) {
        let node = if above { last + 1 } else { first };
        return (node, node, 0.0);
    }
    let idx = s_nodes.partition_point(|&x| x < s - tol);
    if idx >= n {
        return (n - 1, n - 1, 0.0);
    }
    if (s_nodes[idx] - s).abs() <= tol || idx == 0 {
        return (idx, idx, 0.0);
    }
    let (a, b) = (s_nodes[idx - 1], s_nodes[idx]);
    let w = ((s - a) / (b - a)).clamp(0.0, 1.0);
    (idx - 1, idx, w)
}

// ---------------------------------------------------------------------------------------
// The integrator.

/// What a run needs besides the mesh.
#[derive(Debug, Clone, Copy)]
struct RunParams {
    /// Scale of the convergence test, m (δ).
    delta: f64,
    /// Energy scale `F_p δ`, J: a balance whose terms are all below 1e-12 of it is noise
    /// (nothing moves) and is reported as a relative difference of 0.
    energy_scale: f64,
    dt: f64,
    steps: usize,
    max_periods: usize,
    tolerance: f64,
}

/// What a run returns at one station.
#[derive(Debug, Clone, Copy)]
struct StationResult {
    u: C,
    half_peak_to_peak: f64,
    mean: f64,
    peak_velocity: f64,
}

/// What a run returns.
#[derive(Debug, Clone)]
struct RunResult {
    periods: usize,
    converged: bool,
    change: f64,
    node_u: Vec<C>,
    stations: Vec<StationResult>,
    histories: Vec<Vec<f64>>,
    energy: EnergyBalance,
}

/// A degree of freedom with prescribed motion (a fixed end): `u_i = c_i e(t)`.
#[derive(Debug, Clone)]
struct Prescribed {
    nodes: Vec<(usize, f64)>,
}

/// A run of consecutive degrees of freedom without mass, condensed statically.
#[derive(Debug, Clone)]
struct MasslessRun {
    /// (first node, last node) of each degree of freedom, bottom up.
    dofs: Vec<(usize, usize)>,
}

/// Per-step bookkeeping of the recorded period.
#[derive(Debug, Clone, Default)]
struct Energy {
    work: f64,
    friction: f64,
    viscous: f64,
}

/// The explicit integrator's state and constants.
struct Integrator<'m> {
    mesh: &'m Mesh,
    dt: f64,
    steps: usize,
    ramp: usize,
    cos: Vec<f64>,
    sin: Vec<f64>,
    /// Displacement at step n, m.
    u: Vec<f64>,
    /// Velocity at step n − ½, m/s.
    v: Vec<f64>,
    /// Padded tensions: `tp[i+1] − tp[i]` is the force on node i.
    tp: Vec<f64>,
    /// `(m − Δt c/2)/(m + Δt c/2)`.
    ca: Vec<f64>,
    /// `Δt/(m + Δt c/2)`.
    cb: Vec<f64>,
    /// `Δt F_c/(m + Δt c/2)`.
    cap: Vec<f64>,
    /// Node ranges updated by the plain kernel.
    ranges: Vec<(usize, usize)>,
    /// The jump's lower node, when its degree of freedom is free and has mass.
    jump_dof: Option<usize>,
    prescribed: Vec<Prescribed>,
    massless: Vec<MasslessRun>,
    /// Velocities before the step (recorded period only).
    v_old: Vec<f64>,
    /// U⁺ − U⁻ across the force-mode tool one step earlier.
    spring_prev: f64,
}

impl<'m> Integrator<'m> {
    fn new(mesh: &'m Mesh, dt: f64, steps: usize) -> Self {
        let n = mesh.s.len();
        let mut special = vec![false; n];
        let mut prescribed = Vec::new();
        // Fixed ends.
        for (side, end_node) in [(0usize, 0usize), (1, n - 1)] {
            if !mesh.fixed[side] {
                continue;
            }
            let start = if mesh.is_jump_upper(end_node) {
                end_node - 1
            } else {
                end_node
            };
            let (lo, hi) = mesh.dof_nodes(start);
            let offset = |i: usize| -> f64 {
                match mesh.jump {
                    Some((a, d)) if i == a + 1 => d,
                    _ => 0.0,
                }
            };
            let fixed_offset = offset(end_node);
            if special[lo] {
                continue;
            }
            let nodes: Vec<(usize, f64)> =
                (lo..=hi).map(|i| (i, offset(i) - fixed_offset)).collect();
            for &(i, _) in &nodes {
                special[i] = true;
            }
            prescribed.push(Prescribed { nodes });
        }
        // The jump.
        let mut jump_dof = None;
        if let Some((a, _)) = mesh.jump {
            if !special[a] && mesh.mass[a] + mesh.mass[a + 1] > 0.0 {
                jump_dof = Some(a);
            }
            special[a] = true;
            special[a + 1] = true;
        }
        // Massless degrees of freedom, grouped in runs.
        let mut massless: Vec<MasslessRun> = Vec::new();
        let mut i = 0;
        let mut prev_massless = false;
        while i < n {
            let (lo, hi) = mesh.dof_nodes(i);
            let m: f64 = (lo..=hi).map(|j| mesh.mass[j]).sum();
            let is_prescribed = prescribed
                .iter()
                .any(|p| p.nodes.iter().any(|&(j, _)| j == lo));
            let ml = m <= 0.0 && !is_prescribed;
            if ml {
                special[lo..=hi].fill(true);
                if prev_massless {
                    massless.last_mut().expect("run").dofs.push((lo, hi));
                } else {
                    massless.push(MasslessRun {
                        dofs: vec![(lo, hi)],
                    });
                }
            }
            prev_massless = ml;
            i = hi + 1;
        }
        let mut ranges = Vec::new();
        let mut start = None;
        for (j, &sp) in special.iter().enumerate() {
            match (sp, start) {
                (false, None) => start = Some(j),
                (true, Some(s0)) => {
                    ranges.push((s0, j));
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(s0) = start {
            ranges.push((s0, n));
        }
        let mut ca = vec![0.0; n];
        let mut cb = vec![0.0; n];
        let mut cap = vec![0.0; n];
        for j in 0..n {
            let mp = mesh.mass[j] + 0.5 * dt * mesh.damp[j];
            if mp > 0.0 {
                ca[j] = (mesh.mass[j] - 0.5 * dt * mesh.damp[j]) / mp;
                cb[j] = dt / mp;
                cap[j] = dt * mesh.fric[j] / mp;
            }
        }
        let cos: Vec<f64> = (0..steps)
            .map(|k| (2.0 * std::f64::consts::PI * k as f64 / steps as f64).cos())
            .collect();
        let sin: Vec<f64> = (0..steps)
            .map(|k| (2.0 * std::f64::consts::PI * k as f64 / steps as f64).sin())
            .collect();
        Integrator {
            mesh,
            dt,
            steps,
            ramp: RAMP_PERIODS * steps,
            cos,
            sin,
            u: vec![0.0; n],
            v: vec![0.0; n],
            tp: vec![0.0; n + 1],
            ca,
            cb,
            cap,
            ranges,
            jump_dof,
            prescribed,
            massless,
            v_old: vec![0.0; n],
            spring_prev: 0.0,
        }
    }

    /// The excitation's time function at step k: ramp × cos ωt.
    fn envelope(&self, k: i64) -> f64 {
        if k <= 0 {
            return 0.0;
        }
        let ku = k as usize;
        let c = self.cos[ku % self.steps];
        if ku >= self.ramp {
            c
        } else {
            0.5 * (1.0 - (std::f64::consts::PI * ku as f64 / self.ramp as f64).cos()) * c
        }
    }

    /// Advance from step k to k + 1; with `energy`, account the step's work.
    fn step(&mut self, k: i64, energy: Option<&mut Energy>) {
        let mesh = self.mesh;
        let n = self.u.len();
        let dt = self.dt;
        let e0 = self.envelope(k - 1);
        let e1 = self.envelope(k);
        let e2 = self.envelope(k + 1);
        let recording = energy.is_some();
        if recording {
            self.v_old.copy_from_slice(&self.v);
        }
        // U⁺ − U⁻ across the force-mode tool at step k (recorded period only).
        let spring_now = mesh
            .spring
            .filter(|_| recording)
            .map(|(js, _)| self.u[js + 1] - self.u[js]);
        // Tensions at step k.
        {
            let u = &self.u;
            let tp = &mut self.tp;
            tp[0] = mesh.end_k[0] * u[0];
            for ((t, kk), w) in tp[1..n].iter_mut().zip(&mesh.k).zip(u.windows(2)) {
                *t = kk * (w[1] - w[0]);
            }
            tp[n] = -mesh.end_k[1] * u[n - 1];
            if let Some((js, f)) = mesh.spring {
                tp[js + 1] -= f * e1;
            }
        }
        // Plain nodes: trial velocity, friction impulse with stick, position.
        for &(lo, hi) in &self.ranges {
            let tp = &self.tp[lo..=hi];
            let it = self.u[lo..hi]
                .iter_mut()
                .zip(&mut self.v[lo..hi])
                .zip(tp.windows(2))
                .zip(&self.ca[lo..hi])
                .zip(&self.cb[lo..hi])
                .zip(&self.cap[lo..hi]);
            for (((((u, v), t), &a), &b), &cap) in it {
                let trial = a * *v + b * (t[1] - t[0]);
                let vn = (trial.abs() - cap).max(0.0).copysign(trial);
                *v = vn;
                *u += dt * vn;
            }
        }
        // The jump's degree of freedom: two contacts sliding at v and v + ḋ.
        let mut tool_tension = None;
        if let Some((a, delta)) = mesh.jump {
            let b = a + 1;
            let (d0, d1, d2) = (delta * e0, delta * e1, delta * e2);
            let om = (d1 - d0) / dt;
            let op = (d2 - d1) / dt;
            let fa = self.tp[a + 1] - self.tp[a];
            let fb = self.tp[b + 1] - self.tp[b];
            if self.jump_dof == Some(a) {
                let (ma, mb) = (mesh.mass[a], mesh.mass[b]);
                let (cda, cdb) = (mesh.damp[a], mesh.damp[b]);
                let m = ma + mb;
                let c = cda + cdb;
                let mp = m + 0.5 * dt * c;
                let w_old = self.v[a];
                let trial =
                    ((m - 0.5 * dt * c) * w_old - mb * (op - om) - 0.5 * dt * cdb * (op + om)
                        + dt * (fa + fb))
                        / mp;
                let capa = dt * mesh.fric[a] / mp;
                let capb = dt * mesh.fric[b] / mp;
                let (w, _sa, sb) = two_contacts(trial, capa, capb, op);
                let vb_old = w_old + om;
                let vb = w + op;
                self.v[a] = w;
                self.v[b] = vb;
                self.u[a] += dt * w;
                self.u[b] = self.u[a] + d2;
                if recording {
                    // Balance of node b: m_b a_b = F_b − T − c_b v̄_b − F_c,b s_b.
                    tool_tension = Some(
                        fb - 0.5 * cdb * (vb + vb_old)
                            - mesh.fric[b] * sb
                            - mb * (vb - vb_old) / dt,
                    );
                }
            } else if recording && !self.prescribed.iter().any(|p| p.nodes[0].0 == a) {
                // Massless tool: quasi-static, T = F_b.
                tool_tension = Some(fb);
            }
        }
        // Prescribed degrees of freedom.
        for p in &self.prescribed {
            for &(i, c) in &p.nodes {
                let new = c * e2;
                self.v[i] = (new - self.u[i]) / dt;
                self.u[i] = new;
            }
        }
        if recording
            && tool_tension.is_none()
            && let Some((a, _)) = mesh.jump
            && let Some(p) = self.prescribed.iter().find(|p| p.nodes[0].0 == a)
        {
            // Prescribed tool: T from the balance of the node that moves.
            let b = a + 1;
            let moving_b = p.nodes.iter().any(|&(i, c)| i == b && c.abs() > 0.0);
            let j = if moving_b { b } else { a };
            let f = self.tp[j + 1] - self.tp[j];
            let (vn, vo) = (self.v[j], self.v_old[j]);
            let fr = -mesh.fric[j] * sign0(vn);
            let rest = f - 0.5 * mesh.damp[j] * (vn + vo) + fr - mesh.mass[j] * (vn - vo) / dt;
            tool_tension = Some(if j == b { rest } else { -rest });
        }
        // Massless degrees of freedom at step k + 1.
        for run in &self.massless {
            solve_massless(mesh, run, &mut self.u, &mut self.v, e2, dt);
        }
        if let Some(en) = energy {
            if let Some((_, delta)) = mesh.jump {
                let t = tool_tension.unwrap_or(0.0);
                en.work -= t * delta * (e2 - e0) * 0.5;
            }
            if let (Some((js, f)), Some(before)) = (mesh.spring, spring_now) {
                let now = self.u[js + 1] - self.u[js];
                // Centred: F(t_k) (Δ_{k+1} − Δ_{k−1}) / 2.
                en.work += f * e1 * 0.5 * (now - self.spring_prev);
                self.spring_prev = before;
            }
            let mut fr = 0.0;
            let mut vi = 0.0;
            for i in 0..n {
                fr += mesh.fric[i] * self.v[i].abs();
                let vb = 0.5 * (self.v[i] + self.v_old[i]);
                vi += mesh.damp[i] * vb * vb;
            }
            en.friction += dt * fr;
            en.viscous += dt * vi;
        }
    }
}

/// `sgn` with `sgn(0) = 0`.
fn sign0(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Solve `w + ca Sgn(w) + cb Sgn(w + o) ∋ trial` for w (monotone in w, one solution):
/// the velocity of a degree of freedom whose two contacts slide at w and w + o, with
/// friction impulses bounded by ca and cb. Returns w and the friction fractions
/// `s_a ∈ Sgn(w)`, `s_b ∈ Sgn(w + o)`.
fn two_contacts(trial: f64, ca: f64, cb: f64, o: f64) -> (f64, f64, f64) {
    // Contact j has cap caps[j] and is at rest at w = rest_at[j].
    let caps = [ca, cb];
    let rest_at = [0.0, -o];
    let order = if rest_at[1] < rest_at[0] {
        [1, 0]
    } else {
        [0, 1]
    };
    // g(w) = w + Σ c_j s_j; walk the breakpoints upward with the signs of each region.
    let mut s = [-1.0, -1.0];
    for (rank, &j) in order.iter().enumerate() {
        let p = rest_at[j];
        // The open region below p.
        let w = trial - (caps[0] * s[0] + caps[1] * s[1]);
        if w < p && (rank == 0 || w > rest_at[order[rank - 1]]) {
            return (w, s[0], s[1]);
        }
        // At p, contact j sticks with any fraction in [−1, 1].
        let other = 1 - j;
        let rest = trial - p - caps[other] * s[other];
        if rest.abs() <= caps[j] {
            s[j] = if caps[j] > 0.0 { rest / caps[j] } else { 0.0 };
            return (p, s[0], s[1]);
        }
        s[j] = 1.0;
    }
    let w = trial - (caps[0] * s[0] + caps[1] * s[1]);
    (w, s[0], s[1])
}

/// Static condensation of a run of massless degrees of freedom at the new step: the force
/// balance of each (no inertia, damping or friction there) is a tridiagonal system.
fn solve_massless(mesh: &Mesh, run: &MasslessRun, u: &mut [f64], v: &mut [f64], e: f64, dt: f64) {
    let n = u.len();
    let r = run.dofs.len();
    let offset = |i: usize| -> f64 {
        match mesh.jump {
            Some((a, d)) if i == a + 1 => d * e,
            _ => 0.0,
        }
    };
    let force = |link: usize| -> f64 {
        match mesh.spring {
            Some((js, f)) if js == link => f * e,
            _ => 0.0,
        }
    };
    // Row q: sub x_{q−1} + diag x_q + sup x_{q+1} = rhs.
    let mut sub = vec![0.0; r];
    let mut diag = vec![0.0; r];
    let mut sup = vec![0.0; r];
    let mut rhs = vec![0.0; r];
    for (q, &(lo, hi)) in run.dofs.iter().enumerate() {
        // Tension below: N_l = k_l (x − u_{lo−1}) − f_l e; above: N_u = k_u (u_{hi+1} −
        // x − o_hi) − f_u e; balance N_u − N_l = 0.
        let (kl, fl) = if lo > 0 {
            (mesh.k[lo - 1], force(lo - 1))
        } else {
            (mesh.end_k[0], 0.0)
        };
        let (ku, fu) = if hi + 1 < n {
            (mesh.k[hi], force(hi))
        } else {
            (mesh.end_k[1], 0.0)
        };
        diag[q] = -(kl + ku);
        rhs[q] = ku * offset(hi) + fu - fl;
        if lo > 0 {
            if q > 0 {
                sub[q] = kl;
                rhs[q] -= kl * offset(lo - 1);
            } else {
                rhs[q] -= kl * u[lo - 1];
            }
        }
        if hi + 1 < n {
            if q + 1 < r {
                sup[q] = ku;
            } else {
                rhs[q] -= ku * u[hi + 1];
            }
        }
    }
    // Thomas algorithm (diagonally dominant, connected to a massive or fixed neighbour).
    for q in 1..r {
        let f = sub[q] / diag[q - 1];
        diag[q] -= f * sup[q - 1];
        rhs[q] -= f * rhs[q - 1];
    }
    let mut x = vec![0.0; r];
    for q in (0..r).rev() {
        let next = if q + 1 < r { sup[q] * x[q + 1] } else { 0.0 };
        x[q] = (rhs[q] - next) / diag[q];
    }
    for (q, &(lo, hi)) in run.dofs.iter().enumerate() {
        for i in lo..=hi {
            let new = x[q] + offset(i);
            v[i] = (new - u[i]) / dt;
            u[i] = new;
        }
    }
}

/// Integrate from rest until the periodic steady state (or the budget), then record one
/// period.
fn run(
    mesh: &Mesh,
    p: &RunParams,
    stations: &[(usize, usize, f64)],
    histories: &[(usize, usize, f64)],
    cancel: Option<&std::sync::atomic::AtomicBool>,
) -> Result<RunResult, TimeError> {
    let mut it = Integrator::new(mesh, p.dt, p.steps);
    let n = mesh.s.len();
    let stride = p.steps / SAMPLES_PER_PERIOD;
    let mut k: i64 = 0;
    let mut period = 0usize;
    let zero = C::new(0.0, 0.0);
    // First harmonic and mean of every node over the current and the previous period,
    // from SAMPLES_PER_PERIOD samples (aliasing from harmonics ≥ 63 only).
    let (mut harm, mut harm_prev) = (vec![zero; n], vec![zero; n]);
    let (mut mean, mut mean_prev) = (vec![0.0; n], vec![0.0; n]);
    let mut changes: Vec<f64> = Vec::new();
    let mut converged = false;
    let h_scale = 2.0 / SAMPLES_PER_PERIOD as f64;
    let m_scale = 1.0 / SAMPLES_PER_PERIOD as f64;
    while period + 1 < p.max_periods {
        let track = period >= RAMP_PERIODS;
        if track {
            harm.fill(zero);
            mean.fill(0.0);
        }
        for j in 0..p.steps {
            if track && j % stride == 0 {
                let (c, s) = (it.cos[j] * h_scale, it.sin[j] * h_scale);
                for ((h, m), &x) in harm.iter_mut().zip(&mut mean).zip(&it.u) {
                    *h += C::new(x * c, -x * s);
                    *m += x * m_scale;
                }
            }
            it.step(k, None);
            k += 1;
        }
        period += 1;
        if !it.u.iter().chain(&it.v).all(|x| x.is_finite()) {
            return Err(TimeError::NonFinite { period });
        }
        if cancel.is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed)) {
            return Err(TimeError::Cancelled { period });
        }
        if track {
            if period > RAMP_PERIODS + 1 {
                let dh = harm
                    .iter()
                    .zip(&harm_prev)
                    .map(|(a, b)| (a - b).norm())
                    .fold(0.0, f64::max);
                let dm = mean
                    .iter()
                    .zip(&mean_prev)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                changes.push(dh.max(dm) / p.delta);
                converged = steady(&changes, p.tolerance);
            }
            std::mem::swap(&mut harm, &mut harm_prev);
            std::mem::swap(&mut mean, &mut mean_prev);
        }
        if converged {
            break;
        }
    }
    // The recorded period.
    let mut energy = Energy::default();
    if let Some((js, _)) = mesh.spring {
        // Δ one step before the recorded period starts: from the current velocity.
        it.spring_prev = (it.u[js + 1] - it.u[js]) - p.dt * (it.v[js + 1] - it.v[js]);
    }
    let mut acc = vec![C::new(0.0, 0.0); n];
    let mut mean = vec![0.0; n];
    let ns = stations.len();
    let mut lo = vec![f64::INFINITY; ns];
    let mut hi = vec![f64::NEG_INFINITY; ns];
    let mut vmax = vec![0.0f64; ns];
    let mut hist: Vec<Vec<f64>> = vec![Vec::with_capacity(SAMPLES_PER_PERIOD); histories.len()];
    let interp = |u: &[f64], &(i, j, w): &(usize, usize, f64)| u[i] * (1.0 - w) + u[j] * w;
    for j in 0..p.steps {
        let (c, s) = (it.cos[j], it.sin[j]);
        for ((a, m), &x) in acc.iter_mut().zip(&mut mean).zip(&it.u) {
            *a += C::new(x * c, -x * s);
            *m += x;
        }
        for (q, st) in stations.iter().enumerate() {
            let x = interp(&it.u, st);
            lo[q] = lo[q].min(x);
            hi[q] = hi[q].max(x);
        }
        if j % stride == 0 {
            for (h, st) in hist.iter_mut().zip(histories) {
                h.push(interp(&it.u, st));
            }
        }
        it.step(k, Some(&mut energy));
        for (q, st) in stations.iter().enumerate() {
            vmax[q] = vmax[q].max(interp(&it.v, st).abs());
        }
        k += 1;
    }
    period += 1;
    let scale = 2.0 / p.steps as f64;
    let node_u: Vec<C> = acc.iter().map(|a| a * scale).collect();
    let node_mean: Vec<f64> = mean.iter().map(|m| m / p.steps as f64).collect();
    let station_results: Vec<StationResult> = stations
        .iter()
        .enumerate()
        .map(|(q, &(i, j, w))| StationResult {
            u: node_u[i] * (1.0 - w) + node_u[j] * w,
            half_peak_to_peak: 0.5 * (hi[q] - lo[q]),
            mean: node_mean[i] * (1.0 - w) + node_mean[j] * w,
            peak_velocity: vmax[q],
        })
        .collect();
    let dissipated = energy.friction + energy.viscous;
    let size = energy.work.abs().max(dissipated);
    let rel = if size > 1e-12 * p.energy_scale {
        (energy.work - dissipated) / size
    } else {
        0.0
    };
    let finite = node_u.iter().all(|z| z.is_finite())
        && station_results.iter().all(|r| {
            r.half_peak_to_peak.is_finite() && r.mean.is_finite() && r.peak_velocity.is_finite()
        })
        && hist.iter().flatten().all(|x| x.is_finite())
        && energy.work.is_finite()
        && dissipated.is_finite();
    if !finite {
        return Err(TimeError::NonFinite { period });
    }
    Ok(RunResult {
        periods: period,
        converged,
        change: changes
            .last()
            .copied()
            .unwrap_or(f64::INFINITY)
            .min(f64::MAX),
        node_u,
        stations: station_results,
        histories: hist,
        energy: EnergyBalance {
            excitation_work: energy.work,
            friction_dissipation: energy.friction,
            viscous_dissipation: energy.viscous,
            relative_difference: rel,
        },
    })
}

/// Steady when the last two changes are below the tolerance and the geometric
/// extrapolation of the remaining drift, `c r/(1 − r)` with r the larger of the last two
/// ratios of successive changes, is too.
fn steady(changes: &[f64], tol: f64) -> bool {
    let [.., before, prev, last] = changes else {
        return false;
    };
    if *last >= tol || *prev >= tol {
        return false;
    }
    if *last <= 0.0 {
        return true;
    }
    if *prev <= 0.0 || *before <= 0.0 {
        return false;
    }
    let r = (last / prev).max(prev / before);
    r < 1.0 && last * r / (1.0 - r) < tol
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::case::samples::{baseline, uniform};
    use crate::engine::case::{
        AotSpec, CaseSpec, ComponentSpec, DampingMode, EndSpec, EndType, Excitation, KindSpec,
        WaveOptions,
    };
    use crate::engine::wave;
    use std::time::Instant;

    fn end(kind: EndType, stiffness: Option<f64>, mass: Option<f64>) -> Option<EndSpec> {
        Some(EndSpec {
            kind,
            stiffness,
            mass,
        })
    }

    /// The wave model with X = δ (linear when μ = 0: only the viscous damping acts).
    fn wave_linear(case: &Case) -> WaveSolution {
        let opts = WaveOptions {
            damping: DampingMode::Paper,
            ..case.wave_options()
        };
        wave::solve(case, &opts, None).expect("wave solve")
    }

    /// max over stations of |U_td − U_wave|, as a fraction of the largest |U_wave|.
    fn phasor_error(wave: &WaveSolution, td: &TimeSolution) -> (f64, f64) {
        let peak = td
            .stations
            .iter()
            .map(|st| {
                wave.probe(st.distance_from_bit, st.side == Some(Side::Above))
                    .u
                    .norm()
            })
            .fold(0.0, f64::max);
        let worst = td
            .stations
            .iter()
            .map(|st| {
                let uw = wave
                    .probe(st.distance_from_bit, st.side == Some(Side::Above))
                    .u;
                (st.u - uw).norm()
            })
            .fold(0.0, f64::max);
        (worst / peak, peak)
    }

    fn pipe(name: &str, length: f64) -> ComponentSpec {
        ComponentSpec {
            name: name.into(),
            od: 0.127,
            id: 0.109,
            length,
            ..Default::default()
        }
    }

    /// Linear checks (μ = 0, viscous damping 300 N·s/m²): the time-domain steady state
    /// equals the wave model (exact elements, X irrelevant) within 0.5 % of the peak
    /// amplitude at every station. Two methods: frequency-domain exact elements against
    /// lumped linear elements integrated from rest. Variants cover every end type, both
    /// excitations, a prescribed jump at a fixed end, a massless node condensed
    /// statically (force-mode tool at a free bit) and in-line spring and mass components.
    #[test]
    fn linear_steady_state_equals_the_wave_model() {
        let mut cases: Vec<(&str, CaseSpec)> = Vec::new();
        // (a) Displacement mode, bit and top fixed: the jump drives the 500 m pipe.
        let mut a = uniform(500.0, 0.0);
        a.bit = end(EndType::Fixed, None, None);
        cases.push(("displacement, fixed-fixed", a));
        // (b) Force mode at the very bottom on a bit spring: node 0 has no mass (k_s and
        // k_b in series, condensed statically); top mass-spring.
        let mut b = uniform(400.0, 0.0);
        b.aot.position = Some(0.0);
        b.model.excitation = Some(Excitation::Force);
        b.bit = end(EndType::Spring, Some(5e6), None);
        b.top = end(EndType::MassSpring, Some(2e7), Some(500.0));
        cases.push(("force on a massless bit spring, top mass-spring", b));
        // (c) Displacement mode at a fixed bit (prescribed jump), top spring.
        let mut c = uniform(450.0, 0.0);
        c.aot.position = Some(0.0);
        c.bit = end(EndType::Fixed, None, None);
        c.top = end(EndType::Spring, Some(5e6), None);
        cases.push(("displacement at a fixed bit, top spring", c));
        // (d) In-line spring and lumped mass components, bit mass-spring, top free.
        let mut d = uniform(300.0, 0.0);
        d.string[1].length = 150.0;
        let mut spring = pipe("Shock sub", 2.0);
        spring.kind = KindSpec::Spring;
        spring.stiffness = Some(3e7);
        let mut mass = pipe("Jar", 0.0);
        mass.kind = KindSpec::Mass;
        mass.mass = Some(400.0);
        d.string.push(spring);
        d.string.push(pipe("DP 2", 100.0));
        d.string.push(mass);
        d.string.push(pipe("DP 3", 47.0));
        d.bit = end(EndType::MassSpring, Some(1e7), Some(200.0));
        d.top = end(EndType::Free, None, None);
        cases.push(("spring and mass components, bit mass-spring, top free", d));
        // (e) Force mode, tool at the top of a string held fixed there (AOT last).
        let mut e = uniform(400.0, 0.0);
        e.string.swap(0, 1);
        e.aot.position = Some(400.0);
        e.model.excitation = Some(Excitation::Force);
        e.bit = end(EndType::Spring, Some(1e6), None);
        cases.push(("force at a fixed top", e));
        // (f) Displacement mode at a fixed top (prescribed jump at the top node).
        let mut f = uniform(400.0, 0.0);
        f.string.swap(0, 1);
        f.aot.position = Some(400.0);
        f.bit = end(EndType::Spring, Some(1e6), None);
        cases.push(("displacement at a fixed top", f));
        for (name, mut spec) in cases {
            spec.well.viscous_damping = Some(300.0);
            let case = spec.validate().expect(name);
            let wave = wave_linear(&case);
            let td = solve(&case, &TimeOptions::default()).expect(name);
            let (err, peak) = phasor_error(&wave, &td);
            assert!(td.converged, "{name}: not converged ({:e})", td.change);
            assert!(
                err < 0.005,
                "{name}: max |U_td − U_wave| = {:.3} % of the peak {peak:.3e} m",
                100.0 * err
            );
            assert!(
                td.energy.relative_difference.abs() < 2e-3,
                "{name}: energy {:?}",
                td.energy
            );
        }
    }

    /// The axial force and the peak velocity, linear case (μ = 0, viscous damping), bit
    /// fixed, mass–spring and free (N = 0 there exactly): the element forces
    /// `k (U_j − U_i)` agree with the wave model's `EA U'` within 1 % of the peak force
    /// at every station, and the largest |v| over the period is ω|U| within 1 % of the
    /// peak velocity (the motion is harmonic).
    #[test]
    fn linear_axial_force_and_peak_velocity_match_the_wave_model() {
        for bit in [
            end(EndType::Fixed, None, None),
            end(EndType::MassSpring, Some(1e7), Some(200.0)),
            None,
        ] {
            linear_force_check(bit);
        }
    }

    fn linear_force_check(bit: Option<EndSpec>) {
        let mut spec = uniform(500.0, 0.0);
        let free = bit.is_none();
        spec.bit = bit;
        spec.well.viscous_damping = Some(300.0);
        let case = spec.validate().unwrap();
        let wave = wave_linear(&case);
        let td = solve(&case, &TimeOptions::default()).unwrap();
        assert!(td.converged);
        let probe =
            |st: &TimeStation| wave.probe(st.distance_from_bit, st.side == Some(Side::Above));
        let n_peak = td
            .stations
            .iter()
            .map(|st| probe(st).n.norm())
            .fold(0.0, f64::max);
        let v_peak = td
            .stations
            .iter()
            .map(|st| td.omega * probe(st).u.norm())
            .fold(0.0, f64::max);
        for st in &td.stations {
            let w = probe(st);
            assert!(
                (st.n - w.n).norm() < 0.01 * n_peak,
                "N at {} m: {} vs {} (peak {n_peak:.3e} N)",
                st.distance_from_bit,
                st.n,
                w.n
            );
            let v = td.omega * st.u.norm();
            assert!(
                (st.peak_velocity - v).abs() < 0.01 * v_peak,
                "v at {} m: {} vs ω|U| {v}",
                st.distance_from_bit,
                st.peak_velocity
            );
        }
        if free {
            assert!(
                td.stations[0].n.norm() <= 0.0,
                "free bit: {}",
                td.stations[0].n
            );
        }
    }

    /// Den Hartog (1930), "Forced vibrations with combined viscous and Coulomb damping"
    /// (Phil. Mag. 9, 801), exact symmetric steady state without stops of
    /// `m ẍ + k x + F_f sgn ẋ = F_0 cos ωt`: with `r = ω/ω_n`,
    /// `x₀ / (F_0/k) = √(1/(1 − r²)² − (F_f/F_0)² U²/r²)`, `U = sin(π/r)/(1 + cos(π/r))`.
    fn den_hartog(r: f64, ratio: f64) -> f64 {
        let u = (std::f64::consts::PI / r).sin() / (1.0 + (std::f64::consts::PI / r).cos());
        (1.0 / (1.0 - r * r).powi(2) - (ratio * u / r).powi(2)).sqrt()
    }

    /// Whether Den Hartog's half cycle from x₀ to −x₀ is stop-free (ẋ < 0 throughout),
    /// from the same closed form: `ẋ/(a ω_n) = sin ω_n t − U cos ω_n t − (x₀/a) r sin ωt
    /// + U cos ωt`, with a = F_f/k.
    fn stop_free(r: f64, ratio: f64) -> bool {
        let u = (std::f64::consts::PI / r).sin() / (1.0 + (std::f64::consts::PI / r).cos());
        let x0_over_a = den_hartog(r, ratio) / ratio;
        (1..1000).all(|i| {
            let wt = std::f64::consts::PI * i as f64 / 1000.0; // ωt in (0, π)
            let wnt = wt / r;
            wnt.sin() - u * wnt.cos() - x0_over_a * r * wt.sin() + u * wt.cos() < 0.0
        })
    }

    /// One degree of freedom on the integrator core: node 0 fixed, the force-mode spring
    /// k carrying `F_0 cos ωt`, node 1 of mass m with friction capacity F_f; ω_n = 2π.
    fn oscillator(ratio: f64, r: f64, steps: usize, max_periods: usize) -> (RunResult, f64) {
        let (m, k, f0) = (1.0, (2.0 * std::f64::consts::PI).powi(2), 1.0);
        let mesh = Mesh {
            s: vec![0.0, 0.0],
            mass: vec![0.0, m],
            damp: vec![0.0, 0.0],
            fric: vec![0.0, ratio * f0],
            k: vec![k],
            link_inertia: vec![(0.0, 0.0)],
            bars: 0,
            spring: Some((0, f0)),
            jump: None,
            end_k: [0.0, 0.0],
            fixed: [true, false],
        };
        let omega = r * (k / m).sqrt();
        let x_st = f0 / k;
        let params = RunParams {
            delta: x_st,
            energy_scale: f0 * x_st,
            dt: 2.0 * std::f64::consts::PI / omega / steps as f64,
            steps,
            max_periods,
            tolerance: 1e-6,
        };
        (
            run(&mesh, &params, &[(1, 1, 0.0)], &[], None).unwrap(),
            x_st,
        )
    }

    /// The single-degree-of-freedom oscillator with pure Coulomb friction against Den
    /// Hartog's exact steady-state amplitude (half peak-to-peak), within 1 %, at 2048
    /// steps per period, every case checked to be in the stop-free regime where the
    /// formula holds.
    /// - Below resonance (F_f/F_0 = 0.2 and 0.4 at ω/ω_n = 0.6) the steady state is
    ///   reached in ~14 periods (change < 1e-6 X_st) and matches to 0.02 %; closer to
    ///   resonance (0.3 at 0.8) the transient decays slowly (not within 1e-6 X_st after
    ///   400 periods) and the amplitude is within 0.07 %.
    /// - Above resonance (0.3 and 0.5 at 1.5, 0.5 at 2.5) 0.5/1.5 converges in 15 periods
    ///   (−0.14 %), but at 0.3/1.5 a free oscillation at ω_n rides on the stop-free motion
    ///   for ever: without viscous damping it is not damped (Shaw 1986, J. Sound Vib.
    ///   108, doi:10.1016/S0022-460X(86)80058-X, proves asymptotic stability for positive viscous damping; ζ = 0.005
    ///   makes it converge but moves the amplitude by 0.6 %). The detector rightly never
    ///   declares that one steady, and its amplitude after 400 periods is within 0.05 %.
    #[test]
    fn coulomb_oscillator_matches_den_hartog() {
        for (ratio, r) in [
            (0.2, 0.6),
            (0.4, 0.6),
            (0.3, 0.8),
            (0.3, 1.5),
            (0.5, 1.5),
            (0.5, 2.5),
        ] {
            assert!(stop_free(r, ratio), "F_f/F_0 {ratio}, r {r}: not stop-free");
            let want = den_hartog(r, ratio);
            let (res, x_st) = oscillator(ratio, r, 2048, 400);
            let got = res.stations[0].half_peak_to_peak / x_st;
            println!(
                "F_f/F_0 {ratio} r {r}: x0/X_st {got:.5}, Den Hartog {want:.5} ({:+.3} %), converged {} after {} periods",
                100.0 * (got / want - 1.0),
                res.converged,
                res.periods
            );
            if r <= 0.6 {
                assert!(res.converged, "F_f/F_0 {ratio}, r {r}: not converged");
            }
            if (ratio, r) == (0.3, 1.5) {
                assert!(!res.converged, "a beating motion was declared steady");
            }
            assert!(
                (got / want - 1.0).abs() < 0.01,
                "F_f/F_0 {ratio}, r {r}: x0/X_st {got:.5}, Den Hartog {want:.5}"
            );
            // All the input goes into friction.
            assert!(
                res.energy.relative_difference.abs() < 2e-3,
                "{:?}",
                res.energy
            );
        }
    }

    /// Static friction holds: when the force never exceeds F_f the mass never moves
    /// (exactly zero, not a smoothed creep).
    #[test]
    fn friction_above_the_force_sticks_exactly() {
        let (res, _) = oscillator(1.2, 0.8, 256, 100);
        assert!(res.converged);
        assert!(res.node_u[1].norm() <= 0.0, "{}", res.node_u[1]);
        assert!(res.stations[0].half_peak_to_peak <= 0.0);
        assert!(res.energy.friction_dissipation <= 0.0);
    }

    /// The two-contact inclusion of the jump's degree of freedom against its definition,
    /// on 10 000 seeded random inputs: `w + ca s_a + cb s_b = trial` with
    /// `s_a ∈ Sgn(w)`, `s_b ∈ Sgn(w + o)`.
    #[test]
    fn two_contact_friction_solves_its_inclusion() {
        let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let in_sgn = |s: f64, x: f64| {
            if x > 0.0 {
                (s - 1.0).abs() < 1e-12
            } else if x < 0.0 {
                (s + 1.0).abs() < 1e-12
            } else {
                s.abs() <= 1.0 + 1e-12
            }
        };
        for i in 0..10_000 {
            let trial = 3.0 * next();
            let ca = if i % 7 == 0 { 0.0 } else { next().abs() };
            let cb = if i % 11 == 0 { 0.0 } else { next().abs() };
            let o = if i % 13 == 0 { 0.0 } else { 2.0 * next() };
            let (w, sa, sb) = two_contacts(trial, ca, cb, o);
            assert!(
                (w + ca * sa + cb * sb - trial).abs() < 1e-12,
                "trial {trial} ca {ca} cb {cb} o {o}: w {w} sa {sa} sb {sb}"
            );
            assert!(in_sgn(sa, w), "s_a {sa} at w {w}");
            assert!(in_sgn(sb, w + o), "s_b {sb} at w + o {}", w + o);
        }
    }

    /// Energy balance over the last period, both excitations, friction and viscous
    /// damping together (uniform 800 m, μ = 0.3, c = 50 N·s/m²): excitation work equals
    /// friction + viscous dissipation within 0.2 % (measured ~1e-4).
    #[test]
    fn energy_balance_closes() {
        for excitation in [Excitation::Displacement, Excitation::Force] {
            let mut spec = uniform(800.0, 0.3);
            spec.well.viscous_damping = Some(50.0);
            spec.bit = end(EndType::Fixed, None, None);
            spec.model.excitation = Some(excitation);
            let case = spec.validate().unwrap();
            let td = solve(&case, &TimeOptions::default()).unwrap();
            let e = td.energy;
            assert!(td.converged, "{excitation:?}");
            assert!(e.friction_dissipation > 0.0 && e.viscous_dissipation > 0.0);
            assert!(
                e.relative_difference.abs() < 2e-3,
                "{excitation:?}: W {} J, friction {} J, viscous {} J",
                e.excitation_work,
                e.friction_dissipation,
                e.viscous_dissipation
            );
        }
    }

    /// Mesh and time-step convergence on the baseline at μ = 0.2 (largest change of the
    /// first-harmonic phasor over all stations, fraction of δ): halving h from 2 to 1 m
    /// changes the answer by 0.23 % δ, from 1 to 0.5 m by 0.15 % δ (first-order-like: the
    /// friction switches at reversals within one Δt and the stick fronts within one
    /// element; the linear problem converges as h², 1.9e-4 δ at 1 m); halving the time
    /// step at h = 1 m changes it by 0.08 % δ. The defaults (1 m, cfl 0.9) are therefore
    /// ≈ 0.3–0.4 % δ from the converged answer, inside the 1 % budget.
    #[test]
    fn mesh_and_time_step_convergence() {
        let case = baseline().validate().unwrap();
        let delta = case.aot.delta();
        let at = |h: f64, cfl: f64| {
            let opts = TimeOptions {
                element_length: h,
                cfl,
                max_periods: 150,
                ..TimeOptions::default()
            };
            let td = solve(&case, &opts).unwrap();
            assert!(td.converged, "h {h} cfl {cfl}");
            td
        };
        let change = |a: &TimeSolution, b: &TimeSolution| {
            a.stations
                .iter()
                .zip(&b.stations)
                .map(|(x, y)| (x.u - y.u).norm())
                .fold(0.0, f64::max)
                / delta
        };
        let h2 = at(2.0, 0.9);
        let h1 = at(1.0, 0.9);
        let h05 = at(0.5, 0.9);
        let h1_dt = at(1.0, 0.45);
        let (c21, c105, cdt) = (change(&h2, &h1), change(&h1, &h05), change(&h1, &h1_dt));
        println!("mesh: 2→1 m {c21:.2e} δ, 1→0.5 m {c105:.2e} δ; Δt/2 at 1 m {cdt:.2e} δ");
        assert!(c21 < 0.004, "2 → 1 m: {c21:e}");
        assert!(c105 < 0.0025, "1 → 0.5 m: {c105:e}");
        assert!(c105 < c21, "no convergence: {c21:e} then {c105:e}");
        assert!(cdt < 0.0015, "Δt halved: {cdt:e}");
    }

    /// The headline: the paper's baseline (Table 3, AOT-3 at 19 Hz, 4 km, bit free, top
    /// fixed, displacement mode), the wave model self-consistent against true Coulomb
    /// friction at the time-domain defaults (h = 1 m, cfl 0.9). `(|U|_td − |U|_wave)/δ`,
    /// δ = 9.575 mm, measured:
    ///
    /// | μ   | tool (above) | bit     | 500 m above | 1000 m above | largest               |
    /// |-----|--------------|---------|-------------|--------------|-----------------------|
    /// | 0.2 | −0.30 %      | −0.09 % | −0.21 %     | +0.38 %      | +3.9 % (1765 m above) |
    /// | 0.5 | +0.48 %      | +1.99 % | +1.36 %     | +2.49 %      | +5.7 % (875 m above)  |
    ///
    /// Near the tool the linearisation holds to ≈ 0.5 % of δ (the time domain's own
    /// discretisation error is ≈ 0.3–0.4 % δ, so the bounds below are the measured value
    /// ± 0.5 % δ). It errs where the vibration dies: the equivalent damper
    /// `4μq/(πωX)` grows without bound as X → 0 and stops the wave too soon, while true
    /// Coulomb friction takes a fixed 4 F_c X per cycle and lets it run on. The length
    /// above the tool vibrating at ≥ 1 % δ is 2055 m against the wave model's 1725 m at
    /// μ = 0.2 and 1065 m against 855 m at μ = 0.5, so the wave model is conservative for
    /// planning the friction-reduced length. At μ = 0.5 the string below the tool (motor,
    /// MWD) moves more than the wave model says (+2 % δ at the bit, +37 % of the wave
    /// model's own value there). The energy balance closes to < 1e-3 in both.
    #[test]
    fn headline_baseline_wave_versus_time_domain() {
        struct Bounds {
            mu: f64,
            tool: (f64, f64),
            bit: (f64, f64),
            up500: (f64, f64),
            up1000: (f64, f64),
            max: (f64, f64),
        }
        let table = [
            Bounds {
                mu: 0.2,
                tool: (-0.008, 0.002),
                bit: (-0.006, 0.004),
                up500: (-0.007, 0.003),
                up1000: (-0.001, 0.009),
                max: (0.03, 0.05),
            },
            Bounds {
                mu: 0.5,
                tool: (0.0, 0.010),
                bit: (0.014, 0.025),
                up500: (0.008, 0.019),
                up1000: (0.019, 0.031),
                max: (0.045, 0.07),
            },
        ];
        for b in table {
            let mut spec = baseline();
            spec.well.friction_factor = b.mu;
            let case = spec.validate().unwrap();
            let delta = case.aot.delta();
            let tool = case.aot.position;
            let wave = wave::solve(&case, &case.wave_options(), None).unwrap();
            assert!(wave.convergence.converged);
            let td = solve(&case, &TimeOptions::default()).unwrap();
            assert!(td.converged, "μ {}: not converged", b.mu);
            assert!(
                td.energy.relative_difference.abs() < 1e-3,
                "{:?}",
                td.energy
            );
            let diff = |s: f64, above: bool| {
                (td.probe(s, above).norm() - wave.probe(s, above).u.norm()) / delta
            };
            let d = compare(&case, &wave, &td);
            let worst = d
                .iter()
                .max_by(|x, y| {
                    x.relative_to_delta
                        .abs()
                        .total_cmp(&y.relative_to_delta.abs())
                })
                .unwrap();
            let reach = |amp: &dyn Fn(&StationDifference) -> f64| {
                d.iter()
                    .filter(|x| x.distance_from_tool > 0.0 && amp(x) >= 0.01 * delta)
                    .map(|x| x.distance_from_tool)
                    .fold(0.0, f64::max)
            };
            let (reach_wave, reach_td) = (reach(&|x| x.wave), reach(&|x| x.time));
            let got = [
                ("tool", diff(tool, true), b.tool),
                ("bit", diff(0.0, false), b.bit),
                ("500 m above", diff(tool + 500.0, false), b.up500),
                ("1000 m above", diff(tool + 1000.0, false), b.up1000),
                ("max", worst.relative_to_delta, b.max),
            ];
            println!(
                "μ {}: {} periods, max at {:.0} m above the tool; vibrating length wave {reach_wave:.0} m, time domain {reach_td:.0} m",
                b.mu, td.periods, worst.distance_from_tool
            );
            for (name, v, (lo, hi)) in got {
                println!("  {name}: {:+.3} % δ", 100.0 * v);
                assert!(
                    (lo..=hi).contains(&v),
                    "μ {} {name}: {:+.3} % δ outside [{lo}, {hi}]",
                    b.mu,
                    100.0 * v
                );
            }
            assert!(
                reach_td > reach_wave + 150.0,
                "vibrating length {reach_td} m vs the wave model's {reach_wave} m"
            );
        }
    }

    /// Merging short bars keeps the total mass, friction capacity, damping and
    /// compliance of the chain, and leaves no bar below MERGE_FRACTION × h that could
    /// have been merged (on the baseline at 1 m: the 0.26 m bit joins the motor).
    #[test]
    fn short_bars_are_merged_conserving_mass_and_compliance() {
        let mut spec = baseline();
        spec.well.viscous_damping = Some(10.0);
        let case = spec.validate().unwrap();
        let h = 1.0;
        let mesh = Mesh::build(&case, h);
        let chain = Chain::build(&case, h, case.wave_options().excitation, ToolAs::Source);
        let (mut mass, mut fric, mut damp, mut compliance) = (0.0, 0.0, 0.0, 0.0);
        for link in &chain.links {
            if let Link::Bar(b) = link {
                mass += b.m * b.h;
                fric += case.well.friction_factor * b.q * b.h;
                damp += 10.0 * b.h;
                compliance += b.h / b.ea;
            }
        }
        let mesh_compliance: f64 = (0..mesh.k.len())
            .filter(|&i| mesh.s[i + 1] > mesh.s[i])
            .map(|i| 1.0 / mesh.k[i])
            .sum();
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        assert!(rel(mesh.mass.iter().sum(), mass) < 1e-12);
        assert!(rel(mesh.fric.iter().sum(), fric) < 1e-12);
        assert!(rel(mesh.damp.iter().sum(), damp) < 1e-12);
        assert!(rel(mesh_compliance, compliance) < 1e-12);
        assert_eq!(chain.bar_count(), mesh.bars + 1, "only the bit is merged");
        assert!(
            (mesh.s[1] - (0.26 + 7.71 / 8.0)).abs() < 1e-9,
            "{}",
            mesh.s[1]
        );
        let shortest = (0..mesh.k.len())
            .filter(|&i| mesh.s[i + 1] > mesh.s[i])
            .map(|i| mesh.s[i + 1] - mesh.s[i])
            .fold(f64::INFINITY, f64::min);
        assert!(shortest >= MERGE_FRACTION * h, "{shortest}");
    }

    /// Outputs stay finite where friction stops the string (μ = 5, the largest allowed),
    /// and far stations are exactly at rest.
    #[test]
    fn heavy_friction_sticks_and_stays_finite() {
        let mut spec = uniform(300.0, 5.0);
        spec.bit = end(EndType::Fixed, None, None);
        let case = spec.validate().unwrap();
        let td = solve(&case, &TimeOptions::default()).unwrap();
        assert!(td.converged);
        for st in &td.stations {
            assert!(st.u.is_finite() && st.half_peak_to_peak.is_finite() && st.mean.is_finite());
        }
        let top = td.stations.iter().rev().nth(1).unwrap();
        assert!(top.half_peak_to_peak <= 0.0, "{top:?}");
        let near = td.probe(case.aot.position, true).norm();
        assert!(near > 0.5 * case.aot.delta(), "{near}");
    }

    /// Histories: 64 samples over the last period, from phase 0; their own first harmonic
    /// and range agree with the station's.
    #[test]
    fn histories_sample_the_last_period() {
        let mut spec = uniform(500.0, 0.2);
        spec.bit = end(EndType::Fixed, None, None);
        let case = spec.validate().unwrap();
        let tool = case.aot.position;
        let opts = TimeOptions {
            history_at: vec![tool, 100.0],
            ..TimeOptions::default()
        };
        let td = solve(&case, &opts).unwrap();
        let period = 2.0 * std::f64::consts::PI / td.omega;
        for h in &td.histories {
            assert_eq!(h.u.len(), SAMPLES_PER_PERIOD);
            assert!(h.time[0].abs() < 1e-15);
            assert!((h.time[63] - period * 63.0 / 64.0).abs() < 1e-12);
            let harmonic: C =
                h.u.iter()
                    .zip(&h.time)
                    .map(|(&u, &t)| C::from_polar(u, -td.omega * t))
                    .sum::<C>()
                    * (2.0 / 64.0);
            let above = h.side == Some(Side::Above);
            let want = td.probe(h.distance_from_bit, above);
            assert!(
                (harmonic - want).norm() < 1e-3 * want.norm(),
                "{harmonic} vs {want}"
            );
        }
        assert_eq!(td.histories[0].side, Some(Side::Above));
        assert_eq!(td.histories[1].side, None);
    }

    #[test]
    fn options_are_validated_with_pointers() {
        let case = baseline().validate().unwrap();
        assert!(TimeOptions::default().validate(&case).is_empty());
        let bad = TimeOptions {
            element_length: 0.0,
            cfl: 1.5,
            max_periods: 0,
            steady_tolerance: 0.0,
            history_at: vec![-1.0, 100.0, 5000.0],
        };
        let pointers: Vec<String> = bad.validate(&case).into_iter().map(|v| v.pointer).collect();
        assert_eq!(
            pointers,
            [
                "/time/element_length",
                "/time/cfl",
                "/time/max_periods",
                "/time/steady_tolerance",
                "/time/history_at/0",
                "/time/history_at/2"
            ]
        );
        assert!(matches!(
            solve(&case, &bad),
            Err(TimeError::InvalidOptions(v)) if v.len() == 6
        ));
    }

    #[test]
    fn the_work_bound_is_enforced_and_named() {
        let case = baseline().validate().unwrap();
        let opts = TimeOptions {
            element_length: 0.5,
            ..TimeOptions::default()
        };
        let v = opts.validate(&case);
        assert_eq!(v.len(), 1, "{v:?}");
        assert_eq!(v[0].pointer, "/time/max_periods");
        assert!(v[0].message.contains("at most 2e9"), "{}", v[0].message);
    }

    #[test]
    fn elements_must_resolve_the_wavelength() {
        let mut spec = baseline();
        spec.aot.frequency = 1000.0;
        let case = spec.validate().unwrap();
        let v = TimeOptions::default().validate(&case);
        assert_eq!(v[0].pointer, "/time/element_length", "{v:?}");
        assert!(v[0].message.contains("λ/20"), "{}", v[0].message);
    }

    /// A cancel flag already set stops the integration after its first period.
    #[test]
    fn a_cancelled_solve_stops_after_one_period() {
        let case = baseline().validate().unwrap();
        let flag = std::sync::atomic::AtomicBool::new(true);
        assert_eq!(
            solve_with(&case, &TimeOptions::default(), Some(&flag)).unwrap_err(),
            TimeError::Cancelled { period: 1 }
        );
    }

    #[test]
    fn an_undamped_string_is_refused() {
        let case = uniform(500.0, 0.0).validate().unwrap();
        assert_eq!(
            solve(&case, &TimeOptions::default()).unwrap_err(),
            TimeError::Undamped
        );
    }

    /// Performance (report, not asserted): the baseline at 19 Hz, then the scaling with
    /// string length (the top drill pipe changed) and frequency. Run with
    /// `cargo test --release --lib engine::time_domain::tests::performance -- --ignored
    /// --nocapture`.
    #[test]
    #[ignore]
    fn performance() {
        let run = |label: String, spec: CaseSpec| {
            let case = spec.validate().unwrap();
            let t0 = Instant::now();
            let td = solve(&case, &TimeOptions::default()).unwrap();
            let el = t0.elapsed().as_secs_f64();
            let work = td.elements as f64 * td.steps_per_period as f64 * td.periods as f64;
            println!(
                "{label}: {el:.3} s, {} periods (converged {}), {} elements × {} steps/period, {:.2e} element-steps, {:.2} ns each",
                td.periods,
                td.converged,
                td.elements,
                td.steps_per_period,
                work,
                el / work * 1e9
            );
        };
        for mu in [0.2, 0.5] {
            let mut spec = baseline();
            spec.well.friction_factor = mu;
            run(format!("baseline 4 km 19 Hz μ {mu}"), spec);
        }
        // The bench's cases (`cargo bench --bench engine -- time_domain`): the string
        // exactly 1, 2, 4, 8 km (the top pipe set; 766.96 m below it), then 10, 19, 30 Hz.
        for km in [1.0, 2.0, 4.0, 8.0] {
            let mut spec = baseline();
            spec.string[9].length = km * 1000.0 - 766.96;
            run(format!("{km} km 19 Hz μ 0.2"), spec);
        }
        for f in [10.0, 19.0, 30.0] {
            let mut spec = baseline();
            spec.aot = AotSpec {
                frequency: f,
                ..spec.aot
            };
            run(format!("baseline 4 km {f} Hz μ 0.2"), spec);
        }
    }
}
