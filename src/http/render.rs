//! CSV and SVG renderings of profiles, sweeps and placement scans.
//!
//! Pure functions from engine results to strings, for the HTTP layer's content
//! negotiation (`Accept: text/csv`, `Accept: image/svg+xml`). Every value is converted
//! to the request's unit system.
//!
//! - CSV follows RFC 4180: header row first, `,` separators, LF line endings, fields
//!   with commas, quotes, line breaks or edge spaces quoted with `"` and inner quotes
//!   doubled. Numbers round-trip exactly (shortest representation, exponent form only
//!   for very small or very large magnitudes); a non-finite value is written as `0`.
//! - SVG is self-contained (no scripts, no external references, no `id`s, so several
//!   charts can be inlined in one page), 900 px wide and 560 px high for one or two
//!   panels, with every coordinate inside the `viewBox`. Text is XML-escaped and
//!   characters XML 1.0 forbids are replaced by U+FFFD.
//!
//! [`line_chart`] and [`csv_table`] are the generic layers the specific renderings are
//! built on; a placement plot is one [`line_chart`] call.

use std::borrow::Cow;
use std::fmt::Write as _;

use crate::engine::case::Case;
use crate::engine::placement::{Placement, RankBy};
use crate::engine::response::{Profile, Side, TimeProfile};
use crate::engine::sweep::Sweep;
use crate::engine::units::{Quantity, UnitSystem};

// ---------------------------------------------------------------------------------------
// CSV
// ---------------------------------------------------------------------------------------

/// A CSV document (RFC 4180, LF line endings): `header` then `rows`, each field quoted
/// only when it must be (it contains `,`, `"`, CR or LF, starts or ends with a space, or
/// is the only field of its row and empty, so that the row is not a blank line).
pub fn csv_table(header: &[String], rows: &[Vec<String>]) -> String {
    let mut out = String::new();
    push_csv_row(&mut out, header);
    for row in rows {
        push_csv_row(&mut out, row);
    }
    out
}

fn push_csv_row(out: &mut String, fields: &[String]) {
    if let [only] = fields
        && only.is_empty()
    {
        out.push_str("\"\"\n");
        return;
    }
    for (i, f) in fields.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        out.push_str(&csv_field(f));
    }
    out.push('\n');
}

fn csv_field(f: &str) -> Cow<'_, str> {
    let needs = f.contains([',', '"', '\n', '\r']) || f.starts_with(' ') || f.ends_with(' ');
    if needs {
        Cow::Owned(format!("\"{}\"", f.replace('"', "\"\"")))
    } else {
        Cow::Borrowed(f)
    }
}

/// A number for CSV: exact round trip, compact. Plain decimal for magnitudes in
/// [1e-4, 1e15), exponent form (`1.25e-7`) outside; `0` for zero, −0 and non-finite.
fn csv_num(v: f64) -> String {
    if !v.is_finite() || v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn side_name(side: Option<Side>) -> &'static str {
    match side {
        Some(Side::Below) => "below",
        Some(Side::Above) => "above",
        None => "",
    }
}

fn component_name(case: &Case, index: Option<usize>) -> String {
    match index {
        None => "paper bar".into(),
        Some(i) => case
            .components
            .get(i)
            .map_or_else(|| format!("component {i}"), |c| c.name.clone()),
    }
}

/// The profile as CSV, one row per station from the bit up, in `units`:
/// `distance_from_bit [ft],distance_from_tool [ft],component,side,displacement [in],`
/// `phase [deg],velocity [ft/s],acceleration [ft/s2],acceleration_g [g],axial_force [lbf],`
/// `static_tension [lbf],normal_force [lbf/ft]` (field units; SI uses m, m, m, m/s,
/// m/s2, N, N, N/m). `component` is the component's name (`paper bar` for the paper
/// model's abstract bar), `side` is `below`, `above` or empty; the static columns are
/// empty where the model has none (the paper model).
pub fn profile_csv(case: &Case, profile: &Profile, units: UnitSystem) -> String {
    let (header, rows) = profile_table(case, profile, units);
    csv_table(&header, &rows)
}

/// A time-domain profile as CSV: the columns of [`profile_csv`] (first harmonic), then
/// `peak_displacement [in]` (half peak-to-peak), `mean_displacement [in]`,
/// `peak_velocity [ft/s]`, and with the comparison `wave_displacement [in]` and
/// `difference [in]` (time domain − wave) (field units; SI m, m/s).
pub fn time_profile_csv(case: &Case, tp: &TimeProfile, units: UnitSystem) -> String {
    use Quantity::*;
    let (mut header, mut rows) = profile_table(case, &tp.profile, units);
    header.push(format!(
        "peak_displacement [{}]",
        Displacement.symbol(units)
    ));
    header.push(format!(
        "mean_displacement [{}]",
        Displacement.symbol(units)
    ));
    header.push(format!("peak_velocity [{}]", Velocity.symbol(units)));
    if tp.comparison.is_some() {
        header.push(format!(
            "wave_displacement [{}]",
            Displacement.symbol(units)
        ));
        header.push(format!("difference [{}]", Displacement.symbol(units)));
    }
    for (i, (row, st)) in rows.iter_mut().zip(&tp.td.stations).enumerate() {
        row.push(csv_num(units.from_si(Displacement, st.half_peak_to_peak)));
        row.push(csv_num(units.from_si(Displacement, st.mean)));
        row.push(csv_num(units.from_si(Velocity, st.peak_velocity)));
        if let Some(c) = &tp.comparison {
            let d = &c.stations[i];
            row.push(csv_num(units.from_si(Displacement, d.wave)));
            row.push(csv_num(units.from_si(Displacement, d.difference)));
        }
    }
    csv_table(&header, &rows)
}

/// Header and rows of [`profile_csv`].
fn profile_table(
    case: &Case,
    profile: &Profile,
    units: UnitSystem,
) -> (Vec<String>, Vec<Vec<String>>) {
    use Quantity::*;
    let header = vec![
        format!("distance_from_bit [{}]", Length.symbol(units)),
        format!("distance_from_tool [{}]", Length.symbol(units)),
        "component".to_string(),
        "side".to_string(),
        format!("displacement [{}]", Displacement.symbol(units)),
        "phase [deg]".to_string(),
        format!("velocity [{}]", Velocity.symbol(units)),
        format!("acceleration [{}]", Acceleration.symbol(units)),
        "acceleration_g [g]".to_string(),
        format!("axial_force [{}]", Force.symbol(units)),
        format!("static_tension [{}]", Force.symbol(units)),
        format!("normal_force [{}]", ForcePerLength.symbol(units)),
    ];
    let w = profile.omega;
    let optional = |v: Option<f64>, q: Quantity| {
        v.map_or_else(String::new, |v| csv_num(units.from_si(q, v) + 0.0))
    };
    let tensions = profile.static_tensions();
    let rows: Vec<Vec<String>> = profile
        .stations
        .iter()
        .enumerate()
        .map(|(i, s)| {
            vec![
                csv_num(units.from_si(Length, s.distance_from_bit)),
                csv_num(units.from_si(Length, s.distance_from_tool)),
                component_name(case, s.component),
                side_name(s.side).to_string(),
                csv_num(units.from_si(Displacement, s.displacement())),
                csv_num(s.phase_deg()),
                csv_num(units.from_si(Velocity, s.velocity(w))),
                csv_num(units.from_si(Acceleration, s.acceleration(w))),
                csv_num(s.acceleration_g(w)),
                csv_num(units.from_si(Force, s.axial_force())),
                optional(tensions.as_ref().map(|t| t[i]), Force),
                optional(profile.normal_force(case, s), ForcePerLength),
            ]
        })
        .collect();
    (header, rows)
}

/// The sweep as CSV, one row per solved frequency, in `units`:
/// `frequency [Hz],pressure_drop [psi],delta [in],displacement@1234.5 ft [in],...` (field
/// units; SI uses Pa, m, `displacement@376.28 m [m]`): the pressure drop used, the
/// tool's δ at it, then the displacement amplitude at each station of `observe`
/// (distances from the bit, m, as given to the sweep), named by its distance from the
/// bit in the length unit, with the amplitude unit in brackets. A value the sweep did
/// not report is an empty field.
pub fn sweep_csv(sweep: &Sweep, observe: &[f64], units: UnitSystem) -> String {
    use Quantity::*;
    let mut header = vec![
        "frequency [Hz]".to_string(),
        format!("pressure_drop [{}]", Pressure.symbol(units)),
        format!("delta [{}]", Displacement.symbol(units)),
    ];
    for &s in observe {
        header.push(format!(
            "displacement@{} {} [{}]",
            fmt_sig(units.from_si(Length, s), 10),
            Length.symbol(units),
            Displacement.symbol(units)
        ));
    }
    let rows: Vec<Vec<String>> = sweep
        .points
        .iter()
        .map(|p| {
            let mut row = vec![
                csv_num(p.frequency),
                csv_num(units.from_si(Pressure, p.pressure_drop)),
                csv_num(units.from_si(Displacement, p.delta)),
            ];
            row.extend((0..observe.len()).map(|i| {
                p.values.get(i).map_or_else(String::new, |u| {
                    csv_num(units.from_si(Displacement, u.norm()))
                })
            }));
            row
        })
        .collect();
    csv_table(&header, &rows)
}

