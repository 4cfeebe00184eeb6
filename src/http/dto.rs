//! The wire format (api.md): request and response bodies, in the request's unit system.
//! Field docs become the OpenAPI schema docs; each states its unit in both systems.

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// Unit system of the inputs and of the outputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Units {
    /// m, N, Pa, N/m, m², kg/m³, kg/m, kg, m/s, m/s².
    #[default]
    Si,
    /// ft (lengths), in (diameters, displacement), lbf, psi, lbf/in, in², ppg (mud),
    /// lb/ft³ (steel), lb/ft, lb, ft/s, ft/s².
    Field,
}

/// Component kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ComponentType {
    /// A uniform tubular (default).
    #[default]
    Pipe,
    /// The axial oscillation tool's body: exactly one per string.
    Aot,
    /// An in-line spring (`stiffness` required): a point at the component's middle.
    Spring,
    /// A lumped mass (`mass` required): a point at the component's middle.
    Mass,
}

/// One string component, listed from the bit upward.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"name": "81 x Drillpipe", "od": 0.127, "id": 0.109, "length": 731.52}))]
pub struct Component {
    /// Display name.
    #[schema(example = "81 x Drillpipe")]
    pub name: String,
    /// Outer diameter: m (si) | in (field).
    #[schema(example = 0.127)]
    pub od: f64,
    /// Inner diameter, smaller than od: m | in.
    #[schema(example = 0.109)]
    pub id: f64,
    /// Length along the string: m | ft. Positive, except spring and mass components (≥ 0).
    #[schema(example = 731.52)]
    pub length: f64,
    /// Kind (default `pipe`).
    #[serde(rename = "type", default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<ComponentType>,
    /// Young's modulus: Pa | psi. Default 210 GPa (paper Table 4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub youngs_modulus: Option<f64>,
    /// Steel density: kg/m³ | lb/ft³. Default 7861 kg/m³ (paper Tables 1, 2, 4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
    /// Mass per length, overriding ρA (e.g. pipe with tool joints): kg/m | lb/ft.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear_mass: Option<f64>,
    /// Spring stiffness (spring components): N/m | lbf/in.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
    /// Lumped mass (mass components): kg | lb.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// Inclination of this component, degrees from vertical (overrides the well's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inclination: Option<f64>,
    /// Sensitive component (MWD, motor): its acceleration is checked against its limit.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensitive: Option<bool>,
    /// Acceleration limit, g (default 20 g for sensitive components).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration_limit_g: Option<f64>,
}

/// The AOT's operating parameters.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"spring_rate": 6.12e6, "pump_open_area": 0.010, "pressure_drop": 5.86e6, "frequency": 19.0}))]
pub struct Aot {
    /// Spring rate k_s: N/m | lbf/in (Table 4: 6.12 MN/m).
    #[schema(example = 6.12e6)]
    pub spring_rate: f64,
    /// Pump open area A_p: m² | in² (Table 4: 0.010 m²).
    #[schema(example = 0.010)]
    pub pump_open_area: f64,
    /// Pressure pulse amplitude ΔP: Pa | psi (Table 4: 5.86 MPa).
    #[schema(example = 5.86e6)]
    pub pressure_drop: f64,
    /// Pulse frequency, Hz (Table 4: 19 Hz).
    #[schema(example = 19.0)]
    pub frequency: f64,
    /// Excitation point, distance from the bit: m | ft. Must lie inside the AOT
    /// component; default its middle.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub position: Option<f64>,
}

/// One survey station.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SurveyStation {
    /// Measured depth: m | ft.
    pub md: f64,
    /// Inclination, degrees from vertical (0–180).
    pub inclination: f64,
    /// Azimuth, degrees (0–360).
    pub azimuth: f64,
}

/// Where the normal (contact) force per length q_N of the Coulomb damping
/// `c_eq = 4μq_N/(πωX)` comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum NormalForceType {
    /// `q_N = w_b |sin θ|` with the buoyed weight per length w_b and the inclination θ
    /// (default; physics.md).
    Inclination,
    /// Johancsik soft string: `q_N = √[(T Δα sin θ̄/Δs)² + (T Δθ/Δs + w_b sin θ̄)²]`
    /// from the static tension T (integrated from the bit up for `weight_on_bit` and
    /// `operation`), the dogleg and the weight. Equal to `inclination` in a straight
    /// hole.
    SoftString,
}

/// What the string is doing in the soft-string (torque and drag) integration: the sign
/// of the friction term `dT/ds = w_b cos θ + σ μ q_N`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum OperationType {
    /// Drilling in slide mode, the string moves down (σ = −1; default).
    Sliding,
    /// Running in the hole, slack-off (σ = −1).
    TrippingIn,
    /// Pulling out of the hole, pick-up (σ = +1).
    TrippingOut,
    /// Rotating without axial motion: no axial friction (σ = 0).
    Rotating,
}

