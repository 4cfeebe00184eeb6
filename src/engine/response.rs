//! The steady-state profile along the string: runs the chosen model, places the
//! stations, lists the natural frequencies near the excitation and says, with numbers,
//! what the caller should be warned of.

use std::sync::Arc;

use num_complex::Complex64 as C;

use super::case::{Case, ComponentKind, DampingMode, Model, Violation};
use super::modes::ModeCounter;
use super::paper;
use super::time_domain::{self, TimeError, TimeOptions, TimeSolution};
use super::units::G;
use super::wave::{self, WaveError, WaveSolution};
use super::well::soft_string::{DEFAULT_MAX_SEGMENT, SoftString};
use super::well::transfer::{self, Slide, Transfer};

/// Within this relative distance of a natural frequency a warning is given.
pub const RESONANCE_WARNING: f64 = 0.02;
/// Undamped amplification `1/|1 − (f/fₙ)²|` above which the excitation counts as on the
/// natural frequency (an error: the undamped answer is meaningless there).
pub const UNDAMPED_AMPLIFICATION_LIMIT: f64 = 1e6;

/// Which side of a displacement jump a station is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Down-hole side.
    Below,
    /// Up-hole side (the paper's "0 ft from the AOT").
    Above,
}

/// One output station.
#[derive(Debug, Clone)]
pub struct Station {
    /// Distance from the bit, m.
    pub distance_from_bit: f64,
    /// Signed distance from the excitation point, m (+ up-hole).
    pub distance_from_tool: f64,
    /// Index of the component (None for the paper model's abstract bar).
    pub component: Option<usize>,
    /// Side of a jump.
    pub side: Option<Side>,
    /// Displacement phasor relative to the excitation, m.
    pub u: C,
    /// Axial force phasor, tension +, N.
    pub n: C,
}

impl Station {
    /// Displacement amplitude, m.
    pub fn displacement(&self) -> f64 {
        modulus(self.u)
    }
    /// Phase relative to the excitation, degrees in (−180, 180].
    pub fn phase_deg(&self) -> f64 {
        // |U| = 0 exactly when both parts are zero: no hypot needed to tell.
        if self.u.re == 0.0 && self.u.im == 0.0 {
            0.0
        } else {
            libm::atan2(self.u.im, self.u.re).to_degrees()
        }
    }
    /// Velocity amplitude ω|U|, m/s.
    pub fn velocity(&self, omega: f64) -> f64 {
        omega * modulus(self.u)
    }
    /// Acceleration amplitude ω²|U|, m/s².
    pub fn acceleration(&self, omega: f64) -> f64 {
        omega * omega * modulus(self.u)
    }
    /// Acceleration amplitude in g.
    pub fn acceleration_g(&self, omega: f64) -> f64 {
        self.acceleration(omega) / G
    }
    /// Dynamic axial force amplitude, N.
    pub fn axial_force(&self) -> f64 {
        modulus(self.n)
    }
}

/// `|v|` by a hypot, as `Complex::norm` takes it (no overflow for any finite phasor),
/// but [`libm`]'s: the same bits whatever the host's C library, and cheaper here
/// (6.1 ns against 7.8).
#[inline]
fn modulus(v: C) -> f64 {
    libm::hypot(v.re, v.im)
}

/// The excitation as resolved.
#[derive(Debug, Clone, Copy)]
pub struct ExcitationReport {
    /// f, Hz.
    pub frequency: f64,
    /// δ, m.
    pub displacement: f64,
    /// F_p, N.
    pub force: f64,
    /// Distance from the bit, m.
    pub position: f64,
}

/// How the solver went.
#[derive(Debug, Clone, Copy)]
pub struct SolverReport {
    /// Self-consistent iterations (1 for a linear solve, modes for the paper model).
    pub iterations: usize,
    /// Converged.
    pub converged: bool,
    /// Final residual (max |ΔX|/δ, or the paper series' remainder / δ).
    pub residual: f64,
    /// Mesh elements (wave) or modes summed (paper).
    pub size: usize,
}