/// The placement scan as CSV, one row per candidate in scan order: position, feasible,
/// effective length, bit displacement, worst sensitive acceleration (empty when none is
/// sensitive), nearest natural frequency and margin, score (a length, or a force under
/// `rank_by: delivered_wob`), with a weight transfer the delivered WOB with and without
/// the tool, and the reason.
pub fn placement_csv(placement: &Placement, units: UnitSystem) -> String {
    use Quantity::*;
    // The score is a length, or a force when the candidates are ranked by delivered WOB.
    let score_unit = match placement.rank_by {
        RankBy::EffectiveLength => Length,
        RankBy::DeliveredWob => Force,
    };
    // With a weight transfer, two more columns (before the reason).
    let wob = placement
        .candidates
        .iter()
        .any(|c| c.delivered_wob.is_some());
    let mut header = vec![
        format!("position [{}]", Length.symbol(units)),
        "feasible".to_string(),
        format!("effective_length [{}]", Length.symbol(units)),
        format!("bit_displacement [{}]", Displacement.symbol(units)),
        "max_sensitive_acceleration_g [g]".to_string(),
        "nearest_natural_frequency [Hz]".to_string(),
        "frequency_margin [1]".to_string(),
        format!("score [{}]", score_unit.symbol(units)),
    ];
    if wob {
        header.push(format!("delivered_wob [{}]", Force.symbol(units)));
        header.push(format!("wob_without_aot [{}]", Force.symbol(units)));
    }
    header.push("reason".to_string());
    let opt = |v: Option<f64>| v.map_or_else(String::new, csv_num);
    let rows: Vec<Vec<String>> = placement
        .candidates
        .iter()
        .map(|c| {
            let mut row = vec![
                csv_num(units.from_si(Length, c.position)),
                c.feasible.to_string(),
                csv_num(units.from_si(Length, c.effective_length)),
                csv_num(units.from_si(Displacement, c.bit_displacement)),
                opt(c.max_sensitive_acceleration_g),
                opt(c.nearest_natural_frequency),
                opt(c.frequency_margin),
                csv_num(units.from_si(score_unit, c.score)),
            ];
            if wob {
                row.push(opt(c.delivered_wob.map(|w| units.from_si(Force, w))));
                row.push(opt(c.wob_without_aot.map(|w| units.from_si(Force, w))));
            }
            row.push(c.reason.clone().unwrap_or_default());
            row
        })
        .collect();
    csv_table(&header, &rows)
}

/// The placement scan as an SVG chart: effective length (feasible candidates) above the
/// worst sensitive acceleration in g with the acceleration limits, both against the
/// tool position; the best candidate is a dashed vertical line labelled `best`.
pub fn placement_svg(case: &Case, placement: &Placement, units: UnitSystem) -> String {
    use Quantity::*;
    let x = |m: f64| units.from_si(Length, m);
    let feasible: Vec<(f64, f64)> = placement
        .candidates
        .iter()
        .filter(|c| c.feasible)
        .map(|c| (x(c.position), x(c.effective_length)))
        .collect();
    let all: Vec<(f64, f64)> = placement
        .candidates
        .iter()
        .filter(|c| {
            c.reason
                .as_deref()
                .is_none_or(|r| !r.contains("cannot host"))
        })
        .map(|c| (x(c.position), x(c.effective_length)))
        .collect();
    let accel: Vec<(f64, f64)> = placement
        .candidates
        .iter()
        .filter_map(|c| c.max_sensitive_acceleration_g.map(|g| (x(c.position), g)))
        .collect();
    let mut limits: Vec<f64> = case
        .components
        .iter()
        .filter(|c| c.sensitive)
        .filter_map(|c| c.acceleration_limit_g)
        .collect();
    limits.sort_by(f64::total_cmp);
    limits.dedup();
    let mut vlines = Vec::new();
    if let Some(b) = placement.best {
        vlines.push((x(placement.candidates[b].position), "best".to_string()));
    }
    let len = Length.symbol(units);
    let mut panels = vec![Panel {
        y_label: format!("effective length [{len}]"),
        series: vec![
            Series {
                name: "all solved".into(),
                points: all,
                dashed: true,
            },
            Series {
                name: "feasible".into(),
                points: feasible,
                dashed: false,
            },
        ],
        hlines: vec![],
    }];
    if !accel.is_empty() {
        panels.push(Panel {
            y_label: "sensitive acceleration [g]".into(),
            series: vec![Series {
                name: "worst sensitive component".into(),
                points: accel,
                dashed: false,
            }],
            hlines: limits
                .iter()
                .map(|&g| (g, format!("limit {g} g")))
                .collect(),
        });
    }
    line_chart(&Chart {
        title: format!(
            "Placement scan — {} Hz, {} candidates",
            fmt_sig(case.aot.frequency, 4),
            placement.candidates.len()
        ),
        x_label: format!("tool position from the bit [{len}]"),
        panels,
        vlines,
        bands: vec![],
    })
}

// ---------------------------------------------------------------------------------------
// Specific charts
// ---------------------------------------------------------------------------------------

/// Displacement for charts: mm in SI (metres are unreadable), inches in field units.
fn chart_displacement(units: UnitSystem) -> (fn(f64) -> f64, &'static str) {
    match units {
        UnitSystem::Si => (|m| m * 1e3, "mm"),
        UnitSystem::Field => (
            |m| UnitSystem::Field.from_si(Quantity::Displacement, m),
            "in",
        ),
    }
}

/// Pressure for charts: MPa in SI, psi in field units.
fn chart_pressure(units: UnitSystem) -> (fn(f64) -> f64, &'static str) {
    match units {
        UnitSystem::Si => (|pa| pa * 1e-6, "MPa"),
        UnitSystem::Field => (
            |pa| UnitSystem::Field.from_si(Quantity::Pressure, pa),
            "psi",
        ),
    }
}

/// The profile as an SVG chart: displacement amplitude (mm in SI, in in field units)
/// above acceleration amplitude in g, both against the distance from the bit in the
/// length unit. The excitation point is a dashed vertical line labelled `AOT`;
/// sensitive components within the plotted range are shaded bands labelled with their
/// names, and their acceleration limits are dashed horizontal lines in the lower panel.
/// Stations sharing a distance (the two sides of a jump) draw the jump vertically.
pub fn profile_svg(case: &Case, profile: &Profile, units: UnitSystem) -> String {
    line_chart(&profile_chart(case, profile, units))
}

/// A time-domain profile as an SVG chart: [`profile_svg`] of the first harmonic, titled
/// as the time domain; in comparison mode the wave model's amplitude is a dashed second
/// line in the displacement panel, with a legend.
pub fn time_profile_svg(case: &Case, tp: &TimeProfile, units: UnitSystem) -> String {
    let (disp, _) = chart_displacement(units);
    let mut chart = profile_chart(case, &tp.profile, units);
    chart.title =
        chart
            .title
            .replacen("Axial vibration profile", "Axial vibration, time domain", 1);
    if let Some(c) = &tp.comparison {
        let wave: Vec<(f64, f64)> = c
            .stations
            .iter()
            .map(|d| {
                (
                    units.from_si(Quantity::Length, d.distance_from_bit),
                    disp(d.wave),
                )
            })
            .collect();
        let panel = &mut chart.panels[0];
        panel.series[0].name = "time domain (first harmonic)".into();
        panel.series.push(Series {
            name: "wave model".into(),
            points: wave,
            dashed: true,
        });
    }
    line_chart(&chart)
}

/// The chart of [`profile_svg`].
fn profile_chart(case: &Case, profile: &Profile, units: UnitSystem) -> Chart {
    let (disp, disp_unit) = chart_displacement(units);
    let len_unit = Quantity::Length.symbol(units);
    let x = |s: f64| units.from_si(Quantity::Length, s);
    let w = profile.omega;
    let displacement: Vec<(f64, f64)> = profile
        .stations
        .iter()
        .map(|s| (x(s.distance_from_bit), disp(s.displacement())))
        .collect();
    let acceleration: Vec<(f64, f64)> = profile
        .stations
        .iter()
        .map(|s| (x(s.distance_from_bit), s.acceleration_g(w)))
        .collect();

    // Sensitive components overlapping the stations' range (the paper model only sees
    // the bar above the tool).
    let (lo, hi) = profile
        .stations
        .iter()
        .map(|s| s.distance_from_bit)
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let shown: Vec<_> = case
        .components
        .iter()
        .filter(|c| c.sensitive && c.end() >= lo && c.start <= hi)
        .collect();
    let bands = shown
        .iter()
        .map(|c| (x(c.start), x(c.end()), c.name.clone()))
        .collect();

    let mut limits: Vec<(f64, &str)> = shown
        .iter()
        .filter_map(|c| {
            c.acceleration_limit_g
                .filter(|g| g.is_finite())
                .map(|g| (g, c.name.as_str()))
        })
        .collect();
    limits.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut hlines: Vec<(f64, String)> = Vec::new();
    let mut i = 0;
    while i < limits.len() {
        let g = limits[i].0;
        let mut names = Vec::new();
        while i < limits.len() && (limits[i].0 - g).abs() <= 1e-12 * g.abs() {
            names.push(limits[i].1);
            i += 1;
        }
        hlines.push((
            g,
            truncate(
                &format!("limit {} g: {}", fmt_sig(g, 4), names.join(", ")),
                60,
            ),
        ));
    }

    let title = format!(
        "Axial vibration profile — {} Hz, δ = {} {disp_unit}",
        fmt_sig(profile.excitation.frequency, 4),
        fmt_sig(disp(profile.excitation.displacement), 3)
    );
    Chart {
        title,
        x_label: format!("distance from the bit [{len_unit}]"),
        panels: vec![
            Panel {
                y_label: format!("displacement amplitude [{disp_unit}]"),
                series: vec![Series {
                    name: String::new(),
                    points: displacement,
                    dashed: false,
                }],
                hlines: Vec::new(),
            },
            Panel {
                y_label: "acceleration amplitude [g]".into(),
                series: vec![Series {
                    name: String::new(),
                    points: acceleration,
                    dashed: false,
                }],
                hlines,
            },
        ],
        vlines: vec![(x(profile.excitation.position), "AOT".into())],
        bands,
    }
}

