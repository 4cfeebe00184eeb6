//! Placement analysis (physics.md, "Placement analysis"): move the AOT along the string,
//! solve the wave model at every candidate position and rank the candidates by what a
//! drilling engineer plans with — the length of string that vibrates above a useful
//! amplitude, the amplitude reaching the bit, and the peak acceleration at the
//! components marked sensitive (MWD, motor) against their limits.
//!
//! Moving the tool keeps the bit depth ([`moved_case`]): the tool is taken out of its
//! place (its neighbours join, and its length is given to the top component so the rest
//! of the string does not move), then put back with its excitation point on the
//! candidate position, splitting the component there, and its length is taken off the
//! top component again. A candidate the string cannot host is reported with its reason,
//! never dropped.
//!
//! Each candidate is solved cold (no warm start from its neighbour), so its figures do
//! not depend on the order of the scan or on the number of threads, and a candidate at
//! the case's own tool position reproduces a plain [`response::solve`] on the same mesh.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use super::case::{
    Case, Component, ComponentKind, DEFAULT_ACCELERATION_LIMIT_G, MAX_ELEMENTS, Model, Violation,
    WaveOptions, too_many_elements,
};
use super::chain::Link;
use super::modes::ModeCounter;
use super::response::{self, Profile};
use super::units::{G, Quantity, UnitSystem};
use super::wave::{self, WaveSolution};
use super::well::transfer::{self, Slide};

/// Most candidate positions one scan may evaluate. A candidate costs about one wave
/// solve (≈ 0.7 ms of CPU on the 4 km baseline with 10 m elements), so 5000 candidates
/// are about 3.5 s of CPU (1.8 s on two cores): the most one request should hold the
/// solver for.
pub const MAX_CANDIDATES: usize = 5_000;

/// Default amplitude threshold of the effective length, m (1 mm).
///
/// Axial vibration reduces the drag of a sliding string through the ratio of the
/// vibration's velocity amplitude ω|U| to the string's own axial speed: once ω|U| is
/// well above it, the contact slides back and forth every cycle and the mean friction
/// force falls. 1 mm at a typical pulse frequency of 15–20 Hz is ω|U| ≈ 0.1 m/s, more
/// than ten times a fast 30 m/h rate of penetration; it is also about a tenth of a
/// typical tool stroke δ ≈ 10 mm (paper Table 4: 9.575 mm), so the criterion separates
/// "the vibration has arrived" from "the vibration has died out" rather than fine-tuning
/// a friction model. Callers with their own criterion give `min_displacement` or
/// `min_velocity`.
pub const DEFAULT_MIN_DISPLACEMENT: f64 = 1e-3;

/// Default longest element of the scan's mesh, m. With self-consistent damping the
/// two-point exact elements of this mesh (graded to 10–40 m) put the baseline's bit
/// displacement within 3e-4 δ of a 0.75 m scan's at six tool positions from 100 to
/// 3,000 m above the bit (the mean-amplitude elements before them: 8e-4 δ), well inside
/// the 1 % a placement decision needs. The best candidate's profile is always solved on
/// the case's own mesh (case.rs, `DEFAULT_ELEMENT_LENGTH`).
pub const DEFAULT_SCAN_ELEMENT_LENGTH: f64 = 10.0;

/// A tool end closer than this to a joint between components is put on the joint, m
/// (1 µm): no sliver of a component is left, so no ill-conditioned micro-element is made.
pub const JOINT_SNAP: f64 = 1e-6;

/// Relative width to which the natural frequencies next to the excitation are bisected.
const FREQUENCY_TOLERANCE: f64 = 1e-6;

/// Where to put the tool: its excitation point as distance from the bit, m.
#[derive(Debug, Clone, PartialEq)]
pub enum Scan {
    /// Evenly spaced positions `from, from + step, …` up to `to` (included when the step
    /// lands on it).
    Range {
        /// First position, m from the bit.
        from: f64,
        /// Last position, m from the bit.
        to: f64,
        /// Step, m.
        step: f64,
    },
    /// Explicit positions, m from the bit, evaluated in the order given.
    Positions(Vec<f64>),
}

impl Scan {
    /// The candidate positions, m from the bit (call on a validated scan).
    pub fn positions(&self) -> Vec<f64> {
        match self {
            Scan::Range { from, to, step } => {
                let n = range_count(*from, *to, *step).min(MAX_CANDIDATES as f64) as usize;
                (0..n).map(|k| from + k as f64 * step).collect()
            }
            Scan::Positions(p) => p.clone(),
        }
    }

    /// Check the scan against the case; pointers are under `/scan` (and `/model/type`
    /// when the case does not use the wave model, which placement needs: the paper's
    /// single bar has no string below or around the tool to move it along).
    pub fn validate(&self, case: &Case) -> Vec<Violation> {
        self.validate_in(case, UnitSystem::Si)
    }

    /// [`Self::validate`] for a request made in `units` (the messages quote them).
    pub fn validate_in(&self, case: &Case, units: UnitSystem) -> Vec<Violation> {
        let len = |x: f64| units.show(Quantity::Length, x);
        let mut v = Vec::new();
        let mut fail = |p: &str, m: String| {
            v.push(Violation {
                pointer: p.into(),
                message: m,
            })
        };
        if !has_tool(case) {
            fail(
                "/string",
                "placement needs the tool to move: exactly one component must have type \"aot\""
                    .into(),
            );
        }
        if matches!(case.model, Model::Paper(_)) {
            fail(
                "/model/type",
                "placement analysis uses the wave model: the paper model's single bar cannot move the tool along the string".into(),
            );
        }
        match self {
            Scan::Range { from, to, step } => {
                let (from, to, step) = (*from, *to, *step);
                if !from.is_finite() {
                    fail(
                        "/scan/from",
                        format!(
                            "from must be a finite distance from the bit, got {}",
                            len(from)
                        ),
                    );
                }
                if !to.is_finite() {
                    fail(
                        "/scan/to",
                        format!("to must be a finite distance from the bit, got {}", len(to)),
                    );
                } else if from.is_finite() && from > to {
                    fail(
                        "/scan/to",
                        format!("to must be at least from ({}), got {}", len(from), len(to)),
                    );
                }
                if !(step.is_finite() && step > 0.0) {
                    fail(
                        "/scan/step",
                        format!("step must be > {}, got {}", len(0.0), len(step)),
                    );
                } else if from.is_finite() && to.is_finite() && from <= to {
                    let n = range_count(from, to, step);
                    if n > MAX_CANDIDATES as f64 {
                        fail(
                            "/scan/step",
                            format!(
                                "the scan would evaluate {n:.0} candidates; at most {MAX_CANDIDATES} are allowed"
                            ),
                        );
                    }
                }
            }
            Scan::Positions(p) => {
                if p.is_empty() {
                    fail(
                        "/scan/positions",
                        "positions must list at least one position".into(),
                    );
                } else if p.len() > MAX_CANDIDATES {
                    fail(
                        "/scan/positions",
                        format!(
                            "at most {MAX_CANDIDATES} positions are allowed, got {}",
                            p.len()
                        ),
                    );
                } else {
                    for (i, &x) in p.iter().enumerate() {
                        if !x.is_finite() {
                            fail(
                                &format!("/scan/positions/{i}"),
                                format!("positions must be finite distances from the bit, got {x}"),
                            );
                        }
                    }
                }
            }
        }
        v
    }
}

/// Whether the case has its AOT component at `aot_index` (a structure-only case may not).
fn has_tool(case: &Case) -> bool {
    case.components
        .get(case.aot_index)
        .is_some_and(|c| c.kind == ComponentKind::Aot)
}

/// Number of positions of a range, as a float (no overflow for absurd inputs).
fn range_count(from: f64, to: f64, step: f64) -> f64 {
    ((to - from) / step + 1e-9).floor() + 1.0
}

/// What the candidates are ranked by.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum RankBy {
    /// The length of string vibrating at or above the threshold, m (default).
    #[default]
    EffectiveLength,
    /// The weight on bit delivered with the tool for the criteria's slide (needs
    /// [`Criteria::transfer`]), N.
    DeliveredWob,
}