/// The well.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"friction_factor": 0.2}))]
pub struct Well {
    /// Coulomb friction factor μ between string and hole (≥ 0).
    #[schema(example = 0.2)]
    pub friction_factor: f64,
    /// Mud density for buoyancy: kg/m³ | ppg. Default 0 (the paper's unbuoyed m g).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mud_density: Option<f64>,
    /// Uniform inclination, degrees from vertical. Default 90 (horizontal, the paper's m g).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inclination: Option<f64>,
    /// Survey stations (md increasing); the inclination is interpolated linearly in md.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub survey: Option<Vec<SurveyStation>>,
    /// Measured depth of the bit: m | ft. Default the string length (top at surface).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hole_depth: Option<f64>,
    /// Viscous damping per length: N·s/m² | lbf·s/ft². Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub viscous_damping: Option<f64>,
    /// Normal force model of the Coulomb damping (default `inclination`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal_force: Option<NormalForceType>,
    /// Static weight on bit for the soft-string integration (compression at the bit,
    /// ≥ 0): N | lbf. Default 0 (off bottom).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weight_on_bit: Option<f64>,
    /// What the string is doing, for the soft-string friction (default `sliding`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub operation: Option<OperationType>,
}

/// A slide to compute the weight transfer for: the driller slacks off `slack_off` below
/// the free (rotating, frictionless) string weight and the string slides down at
/// `slide_velocity`; the weight on bit is found with the full friction (without the
/// AOT) and with the friction lowered by the computed vibration,
/// `μ_eff = μ·(2/π)·asin(v_s/(ωX))` where `ωX > v_s` (Littmann, Storck & Wallaschek
/// 2001), along the Johancsik soft-string model (sliding).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"slack_off": 150000.0, "slide_velocity": 0.008333}))]
pub struct Transfer {
    /// Slack-off ΔH below the free string weight (≥ 0): N | lbf. The hook load while
    /// sliding is `free_weight − slack_off`.
    pub slack_off: f64,
    /// Steady sliding velocity v_s (> 0, e.g. the rate of penetration; 30 m/h =
    /// 0.008333 m/s): m/s | ft/s.
    pub slide_velocity: f64,
    /// Friction factor μ of the transfer (≥ 0); default the well's `friction_factor`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_factor: Option<f64>,
}

/// End condition type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum EndType {
    /// N = 0.
    Free,
    /// U = 0.
    Fixed,
    /// Spring to ground (`stiffness`).
    Spring,
    /// Mass on a spring to ground (`stiffness`, `mass`).
    MassSpring,
}

/// An end condition.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct End {
    /// Type.
    #[serde(rename = "type")]
    pub kind: EndType,
    /// Stiffness: N/m | lbf/in.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
    /// Mass: kg | lb.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
}

/// End conditions. Defaults: bit free (off bottom; the largest motion below the tool, the
/// safe side for sensitive tools), top fixed (held by the blocks).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct Ends {
    /// Bit end (s = 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bit: Option<End>,
    /// Top end (s = L).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub top: Option<End>,
}

/// Which model: `wave` (default; the multi-section harmonic model with equivalent
/// viscous damping for Coulomb friction), `paper` (the published single-bar model,
/// Eqs. 13–20) or `time_domain` (the whole string integrated in time from rest with true
/// Coulomb friction and stick–slip until the periodic steady state is detected; options
/// `element_length`, `cfl`, `max_periods`, `steady_tolerance`, `history_at`, `compare`;
/// on `/v1/response`, accepted by `/v1/modes`, refused by `/v1/sweep` and
/// `/v1/placement` with 422 at `/model/type`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ModelType {
    /// The multi-section wave model over the whole string (default).
    #[default]
    Wave,
    /// The published single-bar model (paper Eqs. 13–20).
    Paper,
    /// The whole string integrated in time from rest with true Coulomb friction (stick–slip)
    /// until the periodic steady state is detected: first harmonic, peaks, means and
    /// histories per station (`/v1/response`; `/v1/modes` accepts it and gives the same
    /// undamped modes; `/v1/sweep` and `/v1/placement` refuse it).
    TimeDomain,
}

/// How the AOT drives the string (wave model).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ExcitationType {
    /// The paper's concept: a displacement jump δ = ΔP·A_p/k_s across the tool (default).
    Displacement,
    /// The tool is a spring k_s carrying the pulse force F_p = ΔP·A_p.
    Force,
}

/// Amplitude used in the equivalent Coulomb damping (wave model).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum DampingType {
    /// Each element's own amplitude, iterated to a fixed point (default).
    SelfConsistent,
    /// X = δ everywhere, as the paper does.
    Paper,
}

/// The wave model's mesh.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum MeshType {
    /// Elements of `element_length` where the amplitude varies, up to four times longer
    /// where it is smooth, the string sticks or there is no Coulomb damping (default).
    Graded,
    /// Every element at most `element_length`.
    Uniform,
}

/// Modal load normalisation (paper model).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum NormalisationType {
    /// The paper's printed 2/l (default; reproduces its numbers).
    Printed,
    /// The exact modal projection, norm l/2 + sin(2βl)/(4β).
    Exact,
}