/// A solved profile.
#[derive(Debug, Clone)]
pub struct Profile {
    /// Excitation.
    pub excitation: ExcitationReport,
    /// ω, rad/s.
    pub omega: f64,
    /// Stations, ordered from the bit up.
    pub stations: Vec<Station>,
    /// Natural frequencies below 2f, Hz.
    pub natural_frequencies: Vec<f64>,
    /// Solver report.
    pub solver: SolverReport,
    /// Warnings, each a sentence with its numbers.
    pub warnings: Vec<String>,
    /// Largest displacement amplitude in each sensitive component (index, m), over every
    /// mesh node in it, not only the output stations (wave model; empty for the paper's).
    pub sensitive_peaks: Vec<(usize, f64)>,
    /// The static string (Johancsik soft-string torque and drag for the well's weight on
    /// bit and operation), wave model; None for the paper model or when the survey
    /// cannot be followed by minimum curvature (a warning says so).
    pub static_load: Option<Arc<SoftString>>,
    /// The wave solution (wave model only) and its mesh's element length, m: they feed
    /// the weight transfer, which takes |U| (not taken for a reply that asks for none).
    pub wave: Option<(Arc<WaveSolution>, f64)>,
}

impl Profile {
    /// Weight transfer (see [`transfer`]) with this profile's vibration: the WOB that a
    /// slack-off `slide.slack_off` delivers sliding with the full friction (no AOT) and
    /// with the friction lowered by the vibration (`slide.omega` should be the
    /// excitation's). Violations point under `/transfer`.
    pub fn weight_transfer(&self, case: &Case, slide: &Slide) -> Result<Transfer, Vec<Violation>> {
        let amplitudes = match &self.wave {
            Some((sol, h)) => sampled_amplitudes(sol, *h),
            None => Vec::new(),
        };
        weight_transfer_with(case, &amplitudes, slide)
    }

    /// Static axial tension at every station, in order (tension +, N): from the static
    /// string solved with the profile, found in one pass along the stations; None when
    /// there is none (the paper model).
    pub fn static_tensions(&self) -> Option<Vec<f64>> {
        let ss = self.static_load.as_ref()?;
        Some(ss.tensions_along(self.stations.iter().map(|st| st.distance_from_bit)))
    }

    /// Normal (contact) force per length at a station, N/m, as the wave model's damping
    /// uses it; None for the paper model's abstract bar.
    pub fn normal_force(&self, case: &Case, st: &Station) -> Option<f64> {
        if matches!(case.model, Model::Paper(_)) {
            return None;
        }
        let c = case.components.get(st.component?)?;
        Some(case.normal_force(c, st.distance_from_bit))
    }
}

/// |U| at every node of a wave solution and, inside elements longer than `h` (the
/// graded mesh's), at that spacing from the element's exact shape: (s, |U|) in metres,
/// from the bit up (both sides of a jump). The weight transfer interpolates these
/// linearly, so the points are as close as on the uniform mesh whatever the grading.
pub fn sampled_amplitudes(sol: &WaveSolution, h: f64) -> Vec<(f64, f64)> {
    use super::chain::Link;
    let nodes = &sol.chain.nodes;
    let mut out = Vec::with_capacity(nodes.len());
    for (i, link) in sol.chain.links.iter().enumerate() {
        out.push((nodes[i].s, sol.u[i].norm()));
        if let (Link::Bar(b), Some(el)) = (link, sol.elements[i]) {
            let k = (b.h / h * (1.0 - 1e-9)).ceil().max(1.0) as usize;
            for j in 1..k {
                let t = b.h * j as f64 / k as f64;
                let (u, _) = el.interpolate(sol.u[i], sol.u[i + 1], t);
                out.push((nodes[i].s + t, u.norm()));
            }
        }
    }
    if let (Some(n), Some(u)) = (nodes.last(), sol.u.last()) {
        out.push((n.s, u.norm()));
    }
    out
}

/// |U| at every node of a wave solution, (s, |U|) in metres.
pub fn node_amplitudes(sol: &WaveSolution) -> Vec<(f64, f64)> {
    // No element is longer than an infinite spacing: the nodes alone.
    sampled_amplitudes(sol, f64::INFINITY)
}

