//! Wire format ↔ engine: unit conversion on the way in, and back on the way out.

use crate::engine::case::Violation;
use crate::engine::case::{self as ec, CaseSpec};
use crate::engine::placement::RankBy;
use crate::engine::response::{Profile, Side as ESide, SolverReport, TimeProfile};
use crate::engine::sweep::{PressureLaw as EPressureLaw, Sweep, SweepSpec};
use crate::engine::time_domain::TimeOptions;
use crate::engine::units::{Quantity as Q, UnitSystem};
use crate::engine::well::soft_string::Operation;
use crate::engine::well::transfer::{Slide, Transfer as ETransfer};

use super::dto::*;

impl Units {
    /// The engine's unit system.
    pub fn system(self) -> UnitSystem {
        match self {
            Units::Si => UnitSystem::Si,
            Units::Field => UnitSystem::Field,
        }
    }
}

/// Converts one quantity kind to SI.
struct In(UnitSystem);

impl In {
    fn v(&self, q: Q, x: f64) -> f64 {
        self.0.to_si(q, x)
    }
    fn o(&self, q: Q, x: Option<f64>) -> Option<f64> {
        x.map(|x| self.v(q, x))
    }
}

/// A wire case (or its parts) → engine spec in SI.
pub struct CaseParts<'a> {
    /// Units.
    pub units: Units,
    /// String.
    pub string: &'a [Component],
    /// AOT parameters.
    pub aot: Option<&'a Aot>,
    /// Well.
    pub well: Option<&'a Well>,
    /// Ends.
    pub ends: Option<&'a Ends>,
    /// Model.
    pub model: Option<&'a Model>,
    /// Output.
    pub output: Option<&'a Output>,
}

impl<'a> From<&'a Case> for CaseParts<'a> {
    fn from(c: &'a Case) -> Self {
        CaseParts {
            units: c.units.unwrap_or_default(),
            string: &c.string,
            aot: Some(&c.aot),
            well: Some(&c.well),
            ends: c.ends.as_ref(),
            model: c.model.as_ref(),
            output: c.output.as_ref(),
        }
    }
}