/// The paper model's uniform bar; od/id/E/ρ default to the component directly above the
/// tool, else the tool's own.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Bar {
    /// Bar length l: m | ft (Table 4: 457.2 m).
    pub length: f64,
    /// Outer diameter: m | in.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub od: Option<f64>,
    /// Inner diameter: m | in.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<f64>,
    /// Young's modulus: Pa | psi.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub youngs_modulus: Option<f64>,
    /// Density: kg/m³ | lb/ft³.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<f64>,
}

/// Model and solver settings.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct Model {
    /// `wave` (default), `paper` or `time_domain`.
    #[serde(rename = "type", default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<ModelType>,
    /// Wave and time_domain: excitation (default `displacement`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub excitation: Option<ExcitationType>,
    /// Wave: damping amplitude (default `self_consistent`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<DampingType>,
    /// Wave: amplitude floor of the self-consistent damping, as a fraction of δ (default 1e-4).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x_floor: Option<f64>,
    /// Wave: convergence tolerance on max |ΔX|, as a fraction of δ (default 1e-6).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// Wave: iteration budget of the self-consistent damping (default 200).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_iterations: Option<u32>,
    /// Longest mesh element: m | ft. Wave: default 6 m (exact elements that take the
    /// Coulomb damping at two Gauss points each: within 0.1 % of the mesh-converged
    /// answer; with `mesh` graded, the element where the amplitude varies).
    /// Time_domain: linear elements with lumped mass, default 1 m (3.2808 ft; ≈ 0.3–0.4 %
    /// δ from the converged answer on the baseline), in [0.01, 1000] m and at most λ/20
    /// of the shortest wavelength at f; the comparison's wave model keeps its own 6 m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub element_length: Option<f64>,
    /// Wave: the mesh (default `graded`): `element_length` where |U| varies over an
    /// element of the four times coarser start or its neighbour by more than 4 % of
    /// √(X δ) (twice that length above 1 %) and in sensitive components; that start's
    /// elements where |U| is smooth, where the string sticks and where there is no
    /// Coulomb damping. As accurate as `uniform` on the tested cases (the baseline within
    /// 0.012 % of the peak of a 0.375 m mesh's answer both ways) with half its elements.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mesh: Option<MeshType>,
    /// Time_domain: time step as a fraction of the explicit (CFL) stability limit
    /// `2/ω_max`, in (0, 1] (default 0.9); the step is rounded down to a whole multiple of
    /// 64 steps per period (at least 128).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cfl: Option<f64>,
    /// Time_domain: budget of periods integrated from rest, ramp (4 periods) and the
    /// recorded period included, 1 to 100000 (default 400; elements × steps per period ×
    /// max_periods ≤ 2e9). Running out is not an error: a warning gives the numbers.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_periods: Option<u32>,
    /// Time_domain: steady-state tolerance, fraction of δ, in (0, 0.1] (default 1e-4):
    /// the first harmonic and mean of every node change by less than this over two
    /// successive periods, and so does the extrapolated remaining drift.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steady_tolerance: Option<f64>,
    /// Time_domain: stations for displacement histories over the last period, distance
    /// from the bit: m | ft (at most 100; default none). At a jump the up-hole side.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub history_at: Option<Vec<f64>>,
    /// Time_domain: also solve the wave model (self-consistent, or as `damping` says) and
    /// report the difference per station in `comparison` (default false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compare: Option<bool>,
    /// Paper: the uniform bar.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bar: Option<Bar>,
    /// Paper: fitting stiffness k_f1 tying the bar to the tool: N/m | lbf/in (Table 4: 26.3 MN/m).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fitting_stiffness: Option<f64>,
    /// Paper: modal load normalisation (default `printed`). The restoring-spring sign of
    /// Eq. 8 is used (the printed sign would push the bar the way it moves).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normalisation: Option<NormalisationType>,
    /// Paper: the amplitude X in the damping term: m | in (default δ).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude: Option<f64>,
}

/// Output stations.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Even spacing: m | ft (default 10 m / 30 ft for the wave model, l/50 for the paper model).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spacing: Option<f64>,
    /// Explicit stations: distance from the bit (wave) or from the tool (paper): m | ft.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<f64>>,
}

/// A case: the string, the tool, the well, the ends, the model and the output.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Unit system of inputs and outputs (default `si`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<Units>,
    /// Components from the bit upward; exactly one has `"type": "aot"`.
    pub string: Vec<Component>,
    /// Operating parameters of the AOT.
    pub aot: Aot,
    /// The well.
    pub well: Well,
    /// End conditions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ends: Option<Ends>,
    /// Model and solver settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<Model>,
    /// Output stations.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub output: Option<Output>,
    /// Optional weight-transfer calculation (wave model): the reply's `weight_transfer`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub transfer: Option<Transfer>,
}

/// The excitation as resolved.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Excitation {
    /// Pulse frequency, Hz.
    pub frequency: f64,
    /// δ = ΔP·A_p/k_s: m | in.
    pub displacement: f64,
    /// F_p = ΔP·A_p: N | lbf.
    pub force: f64,
    /// Excitation point, distance from the bit: m | ft.
    pub position: f64,
}