/// Weight transfer of `case` with the vibration amplitudes `amplitudes` ((s, X), m);
/// violations of the slide point under `/transfer`.
pub fn weight_transfer_with(
    case: &Case,
    amplitudes: &[(f64, f64)],
    slide: &Slide,
) -> Result<Transfer, Vec<Violation>> {
    transfer::weight_transfer_case(case, DEFAULT_MAX_SEGMENT, amplitudes, slide).map_err(|v| {
        v.into_iter()
            .map(|x| Violation {
                pointer: if x.pointer.starts_with("/well") {
                    x.pointer
                } else {
                    format!("/transfer{}", x.pointer)
                },
                message: x.message,
            })
            .collect()
    })
}

/// The static string of `case` for a profile, with a warning when it cannot be had.
fn static_load_of(case: &Case, warnings: &mut Vec<String>) -> Option<Arc<SoftString>> {
    match case.static_string() {
        Ok(ss) => Some(ss),
        Err(v) => {
            warnings.push(format!(
                "no static tension: the soft-string model cannot follow the survey ({})",
                v.iter()
                    .map(|x| format!("{}: {}", x.pointer, x.message))
                    .collect::<Vec<_>>()
                    .join("; ")
            ));
            None
        }
    }
}

/// Largest |U| in every sensitive component, m: over the nodes of every link that
/// belongs to it (its ends and every mesh node inside); a sensitive component with no
/// link (a zero-length mass) is probed at its place, both sides.
pub fn sensitive_peaks(case: &Case, sol: &WaveSolution) -> Vec<(usize, f64)> {
    use super::chain::Link;
    let mut peak: Vec<Option<f64>> = vec![None; case.components.len()];
    for (i, link) in sol.chain.links.iter().enumerate() {
        let comp = match *link {
            Link::Bar(b) => b.comp,
            Link::Spring { comp, .. } | Link::Jump { comp, .. } => comp,
        };
        if case.components[comp].sensitive {
            let a = sol.u[i].norm().max(sol.u[i + 1].norm());
            peak[comp] = Some(peak[comp].map_or(a, |p| p.max(a)));
        }
    }
    case.components
        .iter()
        .enumerate()
        .filter(|(_, c)| c.sensitive)
        .map(|(ci, c)| {
            let p = peak[ci].unwrap_or_else(|| {
                sol.probe(c.start, false)
                    .u
                    .norm()
                    .max(sol.probe(c.start, true).u.norm())
            });
            (ci, p)
        })
        .collect()
}

/// Why a case could not be solved.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SolveError {
    /// The excitation is on a natural frequency of an undamped string.
    UndampedResonance {
        /// 1-based mode number.
        mode: usize,
        /// Its frequency, Hz.
        natural_frequency: f64,
        /// The excitation frequency, Hz.
        frequency: f64,
    },
    /// The published model refused its inputs.
    Paper(String),
    /// The string has more natural frequencies below the range than are listed.
    TooManyModes {
        /// How many there are.
        count: usize,
        /// Below this frequency, Hz.
        max_hz: f64,
        /// The most listed.
        limit: usize,
    },
}

impl std::fmt::Display for SolveError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SolveError::UndampedResonance {
                mode,
                natural_frequency,
                frequency,
            } => write!(
                f,
                "undamped resonance: the excitation at {frequency} Hz is on natural frequency {mode} ({natural_frequency:.6} Hz) and the string has no damping (friction factor 0, or no normal force, and no viscous damping); add damping or move the frequency"
            ),
            SolveError::Paper(m) => write!(f, "{m}"),
            SolveError::TooManyModes {
                count,
                max_hz,
                limit,
            } => write!(
                f,
                "the string has {count} natural frequencies below {max_hz} Hz, more than the {limit} a profile lists: lower the frequency or check the sections' wave speeds"
            ),
        }
    }
}

impl std::error::Error for SolveError {}

impl Case {
    /// Whether the wave model has any damping at all.
    pub fn is_damped(&self) -> bool {
        if self.well.viscous_damping > 0.0 {
            return true;
        }
        self.well.friction_factor > 0.0
            && self
                .components
                .iter()
                .any(|c| self.normal_force(c, c.start + 0.5 * c.length) > 0.0 || self.has_survey())
    }