/// What makes a candidate good, and the scan's mesh. Every field is optional.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Criteria {
    /// Amplitude threshold of the effective length, m (default
    /// [`DEFAULT_MIN_DISPLACEMENT`]).
    pub min_displacement: Option<f64>,
    /// Velocity threshold of the effective length, m/s: string with `ω|U|` at or above it
    /// counts (instead of `min_displacement`; give one or the other).
    pub min_velocity: Option<f64>,
    /// Acceleration limit for every sensitive component, g; overrides the components'
    /// own `acceleration_limit_g`.
    pub acceleration_limit_g: Option<f64>,
    /// Longest element of the scan's mesh, m (default: the case's element length, but no
    /// finer than [`DEFAULT_SCAN_ELEMENT_LENGTH`]). The best profile uses the case's mesh.
    pub element_length: Option<f64>,
    /// What the candidates are ranked by (default the effective length).
    pub rank_by: RankBy,
    /// A slide to evaluate every candidate's weight transfer with ([`transfer`]); its
    /// `omega` is replaced by the case's excitation. Required by
    /// [`RankBy::DeliveredWob`].
    pub transfer: Option<Slide>,
}

impl Criteria {
    /// Check the criteria against the case; pointers are under `/criteria`.
    pub fn validate(&self, case: &Case) -> Vec<Violation> {
        self.validate_in(case, UnitSystem::Si)
    }

    /// [`Self::validate`] for a request made in `units` (the messages quote them).
    pub fn validate_in(&self, case: &Case, units: UnitSystem) -> Vec<Violation> {
        let show = |q: Quantity, x: f64| units.show(q, x);
        let mut v = Vec::new();
        let mut fail = |p: &str, m: String| {
            v.push(Violation {
                pointer: p.into(),
                message: m,
            })
        };
        let positive = |x: f64, hi: f64| x.is_finite() && x > 0.0 && x <= hi;
        if let Some(d) = self.min_displacement
            && !positive(d, 10.0)
        {
            fail(
                "/criteria/min_displacement",
                format!(
                    "min_displacement must be in (0, {}], got {}",
                    show(Quantity::Displacement, 10.0),
                    show(Quantity::Displacement, d)
                ),
            );
        }
        if let Some(u) = self.min_velocity
            && !positive(u, 1e3)
        {
            fail(
                "/criteria/min_velocity",
                format!(
                    "min_velocity must be in (0, {}], got {}",
                    show(Quantity::Velocity, 1e3),
                    show(Quantity::Velocity, u)
                ),
            );
        }
        if self.min_displacement.is_some() && self.min_velocity.is_some() {
            fail(
                "/criteria/min_velocity",
                "give either min_displacement or min_velocity, not both".into(),
            );
        }
        if let Some(g) = self.acceleration_limit_g
            && !positive(g, 1e6)
        {
            fail(
                "/criteria/acceleration_limit_g",
                format!("acceleration_limit_g must be in (0, 1e6] g, got {g}"),
            );
        }
        if let Some(h) = self.element_length {
            let length = case.length();
            if !(h.is_finite() && (0.01..=1000.0).contains(&h)) {
                fail(
                    "/criteria/element_length",
                    format!(
                        "element_length must be in [{}, {}], got {}",
                        show(Quantity::Length, 0.01),
                        show(Quantity::Length, 1000.0),
                        show(Quantity::Length, h)
                    ),
                );
            } else if length / h > MAX_ELEMENTS as f64 {
                fail(
                    "/criteria/element_length",
                    too_many_elements(units, h, length),
                );
            }
        }
        if let Some(slide) = &self.transfer {
            let slide = Slide {
                omega: case.aot.omega(),
                ..*slide
            };
            v.extend(
                transfer::check(&slide, units)
                    .into_iter()
                    .map(|x| Violation {
                        pointer: format!("/transfer{}", x.pointer),
                        message: x.message,
                    }),
            );
        } else if self.rank_by == RankBy::DeliveredWob {
            fail(
                "/criteria/rank_by",
                "rank_by \"delivered_wob\" needs a transfer block (slack_off, slide_velocity) to compute the delivered weight on bit".into(),
            );
        }
        v
    }

    /// The amplitude threshold of the effective length at angular frequency `omega`, m.
    pub fn amplitude_threshold(&self, omega: f64) -> f64 {
        match (self.min_velocity, self.min_displacement) {
            (Some(v), _) => v / omega,
            (None, Some(d)) => d,
            (None, None) => DEFAULT_MIN_DISPLACEMENT,
        }
    }

    /// The scan's element length for `case`, m.
    pub fn scan_element_length(&self, case: &Case) -> f64 {
        self.element_length.unwrap_or_else(|| {
            case.wave_options()
                .element_length
                .max(DEFAULT_SCAN_ELEMENT_LENGTH)
        })
    }
}

/// One candidate position and its figures. Every number is finite; a candidate that
/// could not be solved has 0.0 figures and says why in `reason`.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// The tool's excitation point as requested, m from the bit.
    pub position: f64,
    /// Hostable, solved, and every sensitive component within its acceleration limit.
    pub feasible: bool,
    /// Why the candidate is infeasible (None when feasible).
    pub reason: Option<String>,
    /// Length of string whose amplitude is at or above the threshold, m (both sides of
    /// the tool, integrated over the mesh with |U| linear between nodes).
    pub effective_length: f64,
    /// Displacement amplitude at the bit (s = 0), m.
    pub bit_displacement: f64,
    /// Largest `ω²|U|/g` over the components marked sensitive, evaluated at every mesh
    /// node in them and at their ends; None when no component is sensitive.
    pub max_sensitive_acceleration_g: Option<f64>,
    /// The undamped natural frequency of the moved string nearest the excitation, Hz
    /// (a rigid-body mode does not count); None when there is none.
    pub nearest_natural_frequency: Option<f64>,
    /// `|f − fₙ| / fₙ` for that natural frequency.
    pub frequency_margin: Option<f64>,
    /// The rank when feasible, 0 otherwise (see [`scan_with`]): `effective_length` (m),
    /// or `delivered_wob` (N) under [`RankBy::DeliveredWob`].
    pub score: f64,
    /// Whether the self-consistent damping converged (false when not solved).
    pub converged: bool,
    /// Weight on bit delivered with the tool's vibration for the criteria's slide, N
    /// (None without a transfer block, or when the candidate was not solved).
    pub delivered_wob: Option<f64>,
    /// The same slide's weight on bit with the full friction (no vibration), N.
    pub wob_without_aot: Option<f64>,
}

impl Candidate {
    fn infeasible(position: f64, reason: String) -> Self {
        Candidate {
            position,
            feasible: false,
            reason: Some(reason),
            effective_length: 0.0,
            bit_displacement: 0.0,
            max_sensitive_acceleration_g: None,
            nearest_natural_frequency: None,
            frequency_margin: None,
            score: 0.0,
            converged: false,
            delivered_wob: None,
            wob_without_aot: None,
        }
    }
}

/// A scanned placement.
#[derive(Debug, Clone)]
pub struct Placement {
    /// Every candidate, in the order of the scan's positions.
    pub candidates: Vec<Candidate>,
    /// Index of the best feasible candidate; None when none is feasible.
    pub best: Option<usize>,
    /// The full [`response::solve`] profile of the best candidate's moved case on the
    /// case's own mesh (None when there is no best, or the scan was cancelled).
    pub best_profile: Option<Profile>,
    /// Warnings, each a sentence with its numbers.
    pub warnings: Vec<String>,
    /// The amplitude threshold the effective length used, m (`min_velocity / ω` under a
    /// velocity criterion).
    pub amplitude_threshold: f64,
    /// Longest element of the scan's mesh, m.
    pub element_length: f64,
    /// Whether the scan was cancelled before every candidate was evaluated.
    pub cancelled: bool,
    /// What the candidates were ranked by.
    pub rank_by: RankBy,
}