/// The sweep as an SVG chart: displacement amplitude (mm in SI, in in field units)
/// against frequency, one line per station of `observe` (distances from the bit, m, as
/// given to the sweep) with a legend, above the pressure drop used (MPa in SI, psi in
/// field units). The string's natural frequencies are faint dashed vertical lines.
pub fn sweep_svg(sweep: &Sweep, observe: &[f64], units: UnitSystem) -> String {
    let (disp, disp_unit) = chart_displacement(units);
    let (pres, pres_unit) = chart_pressure(units);
    let len_unit = Quantity::Length.symbol(units);
    let series = observe
        .iter()
        .enumerate()
        .map(|(i, &s)| Series {
            name: format!(
                "{} {len_unit} from the bit",
                fmt_sig(units.from_si(Quantity::Length, s), 6)
            ),
            points: sweep
                .points
                .iter()
                .filter_map(|p| p.values.get(i).map(|u| (p.frequency, disp(u.norm()))))
                .collect(),
            dashed: false,
        })
        .collect();
    let pressure = Series {
        name: String::new(),
        points: sweep
            .points
            .iter()
            .map(|p| (p.frequency, pres(p.pressure_drop)))
            .collect(),
        dashed: false,
    };
    let title = match (sweep.points.first(), sweep.points.last()) {
        (Some(a), Some(b)) => format!(
            "Frequency sweep — {}–{} Hz, {} frequencies",
            fmt_sig(a.frequency, 6),
            fmt_sig(b.frequency, 6),
            sweep.points.len()
        ),
        _ => "Frequency sweep — no frequency solved".into(),
    };
    line_chart(&Chart {
        title,
        x_label: "frequency [Hz]".into(),
        panels: vec![
            Panel {
                y_label: format!("displacement amplitude [{disp_unit}]"),
                series,
                hlines: Vec::new(),
            },
            Panel {
                y_label: format!("pressure drop [{pres_unit}]"),
                series: vec![pressure],
                hlines: Vec::new(),
            },
        ],
        vlines: sweep
            .natural_frequencies
            .iter()
            .map(|&f| (f, format!("{} Hz", fmt_sig(f, 4))))
            .collect(),
        bands: Vec::new(),
    })
}

// ---------------------------------------------------------------------------------------
// Generic line chart
// ---------------------------------------------------------------------------------------

/// One line of a panel.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// Legend entry; series with an empty name are left out of the legend.
    pub name: String,
    /// (x, y) in data units, drawn in order (equal consecutive x draw a vertical jump);
    /// non-finite points are skipped.
    pub points: Vec<(f64, f64)>,
    /// Dashed rather than solid.
    pub dashed: bool,
}

/// One panel: its own y axis, all panels sharing the chart's x axis.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Panel {
    /// Y-axis label, with the unit.
    pub y_label: String,
    /// The lines, coloured in order from a fixed palette.
    pub series: Vec<Series>,
    /// Horizontal dashed lines (y, label), e.g. limits; the y range includes them.
    pub hlines: Vec<(f64, String)>,
}

/// A chart of stacked panels sharing one x axis.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Chart {
    /// Title, centred above the panels.
    pub title: String,
    /// X-axis label, with the unit, below the last panel.
    pub x_label: String,
    /// Panels from top to bottom.
    pub panels: Vec<Panel>,
    /// Vertical dashed lines through every panel (x, label), labelled above the first
    /// panel where labels do not overlap; lines outside the x range are left out.
    pub vlines: Vec<(f64, String)>,
    /// Translucent shaded x ranges through every panel (from, to, label), labelled in
    /// the first panel; clipped to the x range.
    pub bands: Vec<(f64, f64, String)>,
}

const WIDTH: f64 = 900.0;
const HEIGHT: f64 = 560.0;
const LEFT: f64 = 84.0;
const RIGHT: f64 = 24.0;
const TOP: f64 = 58.0;
const BOTTOM: f64 = 56.0;
const GAP: f64 = 34.0;
/// Panel height when more than two panels make the chart taller than [`HEIGHT`].
const TALL_PANEL: f64 = 196.0;
/// Rough advance of one character at the 11 px font, for layout.
const CHAR_W: f64 = 6.2;
const PALETTE: [&str; 10] = [
    "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f",
    "#bcbd22", "#17becf",
];
const BAND_PALETTE: [&str; 6] = [
    "#e6a100", "#8e44ad", "#16a085", "#c0392b", "#2c3e50", "#d35400",
];

/// A linear axis: the data range mapped onto a pixel range, with 1-2-5 ticks.
struct Axis {
    lo: f64,
    hi: f64,
    step: f64,
    ticks: Vec<f64>,
    p0: f64,
    p1: f64,
}

impl Axis {
    /// An axis over exactly `[lo, hi]` (padded if degenerate), ticks inside it.
    fn exact(lo: f64, hi: f64, target: f64, p0: f64, p1: f64) -> Axis {
        let (lo, hi) = non_degenerate(lo, hi);
        let step = nice_step(hi - lo, target);
        Axis {
            lo,
            hi,
            step,
            ticks: ticks(lo, hi, step),
            p0,
            p1,
        }
    }

    /// An axis over `[lo, hi]` with a little headroom, widened to whole ticks.
    fn rounded(lo: f64, hi: f64, target: f64, p0: f64, p1: f64) -> Axis {
        let (lo, hi) = non_degenerate(lo, hi);
        let span = hi - lo;
        let (lo, hi) = (
            if lo < 0.0 { lo - 0.04 * span } else { lo },
            if hi > 0.0 { hi + 0.06 * span } else { hi },
        );
        let step = nice_step(hi - lo, target);
        let (lo2, hi2) = ((lo / step).floor() * step, (hi / step).ceil() * step);
        let (lo, hi) = if lo2.is_finite() && hi2.is_finite() && hi2 > lo2 {
            (lo2, hi2)
        } else {
            (lo, hi)
        };
        Axis {
            lo,
            hi,
            step,
            ticks: ticks(lo, hi, step),
            p0,
            p1,
        }
    }

    /// Pixel coordinate of `v`, clamped to the axis.
    fn px(&self, v: f64) -> f64 {
        let t = (v - self.lo) / (self.hi - self.lo);
        let t = if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        };
        self.p0 + t * (self.p1 - self.p0)
    }

    fn contains(&self, v: f64) -> bool {
        let eps = 1e-9 * (self.hi - self.lo);
        v >= self.lo - eps && v <= self.hi + eps
    }

    fn label(&self, v: f64) -> String {
        fmt_tick(v, self.step, self.lo.abs().max(self.hi.abs()))
    }
}

fn non_degenerate(lo: f64, hi: f64) -> (f64, f64) {
    let (lo, hi) = if lo.is_finite() && hi.is_finite() && lo <= hi {
        (lo.max(-1e300), hi.min(1e300))
    } else {
        (0.0, 1.0)
    };
    let scale = lo.abs().max(hi.abs());
    if hi - lo > 1e-12 * scale && hi - lo > f64::MIN_POSITIVE {
        (lo, hi)
    } else if scale > 0.0 {
        (lo - 0.05 * scale, hi + 0.05 * scale)
    } else {
        (0.0, 1.0)
    }
}

/// 1, 2 or 5 times a power of ten, near `span / target`.
fn nice_step(span: f64, target: f64) -> f64 {
    let raw = span / target;
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let mag = 10f64.powf(raw.log10().floor());
    let n = raw / mag;
    let m = if n < 1.5 {
        1.0
    } else if n < 3.5 {
        2.0
    } else if n < 7.5 {
        5.0
    } else {
        10.0
    };
    m * mag
}

fn ticks(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let eps = 1e-9;
    let k0 = (lo / step - eps).ceil();
    let k1 = (hi / step + eps).floor();
    if !(k0.is_finite() && k1.is_finite()) || k1 - k0 > 60.0 {
        return vec![lo, hi];
    }
    let mut out = Vec::new();
    let mut k = k0;
    while k <= k1 {
        out.push(k * step);
        k += 1.0;
    }
    out
}

