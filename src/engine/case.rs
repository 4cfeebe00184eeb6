//! The case: what the caller describes (a [`CaseSpec`], SI, with gaps) and what the
//! solvers use (a [`Case`], validated, every default filled in).
//!
//! [`CaseSpec::validate`] is the only way to a [`Case`]; it reports every violated
//! rule at once, each with the JSON pointer of the field it belongs to, so an API can
//! hand them straight back to the caller.

use std::sync::Arc;

use super::units::{G, Quantity, UnitSystem};
use super::well::soft_string::{self, Operation, SoftString};

/// Young's modulus of steel, Pa (paper Table 4; Table 1's AOT-1 test used 200 GPa and
/// says so in its own case).
pub const DEFAULT_YOUNGS_MODULUS: f64 = 210e9;
/// Density of steel, kg/m³ (paper Tables 1, 2 and 4).
pub const DEFAULT_DENSITY: f64 = 7861.0;
/// Wellbore inclination, degrees: horizontal, so the normal force is the paper's `m g`.
pub const DEFAULT_INCLINATION_DEG: f64 = 90.0;
/// Mud density, kg/m³: none, so the normal force is the paper's unbuoyed `m g`.
pub const DEFAULT_MUD_DENSITY: f64 = 0.0;
/// Amplitude floor of the self-consistent damping, as a fraction of δ (physics.md):
/// keeps `c_eq = 4μq/(πωX)` finite where the vibration dies.
pub const DEFAULT_X_FLOOR: f64 = 1e-4;
/// Convergence tolerance of the self-consistent damping, max |ΔX| as a fraction of δ.
pub const DEFAULT_TOLERANCE: f64 = 1e-6;
/// Iteration budget of the self-consistent damping.
pub const DEFAULT_MAX_ITERATIONS: usize = 200;
/// Longest finite element, m. Exact (dynamic-stiffness) elements are exact for uniform
/// damping; with amplitude-dependent damping the answer's elements take it at two Gauss
/// points, an error of O(h⁴): 6 m gives 0.009 % of the peak on the baseline at μ = 0.2
/// (the mean-amplitude elements of the 3 m mesh before them: 0.027 %), inside the 0.1 %
/// budget (tested).
pub const DEFAULT_ELEMENT_LENGTH: f64 = 6.0;
/// Station spacing of the wave model's profile, m (10 m; 30 ft in field units).
pub const DEFAULT_SPACING_SI: f64 = 10.0;
/// Station spacing of the wave model's profile in field units, ft.
pub const DEFAULT_SPACING_FIELD_FT: f64 = 30.0;
/// Acceleration limit of sensitive components when none is given, g. A common MWD
/// axial shock rating class is 20–50 g for sustained vibration; 20 g is the cautious end.
pub const DEFAULT_ACCELERATION_LIMIT_G: f64 = 20.0;

/// Most components a string may have.
pub const MAX_COMPONENTS: usize = 2_000;
/// Longest string, m.
pub const MAX_STRING_LENGTH: f64 = 30_000.0;
/// Most output stations in one profile.
pub const MAX_STATIONS: usize = 20_000;
/// Most survey stations.
pub const MAX_SURVEY_STATIONS: usize = 10_000;
/// Most mesh elements the wave model will build (string length / element length).
pub const MAX_ELEMENTS: usize = 200_000;
/// Highest excitation frequency accepted, Hz (AOTs run at 5–30 Hz).
pub const MAX_FREQUENCY: f64 = 1_000.0;
/// Smallest stroke δ = ΔP A_p / k_s of the tool, m.
pub const MIN_STROKE: f64 = 1e-9;
/// Largest stroke δ of the tool, m.
pub const MAX_STROKE: f64 = 1.0;
/// Smallest steel section π/4 (od² − id²) of a component, m² (1 mm²).
pub const MIN_SECTION_AREA: f64 = 1e-6;
/// Slowest axial wave speed √(EA/m) of a component, m/s.
pub const MIN_WAVE_SPEED: f64 = 100.0;
/// Fastest axial wave speed √(EA/m) of a component, m/s.
pub const MAX_WAVE_SPEED: f64 = 100_000.0;

/// What a component is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ComponentKind {
    /// A uniform tubular (pipe, collar, sub, motor body).
    Pipe,
    /// The axial oscillation tool's body; the excitation acts inside it.
    Aot,
    /// An in-line spring (fitting, shock sub), N/m; a point at its middle.
    Spring {
        /// Axial stiffness, N/m.
        stiffness: f64,
    },
    /// A lumped mass, kg; a point at its middle.
    Mass {
        /// Mass, kg.
        mass: f64,
    },
}

/// Kind as the caller names it (before the stiffness or mass is checked).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KindSpec {
    /// `"pipe"` (default).
    #[default]
    Pipe,
    /// `"aot"`.
    Aot,
    /// `"spring"`.
    Spring,
    /// `"mass"`.
    Mass,
}

/// One component as given (SI).
#[derive(Debug, Clone, Default)]
pub struct ComponentSpec {
    /// Display name.
    pub name: String,
    /// Kind.
    pub kind: KindSpec,
    /// Outer diameter, m.
    pub od: f64,
    /// Inner diameter, m.
    pub id: f64,
    /// Length, m.
    pub length: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus: Option<f64>,
    /// Density, kg/m³.
    pub density: Option<f64>,
    /// Mass per unit length, kg/m (overrides ρA, e.g. pipe with tool joints).
    pub linear_mass: Option<f64>,
    /// Spring stiffness, N/m (spring components).
    pub stiffness: Option<f64>,
    /// Lumped mass, kg (mass components).
    pub mass: Option<f64>,
    /// Inclination of this component, degrees (overrides the well's).
    pub inclination: Option<f64>,
    /// Marked sensitive (MWD, motor): its acceleration is checked.
    pub sensitive: bool,
    /// Acceleration limit, g.
    pub acceleration_limit_g: Option<f64>,
}

/// The AOT's operating parameters as given (SI).
#[derive(Debug, Clone, Default)]
pub struct AotSpec {
    /// Spring rate k_s, N/m.
    pub spring_rate: f64,
    /// Pump open area A_p, m².
    pub pump_open_area: f64,
    /// Pressure drop amplitude ΔP, Pa.
    pub pressure_drop: f64,
    /// Pulse frequency f, Hz.
    pub frequency: f64,
    /// Excitation point, distance from the bit, m (default: middle of the AOT component).
    pub position: Option<f64>,
}

/// One survey station (measured depth, m; angles in degrees).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurveyStation {
    /// Measured depth, m.
    pub md: f64,
    /// Inclination, degrees from vertical.
    pub inclination: f64,
    /// Azimuth, degrees.
    pub azimuth: f64,
}

/// Where the normal (contact) force per length q_N of the Coulomb damping comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NormalForceModel {
    /// `q_N = w_b |sin θ|` (physics.md; the default, unchanged).
    #[default]
    Inclination,
    /// Johancsik soft string: `q_N = |T Δt/Δs + w_b ĝ⊥|` from the static tension T of
    /// [`soft_string`] for the well's weight on bit and operation (tension × dogleg and
    /// weight × inclination).
    SoftString,
}