/// The case with its AOT moved so that its excitation point is at `position` (m from the
/// bit), keeping the bit depth, or why the string cannot host it there.
///
/// The excitation point keeps its offset inside the tool (`aot.position − tool.start`).
/// The tool is taken out (its neighbours join and its length goes to the top
/// component), then inserted with its lower end at `position − offset`: a component
/// there is split in two (both halves keep its name and properties), everything above
/// moves up by the tool's length, and the top component is shortened by it. Total
/// length, bit depth and the tool itself are unchanged, and every component keeps its
/// length except the split one, whose halves add up to it (lengthening the top and
/// shortening it again cancel out; a tool whose upper end would pass the top of the
/// string does not fit). A tool end within
/// [`JOINT_SNAP`] of a joint is put on the joint.
///
/// Cannot host: a position off the string, a tool reaching below the bit or past the top,
/// a tool inside the bit (the bottom-most component, unless the tool itself is the
/// bottom-most one in the case), inside a spring or mass component, a component of any
/// kind but pipe, or a component marked sensitive (an MWD or motor is not cut in two;
/// the tool goes above or below it).
pub fn moved_case(case: &Case, position: f64) -> Result<Case, String> {
    if !has_tool(case) {
        return Err("the case has no AOT component to move".into());
    }
    let length = case.length();
    let tool = &case.components[case.aot_index];
    let t = tool.length;
    let offset = case.aot.position - tool.start;
    // Distances in the request's units, to the thousandth (mm or 0.001 ft).
    let len = |v: f64| {
        let x = case.units.from_si(Quantity::Length, v);
        format!(
            "{} {}",
            (x * 1e3).round() / 1e3,
            Quantity::Length.symbol(case.units)
        )
    };
    if !position.is_finite() || position < 0.0 || position > length {
        return Err(format!(
            "off the string: position {} is outside the string ({} to {} from the bit)",
            len(position),
            len(0.0),
            len(length)
        ));
    }
    let x = position - offset;
    if x < -JOINT_SNAP {
        return Err(format!(
            "off the string: the tool's lower end would be {} below the bit (the excitation point is {} above the tool's lower end)",
            len(-x),
            len(offset)
        ));
    }
    if x + t > length + JOINT_SNAP {
        return Err(format!(
            "past the top: the tool's upper end would be at {}, above the top of the string ({})",
            len(x + t),
            len(length)
        ));
    }
    let bit = (case.aot_index > 0).then(|| case.components[0].name.clone());
    // The string without the tool, re-flowed: its neighbours join. (Giving the tool's
    // length to the top component and taking it off again after the insertion cancels
    // out, unless the tool lands in the top component, where it is the same split.)
    let mut rest: Vec<Component> = case
        .components
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != case.aot_index)
        .map(|(_, c)| c.clone())
        .collect();
    if rest.is_empty() {
        return Err("the string has no component but the tool to move it along".into());
    }
    restart(&mut rest);

    let h = rest.partition_point(|c| c.end() < x).min(rest.len() - 1);
    let host = &rest[h];
    let (insert_at, lower, upper) = if (x - host.start).abs() <= JOINT_SNAP {
        (h, None, None)
    } else if (host.end() - x).abs() <= JOINT_SNAP {
        (h + 1, None, None)
    } else {
        let span = format!("{} to {}", len(host.start), len(host.end()));
        let name = &host.name;
        if bit.is_some() && h == 0 {
            return Err(format!(
                "inside the bit: the tool's lower end would be inside \"{name}\" ({span}); the bit cannot host the tool"
            ));
        }
        if host.is_point() {
            let what = match host.kind {
                ComponentKind::Spring { .. } => "spring",
                _ => "mass",
            };
            return Err(format!(
                "inside a {what}: the tool's lower end would be inside the {what} component \"{name}\" ({span}); a point component cannot host the tool"
            ));
        }
        if host.kind != ComponentKind::Pipe {
            return Err(format!(
                "the tool's lower end would be inside \"{name}\" ({span}), which is not a pipe and cannot host the tool"
            ));
        }
        if host.sensitive {
            return Err(format!(
                "inside a sensitive component: the tool's lower end would be inside \"{name}\" ({span}); a sensitive component (MWD, motor) is not cut in two"
            ));
        }
        let mut lower = host.clone();
        lower.length = x - host.start;
        let mut upper = host.clone();
        upper.length = host.end() - x;
        (h + 1, Some(lower), Some(upper))
    };
    if insert_at == 0 && bit.is_some() {
        return Err(format!(
            "off the string: the tool would sit below the bit \"{}\"",
            case.components[0].name
        ));
    }
    let mut components: Vec<Component> = Vec::with_capacity(rest.len() + 2);
    if let Some(l) = lower {
        components.extend(rest[..h].iter().cloned());
        components.push(l);
    } else {
        components.extend(rest[..insert_at].iter().cloned());
    }
    let aot_index = components.len();
    components.push(tool.clone());
    components.extend(upper);
    components.extend(rest[insert_at..].iter().cloned());
    restart(&mut components);
    // Keep the total length exact: the rounding of the sums goes to the top-most pipe
    // other than the tool.
    let drift = length - components.last().map_or(0.0, Component::end);
    if let Some(k) = (0..components.len())
        .rev()
        .find(|&k| k != aot_index && !components[k].is_point())
    {
        components[k].length += drift;
        restart(&mut components);
    }
    let mut moved = case.clone();
    let new_tool = &components[aot_index];
    moved.aot.position = (new_tool.start + offset).clamp(new_tool.start, new_tool.end());
    moved.components = components;
    moved.aot_index = aot_index;
    // The soft-string q_N depends on where the weights are: integrate the moved string.
    moved
        .refresh_soft_string()
        .map_err(|v| format!("the soft-string model failed on the moved string: {v:?}"))?;
    debug_assert!(
        check_moved(case, &moved).is_ok(),
        "moved case breaks an invariant: {:?}",
        check_moved(case, &moved)
    );
    Ok(moved)
}

/// Recompute the starts from the lengths, from the bit up.
fn restart(components: &mut [Component]) {
    let mut s = 0.0;
    for c in components {
        c.start = s;
        s += c.length;
    }
}

/// The invariants of a moved case against its original: consecutive starts from 0, the
/// same total length (so the same bit depth), the same tool, exactly one AOT, the
/// excitation inside the tool at the same offset, no component of negative length and
/// none but point components of zero length.
fn check_moved(original: &Case, moved: &Case) -> Result<(), String> {
    let tol = 1e-9 * original.length().max(1.0);
    let mut s = 0.0;
    for (i, c) in moved.components.iter().enumerate() {
        if (c.start - s).abs() > tol {
            return Err(format!(
                "component {i} starts at {} instead of {s}",
                c.start
            ));
        }
        if c.length < 0.0 || (c.length <= 0.0 && !c.is_point()) {
            return Err(format!("component {i} has length {}", c.length));
        }
        s += c.length;
    }
    if (moved.length() - original.length()).abs() > tol {
        return Err(format!(
            "length {} instead of {}",
            moved.length(),
            original.length()
        ));
    }
    let aots: Vec<usize> = (0..moved.components.len())
        .filter(|&i| moved.components[i].kind == ComponentKind::Aot)
        .collect();
    if aots != [moved.aot_index] {
        return Err(format!(
            "AOT components at {aots:?}, aot_index {}",
            moved.aot_index
        ));
    }
    let (a, b) = (
        &original.components[original.aot_index],
        &moved.components[moved.aot_index],
    );
    if (a.length - b.length).abs() > tol || a.name != b.name {
        return Err(format!("the tool changed: {a:?} → {b:?}"));
    }
    let (oa, ob) = (
        original.aot.position - a.start,
        moved.aot.position - b.start,
    );
    if (oa - ob).abs() > tol + JOINT_SNAP
        || moved.aot.position < b.start
        || moved.aot.position > b.end()
    {
        return Err(format!("excitation offset {ob} instead of {oa}"));
    }
    Ok(())
}

/// Evaluate every candidate of a validated scan on all available cores; see
/// [`scan_with`].
pub fn scan(case: &Case, scan: &Scan, criteria: &Criteria) -> Placement {
    let threads = std::thread::available_parallelism().map_or(1, usize::from);
    scan_with(case, scan, criteria, threads, None)
}