impl CaseParts<'_> {
    /// The engine spec (SI).
    pub fn to_spec(&self) -> CaseSpec {
        let u = In(self.units.system());
        let string = self
            .string
            .iter()
            .map(|c| ec::ComponentSpec {
                name: c.name.clone(),
                kind: match c.kind.unwrap_or_default() {
                    ComponentType::Pipe => ec::KindSpec::Pipe,
                    ComponentType::Aot => ec::KindSpec::Aot,
                    ComponentType::Spring => ec::KindSpec::Spring,
                    ComponentType::Mass => ec::KindSpec::Mass,
                },
                od: u.v(Q::Diameter, c.od),
                id: u.v(Q::Diameter, c.id),
                length: u.v(Q::Length, c.length),
                youngs_modulus: u.o(Q::Pressure, c.youngs_modulus),
                density: u.o(Q::SteelDensity, c.density),
                linear_mass: u.o(Q::LinearMass, c.linear_mass),
                stiffness: u.o(Q::Stiffness, c.stiffness),
                mass: u.o(Q::Mass, c.mass),
                inclination: c.inclination,
                sensitive: c.sensitive.unwrap_or(false),
                acceleration_limit_g: c.acceleration_limit_g,
            })
            .collect();
        let aot = self
            .aot
            .map(|a| ec::AotSpec {
                spring_rate: u.v(Q::Stiffness, a.spring_rate),
                pump_open_area: u.v(Q::Area, a.pump_open_area),
                pressure_drop: u.v(Q::Pressure, a.pressure_drop),
                frequency: a.frequency,
                position: u.o(Q::Length, a.position),
            })
            .unwrap_or_default();
        let well = self
            .well
            .map(|w| ec::WellSpec {
                friction_factor: w.friction_factor,
                mud_density: u.o(Q::MudDensity, w.mud_density),
                inclination: w.inclination,
                survey: w.survey.as_ref().map(|s| {
                    s.iter()
                        .map(|st| ec::SurveyStation {
                            md: u.v(Q::Length, st.md),
                            inclination: st.inclination,
                            azimuth: st.azimuth,
                        })
                        .collect()
                }),
                hole_depth: u.o(Q::Length, w.hole_depth),
                viscous_damping: u.o(Q::ViscousDamping, w.viscous_damping),
                normal_force: w.normal_force.map(|m| match m {
                    NormalForceType::Inclination => ec::NormalForceModel::Inclination,
                    NormalForceType::SoftString => ec::NormalForceModel::SoftString,
                }),
                weight_on_bit: u.o(Q::Force, w.weight_on_bit),
                operation: w.operation.map(operation_in),
            })
            .unwrap_or_default();
        let end = |e: &Option<End>| {
            e.as_ref().map(|e| ec::EndSpec {
                kind: match e.kind {
                    EndType::Free => ec::EndType::Free,
                    EndType::Fixed => ec::EndType::Fixed,
                    EndType::Spring => ec::EndType::Spring,
                    EndType::MassSpring => ec::EndType::MassSpring,
                },
                stiffness: u.o(Q::Stiffness, e.stiffness),
                mass: u.o(Q::Mass, e.mass),
            })
        };
        let (bit, top) = match self.ends {
            Some(e) => (end(&e.bit), end(&e.top)),
            None => (None, None),
        };
        let m = self.model.cloned().unwrap_or_default();
        let model = ec::ModelSpec {
            paper: m.kind == Some(ModelType::Paper),
            excitation: m.excitation.map(|e| match e {
                ExcitationType::Displacement => ec::Excitation::Displacement,
                ExcitationType::Force => ec::Excitation::Force,
            }),
            damping: m.damping.map(|d| match d {
                DampingType::SelfConsistent => ec::DampingMode::SelfConsistent,
                DampingType::Paper => ec::DampingMode::Paper,
            }),
            x_floor: m.x_floor,
            tolerance: m.tolerance,
            max_iterations: m.max_iterations.map(|n| n as usize),
            // Time domain: element_length is the time-domain mesh (its own default and
            // checks, `time_options`); the comparison's wave model keeps its 6 m default.
            element_length: if m.kind == Some(ModelType::TimeDomain) {
                None
            } else {
                u.o(Q::Length, m.element_length)
            },
            graded: m.mesh.map(|mesh| mesh == MeshType::Graded),
            bar: m.bar.as_ref().map(|b| ec::BarSpec {
                length: u.v(Q::Length, b.length),
                od: u.o(Q::Diameter, b.od),
                id: u.o(Q::Diameter, b.id),
                youngs_modulus: u.o(Q::Pressure, b.youngs_modulus),
                density: u.o(Q::SteelDensity, b.density),
            }),
            fitting_stiffness: u.o(Q::Stiffness, m.fitting_stiffness),
            normalisation: m.normalisation.map(|n| match n {
                NormalisationType::Printed => ec::Normalisation::Printed,
                NormalisationType::Exact => ec::Normalisation::Exact,
            }),
            amplitude: u.o(Q::Displacement, m.amplitude),
        };
        let o = self.output.cloned().unwrap_or_default();
        CaseSpec {
            string,
            aot,
            well,
            bit,
            top,
            model,
            output: ec::OutputSpec {
                spacing: u.o(Q::Length, o.spacing),
                points: o
                    .points
                    .map(|p| p.into_iter().map(|x| u.v(Q::Length, x)).collect()),
            },
            default_spacing: Some(match self.units {
                Units::Si => ec::DEFAULT_SPACING_SI,
                Units::Field => u.v(Q::Length, ec::DEFAULT_SPACING_FIELD_FT),
            }),
            structure_only: false,
        }
    }
}

fn operation_in(o: OperationType) -> Operation {
    match o {
        OperationType::Sliding => Operation::Sliding,
        OperationType::TrippingIn => Operation::TrippingIn,
        OperationType::TrippingOut => Operation::TrippingOut,
        OperationType::Rotating => Operation::Rotating,
    }
}

fn operation_out(o: Operation) -> OperationType {
    match o {
        Operation::Sliding => OperationType::Sliding,
        Operation::TrippingIn => OperationType::TrippingIn,
        Operation::TrippingOut => OperationType::TrippingOut,
        Operation::Rotating => OperationType::Rotating,
    }
}

fn normal_force_out(m: ec::NormalForceModel) -> NormalForceType {
    match m {
        ec::NormalForceModel::Inclination => NormalForceType::Inclination,
        ec::NormalForceModel::SoftString => NormalForceType::SoftString,
    }
}

/// A wire slide → the engine's (SI), at angular frequency `omega` (rad/s).
pub fn slide(t: &Transfer, units: Units, omega: f64) -> Slide {
    let u = In(units.system());
    Slide {
        slack_off: u.v(Q::Force, t.slack_off),
        slide_velocity: u.v(Q::Velocity, t.slide_velocity),
        omega,
        friction_factor: t.friction_factor,
    }
}