/// A tick label: as many decimals as the step needs, exponent form for extremes.
fn fmt_tick(v: f64, step: f64, magnitude: f64) -> String {
    if v.abs() < step * 1e-6 {
        return "0".into();
    }
    if magnitude >= 1e7 || step < 1e-4 {
        return trim_exp(&format!("{v:.2e}"));
    }
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!("{v:.decimals$}")
}

/// `v` to about `sig` significant digits, trailing zeros trimmed; exponent form for
/// magnitudes outside [1e-4, 1e9).
fn fmt_sig(v: f64, sig: usize) -> String {
    if !v.is_finite() || v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    let sig = sig.max(1);
    if !(1e-4..1e9).contains(&a) {
        return trim_exp(&format!("{:.*e}", sig - 1, v));
    }
    let decimals = (sig as i32 - 1 - a.log10().floor() as i32).clamp(0, 15) as usize;
    let s = format!("{v:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" { "0".into() } else { s }
}

/// `1.50e-5` → `1.5e-5`, `2.00e3` → `2e3`.
fn trim_exp(s: &str) -> String {
    match s.split_once('e') {
        Some((m, e)) if m.contains('.') => {
            format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
        }
        _ => s.to_string(),
    }
}

/// At most `max` characters, with an ellipsis when cut.
fn truncate(s: &str, max: usize) -> String {
    if s.chars().count() <= max {
        s.to_string()
    } else {
        let mut t: String = s.chars().take(max.saturating_sub(1)).collect();
        t.push('…');
        t
    }
}

/// Escape text for XML character data and attribute values; characters XML 1.0 does not
/// allow become U+FFFD.
fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' | '\r' => out.push(ch),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

/// A pixel coordinate for output: one decimal, never non-finite.
fn c(v: f64) -> String {
    let v = if v.is_finite() { v } else { 0.0 };
    let s = format!("{v:.1}");
    if s == "-0.0" { "0.0".into() } else { s }
}

fn text_width(s: &str, char_w: f64) -> f64 {
    s.chars().count() as f64 * char_w
}

/// A self-contained SVG line chart of stacked panels sharing the x axis: 900 × 560 for
/// one or two panels (taller beyond). The x axis spans the finite data of every series
/// exactly; each y axis spans its series and horizontal lines, always includes zero, and
/// is widened to whole 1-2-5 ticks. Series with a single point are drawn as a dot; a
/// panel's legend (top right) lists its named series, up to what fits.
pub fn line_chart(spec: &Chart) -> String {
    let n = spec.panels.len();
    let height = if n <= 2 {
        HEIGHT
    } else {
        TOP + BOTTOM + n as f64 * TALL_PANEL + (n - 1) as f64 * GAP
    };
    let plot_left = LEFT;
    let plot_right = WIDTH - RIGHT;
    let plot_w = plot_right - plot_left;
    let panel_h = if n == 0 {
        height - TOP - BOTTOM
    } else {
        (height - TOP - BOTTOM - (n - 1) as f64 * GAP) / n as f64
    };
    let panel_top = |i: usize| TOP + i as f64 * (panel_h + GAP);
    let plot_bottom = panel_top(n.max(1) - 1) + panel_h;

    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let (xmin, xmax) = spec
        .panels
        .iter()
        .flat_map(|p| p.series.iter())
        .flat_map(|s| s.points.iter().filter(finite))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
    let xa = Axis::exact(xmin, xmax, 8.0, plot_left, plot_right);

    let mut svg = String::with_capacity(16 * 1024);
    let _ = write!(
        svg,
        concat!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n",
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" ",
            "viewBox=\"0 0 {w} {h}\" font-family=\"Helvetica, Arial, sans-serif\" ",
            "font-size=\"11\">\n",
            "<title>{t}</title>\n",
            "<rect x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" fill=\"#ffffff\"/>\n",
            "<text x=\"{cx}\" y=\"24\" text-anchor=\"middle\" font-size=\"15\" ",
            "font-weight=\"bold\">{t}</text>\n"
        ),
        w = WIDTH,
        h = height,
        cx = c(WIDTH / 2.0),
        t = xml_escape(&truncate(&spec.title, 110)),
    );

    // Bands, clipped to the x range, at least 1.5 px wide.
    let bands: Vec<BandPx> = spec
        .bands
        .iter()
        .filter(|b| b.0.is_finite() && b.1.is_finite())
        .enumerate()
        .filter_map(|(i, (a, b, label))| {
            let (a, b) = (a.min(*b), a.max(*b));
            if b < xa.lo || a > xa.hi {
                return None;
            }
            let (mut x0, mut x1) = (xa.px(a), xa.px(b));
            if x1 - x0 < 1.5 {
                let mid = 0.5 * (x0 + x1);
                x0 = (mid - 0.75).max(plot_left);
                x1 = (x0 + 1.5).min(plot_right);
                x0 = x1 - 1.5;
            }
            Some(BandPx {
                x0,
                x1,
                label: label.clone(),
                colour: BAND_PALETTE[i % BAND_PALETTE.len()],
            })
        })
        .collect();
    let vlines: Vec<(f64, &str)> = spec
        .vlines
        .iter()
        .filter(|v| v.0.is_finite() && xa.contains(v.0))
        .map(|(x, l)| (xa.px(*x), l.as_str()))
        .collect();

    for (pi, panel) in spec.panels.iter().enumerate() {
        let top = panel_top(pi);
        let bottom = top + panel_h;
        let (mut ylo, mut yhi) = (0.0f64, 0.0f64);
        for p in panel
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter(finite))
        {
            ylo = ylo.min(p.1);
            yhi = yhi.max(p.1);
        }
        for h in panel.hlines.iter().filter(|h| h.0.is_finite()) {
            ylo = ylo.min(h.0);
            yhi = yhi.max(h.0);
        }
        let ya = Axis::rounded(ylo, yhi, 5.0, bottom, top);
        svg.push_str("<g>\n");

        for b in &bands {
            let _ = writeln!(
                svg,
                "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" fill-opacity=\"0.18\"><title>{}</title></rect>",
                c(b.x0),
                c(top),
                c(b.x1 - b.x0),
                c(panel_h),
                b.colour,
                xml_escape(&b.label)
            );
        }
        // Grid.
        for &t in &ya.ticks {
            let y = ya.px(t);
            let _ = writeln!(
                svg,
                "<line x1=\"{}\" y1=\"{y}\" x2=\"{}\" y2=\"{y}\" stroke=\"#e3e3e3\" stroke-width=\"1\"/>",
                c(plot_left),
                c(plot_right),
                y = c(y)
            );
            let _ = writeln!(
                svg,
                "<text x=\"{}\" y=\"{}\" dy=\"0.35em\" text-anchor=\"end\">{}</text>",
                c(plot_left - 6.0),
                c(y),
                xml_escape(&ya.label(t))
            );
        }
        for &t in &xa.ticks {
            let x = xa.px(t);
            let _ = writeln!(
                svg,
                "<line x1=\"{x}\" y1=\"{}\" x2=\"{x}\" y2=\"{}\" stroke=\"#e3e3e3\" stroke-width=\"1\"/>",
                c(top),
                c(bottom),
                x = c(x)
            );
        }
        // Zero line when the range straddles zero.
        if ya.lo < 0.0 && ya.hi > 0.0 {
            let y = c(ya.px(0.0));
            let _ = writeln!(
                svg,
                "<line x1=\"{}\" y1=\"{y}\" x2=\"{}\" y2=\"{y}\" stroke=\"#999999\" stroke-width=\"1\"/>",
                c(plot_left),
                c(plot_right)
            );
        }
        // Y label, rotated, centred on the panel.
        let yl = truncate(&panel.y_label, (panel_h / CHAR_W) as usize);
        let yc = c(top + panel_h / 2.0);
        let _ = writeln!(
            svg,
            "<text x=\"18\" y=\"{yc}\" transform=\"rotate(-90 18 {yc})\" text-anchor=\"middle\" dy=\"0.35em\">{}</text>",
            xml_escape(&yl)
        );
        // Horizontal lines.
        for (y, label) in panel.hlines.iter().filter(|h| h.0.is_finite()) {
            let py = ya.px(*y);
            let _ = writeln!(
                svg,
                "<line x1=\"{}\" y1=\"{py}\" x2=\"{}\" y2=\"{py}\" stroke=\"#c0392b\" stroke-width=\"1.2\" stroke-dasharray=\"6 4\"/>",
                c(plot_left),
                c(plot_right),
                py = c(py)
            );
            let ty = if py - 4.0 < top + 11.0 {
                py + 12.0
            } else {
                py - 4.0
            };
            let _ = writeln!(
                svg,
                "<text x=\"{}\" y=\"{}\" text-anchor=\"end\" font-size=\"10\" fill=\"#c0392b\">{}</text>",
                c(plot_right - 4.0),
                c(ty.min(bottom - 2.0)),
                xml_escape(label)
            );
        }
        // Vertical lines.
        for &(x, _) in &vlines {
            let _ = writeln!(
                svg,
                "<line x1=\"{x}\" y1=\"{}\" x2=\"{x}\" y2=\"{}\" stroke=\"#555555\" stroke-opacity=\"0.7\" stroke-width=\"1\" stroke-dasharray=\"4 3\"/>",
                c(top),
                c(bottom),
                x = c(x)
            );
        }
        // Series.
        let mut legend = Vec::new();
        let mut drawn: Vec<Vec<(f64, f64)>> = Vec::new();
        for (si, s) in panel.series.iter().enumerate() {
            let colour = PALETTE[si % PALETTE.len()];
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .filter(finite)
                .map(|p| (xa.px(p.0), ya.px(p.1)))
                .collect();
            let dash = if s.dashed {
                " stroke-dasharray=\"6 4\""
            } else {
                ""
            };
            match pts.len() {
                0 => {}
                1 => {
                    let _ = writeln!(
                        svg,
                        "<circle cx=\"{}\" cy=\"{}\" r=\"2.5\" fill=\"{colour}\"/>",
                        c(pts[0].0),
                        c(pts[0].1)
                    );
                }
                _ => {
                    let mut attr = String::with_capacity(pts.len() * 12);
                    for (k, (x, y)) in pts.iter().enumerate() {
                        if k > 0 {
                            attr.push(' ');
                        }
                        let _ = write!(attr, "{},{}", c(*x), c(*y));
                    }
                    let _ = writeln!(
                        svg,
                        "<polyline points=\"{attr}\" fill=\"none\" stroke=\"{colour}\" stroke-width=\"1.6\" stroke-linejoin=\"round\"{dash}/>"
                    );
                }
            }
            if !s.name.is_empty() {
                legend.push((s.name.as_str(), colour, dash));
            }
            drawn.push(pts);
        }
        // Frame.
        let _ = writeln!(
            svg,
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#333333\" stroke-width=\"1\"/>",
            c(plot_left),
            c(top),
            c(plot_w),
            c(panel_h)
        );
        // Band labels in the first panel, stacked in rows where they would overlap.
        if pi == 0 {
            band_labels(&mut svg, &bands, top, panel_h, plot_left, plot_right);
        }
        if !legend.is_empty() {
            let area = PlotArea {
                left: plot_left,
                right: plot_right,
                top,
                bottom,
            };
            legend_box(&mut svg, &legend, &area, &drawn);
        }
        svg.push_str("</g>\n");
    }

    if n == 0 {
        let _ = writeln!(
            svg,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" fill=\"#777777\">no data</text>",
            c(WIDTH / 2.0),
            c(height / 2.0)
        );
    } else {
        // X tick labels and the x label under the last panel.
        for &t in &xa.ticks {
            let _ = writeln!(
                svg,
                "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
                c(xa.px(t)),
                c(plot_bottom + 16.0),
                xml_escape(&xa.label(t))
            );
        }
        // Vline labels above the first panel, skipping those that would overlap.
        let mut sorted = vlines.clone();
        sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut last_end = f64::NEG_INFINITY;
        for (x, label) in sorted {
            let label = truncate(label, 24);
            let w = text_width(&label, 5.6);
            let cx = x.clamp(w / 2.0 + 2.0, WIDTH - w / 2.0 - 2.0);
            if cx - w / 2.0 < last_end + 4.0 {
                continue;
            }
            last_end = cx + w / 2.0;
            let _ = writeln!(
                svg,
                "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"10\" fill=\"#444444\">{}</text>",
                c(cx),
                c(TOP - 6.0),
                xml_escape(&label)
            );
        }
    }
    let _ = writeln!(
        svg,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
        c(plot_left + plot_w / 2.0),
        c(height - 14.0),
        xml_escape(&truncate(&spec.x_label, 120))
    );
    svg.push_str("</svg>\n");
    svg
}