/// Side of a displacement jump.
#[derive(Debug, Clone, Copy, Serialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// Down-hole side.
    Below,
    /// Up-hole side (the paper's "0 ft from the AOT").
    Above,
}

/// One station of the profile.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Station {
    /// Distance from the bit: m | ft.
    pub distance_from_bit: f64,
    /// Signed distance from the excitation point, + up-hole: m | ft.
    pub distance_from_tool: f64,
    /// Component name (`paper bar` for the paper model).
    // Shared: a reply names each component at hundreds of stations.
    #[schema(value_type = String)]
    pub component: std::sync::Arc<str>,
    /// Where the displacement jumps (tool, springs): which side this station is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub side: Option<Side>,
    /// Displacement amplitude (zero-to-peak): m | in.
    pub displacement: f64,
    /// Phase relative to the excitation, degrees.
    pub phase: f64,
    /// Velocity amplitude ω|U|: m/s | ft/s.
    pub velocity: f64,
    /// Acceleration amplitude ω²|U|: m/s² | ft/s².
    pub acceleration: f64,
    /// Acceleration amplitude in g (9.80665 m/s²).
    pub acceleration_g: f64,
    /// Dynamic axial force amplitude |EA U'|: N | lbf. Time_domain: the first harmonic of
    /// the element forces, carried to the station through the half element's inertia and
    /// damping (at a free or spring end, the end condition's force).
    pub axial_force: f64,
    /// Static axial load (tension +) of the Johancsik soft-string integration for the
    /// well's `weight_on_bit` and `operation`, whatever the normal force model: N | lbf
    /// (wave model).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub static_tension: Option<f64>,
    /// Normal (contact) force per length q_N the Coulomb damping uses here (the well's
    /// `normal_force` model): N/m | lbf/ft (wave model).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub normal_force: Option<f64>,
    /// Time_domain only: half the peak-to-peak displacement over the last period: m | in.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_displacement: Option<f64>,
    /// Time_domain only: mean displacement over the last period (offset locked in by
    /// friction): m | in.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mean_displacement: Option<f64>,
    /// Time_domain only: largest |velocity| over the last period: m/s | ft/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_velocity: Option<f64>,
}

/// The static string in its well (Johancsik soft-string torque and drag).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct WellStatic {
    /// The normal force model the damping used.
    pub normal_force: NormalForceType,
    /// The operation of the soft-string integration.
    pub operation: OperationType,
    /// Weight on bit (compression at the bit): N | lbf.
    pub weight_on_bit: f64,
    /// Hook load: the static tension at the top of the string: N | lbf.
    pub hook_load: f64,
    /// Free (rotating, frictionless) string weight Σ w_b ΔTVD, the reference of drag and
    /// slack-off: N | lbf.
    pub free_weight: f64,
    /// Friction drag |hook_load − (free_weight − weight_on_bit)| (0 when rotating): N | lbf.
    pub friction_drag: f64,
    /// Largest normal force per length along the string that the damping uses: N/m | lbf/ft.
    pub max_normal_force: f64,
}

/// The weight that reaches the bit for the request's slide, with and without the AOT.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct WeightTransfer {
    /// Slack-off below the free string weight: N | lbf.
    pub slack_off: f64,
    /// Sliding velocity v_s: m/s | ft/s.
    pub slide_velocity: f64,
    /// Friction factor μ used.
    pub friction_factor: f64,
    /// Free (rotating, frictionless) string weight: N | lbf.
    pub free_weight: f64,
    /// Hook load while sliding, free_weight − slack_off: N | lbf.
    pub hook_load: f64,
    /// Weight on bit with the full friction μ (no vibration): N | lbf.
    pub wob_without_aot: f64,
    /// Weight on bit with μ_eff = μ·(2/π)·asin(v_s/(ωX)) where the computed vibration's
    /// velocity amplitude ωX exceeds v_s: N | lbf.
    pub wob_with_aot: f64,
    /// wob_with_aot − wob_without_aot (≥ 0): N | lbf.
    pub gain: f64,
    /// Whether the slack-off overcomes the drag without the AOT (false: the string hangs
    /// up and no weight reaches the bit).
    pub sliding_without_aot: bool,
    /// The same with the AOT.
    pub sliding_with_aot: bool,
    /// Length of string whose friction the vibration lowers (ωX > v_s): m | ft.
    pub reduced_friction_length: f64,
}