/// A slide's own violations, under `/transfer`, quoting values in `units`.
pub fn slide_violations(s: &Slide, units: Units) -> Vec<ec::Violation> {
    crate::engine::well::transfer::check(s, units.system())
        .into_iter()
        .map(|v| ec::Violation {
            pointer: format!("/transfer{}", v.pointer),
            message: v.message,
        })
        .collect()
}

/// The weight transfer in the reply's units.
pub fn weight_transfer(t: &ETransfer, s: &Slide, mu: f64, units: Units) -> WeightTransfer {
    let o = Out(units.system());
    let reduced: f64 = t
        .with_vibration
        .profile
        .segments
        .iter()
        .filter(|g| g.friction_factor < mu)
        .map(|g| g.s1 - g.s0)
        .sum();
    WeightTransfer {
        slack_off: o.v(Q::Force, s.slack_off),
        slide_velocity: o.v(Q::Velocity, s.slide_velocity),
        friction_factor: finite(mu),
        free_weight: o.v(Q::Force, t.free_weight),
        hook_load: o.v(Q::Force, t.hook_load),
        wob_without_aot: o.v(Q::Force, t.without_vibration.wob),
        wob_with_aot: o.v(Q::Force, t.with_vibration.wob),
        gain: o.v(Q::Force, t.gain()),
        sliding_without_aot: t.without_vibration.sliding,
        sliding_with_aot: t.with_vibration.sliding,
        reduced_friction_length: o.v(Q::Length, reduced),
    }
}

/// The echo of a slide in the request's units, its friction factor resolved.
pub fn transfer_echo(t: &Transfer, mu: f64) -> Transfer {
    Transfer {
        friction_factor: Some(t.friction_factor.unwrap_or(mu)),
        ..t.clone()
    }
}

/// The static-string block of a profile (wave model).
pub fn well_static(case: &ec::Case, profile: &Profile, units: Units) -> Option<WellStatic> {
    let ss = profile.static_load.as_ref()?;
    let o = Out(units.system());
    let free = ss.free_weight;
    let wob = case.well.weight_on_bit;
    // The soft string's own elements; else every component's middle and, where q_N
    // varies inside a component (along a survey), every station in it.
    let max_q = match &case.well.soft_string {
        Some(ss) => ss
            .segments
            .iter()
            .map(|g| g.normal_force)
            .fold(0.0, f64::max),
        None => case
            .components
            .iter()
            .map(|c| case.normal_force(c, c.start + 0.5 * c.length))
            .chain(profile.stations.iter().filter_map(|st| {
                let c = &case.components[st.component?];
                case.normal_force_varies(c)
                    .then(|| case.normal_force(c, st.distance_from_bit))
            }))
            .fold(0.0, f64::max),
    };
    Some(WellStatic {
        normal_force: normal_force_out(case.well.normal_force),
        operation: operation_out(ss.operation),
        weight_on_bit: o.v(Q::Force, ss.wob),
        hook_load: o.v(Q::Force, ss.hook_load()),
        free_weight: o.v(Q::Force, free),
        friction_drag: o.v(Q::Force, (ss.hook_load() - (free - wob)).abs()),
        max_normal_force: o.v(Q::ForcePerLength, max_q),
    })
}

/// Converts SI to the reply's units.
struct Out(UnitSystem);

impl Out {
    fn v(&self, q: Q, x: f64) -> f64 {
        finite(self.0.from_si(q, x))
    }
}

/// The engine never yields non-finite numbers; this keeps a bug from ever becoming
/// invalid JSON (serde_json writes NaN as null).
fn finite(x: f64) -> f64 {
    if x.is_finite() { x } else { 0.0 }
}