/// The well as given (SI).
#[derive(Debug, Clone, Default)]
pub struct WellSpec {
    /// Coulomb friction factor μ.
    pub friction_factor: f64,
    /// Mud density, kg/m³.
    pub mud_density: Option<f64>,
    /// Uniform inclination, degrees.
    pub inclination: Option<f64>,
    /// Survey stations.
    pub survey: Option<Vec<SurveyStation>>,
    /// Measured depth of the bit, m.
    pub hole_depth: Option<f64>,
    /// Viscous damping per unit length, N·s/m².
    pub viscous_damping: Option<f64>,
    /// Normal force model (default [`NormalForceModel::Inclination`]).
    pub normal_force: Option<NormalForceModel>,
    /// Static weight on bit for the soft-string integration, N (≥ 0; default 0).
    pub weight_on_bit: Option<f64>,
    /// What the string is doing (default sliding).
    pub operation: Option<Operation>,
}

/// End condition as named by the caller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndType {
    /// `N = 0`.
    Free,
    /// `U = 0`.
    Fixed,
    /// A spring to ground.
    Spring,
    /// A mass on a spring to ground.
    MassSpring,
}

/// An end as given (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndSpec {
    /// Type.
    pub kind: EndType,
    /// Stiffness, N/m.
    pub stiffness: Option<f64>,
    /// Mass, kg.
    pub mass: Option<f64>,
}

/// A resolved end condition.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum End {
    /// Free end, N = 0.
    Free,
    /// Fixed end, U = 0.
    Fixed,
    /// Spring to ground with stiffness k (N/m) and mass M (kg, 0 for a plain spring).
    MassSpring {
        /// Stiffness, N/m.
        stiffness: f64,
        /// Mass, kg.
        mass: f64,
    },
}

impl End {
    /// Whether this end holds the string against rigid-body motion.
    pub fn grounds(self) -> bool {
        match self {
            End::Free => false,
            End::Fixed => true,
            End::MassSpring { stiffness, .. } => stiffness > 0.0,
        }
    }
}

/// How the AOT drives the string.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Excitation {
    /// The paper's concept: a displacement jump `U⁺ − U⁻ = δ` across the tool.
    #[default]
    Displacement,
    /// A spring k_s carrying the pulse force: `U⁺ − U⁻ = (N + F_p)/k_s`.
    Force,
}

/// How the amplitude X in the equivalent Coulomb damping is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DampingMode {
    /// Each element's own amplitude, iterated to a fixed point.
    #[default]
    SelfConsistent,
    /// X = δ everywhere, as the paper does.
    Paper,
}

/// How the paper model's modal load is normalised.
pub use super::paper::Normalisation;

/// Which model and its settings, as given.
#[derive(Debug, Clone, Default)]
pub struct ModelSpec {
    /// `"paper"` when true, else `"wave"`.
    pub paper: bool,
    /// Wave model excitation.
    pub excitation: Option<Excitation>,
    /// Wave model damping.
    pub damping: Option<DampingMode>,
    /// Fraction of δ.
    pub x_floor: Option<f64>,
    /// Fraction of δ.
    pub tolerance: Option<f64>,
    /// Iteration budget.
    pub max_iterations: Option<usize>,
    /// Longest element, m.
    pub element_length: Option<f64>,
    /// The graded mesh (default true; see [`WaveOptions::graded`]).
    pub graded: Option<bool>,
    /// Paper model bar.
    pub bar: Option<BarSpec>,
    /// Paper model fitting stiffness k_f1, N/m.
    pub fitting_stiffness: Option<f64>,
    /// Paper model normalisation.
    pub normalisation: Option<Normalisation>,
    /// Paper model amplitude X, m (default δ).
    pub amplitude: Option<f64>,
}

/// The paper model's uniform bar as given (SI).
#[derive(Debug, Clone, Default)]
pub struct BarSpec {
    /// Length l, m.
    pub length: f64,
    /// Outer diameter, m.
    pub od: Option<f64>,
    /// Inner diameter, m.
    pub id: Option<f64>,
    /// Young's modulus, Pa.
    pub youngs_modulus: Option<f64>,
    /// Density, kg/m³.
    pub density: Option<f64>,
}

/// Output stations as given (SI).
#[derive(Debug, Clone, Default)]
pub struct OutputSpec {
    /// Even spacing, m.
    pub spacing: Option<f64>,
    /// Explicit stations (from the bit for the wave model, from the tool for the paper model).
    pub points: Option<Vec<f64>>,
}

/// A whole case as given, in SI.
#[derive(Debug, Clone, Default)]
pub struct CaseSpec {
    /// From the bit upward.
    pub string: Vec<ComponentSpec>,
    /// Operating parameters.
    pub aot: AotSpec,
    /// Well.
    pub well: WellSpec,
    /// Bit end.
    pub bit: Option<EndSpec>,
    /// Top end.
    pub top: Option<EndSpec>,
    /// Model.
    pub model: ModelSpec,
    /// Output.
    pub output: OutputSpec,
    /// Default station spacing when output.spacing is absent, m (callers in field units
    /// pass 30 ft).
    pub default_spacing: Option<f64>,
    /// Validate the structure only (for natural frequencies): no AOT component is
    /// needed and the operating parameters are checked only where used (k_s in force
    /// mode).
    pub structure_only: bool,
}

/// One violated rule: the JSON pointer of the field and a sentence.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Violation {
    /// RFC 6901 pointer into the request, e.g. `/string/3/id`.
    pub pointer: String,
    /// What is wrong, restating the rule.
    pub message: String,
}

/// A validated component with every property resolved.
#[derive(Debug, Clone)]
pub struct Component {
    /// Display name.
    pub name: String,
    /// Kind.
    pub kind: ComponentKind,
    /// Outer diameter, m.
    pub od: f64,
    /// Inner diameter, m.
    pub id: f64,
    /// Length, m (0 only for point components).
    pub length: f64,
    /// Distance of its lower end from the bit, m.
    pub start: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus: f64,
    /// Density, kg/m³.
    pub density: f64,
    /// Mass per unit length, kg/m.
    pub linear_mass: f64,
    /// Inclination override, degrees.
    pub inclination: Option<f64>,
    /// Sensitive component.
    pub sensitive: bool,
    /// Acceleration limit, g (resolved only for sensitive components).
    pub acceleration_limit_g: Option<f64>,
}

impl Component {
    /// Steel cross-section, m².
    pub fn area(&self) -> f64 {
        std::f64::consts::FRAC_PI_4 * (self.od * self.od - self.id * self.id)
    }
    /// Axial rigidity EA, N.
    pub fn ea(&self) -> f64 {
        self.youngs_modulus * self.area()
    }
    /// Distance of its upper end from the bit, m.
    pub fn end(&self) -> f64 {
        self.start + self.length
    }
    /// Whether the component is a point element (spring or mass).
    pub fn is_point(&self) -> bool {
        matches!(
            self.kind,
            ComponentKind::Spring { .. } | ComponentKind::Mass { .. }
        )
    }
}

/// Validated operating parameters.
#[derive(Debug, Clone, Copy)]
pub struct Aot {
    /// k_s, N/m.
    pub spring_rate: f64,
    /// A_p, m².
    pub pump_open_area: f64,
    /// ΔP, Pa.
    pub pressure_drop: f64,
    /// f, Hz.
    pub frequency: f64,
    /// Excitation point, distance from the bit, m.
    pub position: f64,
}