/// A band in pixels.
struct BandPx {
    x0: f64,
    x1: f64,
    label: String,
    colour: &'static str,
}

/// Labels of the bands in the first panel: centred over their band (kept inside the
/// plot), coloured like it, in the first row where they do not overlap.
fn band_labels(svg: &mut String, bands: &[BandPx], top: f64, panel_h: f64, left: f64, right: f64) {
    let row_h = 12.0;
    let max_rows = (((panel_h - 8.0) / row_h).floor() as usize).clamp(1, 6);
    let mut row_ends: Vec<f64> = Vec::new();
    for b in bands {
        let label = truncate(&b.label, 40);
        let w = text_width(&label, 5.6);
        let cx = (0.5 * (b.x0 + b.x1)).clamp(left + w / 2.0 + 2.0, right - w / 2.0 - 2.0);
        let cx = if cx.is_finite() {
            cx
        } else {
            0.5 * (left + right)
        };
        let row = row_ends
            .iter()
            .position(|&end| cx - w / 2.0 >= end + 4.0)
            .unwrap_or_else(|| {
                if row_ends.len() < max_rows {
                    row_ends.push(f64::NEG_INFINITY);
                    row_ends.len() - 1
                } else {
                    max_rows - 1
                }
            });
        row_ends[row] = row_ends[row].max(cx + w / 2.0);
        let _ = writeln!(
            svg,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"10\" fill=\"{}\" stroke=\"#ffffff\" stroke-width=\"3\" paint-order=\"stroke\">{}</text>",
            c(cx),
            c(top + 12.0 + row as f64 * row_h),
            b.colour,
            xml_escape(&label)
        );
    }
}

/// A panel's plotting rectangle, pixels.
struct PlotArea {
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
}

/// How many of the lines' samples (vertices and points along each segment) fall in the
/// rectangle `(x0, y0, w, h)`.
fn covered(lines: &[Vec<(f64, f64)>], x0: f64, y0: f64, w: f64, h: f64) -> usize {
    let inside = |x: f64, y: f64| x >= x0 && x <= x0 + w && y >= y0 && y <= y0 + h;
    let mut n = 0;
    for line in lines {
        if let [only] = line.as_slice() {
            n += usize::from(inside(only.0, only.1));
        }
        for seg in line.windows(2) {
            let ((ax, ay), (bx, by)) = (seg[0], seg[1]);
            for k in 0..6 {
                let t = k as f64 / 6.0;
                n += usize::from(inside(ax + t * (bx - ax), ay + t * (by - ay)));
            }
        }
    }
    n
}