/// The resolved case, echoed back in the request's units.
pub fn resolved_inputs(case: &ec::Case, units: Units) -> Case {
    let o = Out(units.system());
    let string = case
        .components
        .iter()
        .map(|c| {
            let (kind, stiffness, mass) = match c.kind {
                ec::ComponentKind::Pipe => (ComponentType::Pipe, None, None),
                ec::ComponentKind::Aot => (ComponentType::Aot, None, None),
                ec::ComponentKind::Spring { stiffness } => (
                    ComponentType::Spring,
                    Some(o.v(Q::Stiffness, stiffness)),
                    None,
                ),
                ec::ComponentKind::Mass { mass } => {
                    (ComponentType::Mass, None, Some(o.v(Q::Mass, mass)))
                }
            };
            Component {
                name: c.name.clone(),
                od: o.v(Q::Diameter, c.od),
                id: o.v(Q::Diameter, c.id),
                length: o.v(Q::Length, c.length),
                kind: Some(kind),
                youngs_modulus: Some(o.v(Q::Pressure, c.youngs_modulus)),
                density: Some(o.v(Q::SteelDensity, c.density)),
                linear_mass: Some(o.v(Q::LinearMass, c.linear_mass)),
                stiffness,
                mass,
                inclination: Some(case.inclination_at(c.start + 0.5 * c.length)),
                sensitive: Some(c.sensitive),
                acceleration_limit_g: c.acceleration_limit_g,
            }
        })
        .collect();
    let a = case.aot;
    let end = |e: ec::End| match e {
        ec::End::Free => End {
            kind: EndType::Free,
            stiffness: None,
            mass: None,
        },
        ec::End::Fixed => End {
            kind: EndType::Fixed,
            stiffness: None,
            mass: None,
        },
        ec::End::MassSpring {
            stiffness,
            mass: 0.0,
        } => End {
            kind: EndType::Spring,
            stiffness: Some(o.v(Q::Stiffness, stiffness)),
            mass: None,
        },
        ec::End::MassSpring { stiffness, mass } => End {
            kind: EndType::MassSpring,
            stiffness: Some(o.v(Q::Stiffness, stiffness)),
            mass: Some(o.v(Q::Mass, mass)),
        },
    };
    let (inclination, survey) = match &case.well.inclination {
        ec::Inclination::Uniform(x) => (Some(*x), None),
        ec::Inclination::Survey(s) => (
            None,
            Some(
                s.iter()
                    .map(|st| SurveyStation {
                        md: o.v(Q::Length, st.md),
                        inclination: st.inclination,
                        azimuth: st.azimuth,
                    })
                    .collect(),
            ),
        ),
    };
    let model = match case.model {
        ec::Model::Wave(w) => Model {
            kind: Some(ModelType::Wave),
            excitation: Some(match w.excitation {
                ec::Excitation::Displacement => ExcitationType::Displacement,
                ec::Excitation::Force => ExcitationType::Force,
            }),
            damping: Some(match w.damping {
                ec::DampingMode::SelfConsistent => DampingType::SelfConsistent,
                ec::DampingMode::Paper => DampingType::Paper,
            }),
            x_floor: Some(w.x_floor),
            tolerance: Some(w.tolerance),
            max_iterations: Some(w.max_iterations as u32),
            element_length: Some(o.v(Q::Length, w.element_length)),
            mesh: Some(if w.graded {
                MeshType::Graded
            } else {
                MeshType::Uniform
            }),
            ..Model::default()
        },
        ec::Model::Paper(p) => Model {
            kind: Some(ModelType::Paper),
            bar: Some(Bar {
                length: o.v(Q::Length, p.length),
                od: Some(o.v(Q::Diameter, p.od)),
                id: Some(o.v(Q::Diameter, p.id)),
                youngs_modulus: Some(o.v(Q::Pressure, p.youngs_modulus)),
                density: Some(o.v(Q::SteelDensity, p.density)),
            }),
            fitting_stiffness: Some(o.v(Q::Stiffness, p.fitting_stiffness)),
            normalisation: Some(match p.normalisation {
                ec::Normalisation::Printed => NormalisationType::Printed,
                ec::Normalisation::Exact => NormalisationType::Exact,
            }),
            amplitude: Some(o.v(
                Q::Displacement,
                if p.amplitude.is_finite() {
                    p.amplitude
                } else {
                    a.delta()
                },
            )),
            ..Model::default()
        },
    };
    Case {
        units: Some(units),
        string,
        aot: Aot {
            spring_rate: o.v(Q::Stiffness, a.spring_rate),
            pump_open_area: o.v(Q::Area, a.pump_open_area),
            pressure_drop: o.v(Q::Pressure, a.pressure_drop),
            frequency: a.frequency,
            position: Some(o.v(Q::Length, a.position)),
        },
        well: Well {
            friction_factor: case.well.friction_factor,
            mud_density: Some(o.v(Q::MudDensity, case.well.mud_density)),
            inclination,
            survey,
            hole_depth: Some(o.v(Q::Length, case.well.hole_depth)),
            viscous_damping: Some(o.v(Q::ViscousDamping, case.well.viscous_damping)),
            normal_force: Some(normal_force_out(case.well.normal_force)),
            weight_on_bit: Some(o.v(Q::Force, case.well.weight_on_bit)),
            operation: Some(operation_out(case.well.operation)),
        },
        ends: Some(Ends {
            bit: Some(end(case.bit)),
            top: Some(end(case.top)),
        }),
        model: Some(model),
        output: Some(Output {
            spacing: Some(o.v(Q::Length, case.spacing)),
            points: case
                .points
                .as_ref()
                .map(|p| p.iter().map(|&x| o.v(Q::Length, x)).collect()),
        }),
        transfer: None,
    }
}