    fn has_survey(&self) -> bool {
        matches!(self.well.inclination, super::case::Inclination::Survey(_))
    }
}

/// Most natural frequencies a profile or a sweep lists: past it a string is far from
/// anything an AOT drives (a 30 km steel string has about 23,500 below 2 kHz), and the
/// list alone would cost seconds.
pub const MAX_LISTED_MODES: usize = 25_000;

/// Natural frequencies of the whole string below `max_hz` with the case's excitation
/// mode (force mode puts k_s in series); counted first, refused past
/// [`MAX_LISTED_MODES`].
pub fn string_frequencies(case: &Case, max_hz: f64) -> Result<Vec<f64>, SolveError> {
    let counter = ModeCounter::new(case, case.wave_options().excitation);
    let count = counter.count_below(2.0 * std::f64::consts::PI * max_hz);
    if count > MAX_LISTED_MODES {
        return Err(SolveError::TooManyModes {
            count,
            max_hz,
            limit: MAX_LISTED_MODES,
        });
    }
    Ok(counter.frequencies_below(max_hz).frequencies)
}

/// Warn when the excitation is near a natural frequency; fail when it is on one and the
/// string is undamped.
pub fn resonance_check(
    frequency: f64,
    natural: &[f64],
    damped: bool,
    warnings: &mut Vec<String>,
) -> Result<(), SolveError> {
    let nearest = natural
        .iter()
        .enumerate()
        .filter(|(_, fn_)| **fn_ > 0.0)
        .min_by(|a, b| (a.1 - frequency).abs().total_cmp(&(b.1 - frequency).abs()));
    let Some((i, &fnat)) = nearest else {
        return Ok(());
    };
    let rel = (frequency - fnat).abs() / fnat;
    let amplification = 1.0 / (1.0 - (frequency / fnat).powi(2)).abs();
    if !damped && amplification > UNDAMPED_AMPLIFICATION_LIMIT {
        return Err(SolveError::UndampedResonance {
            mode: i + 1,
            natural_frequency: fnat,
            frequency,
        });
    }
    if rel < RESONANCE_WARNING {
        if damped {
            warnings.push(format!(
                "resonance: the excitation ({frequency} Hz) is within {:.2} % of natural frequency {} ({fnat:.4} Hz); the amplitude there is set by damping alone and is sensitive to it",
                rel * 100.0,
                i + 1
            ));
        } else {
            warnings.push(format!(
                "undamped resonance: the excitation ({frequency} Hz) is within {:.2} % of natural frequency {} ({fnat:.4} Hz) with no damping; the single-mode amplification 1/|1 − (f/fₙ)²| is {amplification:.1}",
                rel * 100.0,
                i + 1
            ));
        }
    }
    Ok(())
}

/// Solve `case` with its model and return the profile.
pub fn solve(case: &Case) -> Result<Profile, SolveError> {
    match case.model {
        Model::Wave(_) => solve_wave(case),
        Model::Paper(_) => solve_paper(case),
    }
}

/// The stations of a wave profile: the grid (or the caller's points), the bit, the top,
/// every component boundary, and both sides of the tool and of every spring.
pub fn wave_stations(case: &Case) -> Vec<(f64, Option<Side>, Option<usize>)> {
    let length = case.length();
    let mut plain: Vec<f64> = match &case.points {
        Some(p) => p.clone(),
        None => {
            let n = (length / case.spacing).floor() as usize;
            (0..=n).map(|k| k as f64 * case.spacing).collect()
        }
    };
    plain.push(0.0);
    plain.push(length);
    plain.extend(case.components.iter().map(|c| c.start));
    let mut jumps: Vec<(f64, usize)> = Vec::new();
    jumps.push((case.aot.position, case.aot_index));
    for (i, c) in case.components.iter().enumerate() {
        match c.kind {
            ComponentKind::Spring { .. } => jumps.push((c.start + 0.5 * c.length, i)),
            ComponentKind::Mass { .. } => plain.push(c.start + 0.5 * c.length),
            _ => {}
        }
    }
    let tol = 1e-9 * length.max(1.0);
    plain.retain(|s| !jumps.iter().any(|(j, _)| (s - j).abs() <= tol));
    plain.sort_by(f64::total_cmp);
    plain.dedup_by(|a, b| (*a - *b).abs() <= tol);
    let mut out: Vec<(f64, Option<Side>, Option<usize>)> =
        plain.into_iter().map(|s| (s, None, None)).collect();
    for (s, i) in jumps {
        out.push((s, Some(Side::Below), Some(i)));
        out.push((s, Some(Side::Above), Some(i)));
    }
    out.sort_by(|a, b| {
        a.0.total_cmp(&b.0)
            .then((a.1 == Some(Side::Above)).cmp(&(b.1 == Some(Side::Above))))
    });
    out
}