impl Aot {
    /// Pulse force F_p = ΔP·A_p, N.
    pub fn force(&self) -> f64 {
        self.pressure_drop * self.pump_open_area
    }
    /// Spring displacement δ = F_p / k_s, m (paper Eq. 10).
    pub fn delta(&self) -> f64 {
        self.force() / self.spring_rate
    }
    /// Angular frequency ω = 2πf, rad/s.
    pub fn omega(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.frequency
    }
}

/// Where the inclination comes from.
#[derive(Debug, Clone)]
pub enum Inclination {
    /// One inclination, degrees.
    Uniform(f64),
    /// Survey stations, md increasing.
    Survey(Vec<SurveyStation>),
}

/// Validated well.
#[derive(Debug, Clone)]
pub struct Well {
    /// μ.
    pub friction_factor: f64,
    /// kg/m³.
    pub mud_density: f64,
    /// Inclination source.
    pub inclination: Inclination,
    /// Measured depth of the bit, m.
    pub hole_depth: f64,
    /// N·s/m².
    pub viscous_damping: f64,
    /// Normal force model of the Coulomb damping.
    pub normal_force: NormalForceModel,
    /// Static weight on bit, N.
    pub weight_on_bit: f64,
    /// Operation (sign of the soft-string friction).
    pub operation: Operation,
    /// The soft-string solution q_N(s) is read from, when `normal_force` is
    /// `SoftString` (computed once by [`CaseSpec::validate`], again by
    /// [`Case::refresh_soft_string`] when the string changes).
    pub soft_string: Option<Arc<SoftString>>,
}

impl Well {
    /// Inclination in degrees at measured depth `md`: linear in md between survey
    /// stations, held constant beyond the first and last.
    pub fn inclination_at_md(&self, md: f64) -> f64 {
        match &self.inclination {
            Inclination::Uniform(deg) => *deg,
            Inclination::Survey(st) => {
                let first = st[0];
                let last = st[st.len() - 1];
                if md <= first.md {
                    return first.inclination;
                }
                if md >= last.md {
                    return last.inclination;
                }
                let i = st.partition_point(|p| p.md <= md).max(1);
                let (a, b) = (st[i - 1], st[i]);
                a.inclination + (b.inclination - a.inclination) * (md - a.md) / (b.md - a.md)
            }
        }
    }
}

/// Validated wave-model settings.
#[derive(Debug, Clone, Copy)]
pub struct WaveOptions {
    /// Excitation.
    pub excitation: Excitation,
    /// Damping.
    pub damping: DampingMode,
    /// Fraction of δ.
    pub x_floor: f64,
    /// Fraction of δ.
    pub tolerance: f64,
    /// Budget.
    pub max_iterations: usize,
    /// Longest element, m (with `graded`, the element where the amplitude varies).
    pub element_length: f64,
    /// The default graded mesh: `element_length` where the amplitude varies, up to
    /// four times longer where it is smooth; sensitive components always at the finest
    /// (the rule is on `wave::grading`). False: uniform.
    pub graded: bool,
}

/// Validated paper-model settings.
#[derive(Debug, Clone, Copy)]
pub struct PaperModel {
    /// l, m.
    pub length: f64,
    /// m.
    pub od: f64,
    /// m.
    pub id: f64,
    /// Pa.
    pub youngs_modulus: f64,
    /// kg/m³.
    pub density: f64,
    /// k_f1, N/m.
    pub fitting_stiffness: f64,
    /// Normalisation.
    pub normalisation: Normalisation,
    /// X, m.
    pub amplitude: f64,
}

/// Which model runs.
#[derive(Debug, Clone, Copy)]
pub enum Model {
    /// The multi-section wave model.
    Wave(WaveOptions),
    /// The published single-bar model.
    Paper(PaperModel),
}

/// A validated case: every default filled in.
#[derive(Debug, Clone)]
pub struct Case {
    /// From the bit upward.
    pub components: Vec<Component>,
    /// Index of the AOT component.
    pub aot_index: usize,
    /// Operating parameters.
    pub aot: Aot,
    /// Well.
    pub well: Well,
    /// Bit end (s = 0).
    pub bit: End,
    /// Top end (s = L).
    pub top: End,
    /// Model.
    pub model: Model,
    /// Even station spacing, m.
    pub spacing: f64,
    /// Explicit stations, m.
    pub points: Option<Vec<f64>>,
    /// The units the request gave its values in: messages quote values in them.
    pub units: UnitSystem,
}

impl Case {
    /// String length L, m.
    pub fn length(&self) -> f64 {
        self.components.last().map_or(0.0, Component::end)
    }
    /// Wave-model options, or the defaults when the paper model is selected
    /// (modes and sweeps of a paper case still use the whole string).
    pub fn wave_options(&self) -> WaveOptions {
        match self.model {
            Model::Wave(w) => w,
            Model::Paper(_) => WaveOptions {
                excitation: Excitation::Displacement,
                damping: DampingMode::Paper,
                x_floor: DEFAULT_X_FLOOR,
                tolerance: DEFAULT_TOLERANCE,
                max_iterations: DEFAULT_MAX_ITERATIONS,
                element_length: DEFAULT_ELEMENT_LENGTH,
                graded: true,
            },
        }
    }
    /// Index of the component containing distance `s` from the bit (the lower one at a
    /// joint, the last one at the top).
    pub fn component_at(&self, s: f64) -> usize {
        let i = self.components.partition_point(|c| c.end() < s);
        i.min(self.components.len() - 1)
    }
    /// Inclination in degrees at distance `s` from the bit.
    pub fn inclination_at(&self, s: f64) -> f64 {
        let c = &self.components[self.component_at(s)];
        c.inclination
            .unwrap_or_else(|| self.well.inclination_at_md(self.well.hole_depth - s))
    }
    /// Normal (contact) force per unit length at `s` for component `c`, N/m:
    /// soft-string `q_N = w_b |sin θ|` with buoyed weight `w_b = m g (1 − ρ_mud/ρ)`.
    pub fn normal_force(&self, c: &Component, s: f64) -> f64 {
        if let Some(ss) = &self.well.soft_string {
            return ss.q_in(self.index_of(c), s);
        }
        let buoyancy = (1.0 - self.well.mud_density / c.density).max(0.0);
        // The component's own inclination, never its neighbour's at a shared joint.
        let inclination = c
            .inclination
            .unwrap_or_else(|| self.well.inclination_at_md(self.well.hole_depth - s));
        c.linear_mass * G * buoyancy * inclination.to_radians().sin().abs()
    }
}

impl Case {
    /// Index of component `c` (one of `self.components`), found by its start; a
    /// component that is not one of them gives the one containing its start.
    fn index_of(&self, c: &Component) -> usize {
        let first = self.components.partition_point(|x| x.start < c.start);
        (first..self.components.len())
            .take_while(|&i| self.components[i].start <= c.start)
            .find(|&i| std::ptr::eq(&self.components[i], c))
            .unwrap_or_else(|| self.component_at(c.start))
    }

    /// Whether q_N varies along a component (a survey or the soft string), so the
    /// chain samples it per element instead of once per component.
    pub fn normal_force_varies(&self, c: &Component) -> bool {
        self.well.soft_string.is_some()
            || (matches!(self.well.inclination, Inclination::Survey(_)) && c.inclination.is_none())
    }