/// A wave (or paper) solve's report, with the time-domain fields absent.
fn wave_solver(r: &SolverReport) -> Solver {
    Solver {
        iterations: r.iterations,
        converged: r.converged,
        residual: finite(r.residual),
        size: r.size,
        periods: None,
        steady_change: None,
        time_step: None,
        steps_per_period: None,
        elements: None,
        energy: None,
    }
}

/// The profile's stations in the reply's units.
pub fn stations(case: &ec::Case, profile: &Profile, units: Units) -> Vec<Station> {
    let o = Out(units.system());
    let w = profile.omega;
    // Each component's name once, shared by its stations.
    let names: Vec<std::sync::Arc<str>> = case
        .components
        .iter()
        .map(|c| c.name.as_str().into())
        .collect();
    let paper_bar: std::sync::Arc<str> = "paper bar".into();
    // q_N of a component it does not vary along, once (a sine per station otherwise);
    // none for the paper model's abstract bar, which `Profile::normal_force` answers.
    let fixed: Vec<Option<f64>> = if matches!(case.model, ec::Model::Paper(_)) {
        Vec::new()
    } else {
        case.components
            .iter()
            .map(|c| (!case.normal_force_varies(c)).then(|| case.normal_force(c, c.start)))
            .collect()
    };
    let normal_force =
        |st: &crate::engine::response::Station| match st.component.and_then(|i| fixed.get(i)) {
            Some(Some(q)) => Some(*q),
            _ => profile.normal_force(case, st),
        };
    let tensions = profile.static_tensions();
    profile
        .stations
        .iter()
        .enumerate()
        .map(|(i, st)| {
            // |U| once (a hypot), then the same products as Station's own methods.
            let d = st.displacement();
            let a = w * w * d;
            Station {
                distance_from_bit: o.v(Q::Length, st.distance_from_bit),
                distance_from_tool: o.v(Q::Length, st.distance_from_tool),
                component: st
                    .component
                    .and_then(|i| names.get(i))
                    .unwrap_or(&paper_bar)
                    .clone(),
                side: st.side.map(|s| match s {
                    ESide::Below => Side::Below,
                    ESide::Above => Side::Above,
                }),
                displacement: o.v(Q::Displacement, d),
                phase: finite(st.phase_deg()),
                velocity: o.v(Q::Velocity, w * d),
                acceleration: o.v(Q::Acceleration, a),
                acceleration_g: finite(a / crate::engine::units::G),
                axial_force: o.v(Q::Force, st.axial_force()),
                // + 0.0: the bit's −WOB of 0 is written 0, not −0.
                static_tension: tensions.as_ref().map(|t| o.v(Q::Force, t[i]) + 0.0),
                normal_force: normal_force(st).map(|q| o.v(Q::ForcePerLength, q)),
                peak_displacement: None,
                mean_displacement: None,
                peak_velocity: None,
            }
        })
        .collect()
}

/// The headline figures of a profile (SI in, reply units out).
pub fn summary(case: &ec::Case, profile: &Profile, units: Units) -> Summary {
    let o = Out(units.system());
    let w = profile.omega;
    let paper = matches!(case.model, ec::Model::Paper(_));
    let bit = (!paper)
        .then(|| {
            profile
                .stations
                .first()
                .map(|s| o.v(Q::Displacement, s.displacement()))
        })
        .flatten();
    let tool = profile
        .stations
        .iter()
        .find(|s| s.side == Some(ESide::Above) && s.component == Some(case.aot_index))
        .or_else(|| {
            profile.stations.iter().min_by(|a, b| {
                a.distance_from_tool
                    .abs()
                    .total_cmp(&b.distance_from_tool.abs())
            })
        })
        .map_or(0.0, |s| o.v(Q::Displacement, s.displacement()));
    let best = profile
        .sensitive_peaks
        .iter()
        .map(|&(i, u)| (w * w * u / crate::engine::units::G, i))
        .max_by(|a, b| a.0.total_cmp(&b.0));
    Summary {
        bit_displacement: bit,
        tool_displacement: tool,
        max_sensitive_acceleration_g: best.map(|(g, _)| finite(g)),
        max_sensitive_component: best.map(|(_, i)| case.components[i].name.clone()),
    }
}