/// Evaluate every candidate of a validated scan on `threads` OS threads (at least one;
/// candidates are handed out one at a time, so the load balances), stopping early when
/// `cancel` becomes true (checked between candidates).
///
/// Per candidate: [`moved_case`], the two undamped natural frequencies bracketing the
/// excitation (Wittrick–Williams counts, bisected to a relative 1e-6), and a cold
/// [`wave::solve`] with the case's wave options on the scan mesh
/// ([`Criteria::scan_element_length`]).
///
/// Ranking: `score = effective_length` in metres for a feasible candidate and 0 for an
/// infeasible one — the length of string the tool keeps moving is what reduces drag,
/// and it reads directly as "metres of string helped". Under [`RankBy::DeliveredWob`]
/// the score is instead the weight on bit (N) that the criteria's slide delivers with
/// the candidate's vibration ([`transfer`], on the moved string's soft-string model and
/// the scan mesh's amplitudes): the drag reduction itself, in the units the driller
/// reads. With a transfer block every candidate also reports both WOBs, whatever the
/// ranking. Sensitive components are a
/// constraint, not a trade-off: a candidate over any limit is infeasible. The best is
/// the feasible candidate with the highest score; ties go to the larger bit displacement
/// (more motion reaching the bit), then to the earlier candidate.
///
/// Every candidate's figures, the ranking and the acceleration check come from the scan
/// mesh; the best profile is solved on the case's own mesh, so its figures can differ
/// from the best candidate's by the scan mesh's error (about 0.3 % at 10 m) and are
/// identical when the two meshes are the same.
///
/// A cancelled scan returns the candidates it evaluated; the others are infeasible
/// with the reason "not evaluated", the best is picked among the evaluated ones, no
/// best profile is solved, and a warning says how far the scan got.
pub fn scan_with(
    case: &Case,
    scan: &Scan,
    criteria: &Criteria,
    threads: usize,
    cancel: Option<&AtomicBool>,
) -> Placement {
    let positions = scan.positions();
    let mut warnings = Vec::new();
    let mut work = case.clone();
    if let Model::Paper(_) = case.model {
        warnings.push(
            "the placement scan uses the wave model with its default settings; the case's paper model is ignored".into(),
        );
        work.model = Model::Wave(case.wave_options());
    }
    let omega = work.aot.omega();
    let element_length = criteria.scan_element_length(&work);
    let setup = Setup {
        opts: WaveOptions {
            element_length,
            ..work.wave_options()
        },
        threshold: criteria.amplitude_threshold(omega),
        limit: criteria.acceleration_limit_g,
        rank_by: criteria.rank_by,
        transfer: criteria.transfer.map(|s| Slide { omega, ..s }),
    };
    let cancelled_now = || cancel.is_some_and(|c| c.load(Ordering::Relaxed));

    let n = positions.len();
    let threads = threads.clamp(1, n.max(1));
    let next = AtomicUsize::new(0);
    let worker = || {
        let mut out = Vec::new();
        while !cancelled_now() {
            let i = next.fetch_add(1, Ordering::Relaxed);
            if i >= n {
                break;
            }
            out.push((i, evaluate(&work, &setup, positions[i])));
        }
        out
    };
    let results: Vec<(usize, Evaluated)> = if threads == 1 {
        worker()
    } else {
        std::thread::scope(|s| {
            let handles: Vec<_> = (0..threads).map(|_| s.spawn(worker)).collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().expect("placement worker panicked"))
                .collect()
        })
    };
    let evaluated = results.len();
    let mut slots: Vec<Option<Evaluated>> = vec![None; n];
    for (i, e) in results {
        slots[i] = Some(e);
    }
    let (mut unsolved, mut unconverged, mut near_resonance) = (0, 0, 0);
    let candidates: Vec<Candidate> = slots
        .into_iter()
        .zip(&positions)
        .map(|(e, &p)| match e {
            Some(e) => {
                unsolved += usize::from(!e.solved);
                unconverged += usize::from(e.solved && !e.candidate.converged);
                near_resonance += usize::from(e.near_resonance);
                e.candidate
            }
            None => Candidate::infeasible(
                p,
                "not evaluated: the scan was cancelled before this candidate".into(),
            ),
        })
        .collect();
    let cancelled = evaluated < n;
    let best = best_of(&candidates);
    let over = candidates
        .iter()
        .filter(|c| {
            c.reason
                .as_deref()
                .is_some_and(|r| r.starts_with(OVER_LIMIT))
        })
        .count();
    if cancelled {
        warnings.push(format!(
            "cancelled: the scan stopped after {evaluated} of {n} candidates; the others are marked \"not evaluated\" and no best profile was solved"
        ));
    }
    if unsolved > 0 {
        warnings.push(format!(
            "{unsolved} of {n} candidates could not be placed or solved; each says why in its reason"
        ));
    }
    if over > 0 {
        warnings.push(format!(
            "{over} of {n} candidates put a sensitive component over its acceleration limit"
        ));
    }
    if unconverged > 0 {
        warnings.push(format!(
            "non-convergence: the self-consistent damping did not reach its tolerance at {unconverged} of {n} candidates; their figures are the last iterate"
        ));
    }
    if near_resonance > 0 {
        warnings.push(format!(
            "resonance: at {near_resonance} of {n} candidates the excitation is within {:.0} % of a natural frequency of the moved string; the amplitude there is set by damping alone and is sensitive to it",
            response::RESONANCE_WARNING * 100.0
        ));
    }
    if best.is_none() && n > 0 && !cancelled {
        warnings
            .push("no feasible candidate: every position is infeasible (see the reasons)".into());
    }
    let mut best_profile = None;
    if let Some(b) = best.filter(|_| !cancelled && !cancelled_now()) {
        match moved_case(&work, positions[b]).map(|c| response::solve(&c)) {
            Ok(Ok(profile)) => {
                warnings.extend(
                    profile
                        .warnings
                        .iter()
                        .map(|w| format!("best candidate ({} m): {w}", positions[b])),
                );
                best_profile = Some(profile);
            }
            Ok(Err(e)) => warnings.push(format!(
                "the best candidate's profile could not be solved on the case's mesh: {e}"
            )),
            Err(e) => warnings.push(format!("the best candidate could not be placed: {e}")),
        }
    }
    Placement {
        candidates,
        best,
        best_profile,
        warnings,
        amplitude_threshold: setup.threshold,
        element_length,
        cancelled,
        rank_by: criteria.rank_by,
    }
}

/// The index of the best feasible candidate: highest score, then highest bit
/// displacement, then the earliest.
fn best_of(candidates: &[Candidate]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, c) in candidates.iter().enumerate().filter(|(_, c)| c.feasible) {
        let better = best.is_none_or(|b| {
            let o = &candidates[b];
            c.score
                .total_cmp(&o.score)
                .then(c.bit_displacement.total_cmp(&o.bit_displacement))
                .is_gt()
        });
        if better {
            best = Some(i);
        }
    }
    best
}

/// What every candidate's evaluation shares.
struct Setup {
    opts: WaveOptions,
    threshold: f64,
    limit: Option<f64>,
    rank_by: RankBy,
    transfer: Option<Slide>,
}

/// A candidate with what the summary warnings count.
#[derive(Debug, Clone)]
struct Evaluated {
    candidate: Candidate,
    /// Whether the wave model was solved (placed, and not on an undamped resonance).
    solved: bool,
    /// Whether the excitation is within `RESONANCE_WARNING` of a natural frequency.
    near_resonance: bool,
}

/// Start of the reason of a candidate over an acceleration limit.
const OVER_LIMIT: &str = "over the acceleration limit";