/// How the solver went.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Solver {
    /// Linear solves of the self-consistent damping on the final mesh (1 when linear);
    /// modes summed for the paper model; periods integrated for time_domain.
    pub iterations: usize,
    /// Whether the iteration (or modal sum) reached its tolerance; time_domain: whether
    /// the periodic steady state was detected within `max_periods`.
    pub converged: bool,
    /// Final residual: max |X_new − X|/δ (wave), the modal remainder bound / δ (paper),
    /// or the last period-to-period change / δ (time_domain).
    pub residual: f64,
    /// Mesh elements (wave), modes summed (paper) or bar elements after merging short
    /// ones (time_domain).
    pub size: usize,
    /// Time_domain: periods integrated (ramp and recorded period included; also in
    /// `iterations`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub periods: Option<usize>,
    /// Time_domain: the last period-to-period change of the first harmonic and mean, max
    /// over nodes, fraction of δ (also in `residual`); absent when the budget ended
    /// before two periods after the ramp (`residual` is then 1.8e308, the largest double).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steady_change: Option<f64>,
    /// Time_domain: time step, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_step: Option<f64>,
    /// Time_domain: time steps per period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps_per_period: Option<usize>,
    /// Time_domain: bar elements (also in `size`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub elements: Option<usize>,
    /// Time_domain: the energy balance of the last period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub energy: Option<EnergyBalance>,
}

/// Energy over the last period of a time-domain solve (a periodic state stores no net
/// energy, so the work in equals the dissipation).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct EnergyBalance {
    /// Work done by the excitation over the period: J | ft·lbf.
    pub excitation_work: f64,
    /// Dissipated by Coulomb friction: J | ft·lbf.
    pub friction_dissipation: f64,
    /// Dissipated by viscous damping: J | ft·lbf.
    pub viscous_dissipation: f64,
    /// (work − dissipation) / max(|work|, dissipation); a warning above 1 %.
    pub relative_mismatch: f64,
}

/// Displacement over the last period at one requested station (time_domain).
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct History {
    /// Distance from the bit: m | ft (as requested).
    pub distance_from_bit: f64,
    /// At a jump or point spring: the side taken (always `above`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub side: Option<Side>,
    /// Time from phase 0 of the excitation (δ cos ωt at its maximum), s; 64 samples.
    pub time: Vec<f64>,
    /// Displacement at those times: m | in.
    pub displacement: Vec<f64>,
}

/// The wave model against the time domain at one station.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ComparisonStation {
    /// Distance from the bit: m | ft.
    pub distance_from_bit: f64,
    /// Signed distance from the excitation point, + up-hole: m | ft.
    pub distance_from_tool: f64,
    /// Side of a jump.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub side: Option<Side>,
    /// Wave model amplitude |U|: m | in.
    pub wave_displacement: f64,
    /// Time-domain first-harmonic amplitude: m | in.
    pub time_domain_displacement: f64,
    /// `time_domain_displacement − wave_displacement`: m | in.
    pub difference: f64,
    /// `difference / δ`.
    pub relative_to_delta: f64,
    /// Phase of the time domain's first harmonic minus the wave model's, degrees.
    pub phase_difference: f64,
}

/// Where the two models differ most and how far each says the vibration reaches.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ComparisonSummary {
    /// The largest |difference| (signed, time domain − wave): m | in.
    pub largest_difference: f64,
    /// The same, fraction of δ.
    pub largest_relative_to_delta: f64,
    /// Where: distance from the bit: m | ft.
    pub largest_at_distance_from_bit: f64,
    /// Where: signed distance from the tool, + up-hole: m | ft.
    pub largest_at_distance_from_tool: f64,
    /// Amplitude counted as vibrating, 1 % of δ: m | in.
    pub threshold: f64,
    /// Length of string above the tool vibrating at ≥ threshold in the wave model (the
    /// farthest such station above the tool): m | ft.
    pub vibrating_length_wave: f64,
    /// The same in the time domain: m | ft.
    pub vibrating_length_time_domain: f64,
}

/// Comparison mode (`model.compare`): the same case through the wave model and the time
/// domain.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Comparison {
    /// The wave model's solver report.
    pub wave_solver: Solver,
    /// Per station, from the bit up.
    pub stations: Vec<ComparisonStation>,
    /// Headline figures.
    pub summary: ComparisonSummary,
}

/// Figures an engineer reads first.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Summary {
    /// Displacement amplitude at the bit: m | in (wave model only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bit_displacement: Option<f64>,
    /// Displacement amplitude just up-hole of the tool: m | in.
    pub tool_displacement: f64,
    /// Largest acceleration at a sensitive component, g (null when none is sensitive).
    pub max_sensitive_acceleration_g: Option<f64>,
    /// Name of that component.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_sensitive_component: Option<String>,
}

/// `POST /v1/response` reply.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ResponseBody {
    /// The model that ran.
    pub model: ModelType,
    /// Unit system of the figures.
    pub units: Units,
    /// The excitation.
    pub excitation: Excitation,
    /// Natural frequencies below 2f, Hz (the whole string for the wave model, the bar for the paper model).
    pub natural_frequencies: Vec<f64>,
    /// Stations from the bit up.
    pub stations: Vec<Station>,
    /// Headline figures.
    pub summary: Summary,
    /// Solver report.
    pub solver: Solver,
    /// The static string (wave model): hook load, weight on bit, drag.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub well: Option<WellStatic>,
    /// Weight transfer with and without the AOT, when the request has `transfer`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weight_transfer: Option<WeightTransfer>,
    /// Warnings, each with its numbers: resonance, non-convergence, use outside validity.
    pub warnings: Vec<String>,
    /// Time_domain with `history_at`: the displacement histories.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub histories: Option<Vec<History>>,
    /// Time_domain with `compare`: the wave model against the time domain.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub comparison: Option<Comparison>,
    /// The case with every default filled in.
    pub inputs: Case,
}