/// The whole `/v1/response` reply.
pub fn response_body(case: &ec::Case, profile: &Profile, units: Units) -> ResponseBody {
    let o = Out(units.system());
    ResponseBody {
        model: match case.model {
            ec::Model::Wave(_) => ModelType::Wave,
            ec::Model::Paper(_) => ModelType::Paper,
        },
        units,
        excitation: Excitation {
            frequency: profile.excitation.frequency,
            displacement: o.v(Q::Displacement, profile.excitation.displacement),
            force: o.v(Q::Force, profile.excitation.force),
            position: o.v(Q::Length, profile.excitation.position),
        },
        natural_frequencies: profile.natural_frequencies.clone(),
        stations: stations(case, profile, units),
        summary: summary(case, profile, units),
        solver: wave_solver(&profile.solver),
        well: well_static(case, profile, units),
        weight_transfer: None,
        warnings: profile.warnings.clone(),
        histories: None,
        comparison: None,
        inputs: resolved_inputs(case, units),
    }
}

/// Fields of `model` that only the time-domain model reads, with their names.
fn time_fields(m: &Model) -> Vec<&'static str> {
    let mut out = Vec::new();
    if m.cfl.is_some() {
        out.push("cfl");
    }
    if m.max_periods.is_some() {
        out.push("max_periods");
    }
    if m.steady_tolerance.is_some() {
        out.push("steady_tolerance");
    }
    if m.history_at.is_some() {
        out.push("history_at");
    }
    if m.compare.is_some() {
        out.push("compare");
    }
    out
}

/// Violations of the rules on the model's type that case validation does not know:
/// time-domain-only fields with another model, and `time_domain` on an endpoint that
/// does not run it (`allowed` false), naming `/model/type`.
pub fn model_type_violations(
    model: Option<&Model>,
    allowed: bool,
    endpoint: &str,
) -> Vec<Violation> {
    let Some(m) = model else {
        return Vec::new();
    };
    let td = m.kind == Some(ModelType::TimeDomain);
    let mut out = Vec::new();
    if td && !allowed {
        out.push(Violation {
            pointer: "/model/type".into(),
            message: format!(
                "model type time_domain is not available on {endpoint}: it integrates one case in time (≈ 0.3 s for the baseline) and runs on /v1/response only; use \"wave\" here"
            ),
        });
    }
    if !td {
        for f in time_fields(m) {
            out.push(Violation {
                pointer: format!("/model/{f}"),
                message: format!("{f} is a time-domain option: it needs \"type\": \"time_domain\""),
            });
        }
    }
    out
}

/// The time-domain options of a `time_domain` model (SI; defaults filled in) and whether
/// the comparison was asked for; None for other models.
pub fn time_options(model: Option<&Model>, units: Units) -> Option<(TimeOptions, bool)> {
    let m = model.filter(|m| m.kind == Some(ModelType::TimeDomain))?;
    let u = In(units.system());
    let d = TimeOptions::default();
    Some((
        TimeOptions {
            element_length: u.o(Q::Length, m.element_length).unwrap_or(d.element_length),
            cfl: m.cfl.unwrap_or(d.cfl),
            max_periods: m.max_periods.map_or(d.max_periods, |n| n as usize),
            steady_tolerance: m.steady_tolerance.unwrap_or(d.steady_tolerance),
            history_at: m
                .history_at
                .as_ref()
                .map(|h| h.iter().map(|&x| u.v(Q::Length, x)).collect())
                .unwrap_or_default(),
        },
        m.compare.unwrap_or(false),
    ))
}

/// The time-domain solver's violations (pointers under `/time`) as fields of `model`.
pub fn time_violations(v: Vec<Violation>) -> Vec<Violation> {
    v.into_iter()
        .map(|x| Violation {
            pointer: match x.pointer.strip_prefix("/time/") {
                Some(rest) => format!("/model/{rest}"),
                None => x.pointer,
            },
            message: x.message,
        })
        .collect()
}