fn evaluate(case: &Case, setup: &Setup, position: f64) -> Evaluated {
    let plain = |candidate| Evaluated {
        candidate,
        solved: false,
        near_resonance: false,
    };
    let moved = match moved_case(case, position) {
        Ok(c) => c,
        Err(reason) => return plain(Candidate::infeasible(position, reason)),
    };
    let f = moved.aot.frequency;
    let counter = ModeCounter::new(&moved, setup.opts.excitation);
    let (below, above) = neighbouring_frequencies(&counter, f);
    let natural: Vec<f64> = below.into_iter().chain(above).collect();
    let nearest = natural
        .iter()
        .copied()
        .min_by(|a, b| (a - f).abs().total_cmp(&(b - f).abs()));
    let margin = nearest.map(|fnat| (f - fnat).abs() / fnat);
    let with_modes = |mut c: Candidate| {
        c.nearest_natural_frequency = nearest;
        c.frequency_margin = margin;
        c
    };
    let mut notes = Vec::new();
    if let Err(e) = response::resonance_check(f, &natural, moved.is_damped(), &mut notes) {
        return plain(with_modes(Candidate::infeasible(position, e.to_string())));
    }
    let sol = match wave::solve(&moved, &setup.opts, None) {
        Ok(s) if s.u.iter().all(|u| u.is_finite()) => s,
        Ok(_) => {
            return plain(with_modes(Candidate::infeasible(
                position,
                "the wave solution is not finite (undamped resonance)".into(),
            )));
        }
        Err(e) => return plain(with_modes(Candidate::infeasible(position, e.to_string()))),
    };
    let omega = sol.omega;
    let effective_length = length_at_or_above(&sol, setup.threshold);
    let bit_displacement = sol.u[0].norm();
    let peaks = response::sensitive_peaks(&moved, &sol);
    let scale = omega * omega / G;
    let mut max_acc: Option<f64> = None;
    let mut over = Vec::new();
    for (ci, peak) in peaks {
        let c = &moved.components[ci];
        let acc = scale * peak;
        max_acc = Some(max_acc.map_or(acc, |m| m.max(acc)));
        let limit = setup
            .limit
            .or(c.acceleration_limit_g)
            .unwrap_or(DEFAULT_ACCELERATION_LIMIT_G);
        if acc > limit {
            let text = format!("\"{}\" reaches {acc:.2} g (limit {limit} g)", c.name);
            if !over.contains(&text) {
                over.push(text);
            }
        }
    }
    let figures_finite = effective_length.is_finite()
        && bit_displacement.is_finite()
        && max_acc.is_none_or(f64::is_finite);
    if !figures_finite {
        return plain(with_modes(Candidate::infeasible(
            position,
            "the figures are not finite".into(),
        )));
    }
    let mut feasible = over.is_empty();
    let mut reason = (!feasible).then(|| format!("{OVER_LIMIT}: {}", over.join("; ")));
    let (mut delivered_wob, mut wob_without_aot) = (None, None);
    if let Some(slide) = &setup.transfer {
        match response::weight_transfer_with(&moved, &response::node_amplitudes(&sol), slide) {
            Ok(t) => {
                delivered_wob = Some(t.with_vibration.wob);
                wob_without_aot = Some(t.without_vibration.wob);
            }
            Err(v) => {
                feasible = false;
                reason.get_or_insert_with(|| {
                    format!(
                        "the weight transfer could not be computed: {}",
                        v.iter()
                            .map(|x| x.message.as_str())
                            .collect::<Vec<_>>()
                            .join("; ")
                    )
                });
            }
        }
    }
    let score = match (feasible, setup.rank_by) {
        (false, _) => 0.0,
        (true, RankBy::EffectiveLength) => effective_length,
        (true, RankBy::DeliveredWob) => delivered_wob.unwrap_or(0.0),
    };
    Evaluated {
        candidate: Candidate {
            position,
            feasible,
            reason,
            effective_length,
            bit_displacement,
            max_sensitive_acceleration_g: max_acc,
            nearest_natural_frequency: nearest,
            frequency_margin: margin,
            score,
            converged: sol.convergence.converged,
            delivered_wob,
            wob_without_aot,
        },
        solved: true,
        near_resonance: !notes.is_empty(),
    }
}

/// Length of string whose amplitude is at least `threshold`, m: per bar element, with
/// |U| linear between its nodes, the part at or above the threshold (exact crossing
/// points). Springs and jumps have no length.
fn length_at_or_above(sol: &WaveSolution, threshold: f64) -> f64 {
    let nodes = &sol.chain.nodes;
    sol.chain
        .links
        .iter()
        .enumerate()
        .filter(|(_, l)| matches!(l, Link::Bar(_)))
        .map(|(i, _)| {
            let h = nodes[i + 1].s - nodes[i].s;
            h * fraction_at_or_above(sol.u[i].norm(), sol.u[i + 1].norm(), threshold)
        })
        .sum()
}

/// The fraction of [0, 1] where `a + (b − a) t ≥ threshold`.
fn fraction_at_or_above(a: f64, b: f64, threshold: f64) -> f64 {
    match (a >= threshold, b >= threshold) {
        (true, true) => 1.0,
        (false, false) => 0.0,
        // One end above, one below, so b ≠ a: the crossing is at t = (threshold − a)/(b − a).
        (true, false) => ((threshold - a) / (b - a)).clamp(0.0, 1.0),
        (false, true) => 1.0 - ((threshold - a) / (b - a)).clamp(0.0, 1.0),
    }
}