/// Evaluate a wave solution at the profile's stations.
pub fn stations_of(
    case: &Case,
    sol: &WaveSolution,
    at: &[(f64, Option<Side>, Option<usize>)],
) -> Vec<Station> {
    let probes = sol.probe_all(
        at.iter()
            .map(|&(s, side, _)| (s, side == Some(Side::Above))),
    );
    at.iter()
        .zip(probes)
        .map(|(&(s, side, comp), p)| Station {
            distance_from_bit: s,
            distance_from_tool: s - case.aot.position,
            component: Some(comp.unwrap_or_else(|| case.component_at(s))),
            side,
            u: p.u,
            n: p.n,
        })
        .collect()
}

fn solve_wave(case: &Case) -> Result<Profile, SolveError> {
    let opts = case.wave_options();
    let f = case.aot.frequency;
    let natural = string_frequencies(case, 2.0 * f)?;
    let mut warnings = Vec::new();
    let damped = case.is_damped();
    resonance_check(f, &natural, damped, &mut warnings)?;
    let sol = wave::solve(case, &opts, None).map_err(|e| match e {
        WaveError::Singular => undamped_error(f, &natural),
    })?;
    if !sol.convergence.converged {
        warnings.push(format!(
            "non-convergence: the self-consistent damping did not converge in {} iterations (residual {:.3e} δ, tolerance {:.1e} δ); the profile is the last iterate",
            sol.convergence.iterations, sol.convergence.residual, opts.tolerance
        ));
    }
    let at = wave_stations(case);
    let stations = stations_of(case, &sol, &at);
    if stations
        .iter()
        .any(|s| !s.u.is_finite() || !s.n.is_finite())
    {
        return Err(undamped_error(f, &natural));
    }
    if opts.damping == DampingMode::Paper && case.well.friction_factor > 0.0 {
        warnings.push(
            "damping \"paper\" uses X = δ everywhere: friction is underestimated where the string moves less than the tool".into(),
        );
    }
    let peaks = sensitive_peaks(case, &sol);
    let static_load = static_load_of(case, &mut warnings);
    let solver = SolverReport {
        iterations: sol.convergence.iterations,
        converged: sol.convergence.converged,
        residual: sol.convergence.residual,
        size: sol.chain.bar_count(),
    };
    Ok(Profile {
        static_load,
        omega: sol.omega,
        wave: Some((Arc::new(sol), opts.element_length)),
        sensitive_peaks: peaks,
        excitation: excitation_of(case),
        stations,
        natural_frequencies: natural,
        solver,
        warnings,
    })
}

fn undamped_error(frequency: f64, natural: &[f64]) -> SolveError {
    let (i, fnat) = natural
        .iter()
        .enumerate()
        .min_by(|a, b| (a.1 - frequency).abs().total_cmp(&(b.1 - frequency).abs()))
        .map_or((0, frequency), |(i, v)| (i, *v));
    SolveError::UndampedResonance {
        mode: i + 1,
        natural_frequency: fnat,
        frequency,
    }
}

fn excitation_of(case: &Case) -> ExcitationReport {
    ExcitationReport {
        frequency: case.aot.frequency,
        displacement: case.aot.delta(),
        force: case.aot.force(),
        position: case.aot.position,
    }
}