/// Energy: J | ft·lbf.
fn energy(units: Units, x: f64) -> f64 {
    finite(match units {
        Units::Si => x,
        Units::Field => x / (crate::engine::units::FOOT * crate::engine::units::POUND_FORCE),
    })
}

/// The `/v1/response` reply of a time-domain solve: the wave model's shape (first
/// harmonic) plus peaks and means per station, the solver's time-domain report,
/// histories, the comparison, and the time options echoed in `inputs.model`.
pub fn time_response_body(
    case: &ec::Case,
    tp: &TimeProfile,
    opts: &TimeOptions,
    compare: bool,
    units: Units,
) -> ResponseBody {
    let o = Out(units.system());
    let td = &tp.td;
    let mut body = response_body(case, &tp.profile, units);
    body.model = ModelType::TimeDomain;
    for (st, t) in body.stations.iter_mut().zip(&td.stations) {
        st.peak_displacement = Some(o.v(Q::Displacement, t.half_peak_to_peak));
        st.mean_displacement = Some(o.v(Q::Displacement, t.mean));
        st.peak_velocity = Some(o.v(Q::Velocity, t.peak_velocity));
    }
    let measured = td.change < f64::MAX;
    body.solver.periods = Some(td.periods);
    body.solver.steady_change = measured.then(|| finite(td.change));
    body.solver.residual = if measured {
        finite(td.change)
    } else {
        f64::MAX
    };
    body.solver.time_step = Some(finite(td.dt));
    body.solver.steps_per_period = Some(td.steps_per_period);
    body.solver.elements = Some(td.elements);
    body.solver.energy = Some(EnergyBalance {
        excitation_work: energy(units, td.energy.excitation_work),
        friction_dissipation: energy(units, td.energy.friction_dissipation),
        viscous_dissipation: energy(units, td.energy.viscous_dissipation),
        relative_mismatch: finite(td.energy.relative_difference),
    });
    let side = |s: Option<ESide>| {
        s.map(|s| match s {
            ESide::Below => Side::Below,
            ESide::Above => Side::Above,
        })
    };
    if !opts.history_at.is_empty() {
        body.histories = Some(
            td.histories
                .iter()
                .map(|h| History {
                    distance_from_bit: o.v(Q::Length, h.distance_from_bit),
                    side: side(h.side),
                    time: h.time.iter().map(|&t| finite(t)).collect(),
                    displacement: h.u.iter().map(|&x| o.v(Q::Displacement, x)).collect(),
                })
                .collect(),
        );
    }
    if let Some(c) = &tp.comparison {
        let largest = c.largest.map(|i| c.stations[i]);
        body.comparison = Some(Comparison {
            wave_solver: wave_solver(&c.wave_solver),
            stations: c
                .stations
                .iter()
                .map(|d| ComparisonStation {
                    distance_from_bit: o.v(Q::Length, d.distance_from_bit),
                    distance_from_tool: o.v(Q::Length, d.distance_from_tool),
                    side: side(d.side),
                    wave_displacement: o.v(Q::Displacement, d.wave),
                    time_domain_displacement: o.v(Q::Displacement, d.time),
                    difference: o.v(Q::Displacement, d.difference),
                    relative_to_delta: finite(d.relative_to_delta),
                    phase_difference: finite(d.phase_difference_deg),
                })
                .collect(),
            summary: ComparisonSummary {
                largest_difference: largest.map_or(0.0, |d| o.v(Q::Displacement, d.difference)),
                largest_relative_to_delta: largest.map_or(0.0, |d| finite(d.relative_to_delta)),
                largest_at_distance_from_bit: largest
                    .map_or(0.0, |d| o.v(Q::Length, d.distance_from_bit)),
                largest_at_distance_from_tool: largest
                    .map_or(0.0, |d| o.v(Q::Length, d.distance_from_tool)),
                threshold: o.v(Q::Displacement, c.threshold),
                vibrating_length_wave: o.v(Q::Length, c.reach_wave),
                vibrating_length_time_domain: o.v(Q::Length, c.reach_time),
            },
        });
    }
    if let Some(m) = body.inputs.model.as_mut() {
        m.kind = Some(ModelType::TimeDomain);
        m.element_length = Some(o.v(Q::Length, opts.element_length));
        m.cfl = Some(opts.cfl);
        m.max_periods = Some(opts.max_periods as u32);
        m.steady_tolerance = Some(opts.steady_tolerance);
        m.history_at = Some(opts.history_at.iter().map(|&x| o.v(Q::Length, x)).collect());
        m.compare = Some(compare);
    }
    body
}