/// The natural frequencies just below and at-or-above `f` (Hz), each bisected on the
/// Wittrick–Williams count to a relative [`FREQUENCY_TOLERANCE`]: one count at f, a
/// geometric search for a bracket, then ~20 counts per root, instead of every root
/// below 2f. A rigid-body mode (0 Hz) is not returned.
fn neighbouring_frequencies(counter: &ModeCounter, f: f64) -> (Option<f64>, Option<f64>) {
    let two_pi = 2.0 * std::f64::consts::PI;
    let w = two_pi * f;
    let count = |omega: f64| {
        if omega > 0.0 {
            counter.count_below(omega)
        } else {
            0
        }
    };
    let j = count(w);
    let first_elastic = if counter.rigid_body() { 2 } else { 1 };
    // Root n lies in [lo, hi) when count(lo) < n ≤ count(hi).
    let bisect = |mut lo: f64, mut hi: f64, n: usize| {
        while hi - lo > FREQUENCY_TOLERANCE * hi {
            let mid = 0.5 * (lo + hi);
            if count(mid) >= n {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        0.5 * (lo + hi) / two_pi
    };
    let below = (j >= first_elastic).then(|| {
        let mut d = 0.02 * w;
        let lo = loop {
            let lo = w - d;
            if lo <= 0.0 || count(lo) < j {
                break lo.max(0.0);
            }
            d *= 2.0;
        };
        bisect(lo, w, j)
    });
    let above = {
        let mut d = 0.02 * w;
        let mut hi = None;
        for _ in 0..60 {
            if count(w + d) > j {
                hi = Some(w + d);
                break;
            }
            d *= 2.0;
        }
        hi.map(|hi| bisect(w, hi, j + 1))
    };
    (below, above)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::case::samples::baseline;
    use crate::engine::case::{KindSpec, Model};

    fn base() -> Case {
        baseline().validate().expect("valid baseline")
    }

    /// The baseline with the case's mesh set to `h` m.
    fn with_mesh(mut case: Case, h: f64) -> Case {
        if let Model::Wave(w) = &mut case.model {
            w.element_length = h;
        }
        case
    }

    #[test]
    fn moving_the_tool_keeps_the_length_the_bit_and_the_tool() {
        let case = base();
        let l = case.length();
        let tool = case.components[case.aot_index].clone();
        let mut placed = 0;
        for k in 0..=400 {
            let p = l * k as f64 / 400.0;
            let Ok(m) = moved_case(&case, p) else {
                continue;
            };
            placed += 1;
            check_moved(&case, &m).unwrap_or_else(|e| panic!("at {p} m: {e}"));
            assert!((m.length() - l).abs() < 1e-9, "length at {p}");
            let sum: f64 = m.components.iter().map(|c| c.length).sum();
            assert!((sum - l).abs() < 1e-9, "sum of lengths at {p}");
            assert!(
                (m.aot.position - p).abs() <= JOINT_SNAP + 1e-9,
                "position at {p}"
            );
            let t = &m.components[m.aot_index];
            assert!((t.length - tool.length).abs() < 1e-12);
            assert!((m.aot.position - t.start - (case.aot.position - tool.start)).abs() < 1e-6);
            // The BHA below the first drill pipe is never cut (sensitive or bit).
            assert_eq!(m.components[0].name, "Bit");
            assert!((m.components[0].length - 0.26).abs() < 1e-12);
            // The top stays the top and is what is shortened.
            assert_eq!(m.components.last().unwrap().name, "DP to Surface");
            // Every other component keeps its length, except a split one whose halves
            // add up to it.
            for name in ["Motor", "2 x NMDC", "81 x Drillpipe"] {
                let total: f64 = m
                    .components
                    .iter()
                    .filter(|c| c.name == name)
                    .map(|c| c.length)
                    .sum();
                let orig = case.components.iter().find(|c| c.name == name).unwrap();
                assert!((total - orig.length).abs() < 1e-9, "{name} at {p}");
            }
        }
        assert!(placed > 350, "only {placed} of 401 placed");
    }

    #[test]
    fn the_original_position_gives_back_the_original_string() {
        let case = base();
        let m = moved_case(&case, case.aot.position).unwrap();
        assert_eq!(m.components.len(), case.components.len());
        assert_eq!(m.aot_index, case.aot_index);
        for (a, b) in case.components.iter().zip(&m.components) {
            assert_eq!(a.name, b.name);
            assert!((a.start - b.start).abs() < 1e-9 && (a.length - b.length).abs() < 1e-9);
        }
    }

    #[test]
    fn a_split_component_keeps_its_name_and_properties_on_both_sides() {
        let case = base();
        // Lower end of the tool 100 m up the top drill pipe.
        let offset = case.aot.position - case.components[case.aot_index].start;
        let top_start = case.components[case.aot_index].start;
        let m = moved_case(&case, top_start + 100.0 + offset).unwrap();
        let t = m.aot_index;
        let (below, above) = (&m.components[t - 1], &m.components[t + 1]);
        assert_eq!(below.name, "DP to Surface");
        assert_eq!(above.name, "DP to Surface");
        assert!((below.length - 100.0).abs() < 1e-9);
        assert!((below.ea() - above.ea()).abs() < 1e-6);
        assert!((below.linear_mass - above.linear_mass).abs() < 1e-12);
        // The lower drill pipe now sits directly on the crossover (the tool left it).
        assert_eq!(m.components[t - 2].name, "81 x Drillpipe");
        assert!((m.components[t - 2].end() - top_start).abs() < 1e-9);
    }

    #[test]
    fn unhostable_positions_say_why() {
        let mut spec = baseline();
        spec.string[5].kind = KindSpec::Spring; // "Flex Joint", 28.13 to 30.26 m
        spec.string[5].stiffness = Some(1e9);
        let case = spec.validate().unwrap();
        let l = case.length();
        let offset = case.aot.position - case.components[case.aot_index].start;
        let reason = |p: f64| moved_case(&case, p).expect_err("infeasible");
        assert!(reason(-1.0).contains("off the string"));
        assert!(reason(l + 1.0).contains("off the string"));
        assert!(reason(0.5).contains("below the bit"));
        assert!(reason(0.1 + offset).contains("inside the bit"));
        assert!(reason(29.0 + offset).contains("spring"));
        assert!(reason(3.0 + offset).contains("sensitive"), "motor");
        assert!(reason(l - 1.0).contains("past the top"));
        // Right on a joint is fine: directly above the bit, or at the very top.
        assert!(moved_case(&case, 0.26 + offset).is_ok());
        let t = case.components[case.aot_index].length;
        let top = moved_case(&case, l - t + offset).unwrap();
        assert_eq!(top.aot_index, top.components.len() - 1);
        check_moved(&case, &top).unwrap();
    }

    #[test]
    fn reasons_quote_distances_in_the_requests_units() {
        let si = baseline().validate().unwrap();
        let field = baseline()
            .validate_in(crate::engine::units::UnitSystem::Field)
            .unwrap();
        let l = si.length();
        let off = moved_case(&si, l + 1.0).unwrap_err();
        assert!(
            off.contains("position 4028.1 m") && off.contains("0 m to 4027.1 m"),
            "{off}"
        );
        let off = moved_case(&field, l + 1.0).unwrap_err();
        // 4028.1 m and 4027.1 m in feet, to the thousandth.
        assert!(
            off.contains("position 13215.551 ft") && off.contains("0 ft to 13212.27 ft"),
            "{off}"
        );
        let offset = si.aot.position - si.components[si.aot_index].start;
        let motor = moved_case(&field, 3.0 + offset).unwrap_err();
        assert!(motor.contains("(0.853 ft to 26.148 ft)"), "{motor}");
    }

    #[test]
    fn a_tool_at_the_top_of_the_case_comes_back_and_may_sit_on_any_joint() {
        let mut spec = baseline();
        // Bit, motor (sensitive), the AOT on top: nothing may be split.
        spec.string.truncate(2);
        spec.string.push(baseline().string[8].clone());
        let case = spec.validate().unwrap();
        assert_eq!(case.aot_index, 2);
        let offset = case.aot.position - case.components[2].start;
        let back = moved_case(&case, case.aot.position).unwrap();
        assert_eq!(back.aot_index, 2);
        check_moved(&case, &back).unwrap();
        // Between the bit and the motor: a joint, so it fits.
        let low = moved_case(&case, 0.26 + offset).unwrap();
        assert_eq!(low.aot_index, 1);
        assert_eq!(low.components[2].name, "Motor");
        check_moved(&case, &low).unwrap();
        assert!(
            moved_case(&case, 3.0 + offset)
                .unwrap_err()
                .contains("sensitive")
        );
        assert!(moved_case(&case, 0.1 + offset).unwrap_err().contains("bit"));
        assert!(
            moved_case(&case, case.aot.position + 0.5)
                .unwrap_err()
                .contains("past the top")
        );
    }

    #[test]
    fn scan_validation_names_every_bad_field() {
        let case = base();
        let pointers = |s: &Scan, c: &Criteria| -> Vec<String> {
            s.validate(&case)
                .into_iter()
                .chain(c.validate(&case))
                .map(|v| v.pointer)
                .collect()
        };
        let bad = Scan::Range {
            from: 10.0,
            to: 5.0,
            step: 0.0,
        };
        let criteria = Criteria {
            min_displacement: Some(-1.0),
            min_velocity: Some(f64::NAN),
            acceleration_limit_g: Some(0.0),
            element_length: Some(1e-6),
            ..Default::default()
        };
        let p = pointers(&bad, &criteria);
        for want in [
            "/scan/to",
            "/scan/step",
            "/criteria/min_displacement",
            "/criteria/min_velocity",
            "/criteria/acceleration_limit_g",
            "/criteria/element_length",
        ] {
            assert!(p.iter().any(|x| x == want), "missing {want} in {p:?}");
        }
        let nan = Scan::Range {
            from: f64::NAN,
            to: f64::INFINITY,
            step: 1.0,
        };
        assert_eq!(
            pointers(&nan, &Criteria::default()),
            ["/scan/from", "/scan/to"]
        );
        let list = Scan::Positions(vec![1.0, 2.0, 3.0, f64::NAN]);
        assert_eq!(pointers(&list, &Criteria::default()), ["/scan/positions/3"]);
        assert_eq!(
            pointers(&Scan::Positions(vec![]), &Criteria::default()),
            ["/scan/positions"]
        );
        let too_many = Scan::Range {
            from: 0.0,
            to: 5000.0,
            step: 1.0,
        };
        let v = too_many.validate(&case);
        assert_eq!(v.len(), 1);
        assert!(v[0].message.contains("5000"), "{}", v[0].message);
        let at_limit = Scan::Range {
            from: 0.0,
            to: 4999.0,
            step: 1.0,
        };
        assert!(at_limit.validate(&case).is_empty());
        assert_eq!(at_limit.positions().len(), MAX_CANDIDATES);
        let v = Scan::Positions(vec![1.0; MAX_CANDIDATES + 1]).validate(&case);
        assert!(v[0].message.contains("5000"), "{}", v[0].message);
        let both = Criteria {
            min_displacement: Some(1e-3),
            min_velocity: Some(0.1),
            ..Default::default()
        };
        assert_eq!(both.validate(&case).len(), 1);
        // Placement needs the wave model and a tool.
        let mut spec = baseline();
        spec.model.paper = true;
        spec.model.bar = Some(crate::engine::case::BarSpec {
            length: 457.2,
            ..Default::default()
        });
        spec.model.fitting_stiffness = Some(1e9);
        let paper = spec.validate().unwrap();
        let ok = Scan::Positions(vec![100.0]);
        let p: Vec<String> = ok.validate(&paper).into_iter().map(|v| v.pointer).collect();
        assert_eq!(p, ["/model/type"]);
        let mut toolless = case.clone();
        toolless.components[toolless.aot_index].kind = ComponentKind::Pipe;
        let p: Vec<String> = ok
            .validate(&toolless)
            .into_iter()
            .map(|v| v.pointer)
            .collect();
        assert_eq!(p, ["/string"]);
        assert!(moved_case(&toolless, 100.0).is_err());
    }

    #[test]
    fn the_crossing_fraction_is_exact_for_a_linear_amplitude() {
        assert!((fraction_at_or_above(0.0, 2.0, 0.5) - 0.75).abs() < 1e-15);
        assert!((fraction_at_or_above(2.0, 0.0, 0.5) - 0.75).abs() < 1e-15);
        assert!((fraction_at_or_above(1.0, 1.0, 0.5) - 1.0).abs() < 1e-15);
        assert!(fraction_at_or_above(0.1, 0.2, 0.5).abs() < 1e-15);
        assert!((fraction_at_or_above(0.5, 0.0, 0.5)).abs() < 1e-15);
    }

    #[test]
    fn the_bracketing_frequencies_match_the_full_mode_list() {
        let case = base();
        let f = case.aot.frequency;
        let all = response::string_frequencies(&case, 2.0 * f).expect("listed");
        let counter = ModeCounter::new(&case, case.wave_options().excitation);
        let (lo, hi) = neighbouring_frequencies(&counter, f);
        let (lo, hi) = (lo.unwrap(), hi.unwrap());
        let want_lo = all.iter().copied().filter(|&x| x < f).fold(0.0, f64::max);
        let want_hi = all.iter().copied().find(|&x| x >= f).unwrap();
        assert!((lo - want_lo).abs() < 2e-6 * want_lo, "{lo} vs {want_lo}");
        assert!((hi - want_hi).abs() < 2e-6 * want_hi, "{hi} vs {want_hi}");
        // Between roots at several frequencies.
        for g in [0.1, 0.5, 3.0, 25.0] {
            let all = response::string_frequencies(&case, 4.0 * g + 5.0).expect("listed");
            let (lo, hi) = neighbouring_frequencies(&counter, g);
            let want_lo = all.iter().copied().rfind(|&x| x < g);
            let want_hi = all.iter().copied().find(|&x| x >= g);
            match (lo, want_lo) {
                (Some(a), Some(b)) => assert!((a - b).abs() < 2e-6 * b, "{g}: {a} vs {b}"),
                (a, b) => assert!(a.is_none() && b.is_none(), "{g}: {a:?} vs {b:?}"),
            }
            let (a, b) = (hi.unwrap(), want_hi.unwrap());
            assert!((a - b).abs() < 2e-6 * b, "{g}: {a} vs {b}");
        }
        // On a root itself (to the last bits, either side may hold it): the nearest is it.
        let (lo, hi) = neighbouring_frequencies(&counter, want_hi);
        let nearest = [lo.unwrap(), hi.unwrap()]
            .into_iter()
            .min_by(|a, b| (a - want_hi).abs().total_cmp(&(b - want_hi).abs()))
            .unwrap();
        assert!((nearest - want_hi).abs() < 2e-6 * want_hi);
    }

    /// The test's own evaluation of a candidate straight from the engine: feasibility
    /// and score.
    fn brute_force(case: &Case, h: f64, p: f64, threshold: f64) -> Option<(f64, f64)> {
        let m = moved_case(case, p).ok()?;
        let opts = WaveOptions {
            element_length: h,
            ..m.wave_options()
        };
        let sol = wave::solve(&m, &opts, None).ok()?;
        let w2g = sol.omega * sol.omega / G;
        let mut length = 0.0;
        for (i, link) in sol.chain.links.iter().enumerate() {
            let (a, b) = (sol.u[i].norm(), sol.u[i + 1].norm());
            if let Link::Bar(bar) = link {
                let (lo, hi) = (a.min(b), a.max(b));
                length += if lo >= threshold {
                    bar.h
                } else if hi < threshold {
                    0.0
                } else {
                    bar.h * (hi - threshold) / (hi - lo)
                };
                let c = &m.components[bar.comp];
                if c.sensitive && w2g * hi > c.acceleration_limit_g.unwrap() {
                    return None;
                }
            }
        }
        Some((length, sol.u[0].norm()))
    }

    #[test]
    fn the_best_is_the_argmax_of_a_brute_force_scan_and_the_curve_is_real() {
        let case = base();
        let scan_spec = Scan::Range {
            from: 0.0,
            to: 1500.0,
            step: 25.0,
        };
        let criteria = Criteria::default();
        assert!(scan_spec.validate(&case).is_empty());
        let out = scan_with(&case, &scan_spec, &criteria, 2, None);
        assert!(!out.cancelled);
        assert!((out.element_length - DEFAULT_SCAN_ELEMENT_LENGTH).abs() < 1e-12);
        let positions = scan_spec.positions();
        assert_eq!(out.candidates.len(), positions.len());
        let mut want: Option<(usize, f64, f64)> = None;
        for (i, (&p, c)) in positions.iter().zip(&out.candidates).enumerate() {
            assert!((c.position - p).abs() < 1e-12);
            for x in [c.effective_length, c.bit_displacement, c.score] {
                assert!(x.is_finite());
            }
            assert!(c.max_sensitive_acceleration_g.is_some_and(f64::is_finite) || !c.feasible);
            let bf = brute_force(&case, out.element_length, p, DEFAULT_MIN_DISPLACEMENT);
            assert_eq!(bf.is_some(), c.feasible, "feasibility at {p}: {c:?}");
            assert_eq!(c.feasible, c.reason.is_none());
            if let Some((len, bit)) = bf {
                assert!(
                    (len - c.effective_length).abs() < 1e-9 * len.max(1.0),
                    "{p}"
                );
                assert!((bit - c.bit_displacement).abs() < 1e-12, "{p}");
                if want.is_none_or(|(_, l, b)| len.total_cmp(&l).then(bit.total_cmp(&b)).is_gt()) {
                    want = Some((i, len, bit));
                }
            } else {
                assert!(c.score.abs() < 1e-300);
            }
        }
        let best = out.best.expect("a feasible candidate");
        assert_eq!(best, want.unwrap().0);
        assert!(out.candidates[best].feasible);
        // A non-trivial curve: the effective length varies along the scan.
        let feasible: Vec<f64> = out
            .candidates
            .iter()
            .filter(|c| c.feasible)
            .map(|c| c.effective_length)
            .collect();
        let (lo, hi) = feasible
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        assert!(feasible.len() > 40, "{}", feasible.len());
        assert!(hi > 1.2 * lo && lo > 0.0, "{lo}..{hi}");
        // The best profile is a plain response of the best candidate's case.
        let profile = out.best_profile.as_ref().expect("profile");
        let plain = response::solve(&moved_case(&case, positions[best]).unwrap()).unwrap();
        assert_eq!(profile.stations.len(), plain.stations.len());
        let rel = (profile.stations[0].displacement() - plain.stations[0].displacement()).abs();
        assert!(rel < 1e-12);
        // Infeasible candidates never win, and the unhostable ones say why.
        let inside_bit = &out.candidates[0];
        assert!(!inside_bit.feasible && inside_bit.reason.is_some());
        // Thread count does not change a single figure.
        let one = scan_with(&case, &scan_spec, &criteria, 1, None);
        assert_eq!(one.candidates, out.candidates);
    }

    #[test]
    fn at_the_papers_own_position_the_figures_equal_a_plain_response() {
        let case = with_mesh(base(), 10.0);
        let out = scan(
            &case,
            &Scan::Positions(vec![case.aot.position]),
            &Criteria::default(),
        );
        let c = &out.candidates[0];
        assert!(c.feasible, "{c:?}");
        assert!(c.converged);
        let plain = response::solve(&case).unwrap();
        let at_bit = plain.stations[0].displacement();
        assert!(plain.stations[0].distance_from_bit.abs() < 1e-12);
        assert!(
            (c.bit_displacement - at_bit).abs() <= 1e-9 * at_bit,
            "{} vs {at_bit}",
            c.bit_displacement
        );
        // The dense maximum over the sensitive components bounds the profile's stations
        // in them (every 10 m plus every boundary) and is close to it: the mesh nodes
        // inside the 18 m NMDC are not stations.
        let w2g = plain.omega * plain.omega / G;
        let station_max = plain
            .stations
            .iter()
            .filter(|s| s.component.is_some_and(|i| case.components[i].sensitive))
            .map(|s| s.displacement() * w2g)
            .fold(0.0, f64::max);
        let dense = c.max_sensitive_acceleration_g.unwrap();
        assert!(
            dense >= station_max * (1.0 - 1e-9),
            "{dense} < {station_max}"
        );
        assert!(dense <= station_max * 1.05, "{dense} vs {station_max}");
        // The nearest natural frequency is the profile's own nearest one.
        let f = case.aot.frequency;
        let want = plain
            .natural_frequencies
            .iter()
            .copied()
            .min_by(|a, b| (a - f).abs().total_cmp(&(b - f).abs()))
            .unwrap();
        let got = c.nearest_natural_frequency.unwrap();
        assert!((got - want).abs() < 2e-6 * want, "{got} vs {want}");
        assert!((c.frequency_margin.unwrap() - (f - want).abs() / want).abs() < 1e-5);
        // The best profile is that very response.
        let profile = out.best_profile.unwrap();
        assert!((profile.stations[0].displacement() - at_bit).abs() <= 1e-12 * at_bit);
    }

    #[test]
    fn a_sensitive_component_over_its_limit_makes_the_candidate_infeasible() {
        let case = base();
        let scan_spec = Scan::Range {
            from: 40.0,
            to: 1000.0,
            step: 40.0,
        };
        let open = scan_with(&case, &scan_spec, &Criteria::default(), 2, None);
        let worst = open
            .candidates
            .iter()
            .filter_map(|c| c.max_sensitive_acceleration_g)
            .fold(0.0, f64::max);
        assert!(worst > 0.0);
        // A limit below every candidate's peak: nothing is feasible, and none is best.
        let strict = Criteria {
            acceleration_limit_g: Some(1e-6),
            ..Default::default()
        };
        let out = scan_with(&case, &scan_spec, &strict, 2, None);
        assert!(out.best.is_none() && out.best_profile.is_none());
        for c in &out.candidates {
            assert!(!c.feasible);
            assert!(c.score.abs() < 1e-300);
        }
        let solved: Vec<&Candidate> = out.candidates.iter().filter(|c| c.converged).collect();
        assert!(!solved.is_empty());
        for c in solved {
            assert!(
                c.reason.as_deref().unwrap().starts_with(OVER_LIMIT),
                "{c:?}"
            );
            assert!(c.effective_length > 0.0, "figures are still reported");
        }
        // A per-component limit: the motor alone, just under the median candidate's
        // motor peak, rules out some candidates but not others.
        let mut peaks: Vec<f64> = open
            .candidates
            .iter()
            .filter(|c| c.feasible)
            .map(|c| c.max_sensitive_acceleration_g.unwrap())
            .collect();
        peaks.sort_by(f64::total_cmp);
        let mut tight = case.clone();
        let limit = peaks[peaks.len() / 2];
        for c in &mut tight.components {
            if c.sensitive {
                c.acceleration_limit_g = Some(limit);
            }
        }
        let out = scan_with(&tight, &scan_spec, &Criteria::default(), 2, None);
        let mut some_out = false;
        for (a, b) in open.candidates.iter().zip(&out.candidates) {
            if let Some(g) = a.max_sensitive_acceleration_g.filter(|_| a.feasible) {
                assert_eq!(b.feasible, g <= limit, "{b:?}");
                some_out |= !b.feasible;
            }
        }
        assert!(some_out);
        let best = out.best.unwrap();
        assert!(out.candidates[best].feasible);
        assert!(out.candidates[best].max_sensitive_acceleration_g.unwrap() <= limit);
    }

    #[test]
    fn infeasible_candidates_are_reported_and_never_best() {
        let mut spec = baseline();
        spec.string[5].kind = KindSpec::Spring;
        spec.string[5].stiffness = Some(1e9);
        let case = spec.validate().unwrap();
        let l = case.length();
        let offset = case.aot.position - case.components[case.aot_index].start;
        let positions = vec![0.1 + offset, 29.0 + offset, l - 1.0, 300.0, -5.0];
        let out = scan_with(
            &case,
            &Scan::Positions(positions),
            &Criteria::default(),
            2,
            None,
        );
        let reasons: Vec<String> = out
            .candidates
            .iter()
            .map(|c| c.reason.clone().unwrap_or_default())
            .collect();
        assert!(reasons[0].contains("bit"), "{reasons:?}");
        assert!(reasons[1].contains("spring"), "{reasons:?}");
        assert!(reasons[2].contains("past the top"), "{reasons:?}");
        assert!(reasons[4].contains("off the string"), "{reasons:?}");
        assert_eq!(out.best, Some(3));
        for c in &out.candidates {
            assert!(c.effective_length.is_finite() && c.score.is_finite());
        }
    }

    #[test]
    fn a_velocity_criterion_is_the_displacement_criterion_at_v_over_omega() {
        let case = base();
        let omega = case.aot.omega();
        let s = Scan::Positions(vec![400.0]);
        let by_u = scan_with(
            &case,
            &s,
            &Criteria {
                min_displacement: Some(2e-3),
                ..Default::default()
            },
            1,
            None,
        );
        let by_v = scan_with(
            &case,
            &s,
            &Criteria {
                min_velocity: Some(2e-3 * omega),
                ..Default::default()
            },
            1,
            None,
        );
        let (a, b) = (&by_u.candidates[0], &by_v.candidates[0]);
        assert!((a.effective_length - b.effective_length).abs() < 1e-9 * a.effective_length);
        // A lower threshold counts more string.
        let low = scan_with(
            &case,
            &s,
            &Criteria {
                min_displacement: Some(0.5e-3),
                ..Default::default()
            },
            1,
            None,
        );
        assert!(low.candidates[0].effective_length > a.effective_length);
    }

    #[test]
    fn a_cancelled_scan_returns_what_it_has_with_a_warning() {
        let case = base();
        let stop = AtomicBool::new(true);
        let s = Scan::Range {
            from: 100.0,
            to: 500.0,
            step: 100.0,
        };
        let out = scan_with(&case, &s, &Criteria::default(), 2, Some(&stop));
        assert!(out.cancelled);
        assert_eq!(out.candidates.len(), 5);
        assert!(out.candidates.iter().all(|c| !c.feasible));
        assert!(out.best.is_none() && out.best_profile.is_none());
        assert!(out.warnings.iter().any(|w| w.starts_with("cancelled")));
        let go = AtomicBool::new(false);
        let out = scan_with(&case, &s, &Criteria::default(), 2, Some(&go));
        assert!(!out.cancelled && out.best.is_some());
    }

    #[test]
    fn a_tool_at_the_bottom_of_the_case_may_move_and_come_back() {
        // physics.md's closed-form case: the AOT is the bottom-most component, so there
        // is no bit to keep it above.
        let case = crate::engine::case::samples::uniform(1000.0, 0.2)
            .validate()
            .unwrap();
        let back = moved_case(&case, case.aot.position).unwrap();
        assert_eq!(back.aot_index, 0);
        let up = moved_case(&case, 500.0).unwrap();
        assert_eq!(up.aot_index, 1);
        assert_eq!(up.components.len(), 3);
        check_moved(&case, &up).unwrap();
        let out = scan_with(
            &case,
            &Scan::Range {
                from: 0.5,
                to: 999.5,
                step: 111.0,
            },
            &Criteria::default(),
            2,
            None,
        );
        assert!(out.candidates.iter().all(|c| c.feasible), "{out:?}");
        assert!(
            out.candidates
                .iter()
                .all(|c| c.max_sensitive_acceleration_g.is_none())
        );
    }

    #[test]
    fn an_undamped_string_gives_finite_figures_or_names_the_resonance() {
        let mut spec = baseline();
        spec.well.friction_factor = 0.0;
        let case = spec.validate().unwrap();
        assert!(!case.is_damped());
        let out = scan_with(
            &case,
            &Scan::Range {
                from: 40.0,
                to: 4000.0,
                step: 180.0,
            },
            &Criteria::default(),
            2,
            None,
        );
        for c in &out.candidates {
            for x in [c.effective_length, c.bit_displacement, c.score] {
                assert!(x.is_finite(), "{c:?}");
            }
            assert!(c.nearest_natural_frequency.is_some_and(f64::is_finite));
            if let Some(r) = &c.reason {
                assert!(r.contains("resonance") || r.starts_with(OVER_LIMIT), "{r}");
            }
        }
    }

    /// Wall time of 50, 500 and 5000 candidates on the baseline (release, 2 threads):
    /// `cargo test --release --lib engine::placement -- --ignored --nocapture`.
    #[test]
    #[ignore = "timing"]
    fn timing_on_the_baseline() {
        let case = base();
        let threads = std::thread::available_parallelism().map_or(1, usize::from);
        for n in [50usize, 500, 5000] {
            let l = case.length();
            let step = (l - 40.0) / n as f64;
            let s = Scan::Range {
                from: 30.0,
                to: 30.0 + step * (n as f64 - 0.5),
                step,
            };
            assert_eq!(s.positions().len(), n);
            let t0 = std::time::Instant::now();
            let out = scan(&case, &s, &Criteria::default());
            let dt = t0.elapsed();
            let feasible = out.candidates.iter().filter(|c| c.feasible).count();
            println!(
                "{n} candidates, {threads} threads: {:.1} ms ({:.3} ms per candidate), {feasible} feasible, best at {:?} m",
                dt.as_secs_f64() * 1e3,
                dt.as_secs_f64() * 1e3 / n as f64,
                out.best.map(|b| out.candidates[b].position)
            );
        }
    }
}