    /// The soft-string options of the well: its weight on bit and operation, the case's
    /// friction factor, the default element length.
    pub fn soft_string_options(&self) -> soft_string::Options {
        soft_string::Options {
            wob: self.well.weight_on_bit,
            operation: self.well.operation,
            ..Default::default()
        }
    }

    /// The static soft-string solution of the string in its well (weight on bit and
    /// operation of `well`): the stored one under the soft-string normal force model,
    /// else computed now.
    pub fn static_string(&self) -> Result<Arc<SoftString>, Vec<Violation>> {
        match &self.well.soft_string {
            Some(ss) => Ok(ss.clone()),
            None => soft_string::solve(self, &self.soft_string_options()).map(Arc::new),
        }
    }

    /// Recompute the stored soft-string solution after the string changed (e.g. the
    /// tool moved): the tension, hence q_N, depends on where each weight is. A no-op
    /// under the inclination model.
    pub fn refresh_soft_string(&mut self) -> Result<(), Vec<Violation>> {
        if self.well.normal_force == NormalForceModel::SoftString {
            self.well.soft_string = None;
            let ss = soft_string::solve(self, &self.soft_string_options())?;
            self.well.soft_string = Some(Arc::new(ss));
        }
        Ok(())
    }
}

/// Why elements of `h` m are refused on a `length` m string (more than [`MAX_ELEMENTS`]),
/// in `units`; shared by every model with a mesh.
pub fn too_many_elements(units: UnitSystem, h: f64, length: f64) -> String {
    format!(
        "element_length {} would need {:.0} elements for a {} string; at most {MAX_ELEMENTS} are allowed",
        units.show(Quantity::Length, h),
        (length / h).ceil(),
        units.show(Quantity::Length, length)
    )
}

/// Collects violations with their pointers; quotes values in the request's units.
struct Checker {
    violations: Vec<Violation>,
    units: UnitSystem,
}

impl Checker {
    fn new(units: UnitSystem) -> Self {
        Checker {
            violations: Vec::new(),
            units,
        }
    }
    fn fail(&mut self, pointer: impl Into<String>, message: impl Into<String>) {
        self.violations.push(Violation {
            pointer: pointer.into(),
            message: message.into(),
        });
    }
    /// The SI value `v` of a `q` as the request gave it (see [`UnitSystem::show`]).
    fn show(&self, q: Quantity, v: f64) -> String {
        self.units.show(q, v)
    }
    /// An inclination in [0°, 180°] (0° vertical, 90° horizontal).
    fn inclination(&mut self, p: &str, v: f64) -> bool {
        self.range(
            p,
            "inclination",
            Quantity::Dimensionless,
            v,
            0.0,
            false,
            180.0,
        )
    }

    /// A finite number in [lo, hi] (with `lo_open` excluding lo).
    #[allow(clippy::too_many_arguments)]
    fn range(
        &mut self,
        p: &str,
        what: &str,
        q: Quantity,
        v: f64,
        lo: f64,
        lo_open: bool,
        hi: f64,
    ) -> bool {
        if !v.is_finite() {
            self.fail(p, format!("{what} must be a finite number, got {v}"));
            return false;
        }
        let below = if lo_open { v <= lo } else { v < lo };
        if below {
            let op = if lo_open { ">" } else { "≥" };
            let msg = format!(
                "{what} must be {op} {}, got {}",
                self.show(q, lo),
                self.show(q, v)
            );
            self.fail(p, msg);
            return false;
        }
        if v > hi {
            let msg = format!(
                "{what} must be ≤ {}, got {}",
                self.show(q, hi),
                self.show(q, v)
            );
            self.fail(p, msg);
            return false;
        }
        true
    }
    fn positive(&mut self, p: &str, what: &str, q: Quantity, v: f64, hi: f64) -> bool {
        self.range(p, what, q, v, 0.0, true, hi)
    }
}

impl CaseSpec {
    /// Check every rule and resolve every default; all violations at once, their
    /// values quoted in SI.
    pub fn validate(&self) -> Result<Case, Vec<Violation>> {
        self.validate_in(UnitSystem::Si)
    }

    /// [`Self::validate`] for a request made in `units`: the messages quote values in
    /// them (the spec itself is SI).
    pub fn validate_in(&self, units: UnitSystem) -> Result<Case, Vec<Violation>> {
        let mut ck = Checker::new(units);
        let components = self.check_string(&mut ck);
        let aot_indices: Vec<usize> = self
            .string
            .iter()
            .enumerate()
            .filter(|(_, c)| c.kind == KindSpec::Aot)
            .map(|(i, _)| i)
            .collect();
        let allowed = aot_indices.len() == 1 || (self.structure_only && aot_indices.is_empty());
        if !self.string.is_empty() && !allowed {
            ck.fail(
                "/string",
                format!(
                    "exactly one component must have type \"aot\", found {}",
                    aot_indices.len()
                ),
            );
        }
        let aot = if self.structure_only {
            self.structure_aot(&mut ck, &components, aot_indices.first().copied())
        } else {
            self.check_aot(&mut ck, &components, aot_indices.first().copied())
        };
        let length = components.last().map_or(0.0, Component::end);
        let well = self.check_well(&mut ck, length);
        let bit = check_end(&mut ck, "/ends/bit", self.bit, End::Free);
        let top = check_end(&mut ck, "/ends/top", self.top, End::Fixed);
        let model = self.check_model(&mut ck, &components, aot_indices.first().copied(), length);
        let (spacing, points) = self.check_output(&mut ck, &model, length);

        if !ck.violations.is_empty() {
            return Err(ck.violations);
        }
        let mut case = Case {
            components,
            aot_index: aot_indices.first().copied().unwrap_or(0),
            aot: aot.expect("checked"),
            well: well.expect("checked"),
            bit,
            top,
            model: model.expect("checked"),
            spacing,
            points,
            units,
        };
        case.refresh_soft_string()?;
        Ok(case)
    }