/// The legend of a panel: a swatch and a name per entry, as many as fit, in the corner
/// (top right, top left, bottom right, bottom left, in that preference) that hides the
/// least of the drawn lines.
fn legend_box(
    svg: &mut String,
    entries: &[(&str, &'static str, &'static str)],
    area: &PlotArea,
    drawn: &[Vec<(f64, f64)>],
) {
    let PlotArea {
        left,
        right,
        top,
        bottom,
    } = *area;
    let panel_h = bottom - top;
    let row_h = 14.0;
    let max_rows = (((panel_h - 12.0) / row_h).floor() as usize).max(1);
    let (shown, more) = if entries.len() > max_rows {
        (max_rows - 1, entries.len() - (max_rows - 1))
    } else {
        (entries.len(), 0)
    };
    let max_chars = (((right - left) * 0.6 - 34.0) / CHAR_W).max(4.0) as usize;
    let names: Vec<String> = entries[..shown]
        .iter()
        .map(|e| truncate(e.0, max_chars))
        .collect();
    let more_label = (more > 0).then(|| format!("… and {more} more"));
    let widest = names
        .iter()
        .chain(more_label.iter())
        .map(|s| text_width(s, CHAR_W))
        .fold(0.0, f64::max);
    let box_w = (widest + 34.0).min(right - left - 8.0);
    let rows = shown + usize::from(more > 0);
    let box_h = (rows as f64 * row_h + 8.0).min(panel_h - 8.0);
    let xr = (right - 6.0 - box_w).max(left + 2.0);
    let yb = (bottom - 6.0 - box_h).max(top + 2.0);
    let candidates = [
        (xr, top + 6.0),
        (left + 6.0, top + 6.0),
        (xr, yb),
        (left + 6.0, yb),
    ];
    let (x0, y0) = candidates
        .iter()
        .copied()
        .min_by_key(|&(x, y)| covered(drawn, x, y, box_w, box_h))
        .unwrap_or(candidates[0]);
    let _ = writeln!(
        svg,
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"#ffffff\" fill-opacity=\"0.85\" stroke=\"#bbbbbb\" stroke-width=\"1\"/>",
        c(x0),
        c(y0),
        c(box_w),
        c(box_h)
    );
    for (k, (name, entry)) in names.iter().zip(entries).enumerate() {
        let y = y0 + 4.0 + row_h * (k as f64 + 0.5);
        let _ = writeln!(
            svg,
            "<line x1=\"{}\" y1=\"{y}\" x2=\"{}\" y2=\"{y}\" stroke=\"{}\" stroke-width=\"2\"{}/>",
            c(x0 + 6.0),
            c(x0 + 26.0),
            entry.1,
            entry.2,
            y = c(y)
        );
        let _ = writeln!(
            svg,
            "<text x=\"{}\" y=\"{}\" dy=\"0.35em\">{}</text>",
            c(x0 + 30.0),
            c(y),
            xml_escape(name)
        );
    }
    if let Some(label) = more_label {
        let y = y0 + 4.0 + row_h * (shown as f64 + 0.5);
        let _ = writeln!(
            svg,
            "<text x=\"{}\" y=\"{}\" dy=\"0.35em\" fill=\"#555555\">{}</text>",
            c(x0 + 30.0),
            c(y),
            xml_escape(&label)
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::case::samples::baseline;
    use crate::engine::response::solve;
    use crate::engine::sweep::{PressureLaw, SweepSpec, sweep};
    use crate::engine::units::{FOOT, INCH, POUND_FORCE, PSI};
    use std::collections::HashMap;

    // ---- a CSV reader (RFC 4180) -------------------------------------------------------

    fn parse_csv(text: &str) -> Vec<Vec<String>> {
        assert!(text.ends_with('\n'), "CSV must end with a line break");
        let mut rows = Vec::new();
        let mut row = Vec::new();
        let mut field = String::new();
        let mut quoted = false;
        let mut was_quoted = false;
        let mut chars = text.chars().peekable();
        while let Some(ch) = chars.next() {
            if quoted {
                if ch == '"' {
                    if chars.peek() == Some(&'"') {
                        chars.next();
                        field.push('"');
                    } else {
                        quoted = false;
                    }
                } else {
                    field.push(ch);
                }
                continue;
            }
            match ch {
                '"' => {
                    assert!(field.is_empty() && !was_quoted, "stray quote in {text:?}");
                    quoted = true;
                    was_quoted = true;
                }
                ',' => {
                    row.push(std::mem::take(&mut field));
                    was_quoted = false;
                }
                '\n' => {
                    row.push(std::mem::take(&mut field));
                    rows.push(std::mem::take(&mut row));
                    was_quoted = false;
                }
                '\r' => panic!("LF line endings expected"),
                c => {
                    assert!(!was_quoted, "text after a closing quote");
                    field.push(c);
                }
            }
        }
        assert!(!quoted, "unterminated quoted field");
        assert!(row.is_empty() && field.is_empty());
        rows
    }

    fn rectangular(rows: &[Vec<String>]) {
        let n = rows[0].len();
        for (i, r) in rows.iter().enumerate() {
            assert_eq!(r.len(), n, "row {i} has {} fields, the header {n}", r.len());
        }
    }

    fn num(s: &str) -> f64 {
        let v: f64 = s.parse().unwrap_or_else(|_| panic!("not a number: {s:?}"));
        assert!(v.is_finite());
        v
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * a.abs().max(b.abs()) + 1e-300
    }

    // ---- an XML well-formedness and coordinate checker ---------------------------------

    struct Tag {
        name: String,
        attrs: HashMap<String, String>,
    }

    fn check_entities(s: &str) -> Result<(), String> {
        let mut rest = s;
        while let Some(i) = rest.find('&') {
            let after = &rest[i + 1..];
            let end = after
                .find(';')
                .filter(|&e| e <= 10)
                .ok_or(format!("bare & in {s:?}"))?;
            let name = &after[..end];
            let ok = matches!(name, "amp" | "lt" | "gt" | "quot" | "apos")
                || name
                    .strip_prefix("#x")
                    .is_some_and(|h| !h.is_empty() && h.chars().all(|c| c.is_ascii_hexdigit()))
                || name
                    .strip_prefix('#')
                    .is_some_and(|d| !d.is_empty() && d.chars().all(|c| c.is_ascii_digit()));
            if !ok {
                return Err(format!("unknown entity &{name};"));
            }
            rest = &after[end + 1..];
        }
        Ok(())
    }

    fn check_text(s: &str) -> Result<(), String> {
        if let Some(ch) = s
            .chars()
            .find(|&c| (c as u32) < 0x20 && !matches!(c, '\t' | '\n' | '\r'))
        {
            return Err(format!("control character {:?}", ch));
        }
        check_entities(s)
    }

    fn parse_tag(body: &str) -> Result<Tag, String> {
        let name_end = body.find(|c: char| c.is_whitespace()).unwrap_or(body.len());
        let name = &body[..name_end];
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | ':' | '_'))
        {
            return Err(format!("bad tag name {name:?}"));
        }
        let mut attrs = HashMap::new();
        let mut rest = body[name_end..].trim_start();
        while !rest.is_empty() {
            let eq = rest
                .find('=')
                .ok_or(format!("attribute without = in <{body}>"))?;
            let key = rest[..eq].trim();
            if key.is_empty() || key.contains(char::is_whitespace) {
                return Err(format!("bad attribute name {key:?}"));
            }
            let after = &rest[eq + 1..];
            let q = after.chars().next().ok_or("missing value")?;
            if q != '"' && q != '\'' {
                return Err(format!("unquoted attribute {key}"));
            }
            let close = after[1..].find(q).ok_or("unterminated attribute")?;
            let value = &after[1..1 + close];
            if value.contains('<') {
                return Err(format!("< in attribute {key}"));
            }
            check_text(value)?;
            if attrs.insert(key.to_string(), value.to_string()).is_some() {
                return Err(format!("duplicate attribute {key}"));
            }
            rest = after[close + 2..].trim_start();
        }
        Ok(Tag {
            name: name.to_string(),
            attrs,
        })
    }

    /// Well-formedness (tags balanced, one root, attributes quoted, entities known);
    /// returns every start tag.
    fn check_xml(s: &str) -> Result<Vec<Tag>, String> {
        let mut stack: Vec<String> = Vec::new();
        let mut tags = Vec::new();
        let mut roots = 0;
        let mut i = 0;
        while i < s.len() {
            let rest = &s[i..];
            if !rest.starts_with('<') {
                let end = rest.find('<').unwrap_or(rest.len());
                let text = &rest[..end];
                if stack.is_empty() && !text.trim().is_empty() {
                    return Err(format!("text outside the root: {text:?}"));
                }
                if text.contains('>') {
                    // Legal, but our escaper never leaves one.
                    return Err(format!("raw > in text {text:?}"));
                }
                check_text(text)?;
                i += end;
                continue;
            }
            if let Some(r) = rest.strip_prefix("<?") {
                if i != 0 {
                    return Err("declaration not at the start".into());
                }
                i += 2 + r.find("?>").ok_or("unterminated <?")? + 2;
                continue;
            }
            if let Some(r) = rest.strip_prefix("<!--") {
                i += 4 + r.find("-->").ok_or("unterminated comment")? + 3;
                continue;
            }
            let end = rest.find('>').ok_or("unterminated tag")?;
            let body = &rest[1..end];
            if body.contains('<') {
                return Err(format!("< inside a tag: {body:?}"));
            }
            if let Some(name) = body.strip_prefix('/') {
                match stack.pop() {
                    Some(open) if open == name.trim() => {}
                    other => return Err(format!("</{name}> closes {other:?}")),
                }
            } else {
                let self_closing = body.ends_with('/');
                let tag = parse_tag(body.trim_end_matches('/').trim_end())?;
                if stack.is_empty() {
                    roots += 1;
                    if roots > 1 {
                        return Err("more than one root".into());
                    }
                }
                if !self_closing {
                    stack.push(tag.name.clone());
                }
                tags.push(tag);
            }
            i += end + 1;
        }
        if !stack.is_empty() {
            return Err(format!("unclosed {stack:?}"));
        }
        if roots != 1 {
            return Err("no root".into());
        }
        Ok(tags)
    }

    /// The SVG is well formed, has a root `svg` with `xmlns` and `viewBox`, no NaN or
    /// infinity, and every coordinate lies inside the viewBox.
    fn check_svg(svg: &str) -> Vec<Tag> {
        let tags = check_xml(svg).unwrap_or_else(|e| panic!("not well-formed: {e}"));
        assert!(
            !svg.contains("NaN") && !svg.contains("inf"),
            "NaN/inf in SVG"
        );
        let root = &tags[0];
        assert_eq!(root.name, "svg");
        assert_eq!(root.attrs["xmlns"], "http://www.w3.org/2000/svg");
        let vb: Vec<f64> = root.attrs["viewBox"].split_whitespace().map(num).collect();
        assert_eq!(vb.len(), 4);
        let (x0, y0, w, h) = (vb[0], vb[1], vb[2], vb[3]);
        assert!((800.0..=1000.0).contains(&w), "width {w}");
        let inx = |v: f64| v >= x0 - 1e-9 && v <= x0 + w + 1e-9;
        let iny = |v: f64| v >= y0 - 1e-9 && v <= y0 + h + 1e-9;
        for t in &tags {
            let get = |k: &str| t.attrs.get(k).map(|v| num(v));
            for k in ["x", "x1", "x2", "cx"] {
                if let Some(v) = get(k) {
                    assert!(inx(v), "<{} {k}={v}> outside the viewBox", t.name);
                }
            }
            for k in ["y", "y1", "y2", "cy"] {
                if let Some(v) = get(k) {
                    assert!(iny(v), "<{} {k}={v}> outside the viewBox", t.name);
                }
            }
            if t.name != "svg" {
                if let Some(wd) = get("width") {
                    assert!(wd >= 0.0 && inx(get("x").unwrap_or(0.0) + wd), "rect width");
                }
                if let Some(ht) = get("height") {
                    assert!(
                        ht >= 0.0 && iny(get("y").unwrap_or(0.0) + ht),
                        "rect height"
                    );
                }
            }
            if let Some(r) = get("r") {
                let (cx, cy) = (get("cx").unwrap(), get("cy").unwrap());
                assert!(inx(cx - r) && inx(cx + r) && iny(cy - r) && iny(cy + r));
            }
            if let Some(p) = t.attrs.get("points") {
                for pair in p.split_whitespace() {
                    let (a, b) = pair.split_once(',').expect("x,y");
                    assert!(inx(num(a)) && iny(num(b)), "point {pair} outside");
                }
            }
            if let Some(tr) = t.attrs.get("transform") {
                let args = tr
                    .strip_prefix("rotate(")
                    .and_then(|r| r.strip_suffix(')'))
                    .expect("only rotations");
                let v: Vec<f64> = args.split_whitespace().map(num).collect();
                assert!(inx(v[1]) && iny(v[2]));
            }
        }
        tags
    }

    // ---- fixtures ------------------------------------------------------------------------

    fn baseline_profile() -> (Case, Profile) {
        let case = baseline().validate().expect("valid");
        let profile = solve(&case).expect("solves");
        (case, profile)
    }

    fn baseline_sweep() -> (Case, SweepSpec, Sweep) {
        let case = baseline().validate().expect("valid");
        let spec = SweepSpec {
            from: 15.0,
            to: 19.0,
            step: 1.0,
            law: PressureLaw::Quadratic {
                reference_frequency: 19.0,
                reference_pressure_drop: 5.86e6,
            },
            observe: vec![case.aot.position + 152.4, 10.0, 2000.0],
        };
        assert!(spec.validate(&case).is_empty());
        let s = sweep(&case, &spec).expect("sweeps");
        (case, spec, s)
    }

    // ---- CSV -----------------------------------------------------------------------------

    #[test]
    fn csv_table_quotes_per_rfc_4180() {
        let header = vec!["a".to_string(), "b, c".to_string()];
        let rows = vec![
            vec!["say \"hi\"".to_string(), "two\nlines".to_string()],
            vec![" pad".to_string(), String::new()],
        ];
        let text = csv_table(&header, &rows);
        assert_eq!(
            text,
            "a,\"b, c\"\n\"say \"\"hi\"\"\",\"two\nlines\"\n\" pad\",\n"
        );
        let parsed = parse_csv(&text);
        assert_eq!(parsed[0], header);
        assert_eq!(parsed[1..], rows[..]);
        // A row of one empty field is not a blank line.
        assert_eq!(csv_table(&[String::new()], &[]), "\"\"\n");
    }

    #[test]
    fn csv_numbers_round_trip_and_are_never_non_finite() {
        for v in [
            1.0,
            -2.5,
            0.1 + 0.2,
            9.575e-3,
            1.234_567_890_123e-7,
            6.02e23,
            1e-300,
            f64::MAX,
            f64::MIN_POSITIVE,
            123_456.789,
        ] {
            let s = csv_num(v);
            assert!(s.len() <= 26, "{s}");
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), v.to_bits(), "{s}");
        }
        assert_eq!(csv_num(0.0), "0");
        assert_eq!(csv_num(-0.0), "0");
        assert_eq!(csv_num(f64::NAN), "0");
        assert_eq!(csv_num(f64::INFINITY), "0");
        assert_eq!(csv_num(1.25e-7), "1.25e-7");
    }

    #[test]
    fn profile_csv_round_trips_in_both_unit_systems() {
        let (case, profile) = baseline_profile();
        let w = profile.omega;
        for units in [UnitSystem::Si, UnitSystem::Field] {
            let text = profile_csv(&case, &profile, units);
            let rows = parse_csv(&text);
            rectangular(&rows);
            assert_eq!(rows.len(), profile.stations.len() + 1);
            let header = &rows[0];
            assert_eq!(header.len(), 12);
            for (i, h) in header.iter().enumerate() {
                assert_eq!(h.contains('[') && h.ends_with(']'), i != 2 && i != 3, "{h}");
            }
            if units == UnitSystem::Field {
                assert_eq!(
                    text.lines().next().unwrap(),
                    "distance_from_bit [ft],distance_from_tool [ft],component,side,displacement [in],phase [deg],velocity [ft/s],acceleration [ft/s2],acceleration_g [g],axial_force [lbf],static_tension [lbf],normal_force [lbf/ft]"
                );
            } else {
                assert_eq!(header[0], "distance_from_bit [m]");
                assert_eq!(header[7], "acceleration [m/s2]");
                assert_eq!(header[9], "axial_force [N]");
                assert_eq!(header[10], "static_tension [N]");
                assert_eq!(header[11], "normal_force [N/m]");
            }
            use Quantity::*;
            // Each station's own search, against the table's one pass.
            let static_load = profile.static_load.as_ref().expect("a static string");
            for (s, row) in profile.stations.iter().zip(&rows[1..]) {
                let want = [
                    (0, units.from_si(Length, s.distance_from_bit)),
                    (1, units.from_si(Length, s.distance_from_tool)),
                    (4, units.from_si(Displacement, s.displacement())),
                    (5, s.phase_deg()),
                    (6, units.from_si(Velocity, s.velocity(w))),
                    (7, units.from_si(Acceleration, s.acceleration(w))),
                    (8, s.acceleration_g(w)),
                    (9, units.from_si(Force, s.axial_force())),
                    (
                        10,
                        units.from_si(Force, static_load.tension_at(s.distance_from_bit)),
                    ),
                    (
                        11,
                        units.from_si(ForcePerLength, profile.normal_force(&case, s).unwrap()),
                    ),
                ];
                for (col, v) in want {
                    let got = num(&row[col]);
                    assert!(close(got, v, 1e-9), "col {col}: {got} vs {v}");
                }
                assert_eq!(row[2], case.components[s.component.unwrap()].name);
                assert_eq!(row[3], side_name(s.side));
            }
        }
        // The tool's two sides are both there.
        let text = profile_csv(&case, &profile, UnitSystem::Si);
        assert!(text.contains(",AOT-3,below,") && text.contains(",AOT-3,above,"));
    }

    #[test]
    fn field_csv_differs_from_si_by_the_unit_factors() {
        let (case, profile) = baseline_profile();
        let si = parse_csv(&profile_csv(&case, &profile, UnitSystem::Si));
        let field = parse_csv(&profile_csv(&case, &profile, UnitSystem::Field));
        let factors = [
            (0, FOOT),
            (1, FOOT),
            (4, INCH),
            (5, 1.0),
            (6, FOOT),
            (7, FOOT),
            (8, 1.0),
            (9, POUND_FORCE),
        ];
        let mut checked = 0;
        for (a, b) in si[1..].iter().zip(&field[1..]) {
            assert_eq!(a[2], b[2]);
            assert_eq!(a[3], b[3]);
            for (col, k) in factors {
                let (x, y) = (num(&a[col]), num(&b[col]));
                if x.abs() > 1e-12 {
                    assert!(close(x / y, k, 1e-12), "col {col}: {x} / {y} ≠ {k}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000);
    }

    #[test]
    fn paper_bar_stations_are_named() {
        let (case, mut profile) = baseline_profile();
        for s in &mut profile.stations {
            s.component = None;
        }
        let rows = parse_csv(&profile_csv(&case, &profile, UnitSystem::Si));
        assert!(rows[1..].iter().all(|r| r[2] == "paper bar"));
    }

    #[test]
    fn sweep_csv_round_trips() {
        let (_, spec, s) = baseline_sweep();
        assert_eq!(s.points.len(), 5);
        for units in [UnitSystem::Si, UnitSystem::Field] {
            let rows = parse_csv(&sweep_csv(&s, &spec.observe, units));
            rectangular(&rows);
            assert_eq!(rows.len(), s.points.len() + 1);
            assert_eq!(rows[0].len(), 3 + spec.observe.len());
            let h = &rows[0];
            assert_eq!(h[0], "frequency [Hz]");
            match units {
                UnitSystem::Si => {
                    assert_eq!(h[1], "pressure_drop [Pa]");
                    assert_eq!(h[2], "delta [m]");
                    assert_eq!(h[4], "displacement@10 m [m]");
                }
                UnitSystem::Field => {
                    assert_eq!(h[1], "pressure_drop [psi]");
                    assert_eq!(h[2], "delta [in]");
                    assert_eq!(h[4], "displacement@32.80839895 ft [in]");
                }
            }
            for (p, row) in s.points.iter().zip(&rows[1..]) {
                assert!(close(num(&row[0]), p.frequency, 1e-12));
                let dp = num(&row[1]);
                let want = units.from_si(Quantity::Pressure, p.pressure_drop);
                assert!(close(dp, want, 1e-9));
                assert!(close(
                    num(&row[2]),
                    units.from_si(Quantity::Displacement, p.delta),
                    1e-9
                ));
                for (i, u) in p.values.iter().enumerate() {
                    let want = units.from_si(Quantity::Displacement, u.norm());
                    assert!(close(num(&row[3 + i]), want, 1e-9));
                }
            }
        }
        let si = parse_csv(&sweep_csv(&s, &spec.observe, UnitSystem::Si));
        let field = parse_csv(&sweep_csv(&s, &spec.observe, UnitSystem::Field));
        assert!(close(num(&si[1][1]) / num(&field[1][1]), PSI, 1e-12));
        assert!(close(num(&si[1][3]) / num(&field[1][3]), INCH, 1e-12));
    }

    // ---- SVG -----------------------------------------------------------------------------

    #[test]
    fn profile_svg_is_well_formed_and_marks_the_tool_and_sensitive_parts() {
        let (case, profile) = baseline_profile();
        for units in [UnitSystem::Si, UnitSystem::Field] {
            let svg = profile_svg(&case, &profile, units);
            let tags = check_svg(&svg);
            assert!(svg.contains(">AOT</text>"));
            for name in ["Motor", "UBHO", "2 x NMDC"] {
                assert!(svg.contains(&format!(">{name}</text>")), "{name}");
            }
            assert!(svg.contains("limit 20 g: Motor, UBHO, 2 x NMDC"));
            assert!(svg.contains("Axial vibration profile — 19 Hz, δ = "));
            let polylines = tags.iter().filter(|t| t.name == "polyline").count();
            assert_eq!(polylines, 2);
            // One polyline vertex per station (the jump at the tool is drawn).
            let pts = tags.iter().find(|t| t.name == "polyline").unwrap().attrs["points"]
                .split_whitespace()
                .count();
            assert_eq!(pts, profile.stations.len());
            match units {
                UnitSystem::Si => {
                    assert!(svg.contains("δ = 9.58 mm") || svg.contains("δ = 9.57 mm"));
                    assert!(svg.contains("displacement amplitude [mm]"));
                    assert!(svg.contains("distance from the bit [m]"));
                }
                UnitSystem::Field => {
                    assert!(svg.contains("δ = 0.377 in"));
                    assert!(svg.contains("displacement amplitude [in]"));
                    assert!(svg.contains("distance from the bit [ft]"));
                }
            }
            // Bands over the three sensitive components in both panels.
            let bands = tags
                .iter()
                .filter(|t| t.name == "rect" && t.attrs.contains_key("fill-opacity"))
                .filter(|t| t.attrs["fill-opacity"] == "0.18")
                .count();
            assert_eq!(bands, 6);
        }
    }

    #[test]
    fn names_are_escaped_in_csv_and_svg() {
        let mut spec = baseline();
        let nasty = "Mo<&\"',tor\nX";
        spec.string[1].name = nasty.into();
        spec.string[3].name = "bell\u{7}".into();
        let case = spec.validate().expect("valid");
        let profile = solve(&case).unwrap();
        let text = profile_csv(&case, &profile, UnitSystem::Field);
        assert!(text.contains("\"Mo<&\"\"',tor\nX\""));
        let rows = parse_csv(&text);
        rectangular(&rows);
        assert_eq!(rows.len(), profile.stations.len() + 1);
        assert!(rows.iter().any(|r| r[2] == nasty));
        let svg = profile_svg(&case, &profile, UnitSystem::Si);
        check_svg(&svg);
        assert!(svg.contains("Mo&lt;&amp;&quot;&apos;,tor\nX"));
        assert!(!svg.contains("Mo<"));
        assert!(svg.contains("bell\u{FFFD}"));
        assert_eq!(
            xml_escape("a<b>&\"'"),
            "a&lt;b&gt;&amp;&quot;&apos;".to_string()
        );
    }

    #[test]
    fn sweep_svg_is_well_formed_with_legend_and_modes() {
        let (_, spec, s) = baseline_sweep();
        assert!(!s.natural_frequencies.is_empty());
        for units in [UnitSystem::Si, UnitSystem::Field] {
            let svg = sweep_svg(&s, &spec.observe, units);
            let tags = check_svg(&svg);
            // Three station lines and the pressure line.
            assert_eq!(tags.iter().filter(|t| t.name == "polyline").count(), 4);
            let unit = Quantity::Length.symbol(units);
            let first = fmt_sig(units.from_si(Quantity::Length, 10.0), 6);
            assert!(svg.contains(&format!(">{first} {unit} from the bit</text>")));
            let dashed_vertical = tags
                .iter()
                .filter(|t| t.name == "line" && t.attrs.contains_key("stroke-dasharray"))
                .filter(|t| t.attrs["x1"] == t.attrs["x2"])
                .count();
            assert_eq!(dashed_vertical, 2 * s.natural_frequencies.len());
            assert!(svg.contains(match units {
                UnitSystem::Si => "pressure drop [MPa]",
                UnitSystem::Field => "pressure drop [psi]",
            }));
        }
    }

    #[test]
    fn line_chart_handles_placement_and_edge_cases() {
        // A placement plot is one call.
        let positions: Vec<f64> = (0..40).map(|k| 300.0 + 25.0 * k as f64).collect();
        let placement = Chart {
            title: "Placement scan — best 725 m".into(),
            x_label: "tool position from the bit [m]".into(),
            panels: vec![
                Panel {
                    y_label: "effective length [m]".into(),
                    series: vec![Series {
                        name: "effective length".into(),
                        points: positions.iter().map(|&p| (p, 1500.0 + p.sin())).collect(),
                        dashed: false,
                    }],
                    hlines: vec![],
                },
                Panel {
                    y_label: "max sensitive acceleration [g]".into(),
                    series: vec![Series {
                        name: String::new(),
                        points: positions.iter().map(|&p| (p, 30.0 - p / 50.0)).collect(),
                        dashed: true,
                    }],
                    hlines: vec![(20.0, "limit 20 g".into())],
                },
            ],
            vlines: vec![(725.0, "best".into())],
            bands: vec![],
        };
        let svg = line_chart(&placement);
        check_svg(&svg);
        assert!(svg.contains(">best</text>") && svg.contains("stroke-dasharray=\"6 4\""));

        // No panels; empty, single-point, constant, negative, non-finite, huge data;
        // out-of-range vlines and bands; many legend entries; three panels.
        check_svg(&line_chart(&Chart::default()));
        let many: Vec<Series> = (0..200)
            .map(|i| Series {
                name: format!("station {i} with a rather long name, to be cut"),
                points: vec![(0.0, i as f64), (1.0, -(i as f64))],
                dashed: i % 2 == 0,
            })
            .collect();
        let edge = Chart {
            title: "x".repeat(300),
            x_label: "<&>".into(),
            panels: vec![
                Panel {
                    y_label: "empty".into(),
                    series: vec![Series::default()],
                    hlines: vec![(f64::NAN, "nan".into())],
                },
                Panel {
                    y_label: "one point".into(),
                    series: vec![Series {
                        name: "dot".into(),
                        points: vec![(5.0, 3.0), (f64::NAN, 1.0), (1.0, f64::INFINITY)],
                        dashed: false,
                    }],
                    hlines: vec![(-7.0, "below zero".into())],
                },
                Panel {
                    y_label: "many".into(),
                    series: many,
                    hlines: vec![],
                },
                Panel {
                    y_label: "huge and tiny".into(),
                    series: vec![
                        Series {
                            name: String::new(),
                            points: vec![(0.0, 1e300), (2.0, -1e300)],
                            dashed: false,
                        },
                        Series {
                            name: String::new(),
                            points: vec![(0.5, 1e-300), (1.5, 2e-300)],
                            dashed: false,
                        },
                    ],
                    hlines: vec![],
                },
            ],
            vlines: vec![
                (-100.0, "left".into()),
                (1.0, "in".into()),
                (1.0, "dup".into()),
            ],
            bands: vec![
                (-5.0, -4.0, "gone".into()),
                (1.0, 1.0, "thin".into()),
                (9.0, -1.0, "reversed".into()),
                (f64::NAN, 1.0, "nan".into()),
            ],
        };
        let svg = line_chart(&edge);
        let tags = check_svg(&svg);
        assert!(svg.contains("&lt;&amp;&gt;"));
        assert!(svg.contains("more</text>"));
        assert!(svg.contains(">thin</text>") && svg.contains(">reversed</text>"));
        assert!(!svg.contains(">gone</text>") && !svg.contains(">left</text>"));
        assert!(tags.iter().any(|t| t.name == "circle"));
        let h = num(&tags[0].attrs["height"]);
        assert!(h > 560.0);

        // A flat series (constant pressure law) still gets a readable axis.
        let flat = Chart {
            panels: vec![Panel {
                y_label: "p".into(),
                series: vec![Series {
                    name: String::new(),
                    points: vec![(10.0, 5.86), (20.0, 5.86)],
                    dashed: false,
                }],
                hlines: vec![],
            }],
            ..Chart::default()
        };
        check_svg(&line_chart(&flat));
    }

    #[test]
    fn ticks_are_1_2_5_and_labels_compact() {
        for (span, want) in [(4027.1, 500.0), (0.37, 0.05), (23.0, 2.0), (1.0, 0.1)] {
            let s = nice_step(span, 8.0);
            assert!(close(s, want, 1e-12), "{span}: {s}");
        }
        let a = Axis::rounded(0.0, 23.4, 5.0, 100.0, 0.0);
        assert!(close(a.lo, 0.0, 0.0) && close(a.hi, 25.0, 1e-12));
        assert_eq!(a.label(a.ticks[1]), "5");
        assert_eq!(fmt_tick(0.15000000000000002, 0.05, 0.4), "0.15");
        assert_eq!(fmt_tick(2.0e7, 5e6, 2e7), "2e7");
        assert_eq!(fmt_sig(9.575e-3 * 1e3, 3), "9.57");
        assert_eq!(fmt_sig(19.0, 4), "19");
        assert_eq!(fmt_sig(1_234.500_000_000_000_2, 10), "1234.5");
        assert_eq!(fmt_sig(1.5e-7, 3), "1.5e-7");
    }
}