/// The paper model's bar and load for a case.
pub fn paper_inputs(
    case: &Case,
) -> Option<(paper::PaperBar, paper::PaperLoad, paper::PaperOptions)> {
    let Model::Paper(p) = case.model else {
        return None;
    };
    let delta = case.aot.delta();
    Some((
        paper::PaperBar {
            length: p.length,
            youngs_modulus: p.youngs_modulus,
            density: p.density,
            area: std::f64::consts::FRAC_PI_4 * (p.od * p.od - p.id * p.id),
            fitting_stiffness: p.fitting_stiffness,
        },
        paper::PaperLoad {
            delta,
            omega: case.aot.omega(),
            friction_factor: case.well.friction_factor,
            amplitude_x: if p.amplitude.is_finite() {
                p.amplitude
            } else {
                delta
            },
            gravity: G,
        },
        paper::PaperOptions {
            normalisation: p.normalisation,
            ..paper::PaperOptions::default()
        },
    ))
}

fn solve_paper(case: &Case) -> Result<Profile, SolveError> {
    let (bar, load, options) = paper_inputs(case).expect("paper model");
    let l = bar.length;
    let mut ds: Vec<f64> = match &case.points {
        Some(p) => p.clone(),
        None => {
            let n = (l / case.spacing).round().max(1.0) as usize;
            (0..=n).map(|k| (k as f64 * case.spacing).min(l)).collect()
        }
    };
    ds.push(0.0);
    ds.push(l);
    ds.sort_by(f64::total_cmp);
    ds.dedup_by(|a, b| (*a - *b).abs() <= 1e-9 * l);
    let sol = paper::solve(&bar, &load, &options, &ds).map_err(|e| match e {
        paper::PaperError::Resonance { mode, frequency_hz } => SolveError::UndampedResonance {
            mode,
            natural_frequency: frequency_hz,
            frequency: case.aot.frequency,
        },
        other => SolveError::Paper(other.to_string()),
    })?;
    let mut warnings = Vec::new();
    let f = case.aot.frequency;
    let damped = load.friction_factor > 0.0;
    let natural: Vec<f64> = sol
        .natural_frequencies
        .iter()
        .copied()
        .filter(|&x| x < 2.0 * f)
        .collect();
    resonance_check(f, &sol.natural_frequencies, damped, &mut warnings)?;
    if case.well.mud_density > 0.0 {
        warnings.push("the paper model ignores mud density (buoyancy): it uses m g".into());
    }
    if case.well.viscous_damping > 0.0 {
        warnings.push("the paper model ignores viscous_damping".into());
    }
    if case.well.normal_force == super::case::NormalForceModel::SoftString {
        warnings.push(
            "the paper model ignores normal_force \"soft_string\": it takes the normal force as the whole weight m g".into(),
        );
    }
    if !matches!(case.well.inclination, super::case::Inclination::Uniform(x) if (x - 90.0).abs() < 1e-12)
    {
        warnings.push("the paper model ignores the inclination: it takes the normal force as the whole weight m g".into());
    }
    if !sol.converged {
        warnings.push(format!(
            "non-convergence: the modal sum stopped at {} modes with remainder {:.3e} δ",
            sol.modes_used, sol.remainder
        ));
    }
    let above = case.length() - case.aot.position;
    if l > above + 1e-9 {
        warnings.push(format!(
            "outside the paper model's assumptions: its bar ({l:.2} m) is longer than the string above the tool ({above:.2} m)"
        ));
    }
    if load.friction_factor > 0.0 {
        warnings.push(format!(
            "the paper model's damping 4μlg/(πX) = {:.4e} 1/s² scales with the bar length l and not with its weight per metre, which understates friction (physics.md); the wave model applies 4μq/(πωX) per metre",
            sol.damping_rate
        ));
    }
    warnings.push("the paper model sees only the uniform bar above the tool: nothing below the tool (motor, MWD, bit) is modelled".into());
    let stations = sol
        .stations
        .iter()
        .map(|st| Station {
            distance_from_bit: case.aot.position + st.distance_from_tool,
            distance_from_tool: st.distance_from_tool,
            component: None,
            side: None,
            u: st.displacement,
            n: st.axial_force,
        })
        .collect();
    Ok(Profile {
        excitation: excitation_of(case),
        omega: case.aot.omega(),
        stations,
        natural_frequencies: natural,
        sensitive_peaks: Vec::new(),
        static_load: None,
        wave: None,
        solver: SolverReport {
            iterations: sol.modes_used,
            converged: sol.converged,
            residual: sol.remainder,
            size: sol.modes_used,
        },
        warnings,
    })
}