    fn check_string(&self, ck: &mut Checker) -> Vec<Component> {
        if self.string.is_empty() {
            ck.fail("/string", "the string must have at least one component");
        }
        if self.string.len() > MAX_COMPONENTS {
            ck.fail(
                "/string",
                format!(
                    "at most {MAX_COMPONENTS} components are allowed, got {}",
                    self.string.len()
                ),
            );
            return Vec::new();
        }
        let mut out = Vec::with_capacity(self.string.len());
        let mut start = 0.0;
        for (i, c) in self.string.iter().enumerate() {
            let p = |f: &str| format!("/string/{i}/{f}");
            let mut ok = ck.positive(&p("od"), "od", Quantity::Diameter, c.od, 2.0);
            ok &= ck.range(&p("id"), "id", Quantity::Diameter, c.id, 0.0, false, 2.0);
            if ok && c.id >= c.od {
                let msg = format!(
                    "id must be smaller than od ({} ≥ {})",
                    ck.show(Quantity::Diameter, c.id),
                    ck.show(Quantity::Diameter, c.od)
                );
                ck.fail(p("id"), msg);
                ok = false;
            }
            let point = matches!(c.kind, KindSpec::Spring | KindSpec::Mass);
            ok &= if point {
                ck.range(
                    &p("length"),
                    "length",
                    Quantity::Length,
                    c.length,
                    0.0,
                    false,
                    MAX_STRING_LENGTH,
                )
            } else {
                ck.positive(
                    &p("length"),
                    "length",
                    Quantity::Length,
                    c.length,
                    MAX_STRING_LENGTH,
                )
            };
            let e = c.youngs_modulus.unwrap_or(DEFAULT_YOUNGS_MODULUS);
            ok &= ck.range(
                &p("youngs_modulus"),
                "youngs_modulus",
                Quantity::Pressure,
                e,
                1e8,
                false,
                1e13,
            );
            let rho = c.density.unwrap_or(DEFAULT_DENSITY);
            ok &= ck.range(
                &p("density"),
                "density",
                Quantity::SteelDensity,
                rho,
                100.0,
                false,
                50_000.0,
            );
            if let Some(m) = c.linear_mass {
                ok &= ck.positive(
                    &p("linear_mass"),
                    "linear_mass",
                    Quantity::LinearMass,
                    m,
                    1e5,
                );
            }
            if let Some(inc) = c.inclination {
                ok &= ck.inclination(&p("inclination"), inc);
            }
            if let Some(g) = c.acceleration_limit_g {
                ok &= ck.positive(
                    &p("acceleration_limit_g"),
                    "acceleration_limit_g",
                    Quantity::Dimensionless,
                    g,
                    1e6,
                );
            }
            let kind = match c.kind {
                KindSpec::Pipe => ComponentKind::Pipe,
                KindSpec::Aot => ComponentKind::Aot,
                KindSpec::Spring => match c.stiffness {
                    Some(k) => {
                        ok &=
                            ck.positive(&p("stiffness"), "stiffness", Quantity::Stiffness, k, 1e13);
                        ComponentKind::Spring { stiffness: k }
                    }
                    None => {
                        ck.fail(p("stiffness"), "a spring component needs a stiffness");
                        ok = false;
                        ComponentKind::Pipe
                    }
                },
                KindSpec::Mass => match c.mass {
                    Some(m) => {
                        ok &= ck.positive(&p("mass"), "mass", Quantity::Mass, m, 1e7);
                        ComponentKind::Mass { mass: m }
                    }
                    None => {
                        ck.fail(p("mass"), "a mass component needs a mass");
                        ok = false;
                        ComponentKind::Pipe
                    }
                },
            };
            if !ok {
                continue;
            }
            let area = std::f64::consts::FRAC_PI_4 * (c.od * c.od - c.id * c.id);
            let linear_mass = c.linear_mass.unwrap_or(rho * area);
            if area < MIN_SECTION_AREA {
                let msg = format!(
                    "the steel section π/4 (od² − id²) is {}, at least {} is needed",
                    ck.show(Quantity::Area, area),
                    ck.show(Quantity::Area, MIN_SECTION_AREA)
                );
                ck.fail(p("id"), msg);
                continue;
            }
            // Far outside any tubular's √(EA/m) (steel ≈ 5,100 m/s) the string would have
            // countless modes below the excitation, or none, and no answer would mean much.
            let speed = (e * area / linear_mass).sqrt();
            if !(MIN_WAVE_SPEED..=MAX_WAVE_SPEED).contains(&speed) {
                let field = if c.linear_mass.is_some() {
                    "linear_mass"
                } else {
                    "youngs_modulus"
                };
                let msg = format!(
                    "the axial wave speed √(EA/m) is {}, it must be in [{}, {}]: check youngs_modulus, density or linear_mass and the section",
                    ck.show(Quantity::Velocity, speed),
                    ck.show(Quantity::Velocity, MIN_WAVE_SPEED),
                    ck.show(Quantity::Velocity, MAX_WAVE_SPEED)
                );
                ck.fail(p(field), msg);
                continue;
            }
            let comp = Component {
                name: c.name.clone(),
                kind,
                od: c.od,
                id: c.id,
                length: c.length,
                start,
                youngs_modulus: e,
                density: rho,
                linear_mass,
                inclination: c.inclination,
                sensitive: c.sensitive,
                acceleration_limit_g: c
                    .acceleration_limit_g
                    .or(c.sensitive.then_some(DEFAULT_ACCELERATION_LIMIT_G)),
            };
            start += c.length;
            out.push(comp);
        }
        if start > MAX_STRING_LENGTH {
            let msg = format!(
                "the string may be at most {} long, got {}",
                ck.show(Quantity::Length, MAX_STRING_LENGTH),
                ck.show(Quantity::Length, start)
            );
            ck.fail("/string", msg);
        }
        if out.len() == self.string.len() && !out.is_empty() && start <= 0.0 {
            ck.fail("/string", "the string must have a positive total length");
        }
        out
    }

    fn check_aot(
        &self,
        ck: &mut Checker,
        components: &[Component],
        aot_index: Option<usize>,
    ) -> Option<Aot> {
        let a = &self.aot;
        let mut ok = ck.positive(
            "/aot/spring_rate",
            "spring_rate",
            Quantity::Stiffness,
            a.spring_rate,
            1e12,
        );
        ok &= ck.positive(
            "/aot/pump_open_area",
            "pump_open_area",
            Quantity::Area,
            a.pump_open_area,
            10.0,
        );
        ok &= ck.positive(
            "/aot/pressure_drop",
            "pressure_drop",
            Quantity::Pressure,
            a.pressure_drop,
            1e9,
        );
        ok &= ck.positive(
            "/aot/frequency",
            "frequency",
            Quantity::Dimensionless,
            a.frequency,
            MAX_FREQUENCY,
        );
        let mut aot = Aot {
            spring_rate: a.spring_rate,
            pump_open_area: a.pump_open_area,
            pressure_drop: a.pressure_drop,
            frequency: a.frequency,
            position: f64::NAN,
        };
        let stroke = aot.delta();
        if ok && !(MIN_STROKE..=MAX_STROKE).contains(&stroke) {
            let msg = format!(
                "the tool's stroke δ = pressure_drop × pump_open_area / spring_rate is {}, it must be in [{}, {}] (AOTs stroke a few mm)",
                ck.show(Quantity::Displacement, stroke),
                ck.show(Quantity::Displacement, MIN_STROKE),
                ck.show(Quantity::Displacement, MAX_STROKE)
            );
            ck.fail("/aot/spring_rate", msg);
            ok = false;
        }
        let complete = components.len() == self.string.len();
        let mut position = f64::NAN;
        if let (Some(i), true) = (aot_index, complete) {
            let c = &components[i];
            position = a.position.unwrap_or(c.start + 0.5 * c.length);
            if a.position.is_some()
                && ck.range(
                    "/aot/position",
                    "position",
                    Quantity::Length,
                    position,
                    0.0,
                    false,
                    MAX_STRING_LENGTH,
                )
                && (position < c.start - 1e-9 || position > c.end() + 1e-9)
            {
                let msg = format!(
                    "position must lie inside the AOT component \"{}\" ({} to {} from the bit), got {}",
                    c.name,
                    ck.show(Quantity::Length, c.start),
                    ck.show(Quantity::Length, c.end()),
                    ck.show(Quantity::Length, position)
                );
                ck.fail("/aot/position", msg);
                ok = false;
            }
            position = position.clamp(c.start, c.end());
        }
        aot.position = position;
        ok.then_some(aot)
    }