/// `POST /v1/modes` request: a case (the `aot` operating parameters may be left out) and
/// the frequency range.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ModesRequest {
    /// Unit system.
    #[serde(default)]
    pub units: Option<Units>,
    /// Components from the bit upward (at most one AOT; none is allowed here).
    pub string: Vec<Component>,
    /// Operating parameters (needed only for force excitation, where k_s is in series).
    #[serde(default)]
    pub aot: Option<Aot>,
    /// The well (unused by undamped modes; accepted so a whole case can be posted).
    #[serde(default)]
    pub well: Option<Well>,
    /// End conditions.
    #[serde(default)]
    pub ends: Option<Ends>,
    /// Model (its `excitation` decides whether k_s is in series).
    #[serde(default)]
    pub model: Option<Model>,
    /// Output stations for mode shapes.
    #[serde(default)]
    pub output: Option<Output>,
    /// Ignored by modes (accepted so a whole case can be posted).
    #[serde(default)]
    pub transfer: Option<Transfer>,
    /// Highest frequency, Hz (≤ 500).
    #[schema(example = 40.0)]
    pub max_frequency: f64,
    /// Return mode shapes at the output stations.
    #[serde(default)]
    pub mode_shapes: Option<bool>,
}

/// One natural mode.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Mode {
    /// 1-based mode number.
    pub number: usize,
    /// Natural frequency, Hz (0 for a rigid-body mode).
    pub frequency: f64,
    /// Mode shape at the stations (largest |U| = 1), when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shape: Option<Vec<f64>>,
}

/// `POST /v1/modes` reply.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ModesBody {
    /// Unit system of `stations`.
    pub units: Units,
    /// Every natural frequency below `max_frequency`, Hz, ascending.
    pub natural_frequencies: Vec<f64>,
    /// The modes with numbers (and shapes).
    pub modes: Vec<Mode>,
    /// Whether mode 1 is a rigid-body mode at 0 Hz (neither end holds the string).
    pub rigid_body: bool,
    /// Stations of the mode shapes, distance from the bit: m | ft.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stations: Option<Vec<f64>>,
    /// Warnings.
    pub warnings: Vec<String>,
}

/// Pressure drop against frequency.
///
/// Read through [`PressureLawWire`] (a plain struct) rather than as an internally
/// tagged enum: serde buffers a tagged enum's content, which loses the path of an error
/// inside it, so `/sweep/pressure_law/points/1/1` would be reported as
/// `/sweep/pressure_law`.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(
    tag = "type",
    rename_all = "snake_case",
    deny_unknown_fields,
    try_from = "PressureLawWire"
)]
pub enum PressureLaw {
    /// The case's ΔP at every frequency.
    Constant,
    /// ΔP = ΔP_ref (f/f_ref)², the orifice law (f ∝ flow rate). Defaults: the case's aot.
    Quadratic {
        /// f_ref, Hz.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        reference_frequency: Option<f64>,
        /// ΔP_ref: Pa | psi.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        reference_pressure_drop: Option<f64>,
    },
    /// Linear interpolation in a functional test's table of [f Hz, ΔP Pa|psi].
    Table {
        /// Points [f, ΔP], f increasing.
        points: Vec<[f64; 2]>,
    },
}

/// The wire form of [`PressureLaw`]: every field of every variant, checked against
/// `type` after decoding.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureLawWire {
    r#type: PressureLawType,
    #[serde(default)]
    reference_frequency: Option<f64>,
    #[serde(default)]
    reference_pressure_drop: Option<f64>,
    #[serde(default)]
    points: Option<Vec<[f64; 2]>>,
}

/// The `type` of a pressure law.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "snake_case")]
enum PressureLawType {
    Constant,
    Quadratic,
    Table,
}

impl TryFrom<PressureLawWire> for PressureLaw {
    type Error = String;

    fn try_from(w: PressureLawWire) -> Result<Self, String> {
        let quadratic_fields =
            w.reference_frequency.is_some() || w.reference_pressure_drop.is_some();
        match w.r#type {
            PressureLawType::Constant if quadratic_fields || w.points.is_some() => Err(
                "type constant takes no other field (reference_frequency and reference_pressure_drop belong to quadratic, points to table)".into(),
            ),
            PressureLawType::Constant => Ok(PressureLaw::Constant),
            PressureLawType::Quadratic if w.points.is_some() => {
                Err("points belong to type table, not quadratic".into())
            }
            PressureLawType::Quadratic => Ok(PressureLaw::Quadratic {
                reference_frequency: w.reference_frequency,
                reference_pressure_drop: w.reference_pressure_drop,
            }),
            PressureLawType::Table if quadratic_fields => Err(
                "reference_frequency and reference_pressure_drop belong to type quadratic, not table".into(),
            ),
            PressureLawType::Table => w
                .points
                .map(|points| PressureLaw::Table { points })
                .ok_or_else(|| "type table needs points: [[f Hz, ΔP], ...]".into()),
        }
    }
}