/// The sweep request's grid → engine spec (SI), with the quadratic law's defaults.
pub fn sweep_spec(req: &SweepGrid, observe: &[f64], case: &ec::Case, units: Units) -> SweepSpec {
    let u = In(units.system());
    let law = match req.pressure_law.clone().unwrap_or(PressureLaw::Quadratic {
        reference_frequency: None,
        reference_pressure_drop: None,
    }) {
        PressureLaw::Constant => EPressureLaw::Constant,
        PressureLaw::Quadratic {
            reference_frequency,
            reference_pressure_drop,
        } => EPressureLaw::Quadratic {
            reference_frequency: reference_frequency.unwrap_or(case.aot.frequency),
            reference_pressure_drop: u
                .o(Q::Pressure, reference_pressure_drop)
                .unwrap_or(case.aot.pressure_drop),
        },
        PressureLaw::Table { points } => EPressureLaw::Table(
            points
                .iter()
                .map(|[f, dp]| (*f, u.v(Q::Pressure, *dp)))
                .collect(),
        ),
    };
    SweepSpec {
        from: req.from,
        to: req.to,
        step: req.step,
        law,
        observe: observe.iter().map(|&s| u.v(Q::Length, s)).collect(),
    }
}

/// The sweep reply.
pub fn sweep_body(sweep: &Sweep, spec: &SweepSpec, units: Units) -> SweepBody {
    let o = Out(units.system());
    SweepBody {
        units,
        observe: spec.observe.iter().map(|&s| o.v(Q::Length, s)).collect(),
        points: sweep
            .points
            .iter()
            .map(|p| {
                let w = 2.0 * std::f64::consts::PI * p.frequency;
                SweepPoint {
                    frequency: p.frequency,
                    pressure_drop: o.v(Q::Pressure, p.pressure_drop),
                    delta: o.v(Q::Displacement, p.delta),
                    displacement: p
                        .values
                        .iter()
                        .map(|v| o.v(Q::Displacement, v.norm()))
                        .collect(),
                    acceleration_g: p
                        .values
                        .iter()
                        .map(|v| finite(w * w * v.norm() / crate::engine::units::G))
                        .collect(),
                    converged: p.converged,
                }
            })
            .collect(),
        natural_frequencies: sweep.natural_frequencies.clone(),
        warnings: sweep.warnings.clone(),
    }
}

/// The placement reply.
pub fn placement_body(
    case: &ec::Case,
    placement: &crate::engine::placement::Placement,
    units: Units,
) -> PlacementBody {
    let o = Out(units.system());
    let candidate = |c: &crate::engine::placement::Candidate| Candidate {
        position: o.v(Q::Length, c.position),
        feasible: c.feasible,
        reason: c.reason.clone(),
        effective_length: o.v(Q::Length, c.effective_length),
        bit_displacement: o.v(Q::Displacement, c.bit_displacement),
        max_sensitive_acceleration_g: c.max_sensitive_acceleration_g.map(finite),
        nearest_natural_frequency: c.nearest_natural_frequency.map(finite),
        frequency_margin: c.frequency_margin.map(finite),
        score: match placement.rank_by {
            RankBy::EffectiveLength => o.v(Q::Length, c.score),
            RankBy::DeliveredWob => o.v(Q::Force, c.score),
        },
        converged: c.converged,
        delivered_wob: c.delivered_wob.map(|w| o.v(Q::Force, w)),
        wob_without_aot: c.wob_without_aot.map(|w| o.v(Q::Force, w)),
    };
    let best = match (placement.best, &placement.best_profile) {
        (Some(i), Some(profile)) => {
            let c = &placement.candidates[i];
            let moved = crate::engine::placement::moved_case(case, c.position).ok();
            moved.map(|m| Best {
                candidate: candidate(c),
                stations: stations(&m, profile, units),
                summary: summary(&m, profile, units),
                natural_frequencies: profile.natural_frequencies.clone(),
            })
        }
        _ => None,
    };
    PlacementBody {
        units,
        candidates: placement.candidates.iter().map(candidate).collect(),
        best,
        amplitude_threshold: o.v(Q::Displacement, placement.amplitude_threshold),
        element_length: o.v(Q::Length, placement.element_length),
        rank_by: match placement.rank_by {
            RankBy::EffectiveLength => RankByType::EffectiveLength,
            RankBy::DeliveredWob => RankByType::DeliveredWob,
        },
        warnings: placement.warnings.clone(),
    }
}