    /// Operating parameters for a structure-only case: k_s is checked in force mode
    /// (it is in series there); the rest is unused and filled with harmless values.
    fn structure_aot(
        &self,
        ck: &mut Checker,
        components: &[Component],
        aot_index: Option<usize>,
    ) -> Option<Aot> {
        let force = self.model.excitation == Some(Excitation::Force) && aot_index.is_some();
        let k = self.aot.spring_rate;
        if force
            && !ck.positive(
                "/aot/spring_rate",
                "spring_rate (force excitation puts k_s in series)",
                Quantity::Stiffness,
                k,
                1e12,
            )
        {
            return None;
        }
        let position = aot_index
            .filter(|_| components.len() == self.string.len())
            .map_or(0.0, |i| components[i].start + 0.5 * components[i].length);
        Some(Aot {
            spring_rate: if k > 0.0 && k.is_finite() { k } else { 1.0 },
            pump_open_area: 1.0,
            pressure_drop: 1.0,
            frequency: 1.0,
            position,
        })
    }

    fn check_well(&self, ck: &mut Checker, length: f64) -> Option<Well> {
        let w = &self.well;
        let mut ok = ck.range(
            "/well/friction_factor",
            "friction_factor",
            Quantity::Dimensionless,
            w.friction_factor,
            0.0,
            false,
            5.0,
        );
        let mud = w.mud_density.unwrap_or(DEFAULT_MUD_DENSITY);
        ok &= ck.range(
            "/well/mud_density",
            "mud_density",
            Quantity::MudDensity,
            mud,
            0.0,
            false,
            5_000.0,
        );
        let visc = w.viscous_damping.unwrap_or(0.0);
        ok &= ck.range(
            "/well/viscous_damping",
            "viscous_damping",
            Quantity::ViscousDamping,
            visc,
            0.0,
            false,
            1e9,
        );
        let hole_depth = w.hole_depth.unwrap_or(length);
        if w.hole_depth.is_some()
            && ck.range(
                "/well/hole_depth",
                "hole_depth",
                Quantity::Length,
                hole_depth,
                0.0,
                true,
                MAX_STRING_LENGTH * 2.0,
            )
            && hole_depth + 1e-9 < length
        {
            let msg = format!(
                "hole_depth ({}) must be at least the string length ({}): the bit is at hole_depth and the top at or below the surface",
                ck.show(Quantity::Length, hole_depth),
                ck.show(Quantity::Length, length)
            );
            ck.fail("/well/hole_depth", msg);
            ok = false;
        }
        if w.inclination.is_some() && w.survey.is_some() {
            ck.fail(
                "/well/inclination",
                "give either inclination or survey, not both",
            );
            ok = false;
        }
        let inclination = if let Some(survey) = &w.survey {
            ok &= check_survey(ck, survey);
            Inclination::Survey(survey.clone())
        } else {
            let inc = w.inclination.unwrap_or(DEFAULT_INCLINATION_DEG);
            ok &= ck.inclination("/well/inclination", inc);
            Inclination::Uniform(inc)
        };
        let wob = w.weight_on_bit.unwrap_or(0.0);
        ok &= ck.range(
            "/well/weight_on_bit",
            "weight_on_bit",
            Quantity::Force,
            wob,
            0.0,
            false,
            1e8,
        );
        ok.then_some(Well {
            friction_factor: w.friction_factor,
            mud_density: mud,
            inclination,
            hole_depth,
            viscous_damping: visc,
            normal_force: w.normal_force.unwrap_or_default(),
            weight_on_bit: wob,
            operation: w.operation.unwrap_or_default(),
            soft_string: None,
        })
    }

    fn check_model(
        &self,
        ck: &mut Checker,
        components: &[Component],
        aot_index: Option<usize>,
        length: f64,
    ) -> Option<Model> {
        let m = &self.model;
        if !m.paper {
            let x_floor = m.x_floor.unwrap_or(DEFAULT_X_FLOOR);
            let mut ok = ck.range(
                "/model/x_floor",
                "x_floor",
                Quantity::Dimensionless,
                x_floor,
                0.0,
                true,
                1.0,
            );
            let tolerance = m.tolerance.unwrap_or(DEFAULT_TOLERANCE);
            ok &= ck.range(
                "/model/tolerance",
                "tolerance",
                Quantity::Dimensionless,
                tolerance,
                0.0,
                true,
                0.1,
            );
            let max_iterations = m.max_iterations.unwrap_or(DEFAULT_MAX_ITERATIONS);
            if !(1..=10_000).contains(&max_iterations) {
                ck.fail(
                    "/model/max_iterations",
                    format!("max_iterations must be between 1 and 10000, got {max_iterations}"),
                );
                ok = false;
            }
            let h = m.element_length.unwrap_or(DEFAULT_ELEMENT_LENGTH);
            if ck.range(
                "/model/element_length",
                "element_length",
                Quantity::Length,
                h,
                0.01,
                false,
                1000.0,
            ) && length / h > MAX_ELEMENTS as f64
            {
                let msg = too_many_elements(ck.units, h, length);
                ck.fail("/model/element_length", msg);
                ok = false;
            }
            return ok.then_some(Model::Wave(WaveOptions {
                excitation: m.excitation.unwrap_or_default(),
                damping: m.damping.unwrap_or_default(),
                x_floor,
                tolerance,
                max_iterations,
                element_length: h,
                graded: m.graded.unwrap_or(true),
            }));
        }
        // Paper model: the bar defaults to the component directly above the tool.
        let mut ok = true;
        let Some(bar) = &m.bar else {
            ck.fail("/model/bar", "the paper model needs a bar with a length");
            return None;
        };
        ok &= ck.positive(
            "/model/bar/length",
            "bar length",
            Quantity::Length,
            bar.length,
            1e5,
        );
        let kf = m.fitting_stiffness.unwrap_or(f64::NAN);
        if m.fitting_stiffness.is_none() {
            ck.fail(
                "/model/fitting_stiffness",
                "the paper model needs fitting_stiffness (k_f1)",
            );
            ok = false;
        } else {
            ok &= ck.positive(
                "/model/fitting_stiffness",
                "fitting_stiffness",
                Quantity::Stiffness,
                kf,
                1e13,
            );
        }
        let source = aot_index
            .filter(|_| components.len() == self.string.len())
            .map(|i| components.get(i + 1).unwrap_or(&components[i]));
        let pick = |given: Option<f64>, f: fn(&Component) -> f64| {
            given.or(source.map(f)).unwrap_or(f64::NAN)
        };
        let od = pick(bar.od, |c| c.od);
        let id = pick(bar.id, |c| c.id);
        let e = pick(bar.youngs_modulus, |c| c.youngs_modulus);
        let rho = pick(bar.density, |c| c.density);
        if source.is_some() || bar.od.is_some() {
            ok &= ck.positive("/model/bar/od", "bar od", Quantity::Diameter, od, 2.0);
        }
        if source.is_some() || bar.id.is_some() {
            ok &= ck.range(
                "/model/bar/id",
                "bar id",
                Quantity::Diameter,
                id,
                0.0,
                false,
                2.0,
            );
            if ok && id >= od {
                let msg = format!(
                    "bar id must be smaller than od ({} ≥ {})",
                    ck.show(Quantity::Diameter, id),
                    ck.show(Quantity::Diameter, od)
                );
                ck.fail("/model/bar/id", msg);
                ok = false;
            }
        }
        if bar.youngs_modulus.is_some() {
            ok &= ck.range(
                "/model/bar/youngs_modulus",
                "bar youngs_modulus",
                Quantity::Pressure,
                e,
                1e8,
                false,
                1e13,
            );
        }
        if bar.density.is_some() {
            ok &= ck.range(
                "/model/bar/density",
                "bar density",
                Quantity::SteelDensity,
                rho,
                100.0,
                false,
                50_000.0,
            );
        }
        let amplitude = m.amplitude.unwrap_or(f64::NAN);
        if let Some(x) = m.amplitude {
            ok &= ck.positive(
                "/model/amplitude",
                "amplitude",
                Quantity::Displacement,
                x,
                10.0,
            );
        }
        ok.then_some(Model::Paper(PaperModel {
            length: bar.length,
            od,
            id,
            youngs_modulus: e,
            density: rho,
            fitting_stiffness: kf,
            normalisation: m.normalisation.unwrap_or(Normalisation::Printed),
            amplitude,
        }))
        .filter(|_| od.is_finite() && id.is_finite() && e.is_finite() && rho.is_finite())
    }