/// The wave model against the time domain along the string (comparison mode).
#[derive(Debug, Clone)]
pub struct Comparison {
    /// Per station (the time-domain stations).
    pub stations: Vec<time_domain::StationDifference>,
    /// How the wave model's self-consistent damping went.
    pub wave_solver: SolverReport,
    /// Index in `stations` of the largest |difference|.
    pub largest: Option<usize>,
    /// The amplitude that counts as vibrating, m: [`VIBRATING_FRACTION`] × δ.
    pub threshold: f64,
    /// Farthest distance above the tool, m, where the wave model's |U| ≥ threshold (0
    /// when none).
    pub reach_wave: f64,
    /// The same for the time-domain first harmonic, m.
    pub reach_time: f64,
}

/// Fraction of δ above which a station counts as vibrating in the comparison summary.
pub const VIBRATING_FRACTION: f64 = 0.01;

/// A time-domain profile: the stations (first harmonic) as a [`Profile`], so that the
/// wave model's renderers apply, with the full solution and the optional comparison.
#[derive(Debug, Clone)]
pub struct TimeProfile {
    /// First harmonic at the wave model's stations; `solver` carries periods (as
    /// iterations), converged, the last period-to-period change / δ (as residual) and
    /// the elements.
    pub profile: Profile,
    /// The time-domain solution (peaks, means, histories, energy, time step).
    pub td: TimeSolution,
    /// The comparison with the wave model, when asked for.
    pub comparison: Option<Comparison>,
}

/// Why a time-domain profile could not be made.
#[derive(Debug, Clone, PartialEq)]
pub enum TimeProfileError {
    /// The time-domain solver refused (options, no damping).
    Time(TimeError),
    /// The natural-frequency check or the comparison's wave solve refused.
    Solve(SolveError),
}