/// The frequency grid.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepGrid {
    /// First frequency, Hz.
    #[schema(example = 10.0)]
    pub from: f64,
    /// Last frequency, Hz.
    #[schema(example = 20.0)]
    pub to: f64,
    /// Step, Hz.
    #[schema(example = 0.5)]
    pub step: f64,
    /// Pressure law (default quadratic through the case's aot).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure_law: Option<PressureLaw>,
}

/// `POST /v1/sweep` request: a case, the grid and the observed stations.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepRequest {
    /// Unit system.
    #[serde(default)]
    pub units: Option<Units>,
    /// Components from the bit upward.
    pub string: Vec<Component>,
    /// Operating parameters (its frequency is replaced by the grid's).
    pub aot: Aot,
    /// The well.
    pub well: Well,
    /// End conditions.
    #[serde(default)]
    pub ends: Option<Ends>,
    /// Model.
    #[serde(default)]
    pub model: Option<Model>,
    /// Ignored by sweeps (accepted so a whole case can be posted).
    #[serde(default)]
    pub output: Option<Output>,
    /// Ignored by sweeps (accepted so a whole case can be posted).
    #[serde(default)]
    pub transfer: Option<Transfer>,
    /// The grid.
    pub sweep: SweepGrid,
    /// Observed stations, distance from the bit: m | ft.
    pub observe: Vec<f64>,
}

/// One frequency of a sweep.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct SweepPoint {
    /// Frequency, Hz.
    pub frequency: f64,
    /// ΔP used: Pa | psi.
    pub pressure_drop: f64,
    /// δ at that ΔP: m | in.
    pub delta: f64,
    /// Displacement amplitude at each observed station (up-hole side at a jump): m | in.
    pub displacement: Vec<f64>,
    /// Acceleration at each observed station, g.
    pub acceleration_g: Vec<f64>,
    /// Whether the self-consistent damping converged.
    pub converged: bool,
}

/// `POST /v1/sweep` reply.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct SweepBody {
    /// Unit system.
    pub units: Units,
    /// Observed stations, distance from the bit: m | ft.
    pub observe: Vec<f64>,
    /// One entry per frequency solved.
    pub points: Vec<SweepPoint>,
    /// Natural frequencies of the string within the range, Hz.
    pub natural_frequencies: Vec<f64>,
    /// Warnings.
    pub warnings: Vec<String>,
}

/// A built-in example, listed.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ExampleInfo {
    /// Name for `/v1/examples/{name}`.
    pub name: String,
    /// Title.
    pub title: String,
    /// What it is and where it comes from.
    pub description: String,
}

/// `GET /v1/examples` reply.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct ExampleList {
    /// The examples.
    pub examples: Vec<ExampleInfo>,
}

/// One invalid field.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct FieldError {
    /// JSON pointer (RFC 6901) of the field in the request, e.g. `/string/3/id`.
    pub pointer: String,
    /// What is wrong.
    pub message: String,
}

/// RFC 9457 problem details.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct Problem {
    /// A URI naming the problem type.
    #[serde(rename = "type")]
    pub kind: String,
    /// Short summary.
    pub title: String,
    /// HTTP status.
    pub status: u16,
    /// What went wrong in this request.
    pub detail: String,
    /// Every invalid field, for invalid input.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub errors: Vec<FieldError>,
}

/// Liveness / readiness reply.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Health {
    /// `ok`.
    pub status: String,
    /// Service version.
    pub version: String,
}

/// Candidate positions of the tool's excitation point, distance from the bit: either a
/// range (`from`, `to`, `step`) or an explicit list (`positions`).
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct Scan {
    /// First position: m | ft.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<f64>,
    /// Last position: m | ft.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub to: Option<f64>,
    /// Step: m | ft.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
    /// Explicit positions: m | ft.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub positions: Option<Vec<f64>>,
}

/// What makes a placement good.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct Criteria {
    /// Amplitude that counts as "vibrating" for the effective length: m | in (default 1 mm).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_displacement: Option<f64>,
    /// Or a velocity amplitude threshold ω|U|: m/s | ft/s (overrides min_displacement).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_velocity: Option<f64>,
    /// Acceleration limit of every sensitive component, g (default: each component's own, else 20 g).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub acceleration_limit_g: Option<f64>,
    /// Mesh element of the scan: m | ft (default 10 m: on the baseline the bit displacement within 3e-4 δ of a 0.75 m scan's; the best profile uses the case's own mesh).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub element_length: Option<f64>,
    /// What ranks the candidates (default `effective_length`; `delivered_wob` needs the
    /// request's `transfer`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rank_by: Option<RankByType>,
}