    fn check_output(
        &self,
        ck: &mut Checker,
        model: &Option<Model>,
        length: f64,
    ) -> (f64, Option<Vec<f64>>) {
        let span = match model {
            Some(Model::Paper(p)) => p.length,
            _ => length,
        };
        let default = match model {
            Some(Model::Paper(p)) => p.length / 50.0,
            _ => self.default_spacing.unwrap_or(DEFAULT_SPACING_SI),
        };
        let spacing = self.output.spacing.unwrap_or(default);
        if self.output.spacing.is_some()
            && ck.positive("/output/spacing", "spacing", Quantity::Length, spacing, 1e6)
            && span / spacing > MAX_STATIONS as f64
        {
            let msg = format!(
                "spacing {} gives {:.0} stations over {}; at most {MAX_STATIONS} are allowed",
                ck.show(Quantity::Length, spacing),
                (span / spacing).ceil(),
                ck.show(Quantity::Length, span)
            );
            ck.fail("/output/spacing", msg);
        }
        if let Some(points) = &self.output.points {
            if points.len() > MAX_STATIONS {
                ck.fail(
                    "/output/points",
                    format!(
                        "at most {MAX_STATIONS} points are allowed, got {}",
                        points.len()
                    ),
                );
            } else {
                for (i, &x) in points.iter().enumerate() {
                    ck.range(
                        &format!("/output/points/{i}"),
                        "point",
                        Quantity::Length,
                        x,
                        0.0,
                        false,
                        span + 1e-9,
                    );
                }
            }
        }
        (spacing, self.output.points.clone())
    }
}

fn check_survey(ck: &mut Checker, survey: &[SurveyStation]) -> bool {
    let mut ok = true;
    if survey.is_empty() {
        ck.fail("/well/survey", "the survey must have at least one station");
        return false;
    }
    if survey.len() > MAX_SURVEY_STATIONS {
        ck.fail(
            "/well/survey",
            format!(
                "at most {MAX_SURVEY_STATIONS} survey stations are allowed, got {}",
                survey.len()
            ),
        );
        return false;
    }
    for (i, st) in survey.iter().enumerate() {
        let p = |f: &str| format!("/well/survey/{i}/{f}");
        ok &= ck.range(&p("md"), "md", Quantity::Length, st.md, 0.0, false, 1e5);
        ok &= ck.inclination(&p("inclination"), st.inclination);
        ok &= ck.range(
            &p("azimuth"),
            "azimuth",
            Quantity::Dimensionless,
            st.azimuth,
            0.0,
            false,
            360.0,
        );
        if i > 0 && st.md.is_finite() && st.md <= survey[i - 1].md {
            let msg = format!(
                "survey md must increase strictly: {} follows {}",
                ck.show(Quantity::Length, st.md),
                ck.show(Quantity::Length, survey[i - 1].md)
            );
            ck.fail(p("md"), msg);
            ok = false;
        }
    }
    ok
}

fn check_end(ck: &mut Checker, p: &str, spec: Option<EndSpec>, default: End) -> End {
    let Some(e) = spec else { return default };
    let stiffness = |ck: &mut Checker, required: bool| match e.stiffness {
        Some(k) => {
            ck.range(
                &format!("{p}/stiffness"),
                "stiffness",
                Quantity::Stiffness,
                k,
                0.0,
                false,
                1e13,
            );
            k
        }
        None => {
            if required {
                let kind = match e.kind {
                    EndType::MassSpring => "mass_spring",
                    _ => "spring",
                };
                ck.fail(
                    format!("{p}/stiffness"),
                    format!("a {kind} end needs a stiffness"),
                );
            }
            0.0
        }
    };
    match e.kind {
        EndType::Free => End::Free,
        EndType::Fixed => End::Fixed,
        EndType::Spring => {
            let k = stiffness(ck, true);
            End::MassSpring {
                stiffness: k,
                mass: 0.0,
            }
        }
        EndType::MassSpring => {
            let k = stiffness(ck, true);
            let m = match e.mass {
                Some(m) => {
                    ck.range(
                        &format!("{p}/mass"),
                        "mass",
                        Quantity::Mass,
                        m,
                        0.0,
                        false,
                        1e8,
                    );
                    m
                }
                None => {
                    ck.fail(format!("{p}/mass"), "a mass_spring end needs a mass");
                    0.0
                }
            };
            End::MassSpring {
                stiffness: k,
                mass: m,
            }
        }
    }
}

pub mod samples {
    //! Reference cases shared by the engine's tests and the benchmarks: the paper's
    //! Table 3 baseline string and uniform 5" × 4.28" drill-pipe strings, all with the
    //! Table 4 AOT-3 at 19 Hz and default model settings.
    use super::*;

    fn pipe(name: &str, od: f64, id: f64, length: f64) -> ComponentSpec {
        ComponentSpec {
            name: name.into(),
            od,
            id,
            length,
            ..Default::default()
        }
    }

    /// The paper's Table 3 baseline string with the Table 4 AOT-3, μ = 0.2 (SI).
    pub fn baseline() -> CaseSpec {
        let mut string = vec![
            pipe("Bit", 0.216, 0.057, 0.26),
            pipe("Motor", 0.171, 0.121, 7.71),
            pipe("Float Sub", 0.171, 0.070, 0.96),
            pipe("UBHO", 0.171, 0.079, 0.91),
            pipe("2 x NMDC", 0.168, 0.083, 18.29),
            pipe("Flex Joint", 0.171, 0.076, 2.13),
            pipe("Crossover Sub", 0.171, 0.076, 0.91),
            pipe("81 x Drillpipe", 0.127, 0.109, 731.52),
            pipe("AOT-3", 0.171, 0.071, 4.27),
            pipe("DP to Surface", 0.127, 0.109, 3260.14),
        ];
        string[8].kind = KindSpec::Aot;
        for i in [1, 3, 4] {
            string[i].sensitive = true;
        }
        CaseSpec {
            string,
            aot: AotSpec {
                spring_rate: 6.12e6,
                pump_open_area: 0.010,
                pressure_drop: 5.86e6,
                frequency: 19.0,
                position: None,
            },
            well: WellSpec {
                friction_factor: 0.2,
                ..Default::default()
            },
            ..Default::default()
        }
    }