impl std::fmt::Display for TimeProfileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            TimeProfileError::Time(e) => e.fmt(f),
            TimeProfileError::Solve(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for TimeProfileError {}

/// Solve `case` in the time domain (true Coulomb friction, [`time_domain::solve`]) and,
/// with `compare`, with the wave model at the case's wave settings too.
pub fn solve_time_domain(
    case: &Case,
    opts: &TimeOptions,
    compare: bool,
) -> Result<TimeProfile, TimeProfileError> {
    solve_time_domain_with(case, opts, compare, None)
}

/// [`solve_time_domain`], stopping when `cancel` turns true
/// ([`TimeError::Cancelled`]).
pub fn solve_time_domain_with(
    case: &Case,
    opts: &TimeOptions,
    compare: bool,
    cancel: Option<&std::sync::atomic::AtomicBool>,
) -> Result<TimeProfile, TimeProfileError> {
    let td = time_domain::solve_with(case, opts, cancel).map_err(TimeProfileError::Time)?;
    let f = case.aot.frequency;
    let natural = string_frequencies(case, 2.0 * f).map_err(TimeProfileError::Solve)?;
    let mut warnings = Vec::new();
    resonance_check(f, &natural, case.is_damped(), &mut warnings)
        .map_err(TimeProfileError::Solve)?;
    if !td.converged {
        let change = if td.change < f64::MAX {
            format!("{:.3e} δ", td.change)
        } else {
            "not measured (fewer than two periods after the ramp)".to_string()
        };
        warnings.push(format!(
            "non-convergence: the periodic steady state was not detected within max_periods = {} periods (last period-to-period change {change}, steady_tolerance {:.1e} δ); the figures are from the last period integrated",
            opts.max_periods, opts.steady_tolerance
        ));
    }
    let rel = td.energy.relative_difference;
    if rel.abs() > ENERGY_WARNING {
        warnings.push(format!(
            "energy balance: over the last period the excitation work ({:.4e} J) and the dissipation ({:.4e} J) differ by {:.2} %, more than {:.0} %; the state is not periodic yet or the mesh is coarse",
            td.energy.excitation_work,
            td.energy.friction_dissipation + td.energy.viscous_dissipation,
            100.0 * rel,
            100.0 * ENERGY_WARNING
        ));
    }
    let stations = td
        .stations
        .iter()
        .map(|st| Station {
            distance_from_bit: st.distance_from_bit,
            distance_from_tool: st.distance_from_bit - case.aot.position,
            component: Some(st.component),
            side: st.side,
            u: st.u,
            n: st.n,
        })
        .collect();
    let comparison = if compare {
        let wopts = case.wave_options();
        let wave = wave::solve(case, &wopts, None)
            .map_err(|_| TimeProfileError::Solve(undamped_error(f, &natural)))?;
        if !wave.convergence.converged {
            warnings.push(format!(
                "comparison: the wave model's self-consistent damping did not converge in {} iterations (residual {:.3e} δ, tolerance {:.1e} δ); its profile is the last iterate",
                wave.convergence.iterations, wave.convergence.residual, wopts.tolerance
            ));
        }
        let diffs = time_domain::compare(case, &wave, &td);
        let largest = diffs
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.difference.abs().total_cmp(&b.1.difference.abs()))
            .map(|(i, _)| i);
        let threshold = VIBRATING_FRACTION * case.aot.delta();
        let reach = |amp: fn(&time_domain::StationDifference) -> f64| {
            diffs
                .iter()
                .filter(|x| x.distance_from_tool > 0.0 && amp(x) >= threshold)
                .map(|x| x.distance_from_tool)
                .fold(0.0, f64::max)
        };
        Some(Comparison {
            reach_wave: reach(|x| x.wave),
            reach_time: reach(|x| x.time),
            threshold,
            largest,
            wave_solver: SolverReport {
                iterations: wave.convergence.iterations,
                converged: wave.convergence.converged,
                residual: wave.convergence.residual,
                size: wave.chain.bar_count(),
            },
            stations: diffs,
        })
    } else {
        None
    };
    let profile = Profile {
        excitation: excitation_of(case),
        omega: td.omega,
        stations,
        natural_frequencies: natural,
        solver: SolverReport {
            iterations: td.periods,
            converged: td.converged,
            residual: td.change,
            size: td.elements,
        },
        warnings,
        sensitive_peaks: time_sensitive_peaks(case, &td),
        // The static string and the weight transfer belong to the wave model.
        static_load: None,
        wave: None,
    };
    Ok(TimeProfile {
        profile,
        td,
        comparison,
    })
}

/// Relative energy mismatch over the last period above which a warning is given.
pub const ENERGY_WARNING: f64 = 0.01;

/// Largest first-harmonic |U| in every sensitive component, m: at the nodes inside it
/// and at both its ends (a short component may hold no node).
fn time_sensitive_peaks(case: &Case, td: &TimeSolution) -> Vec<(usize, f64)> {
    case.components
        .iter()
        .enumerate()
        .filter(|(_, c)| c.sensitive)
        .map(|(ci, c)| {
            let (a, b) = (c.start, c.start + c.length);
            let inside = td
                .node_s
                .iter()
                .zip(&td.node_u)
                .filter(|(s, _)| **s > a && **s < b)
                .map(|(_, u)| u.norm())
                .fold(0.0, f64::max);
            let ends = td.probe(a, true).norm().max(td.probe(b, false).norm());
            (ci, inside.max(ends))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_string_with_more_modes_than_are_listed_is_refused_with_the_count() {
        // A heavy string at 300 m/s and 200 Hz: about 4 f L / c ≈ 27,000 modes below 2f.
        let mut s = crate::engine::case::samples::uniform(10_000.0, 0.2);
        s.aot.frequency = 200.0;
        for c in &mut s.string {
            c.linear_mass = Some(2.1e11 * 3.3e-3 / (300.0 * 300.0));
        }
        let case = s.validate().expect("valid");
        match solve(&case) {
            Err(SolveError::TooManyModes { count, limit, .. }) => {
                assert!(
                    count > limit && (25_000..30_000).contains(&count),
                    "{count}"
                );
            }
            other => panic!("expected TooManyModes, got {other:?}"),
        }
    }
}