/// What ranks the placement candidates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum RankByType {
    /// Length of string vibrating at or above the threshold (default).
    EffectiveLength,
    /// Weight on bit delivered with the tool for the request's `transfer` slide.
    DeliveredWob,
}

/// `POST /v1/placement` request: a case whose AOT is the tool to move, the scan and the criteria.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PlacementRequest {
    /// Unit system.
    #[serde(default)]
    pub units: Option<Units>,
    /// Components from the bit upward; the AOT component is the tool that moves.
    pub string: Vec<Component>,
    /// Operating parameters.
    pub aot: Aot,
    /// The well.
    pub well: Well,
    /// End conditions.
    #[serde(default)]
    pub ends: Option<Ends>,
    /// Model (the scan always uses the wave model).
    #[serde(default)]
    pub model: Option<Model>,
    /// Output stations of the best profile.
    #[serde(default)]
    pub output: Option<Output>,
    /// Candidate positions.
    pub scan: Scan,
    /// Criteria.
    #[serde(default)]
    pub criteria: Option<Criteria>,
    /// A slide for the weight transfer of every candidate (each then reports
    /// `delivered_wob` and `wob_without_aot`); needed by `criteria.rank_by: delivered_wob`.
    #[serde(default)]
    pub transfer: Option<Transfer>,
}

/// One candidate position.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Candidate {
    /// Excitation point, distance from the bit: m | ft.
    pub position: f64,
    /// Hostable, solved, and every sensitive component within its acceleration limit.
    pub feasible: bool,
    /// Why not feasible.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// Length of string vibrating at or above the threshold: m | ft.
    pub effective_length: f64,
    /// Displacement amplitude at the bit: m | in.
    pub bit_displacement: f64,
    /// Largest acceleration at a sensitive component, g (null when none is sensitive).
    pub max_sensitive_acceleration_g: Option<f64>,
    /// Natural frequency of the moved string nearest the excitation, Hz.
    pub nearest_natural_frequency: Option<f64>,
    /// |f − fₙ|/fₙ for it.
    pub frequency_margin: Option<f64>,
    /// Rank when feasible, 0 otherwise: the effective length (m | ft), or under
    /// `rank_by: delivered_wob` the delivered weight on bit (N | lbf).
    pub score: f64,
    /// Whether the self-consistent damping converged.
    pub converged: bool,
    /// Weight on bit delivered with the tool's vibration for the request's `transfer`:
    /// N | lbf (only with `transfer`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delivered_wob: Option<f64>,
    /// The same slide's weight on bit with the full friction (no vibration): N | lbf.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wob_without_aot: Option<f64>,
}

/// The best candidate with its full profile.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct Best {
    /// The candidate's figures.
    #[serde(flatten)]
    pub candidate: Candidate,
    /// Its profile on the case's own mesh.
    pub stations: Vec<Station>,
    /// Headline figures of that profile.
    pub summary: Summary,
    /// Natural frequencies below 2f of the moved string, Hz.
    pub natural_frequencies: Vec<f64>,
}

/// `POST /v1/placement` reply.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct PlacementBody {
    /// Unit system.
    pub units: Units,
    /// Every scanned position, in the order scanned, feasible or not.
    pub candidates: Vec<Candidate>,
    /// The best feasible candidate (null when none is feasible).
    pub best: Option<Best>,
    /// The amplitude threshold used for the effective length: m | in.
    pub amplitude_threshold: f64,
    /// Mesh element of the scan: m | ft.
    pub element_length: f64,
    /// What ranked the candidates.
    pub rank_by: RankByType,
    /// Warnings.
    pub warnings: Vec<String>,
}

/// `POST /v1/import/witsml` request: WITSML 1.4.1.1 documents as strings, and what
/// WITSML does not carry (the tool's operating parameters and the well's friction).
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
pub struct WitsmlImport {
    /// A `tubulars` document (tubularComponent: typeTubularComp, sequence from the bit,
    /// od, id, len, wtPerLen with uom attributes).
    pub tubulars: String,
    /// An optional `trajectorys` document (trajectoryStation: md, incl, azi).
    #[serde(default)]
    pub trajectory: Option<String>,
    /// Units of `aot` and `well` (and of the returned case's echo).
    #[serde(default)]
    pub units: Option<Units>,
    /// Operating parameters of the AOT.
    pub aot: Aot,
    /// The well (friction factor …); a trajectory document gives its survey.
    pub well: Well,
    /// Sequence number of the AOT when no component names it (agitator / AOT /
    /// oscillat… in nameTag or description, or the single sub-shock).
    #[serde(default)]
    pub aot_sequence: Option<u32>,
}

/// Query of `GET /v1/examples/{name}`.
#[derive(Debug, Clone, Deserialize, utoipa::IntoParams)]
pub struct ExampleQuery {
    /// `json` (default) or `witsml` (a WITSML 1.4.1.1 tubulars document).
    #[serde(default)]
    pub format: Option<String>,
}