    /// A uniform pipe of `length` m with the AOT (a 1 m pipe body) at its bottom (the
    /// closed-form check of physics.md), friction factor `friction`.
    pub fn uniform(length: f64, friction: f64) -> CaseSpec {
        let mut aot = pipe("AOT", 0.127, 0.109, 1.0);
        aot.kind = KindSpec::Aot;
        CaseSpec {
            string: vec![aot, pipe("DP", 0.127, 0.109, length - 1.0)],
            aot: AotSpec {
                spring_rate: 6.12e6,
                pump_open_area: 0.010,
                pressure_drop: 5.86e6,
                frequency: 19.0,
                position: None,
            },
            well: WellSpec {
                friction_factor: friction,
                ..Default::default()
            },
            ..Default::default()
        }
    }

    /// [`uniform`] of `length` m in all, with `below` m of the same pipe under the tool.
    pub fn uniform_above(length: f64, friction: f64, below: f64) -> CaseSpec {
        let mut spec = uniform(length - below, friction);
        let mut pipe = spec.string[1].clone();
        pipe.name = "DP below".into();
        pipe.length = below;
        spec.string.insert(0, pipe);
        spec
    }
}

#[cfg(test)]
mod tests {
    use super::samples::*;
    use super::*;

    fn pointers(spec: &CaseSpec) -> Vec<String> {
        spec.validate()
            .expect_err("should be invalid")
            .into_iter()
            .map(|v| v.pointer)
            .collect()
    }

    #[test]
    fn baseline_validates_with_documented_defaults() {
        let case = baseline().validate().expect("valid");
        assert_eq!(case.aot_index, 8);
        assert!((case.length() - 4027.1).abs() < 1e-6);
        assert_eq!(case.bit, End::Free);
        assert_eq!(case.top, End::Fixed);
        // δ for AOT-3 (physics.md): 9.575 mm.
        assert!((case.aot.delta() * 1e3 - 9.575).abs() < 5e-4);
        // The excitation is at the middle of the tool body.
        let c = &case.components[8];
        assert!((case.aot.position - (c.start + c.length / 2.0)).abs() < 1e-12);
        assert_eq!(case.components[1].acceleration_limit_g, Some(20.0));
        assert_eq!(case.components[0].acceleration_limit_g, None);
    }

    #[test]
    fn strokes_outside_a_nanometre_to_a_metre_are_refused() {
        // Found by the decode fuzz (seed 33): a 1e-320 N/m spring made δ infinite.
        for (k, dp) in [(1e-320, 1e5), (1e3, 1e9), (1e12, 1e-3)] {
            let mut s = uniform(1000.0, 0.2);
            s.aot.spring_rate = k;
            s.aot.pressure_drop = dp;
            assert_eq!(pointers(&s), ["/aot/spring_rate"], "k {k}, ΔP {dp}");
        }
        let mut s = uniform(1000.0, 0.2);
        s.aot.spring_rate = 1e5;
        assert!(s.validate().is_ok(), "a soft 1e5 N/m spring: δ 0.59 m");
    }

    #[test]
    fn vanishing_sections_and_absurd_wave_speeds_are_refused() {
        // Found by the decode fuzz: a denormal section with a linear mass had no
        // stiffness, so the mode count ran away (capacity overflow, gigabytes).
        let mut s = uniform(1000.0, 0.0);
        s.string[1].od = 1e-320;
        s.string[1].id = 2e-321;
        s.string[1].linear_mass = Some(5.0);
        assert_eq!(pointers(&s), ["/string/1/id"]);
        // A real section whose linear mass makes the wave crawl at 30 m/s.
        let mut s = uniform(1000.0, 0.0);
        s.string[1].linear_mass = Some(2.1e11 * 3.3e-3 / (30.0 * 30.0));
        assert_eq!(pointers(&s), ["/string/1/linear_mass"]);
        // Steel, and a heavy pipe at 300 m/s, pass.
        let mut s = uniform(1000.0, 0.0);
        s.string[1].linear_mass = Some(2.1e11 * 3.3e-3 / (300.0 * 300.0));
        assert!(s.validate().is_ok());
        // A modulus and density far from any tubular's (316 km/s).
        let mut s = uniform(1000.0, 0.0);
        s.string[1].youngs_modulus = Some(1e13);
        s.string[1].density = Some(100.0);
        assert_eq!(pointers(&s), ["/string/1/youngs_modulus"]);
    }

    #[test]
    fn every_violation_is_reported_at_once_with_its_pointer() {
        let mut s = baseline();
        s.string[3].id = 0.2; // id ≥ od
        s.string[5].length = -1.0;
        s.aot.frequency = 0.0;
        s.well.friction_factor = -0.1;
        s.string[2].od = f64::NAN;
        let p = pointers(&s);
        for want in [
            "/string/3/id",
            "/string/5/length",
            "/aot/frequency",
            "/well/friction_factor",
            "/string/2/od",
        ] {
            assert!(p.iter().any(|x| x == want), "missing {want} in {p:?}");
        }
    }

    #[test]
    fn exactly_one_aot_is_required() {
        let mut s = baseline();
        s.string[8].kind = KindSpec::Pipe;
        assert_eq!(pointers(&s), vec!["/string".to_string()]);
        let mut s = baseline();
        s.string[2].kind = KindSpec::Aot;
        assert_eq!(pointers(&s), vec!["/string".to_string()]);
    }

    #[test]
    fn aot_position_must_lie_in_the_tool() {
        let mut s = baseline();
        s.aot.position = Some(10.0);
        assert_eq!(pointers(&s), vec!["/aot/position".to_string()]);
    }

    #[test]
    fn absurd_sizes_are_refused() {
        let mut s = baseline();
        s.string[9].length = 1e7;
        assert!(pointers(&s).iter().any(|p| p == "/string/9/length"));
        let mut s = baseline();
        s.output.spacing = Some(1e-4);
        assert_eq!(pointers(&s), vec!["/output/spacing".to_string()]);
    }

    #[test]
    fn survey_md_must_increase() {
        let mut s = baseline();
        s.well.survey = Some(vec![
            SurveyStation {
                md: 0.0,
                inclination: 0.0,
                azimuth: 0.0,
            },
            SurveyStation {
                md: 0.0,
                inclination: 10.0,
                azimuth: 0.0,
            },
        ]);
        assert_eq!(pointers(&s), vec!["/well/survey/1/md".to_string()]);
    }

    #[test]
    fn survey_inclination_interpolates_linearly_in_md() {
        let mut s = baseline();
        s.well.survey = Some(vec![
            SurveyStation {
                md: 0.0,
                inclination: 0.0,
                azimuth: 0.0,
            },
            SurveyStation {
                md: 1000.0,
                inclination: 90.0,
                azimuth: 0.0,
            },
        ]);
        let case = s.validate().unwrap();
        // The bit is at hole depth = string length: md = L − s.
        let l = case.length();
        assert!((case.inclination_at(l - 500.0) - 45.0).abs() < 1e-12);
        assert!((case.inclination_at(0.0) - 90.0).abs() < 1e-12);
        assert!((case.inclination_at(l) - 0.0).abs() < 1e-12);
    }

    #[test]
    fn spring_and_mass_components_need_their_value() {
        let mut s = baseline();
        s.string[6].kind = KindSpec::Spring;
        s.string[5].kind = KindSpec::Mass;
        let p = pointers(&s);
        assert!(p.contains(&"/string/6/stiffness".to_string()));
        assert!(p.contains(&"/string/5/mass".to_string()));
    }
}
