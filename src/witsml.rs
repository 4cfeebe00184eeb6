//! WITSML 1.4.1.1 import and export of cases.
//!
//! **Import.** [`import`] reads a `tubulars` document (namespace
//! `http://www.witsml.org/schemas/1series`) and, optionally, a `trajectorys` document,
//! and returns a wire case ([`crate::http::dto::Case`]) in SI (`units: si`):
//!
//! - `tubular/tubularComponent` → `string`, ordered by `sequence`. In WITSML
//!   `sequence` is "the sequence within which the components entered the hole: a
//!   sequence number of 1 entered first, 2 entered next", and the components of a
//!   tubular "are listed in the order in which they enter the hole, that is, the first
//!   component is the bit" (the Energistics schema annotations of `tubularComponent`),
//!   so **sequence 1 is the bit end**, which is the order of `string` (from the bit up).
//!   A document without any `sequence` is taken in document order; one that numbers some
//!   components and not others, or numbers two alike, is refused.
//! - `od`, `id`, `len` (length measures, `uom` one of m, cm, mm, km, ft, ftUS, in) are
//!   required; `wtPerLen` (`uom` kg/m or lbm/ft) becomes `linear_mass`. The name is the
//!   `description`, else `nameTag/name`, else "`typeTubularComp` `sequence`".
//! - Operating parameters (k_s, A_p, ΔP, f) and the well (μ, mud, …) are not in WITSML:
//!   they come in [`ImportOptions`], in the unit system `ImportOptions::units`, and are
//!   converted to SI.
//! - `trajectory/trajectoryStation` (`md` length, `incl` and `azi` plane angles with
//!   `uom` dega or rad) becomes `well.survey`, sorted by md, azimuths wrapped into
//!   [0, 360). The azimuth reference (true, grid, magnetic) does not matter: the engine
//!   uses the inclination and the curvature, which a constant azimuth offset leaves alone.
//!
//! **Which component is the AOT.** The first rule that picks exactly one component
//! wins; one that picks several is an error naming them:
//! 1. `ImportOptions::aot_sequence`, the `sequence` of the tool (explicit; any other
//!    component marked as the AOT in `customData` is then read as a pipe);
//! 2. an aosd extension marking it (`customData/aosd:component/aosd:type` = `aot`, as
//!    [`export_tubulars`] writes);
//! 3. a component whose `description` or `nameTag/name` contains "agitator" or
//!    "oscillat" (oscillator, oscillation) or the word "AOT" (case-insensitive; "AOT-3"
//!    counts, "float" does not), whatever its `typeTubularComp` (`other`, `sub-shock`, …);
//! 4. the one component of type `sub-shock` (an agitator's shock tool is where the
//!    pulse becomes motion).
//!
//! **Sensitive components** (their acceleration is checked): those marked so in the
//! aosd extension; otherwise motors, MWD/LWD tools, rotary-steerable and directional
//! guidance tools, orienting subs (UBHO) and non-magnetic collars (which house the
//! MWD), by `typeTubularComp`, by a `motor`, `mwdTool` or `rotarySteerableTool`
//! child, or by the word MWD, LWD or UBHO in the name.
//!
//! **Errors** are [`FieldError`]s whose pointer is an XPath-like path into the
//! document, e.g. `/tubular/tubularComponent[3]/od` (1-based, in document order;
//! `/tubular[2]/…` when the document holds several tubulars), and whose message says
//! what is wrong. Physical rules (id < od, positive lengths, exactly one AOT, …) are
//! checked by the engine's own validation and reported against the same paths; the
//! operating parameters keep their JSON pointers (`/aot/spring_rate`, `/well/…`).
//!
//! **Export.** [`export_tubulars`] writes a case's string as a `tubulars` document in
//! the case's own units (`uom` attributes: in and ft in field units, m in SI), with
//! what WITSML has no element for (component type, E, ρ, spring stiffness, lumped mass,
//! inclination, sensitivity) in `customData` under the namespace [`AOSD_NAMESPACE`],
//! so that export then import gives the same components. [`export_trajectory`] writes
//! the survey, when the case has one.

use roxmltree::{Document, Node};

use crate::engine::units::{FOOT, INCH, POUND, POUND_FORCE, PPG, PSI, Quantity};
use crate::http::convert::CaseParts;
use crate::http::dto::{self, Component, ComponentType, FieldError, SurveyStation, Units};

/// The WITSML 1.x data namespace.
pub const NAMESPACE: &str = "http://www.witsml.org/schemas/1series";
/// The WITSML version written.
pub const VERSION: &str = "1.4.1.1";
/// Namespace of the aosd extension elements inside `customData`.
pub const AOSD_NAMESPACE: &str = "urn:aosd:witsml:1";
/// Largest document accepted, bytes.
pub const MAX_DOCUMENT_BYTES: usize = 8 * 1024 * 1024;

/// What the import needs besides the documents.
#[derive(Debug, Clone)]
pub struct ImportOptions {
    /// Unit system of `aot` and `well` (the result is SI whatever this is).
    pub units: Units,
    /// The tool's operating parameters.
    pub aot: dto::Aot,
    /// The well (friction factor, mud, inclination or survey, hole depth, …). Its
    /// `survey` must be empty when a trajectory document is given.
    pub well: dto::Well,
    /// `sequence` of the AOT component, overriding the identification rules.
    pub aot_sequence: Option<u32>,
    /// `uid` of the tubular to read when the document holds several.
    pub tubular_uid: Option<String>,
    /// `uid` of the trajectory to read when the document holds several.
    pub trajectory_uid: Option<String>,
}

/// Properties that WITSML has no element for, read from the aosd extension (SI).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Extension {
    /// Component type.
    pub kind: Option<ComponentType>,
    /// Young's modulus, Pa.
    pub youngs_modulus: Option<f64>,
    /// Steel density, kg/m³.
    pub density: Option<f64>,
    /// Spring stiffness, N/m.
    pub stiffness: Option<f64>,
    /// Lumped mass, kg.
    pub mass: Option<f64>,
    /// Inclination, degrees.
    pub inclination: Option<f64>,
    /// Sensitive component.
    pub sensitive: Option<bool>,
    /// Acceleration limit, g.
    pub acceleration_limit_g: Option<f64>,
}

/// One `tubularComponent`, read and converted to SI.
#[derive(Debug, Clone, PartialEq)]
pub struct TubularComponent {
    /// Its path in the document, e.g. `/tubular/tubularComponent[3]`.
    pub path: String,
    /// `sequence` (or the document position when the document has none), 1 = bit.
    pub sequence: u32,
    /// `typeTubularComp` (empty when absent).
    pub type_tubular_comp: String,
    /// `description`, when present.
    pub description: Option<String>,
    /// `nameTag/name`, when present.
    pub name_tag: Option<String>,
    /// Whether it has a `motor`, `mwdTool` or `rotarySteerableTool` child.
    pub has_tool_detail: bool,
    /// Outer diameter, m.
    pub od: f64,
    /// Inner diameter, m.
    pub id: f64,
    /// Length, m.
    pub len: f64,
    /// `wtPerLen` as mass per length, kg/m.
    pub wt_per_len: Option<f64>,
    /// The aosd extension.
    pub extension: Extension,
}

impl TubularComponent {
    /// Display name: `description`, else `nameTag/name`, else type and sequence.
    pub fn name(&self) -> String {
        self.description
            .clone()
            .or_else(|| self.name_tag.clone())
            .unwrap_or_else(|| {
                let t = if self.type_tubular_comp.is_empty() {
                    "component"
                } else {
                    &self.type_tubular_comp
                };
                format!("{t} {}", self.sequence)
            })
    }
    /// Whether its description or name tag names an axial oscillation tool.
    pub fn names_an_aot(&self) -> bool {
        [&self.description, &self.name_tag]
            .into_iter()
            .flatten()
            .any(|t| names_an_aot(t))
    }
    /// Whether it is sensitive by the rules of the module documentation.
    pub fn is_sensitive(&self) -> bool {
        if let Some(s) = self.extension.sensitive {
            return s;
        }
        let t = self.type_tubular_comp.to_ascii_lowercase();
        SENSITIVE_TYPES.contains(&t.as_str())
            || self.has_tool_detail
            || [&self.description, &self.name_tag]
                .into_iter()
                .flatten()
                .any(|n| ["mwd", "lwd", "ubho"].iter().any(|w| has_word(n, w)))
    }
}

/// `typeTubularComp` values (WITSML 1.4.1.1 enumeration) taken as sensitive.
pub const SENSITIVE_TYPES: &[&str] = &[
    "motor",
    "motor instrumented",
    "motor steerable",
    "mwd hang off sub",
    "mwd pulser",
    "logging while drilling tool",
    "rotary steering tool",
    "directional guidance system",
    "sub-orienting",
    "non-magnetic collar",
];

/// Whether a name or description names an axial oscillation tool: it contains
/// "agitator" or "oscillat", or the word "AOT" (case-insensitive).
pub fn names_an_aot(text: &str) -> bool {
    let l = text.to_lowercase();
    l.contains("agitator") || l.contains("oscillat") || has_word(&l, "aot")
}

/// Whether `word` (lower case) occurs in `text` not inside a longer alphanumeric run.
fn has_word(text: &str, word: &str) -> bool {
    let l = text.to_lowercase();
    let b = l.as_bytes();
    let mut from = 0;
    while let Some(i) = l[from..].find(word) {
        let start = from + i;
        let end = start + word.len();
        let before = start == 0 || !b[start - 1].is_ascii_alphanumeric();
        let after = end >= b.len() || !b[end].is_ascii_alphanumeric();
        if before && after {
            return true;
        }
        from = start + 1;
    }
    false
}

/// Collected errors.
#[derive(Default)]
struct Errors(Vec<FieldError>);

impl Errors {
    fn add(&mut self, pointer: impl Into<String>, message: impl Into<String>) {
        self.0.push(FieldError {
            pointer: pointer.into(),
            message: message.into(),
        });
    }
}

/// Kinds of measure and their accepted `uom`s → SI factor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Measure {
    Length,
    LinearMass,
    Angle,
    Pressure,
    Density,
    Stiffness,
    Mass,
}

impl Measure {
    fn factor(self, uom: &str) -> Option<f64> {
        Some(match (self, uom) {
            (Measure::Length, "m") => 1.0,
            (Measure::Length, "cm") => 0.01,
            (Measure::Length, "mm") => 0.001,
            (Measure::Length, "km") => 1000.0,
            (Measure::Length, "ft") => FOOT,
            (Measure::Length, "ftUS") => 1200.0 / 3937.0,
            (Measure::Length, "in") => INCH,
            (Measure::LinearMass, "kg/m") => 1.0,
            (Measure::LinearMass, "lbm/ft") => Quantity::LinearMass.field_factor(),
            (Measure::Angle, "dega") => 1.0,
            (Measure::Angle, "rad") => 180.0 / std::f64::consts::PI,
            (Measure::Pressure, "Pa") => 1.0,
            (Measure::Pressure, "kPa") => 1e3,
            (Measure::Pressure, "MPa") => 1e6,
            (Measure::Pressure, "GPa") => 1e9,
            (Measure::Pressure, "bar") => 1e5,
            (Measure::Pressure, "psi") => PSI,
            (Measure::Density, "kg/m3") => 1.0,
            (Measure::Density, "g/cm3") => 1000.0,
            (Measure::Density, "lbm/ft3") => Quantity::SteelDensity.field_factor(),
            (Measure::Density, "lbm/galUS") => PPG,
            (Measure::Stiffness, "N/m") => 1.0,
            (Measure::Stiffness, "kN/m") => 1e3,
            (Measure::Stiffness, "lbf/in") => Quantity::Stiffness.field_factor(),
            (Measure::Stiffness, "lbf/ft") => POUND_FORCE / FOOT,
            (Measure::Mass, "kg") => 1.0,
            (Measure::Mass, "lbm") => POUND,
            _ => return None,
        })
    }
    fn accepted(self) -> &'static str {
        match self {
            Measure::Length => "m, cm, mm, km, ft, ftUS, in",
            Measure::LinearMass => "kg/m, lbm/ft",
            Measure::Angle => "dega, rad",
            Measure::Pressure => "Pa, kPa, MPa, GPa, bar, psi",
            Measure::Density => "kg/m3, g/cm3, lbm/ft3, lbm/galUS",
            Measure::Stiffness => "N/m, kN/m, lbf/in, lbf/ft",
            Measure::Mass => "kg, lbm",
        }
    }
    fn what(self) -> &'static str {
        match self {
            Measure::Length => "a length",
            Measure::LinearMass => "a mass per length",
            Measure::Angle => "a plane angle",
            Measure::Pressure => "a pressure",
            Measure::Density => "a density",
            Measure::Stiffness => "a force per length",
            Measure::Mass => "a mass",
        }
    }
}

fn is(node: &Node, ns: &str, name: &str) -> bool {
    node.is_element() && node.tag_name().name() == name && node.tag_name().namespace() == Some(ns)
}

fn children<'a, 'i>(node: Node<'a, 'i>, name: &'a str) -> impl Iterator<Item = Node<'a, 'i>> {
    node.children().filter(move |c| is(c, NAMESPACE, name))
}

fn child<'a, 'i>(node: Node<'a, 'i>, name: &'a str) -> Option<Node<'a, 'i>> {
    children(node, name).next()
}

/// All the text directly inside an element, trimmed.
fn text_of(node: Node) -> String {
    node.children()
        .filter(|c| c.is_text())
        .filter_map(|c| c.text())
        .collect::<String>()
        .trim()
        .to_string()
}

fn number(text: &str, pointer: &str, errors: &mut Errors) -> Option<f64> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Some(v),
        Ok(v) => {
            errors.add(pointer, format!("{v} is not a finite number"));
            None
        }
        Err(_) if text.is_empty() => {
            errors.add(pointer, "is empty; a number is required");
            None
        }
        Err(_) => {
            errors.add(pointer, format!("\"{text}\" is not a number"));
            None
        }
    }
}

/// A measure element: its value in SI, with its `uom` checked.
fn measure(node: Node, kind: Measure, pointer: &str, errors: &mut Errors) -> Option<f64> {
    let Some(uom) = node.attribute("uom") else {
        errors.add(
            pointer,
            format!(
                "needs a uom attribute: {} in one of {}",
                kind.what(),
                kind.accepted()
            ),
        );
        return None;
    };
    let Some(f) = kind.factor(uom.trim()) else {
        errors.add(
            format!("{pointer}/@uom"),
            format!(
                "unit \"{uom}\" is not accepted for {}; use one of {}",
                kind.what(),
                kind.accepted()
            ),
        );
        return None;
    };
    number(&text_of(node), pointer, errors).map(|v| v * f)
}

fn parse_document<'i>(xml: &'i str, root: &str, errors: &mut Errors) -> Option<Document<'i>> {
    if xml.len() > MAX_DOCUMENT_BYTES {
        errors.add(
            "/",
            format!(
                "the document is {} bytes; at most {MAX_DOCUMENT_BYTES} are accepted",
                xml.len()
            ),
        );
        return None;
    }
    let doc = match Document::parse(xml) {
        Ok(d) => d,
        Err(e) => {
            errors.add("/", format!("not well-formed XML: {e}"));
            return None;
        }
    };
    let r = doc.root_element();
    if !is(&r, NAMESPACE, root) {
        errors.add(
            "/",
            format!(
                "expected a WITSML {VERSION} <{root}> document in namespace {NAMESPACE}, found <{}>{}",
                r.tag_name().name(),
                r.tag_name()
                    .namespace()
                    .map_or(" with no namespace".to_string(), |n| format!(" in namespace {n}"))
            ),
        );
        return None;
    }
    if let Some(v) = r.attribute("version")
        && !v.trim().starts_with("1.4")
    {
        errors.add(
            format!("/{root}/@version"),
            format!("version \"{v}\" is not WITSML 1.4.x; this reader implements {VERSION}"),
        );
        return None;
    }
    Some(doc)
}

/// Pick the one object (`tubular`, `trajectory`) of a document: the only one, or the
/// one with `uid`. Returns it and its path.
fn pick_object<'a, 'i>(
    root: Node<'a, 'i>,
    name: &'a str,
    uid: Option<&str>,
    errors: &mut Errors,
) -> Option<(Node<'a, 'i>, String)> {
    let all: Vec<Node> = children(root, name).collect();
    let path = |k: usize| {
        if all.len() == 1 {
            format!("/{name}")
        } else {
            format!("/{name}[{k}]")
        }
    };
    match (all.len(), uid) {
        (0, _) => {
            errors.add(
                format!("/{}", root.tag_name().name()),
                format!("the document has no <{name}>"),
            );
            None
        }
        (_, Some(u)) => match all.iter().position(|n| n.attribute("uid") == Some(u)) {
            Some(k) => Some((all[k], path(k + 1))),
            None => {
                errors.add(
                    format!("/{}", root.tag_name().name()),
                    format!("no <{name}> has uid \"{u}\""),
                );
                None
            }
        },
        (1, None) => Some((all[0], path(1))),
        (n, None) => {
            errors.add(
                format!("/{}", root.tag_name().name()),
                format!("the document holds {n} <{name}> objects; say which one by its uid"),
            );
            None
        }
    }
}

fn parse_extension(node: Node, pointer: &str, errors: &mut Errors) -> Extension {
    let mut ext = Extension::default();
    let Some(custom) = child(node, "customData") else {
        return ext;
    };
    let Some(comp) = custom
        .children()
        .find(|c| is(c, AOSD_NAMESPACE, "component"))
    else {
        return ext;
    };
    let base = format!("{pointer}/customData/aosd:component");
    for c in comp.children().filter(|c| c.is_element()) {
        if c.tag_name().namespace() != Some(AOSD_NAMESPACE) {
            continue;
        }
        let name = c.tag_name().name();
        let p = format!("{base}/aosd:{name}");
        let text = text_of(c);
        match name {
            "type" => {
                ext.kind = match text.as_str() {
                    "pipe" => Some(ComponentType::Pipe),
                    "aot" => Some(ComponentType::Aot),
                    "spring" => Some(ComponentType::Spring),
                    "mass" => Some(ComponentType::Mass),
                    _ => {
                        errors.add(
                            p,
                            format!("\"{text}\" is not a component type (pipe, aot, spring, mass)"),
                        );
                        None
                    }
                }
            }
            "youngsModulus" => ext.youngs_modulus = measure(c, Measure::Pressure, &p, errors),
            "density" => ext.density = measure(c, Measure::Density, &p, errors),
            "stiffness" => ext.stiffness = measure(c, Measure::Stiffness, &p, errors),
            "mass" => ext.mass = measure(c, Measure::Mass, &p, errors),
            "inclination" => ext.inclination = measure(c, Measure::Angle, &p, errors),
            "accelerationLimitG" => ext.acceleration_limit_g = number(&text, &p, errors),
            "sensitive" => {
                ext.sensitive = match text.as_str() {
                    "true" | "1" => Some(true),
                    "false" | "0" => Some(false),
                    _ => {
                        errors.add(p, format!("\"{text}\" is not a boolean (true or false)"));
                        None
                    }
                }
            }
            _ => {}
        }
    }
    ext
}

/// Read the components of a WITSML 1.4.1.1 `tubulars` document, in SI, ordered by
/// `sequence` (bit first). `tubular_uid` selects a tubular when there are several.
pub fn parse_tubulars(
    xml: &str,
    tubular_uid: Option<&str>,
) -> Result<Vec<TubularComponent>, Vec<FieldError>> {
    let mut errors = Errors::default();
    let Some(doc) = parse_document(xml, "tubulars", &mut errors) else {
        return Err(errors.0);
    };
    let Some((tubular, base)) =
        pick_object(doc.root_element(), "tubular", tubular_uid, &mut errors)
    else {
        return Err(errors.0);
    };
    let nodes: Vec<Node> = children(tubular, "tubularComponent").collect();
    if nodes.is_empty() {
        errors.add(
            base.clone(),
            "the tubular has no <tubularComponent>: there is no string to model",
        );
        return Err(errors.0);
    }
    let mut out = Vec::with_capacity(nodes.len());
    let mut numbered = 0;
    for (k, n) in nodes.iter().enumerate() {
        let path = format!("{base}/tubularComponent[{}]", k + 1);
        let seq = child(*n, "sequence").and_then(|s| {
            let t = text_of(s);
            match t.parse::<u32>() {
                Ok(v) if v >= 1 => Some(v),
                _ => {
                    errors.add(
                        format!("{path}/sequence"),
                        format!("\"{t}\" is not a positive integer (1 is the bit end)"),
                    );
                    None
                }
            }
        });
        if child(*n, "sequence").is_some() {
            numbered += 1;
        }
        let req = |name: &str, errors: &mut Errors| -> Option<f64> {
            let p = format!("{path}/{name}");
            match child(*n, name) {
                Some(m) => measure(m, Measure::Length, &p, errors),
                None => {
                    errors.add(
                        p,
                        format!(
                            "is missing; the {} is required",
                            match name {
                                "od" => "outer diameter",
                                "id" => "inner diameter",
                                _ => "length",
                            }
                        ),
                    );
                    None
                }
            }
        };
        let od = req("od", &mut errors);
        let id = req("id", &mut errors);
        let len = req("len", &mut errors);
        let wt = child(*n, "wtPerLen").and_then(|m| {
            measure(
                m,
                Measure::LinearMass,
                &format!("{path}/wtPerLen"),
                &mut errors,
            )
        });
        let opt_text = |name: &str| child(*n, name).map(text_of).filter(|t| !t.is_empty());
        let name_tag = children(*n, "nameTag")
            .filter_map(|t| child(t, "name").map(text_of))
            .find(|t| !t.is_empty());
        let extension = parse_extension(*n, &path, &mut errors);
        out.push(TubularComponent {
            sequence: seq.unwrap_or(k as u32 + 1),
            type_tubular_comp: opt_text("typeTubularComp").unwrap_or_default(),
            description: opt_text("description"),
            name_tag,
            has_tool_detail: ["motor", "mwdTool", "rotarySteerableTool"]
                .iter()
                .any(|t| child(*n, t).is_some()),
            od: od.unwrap_or(f64::NAN),
            id: id.unwrap_or(f64::NAN),
            len: len.unwrap_or(f64::NAN),
            wt_per_len: wt,
            extension,
            path,
        });
    }
    if numbered != 0 && numbered != nodes.len() {
        for (k, n) in nodes.iter().enumerate() {
            if child(*n, "sequence").is_none() {
                errors.add(
                    format!("{base}/tubularComponent[{}]/sequence", k + 1),
                    "is missing: number every component or none (1 is the bit end)",
                );
            }
        }
    }
    let mut by_seq: Vec<(u32, &str)> = out.iter().map(|c| (c.sequence, c.path.as_str())).collect();
    by_seq.sort();
    for w in by_seq.windows(2) {
        if w[0].0 == w[1].0 {
            errors.add(
                format!("{}/sequence", w[1].1),
                format!("sequence {} is also used by {}", w[1].0, w[0].1),
            );
        }
    }
    if !errors.0.is_empty() {
        return Err(errors.0);
    }
    out.sort_by_key(|c| c.sequence);
    Ok(out)
}

/// Read the stations of a WITSML 1.4.1.1 `trajectorys` document: md in m, angles in
/// degrees, sorted by md, azimuth in [0, 360). Also returns each station's path.
pub fn parse_trajectory(
    xml: &str,
    trajectory_uid: Option<&str>,
) -> Result<Vec<(SurveyStation, String)>, Vec<FieldError>> {
    let mut errors = Errors::default();
    let Some(doc) = parse_document(xml, "trajectorys", &mut errors) else {
        return Err(errors.0);
    };
    let Some((traj, base)) = pick_object(
        doc.root_element(),
        "trajectory",
        trajectory_uid,
        &mut errors,
    ) else {
        return Err(errors.0);
    };
    let mut out = Vec::new();
    for (k, n) in children(traj, "trajectoryStation").enumerate() {
        let path = format!("{base}/trajectoryStation[{}]", k + 1);
        let get = |name: &str, kind: Measure, errors: &mut Errors| {
            let p = format!("{path}/{name}");
            match child(n, name) {
                Some(m) => measure(m, kind, &p, errors),
                None => {
                    errors.add(p, "is missing; every station needs md, incl and azi");
                    None
                }
            }
        };
        let md = get("md", Measure::Length, &mut errors);
        let incl = get("incl", Measure::Angle, &mut errors);
        let azi = get("azi", Measure::Angle, &mut errors);
        if let (Some(md), Some(inclination), Some(azimuth)) = (md, incl, azi) {
            out.push((
                SurveyStation {
                    md,
                    inclination,
                    azimuth: azimuth.rem_euclid(360.0),
                },
                path,
            ));
        }
    }
    if out.is_empty() && errors.0.is_empty() {
        errors.add(base, "the trajectory has no <trajectoryStation>");
    }
    if !errors.0.is_empty() {
        return Err(errors.0);
    }
    out.sort_by(|a, b| a.0.md.total_cmp(&b.0.md));
    Ok(out)
}

/// One identification rule: what it looks for, and the test.
type Rule<'a> = (&'a str, &'a dyn Fn(&TubularComponent) -> bool);

/// Which component is the AOT (index into `comps`), by the rules of the module doc.
fn identify_aot(
    comps: &[TubularComponent],
    aot_sequence: Option<u32>,
    errors: &mut Errors,
) -> Option<usize> {
    if let Some(seq) = aot_sequence {
        let found = comps.iter().position(|c| c.sequence == seq);
        if found.is_none() {
            errors.add(
                "aot_sequence",
                format!("no tubularComponent has sequence {seq}"),
            );
        }
        return found;
    }
    let rules: [Rule; 3] = [
        ("are marked as the AOT in customData", &|c| {
            c.extension.kind == Some(ComponentType::Aot)
        }),
        ("name an agitator, oscillator or AOT", &|c| c.names_an_aot()),
        ("are of type sub-shock", &|c| {
            c.type_tubular_comp.eq_ignore_ascii_case("sub-shock")
        }),
    ];
    for (what, rule) in rules {
        let hits: Vec<usize> = (0..comps.len()).filter(|&i| rule(&comps[i])).collect();
        match hits.len() {
            0 => continue,
            1 => return Some(hits[0]),
            _ => {
                let names: Vec<String> = hits
                    .iter()
                    .map(|&i| format!("{} (sequence {})", comps[i].path, comps[i].sequence))
                    .collect();
                errors.add(
                    comps[hits[0]].path.rsplit_once('/').map_or("/", |p| p.0),
                    format!(
                        "{} components {what}: {}; exactly one must be the AOT (pass aot_sequence)",
                        hits.len(),
                        names.join(", ")
                    ),
                );
                return None;
            }
        }
    }
    errors.add(
        comps[0].path.rsplit_once('/').map_or("/", |p| p.0),
        "no component is recognisable as the AOT: none is marked in customData, names an agitator/oscillator/AOT in its description or nameTag, or is the one sub-shock; pass aot_sequence",
    );
    None
}

/// The operating parameters in SI. (Starts from a clone so that fields added to the
/// wire type later are carried; a new field with a unit needs its conversion here.)
fn to_si_aot(a: &dto::Aot, u: Units) -> dto::Aot {
    let s = u.system();
    let mut out = a.clone();
    out.spring_rate = s.to_si(Quantity::Stiffness, a.spring_rate);
    out.pump_open_area = s.to_si(Quantity::Area, a.pump_open_area);
    out.pressure_drop = s.to_si(Quantity::Pressure, a.pressure_drop);
    out.position = a.position.map(|x| s.to_si(Quantity::Length, x));
    out
}

/// The well in SI (as [`to_si_aot`], from a clone).
fn to_si_well(w: &dto::Well, u: Units) -> dto::Well {
    let s = u.system();
    let o = |q: Quantity, x: Option<f64>| x.map(|x| s.to_si(q, x));
    let mut out = w.clone();
    out.mud_density = o(Quantity::MudDensity, w.mud_density);
    out.survey = w.survey.as_ref().map(|v| {
        v.iter()
            .map(|st| {
                let mut st = st.clone();
                st.md = s.to_si(Quantity::Length, st.md);
                st
            })
            .collect()
    });
    out.hole_depth = o(Quantity::Length, w.hole_depth);
    out.viscous_damping = o(Quantity::ViscousDamping, w.viscous_damping);
    out.weight_on_bit = o(Quantity::Force, w.weight_on_bit);
    out
}

/// Import a WITSML `tubulars` document (and optionally a `trajectorys` document) as a
/// wire case in SI. Every problem is reported at once, each with the path of the
/// element it concerns (see the module documentation).
pub fn import(
    tubulars: &str,
    trajectory: Option<&str>,
    opts: &ImportOptions,
) -> Result<dto::Case, Vec<FieldError>> {
    let mut errors = Errors::default();
    let comps = parse_tubulars(tubulars, opts.tubular_uid.as_deref());
    let stations = trajectory.map(|t| parse_trajectory(t, opts.trajectory_uid.as_deref()));
    let comps = match comps {
        Ok(c) => c,
        Err(e) => {
            errors.0.extend(e);
            Vec::new()
        }
    };
    let stations = match stations {
        Some(Ok(s)) => Some(s),
        Some(Err(e)) => {
            errors.0.extend(e);
            None
        }
        None => None,
    };
    if trajectory.is_some() && opts.well.survey.is_some() {
        errors.add(
            "/well/survey",
            "give the survey either in well.survey or as a WITSML trajectory, not both",
        );
    }
    if comps.is_empty() {
        return Err(errors.0);
    }
    let aot = identify_aot(&comps, opts.aot_sequence, &mut errors);
    if !errors.0.is_empty() {
        return Err(errors.0);
    }
    let string: Vec<Component> = comps
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let e = &c.extension;
            let kind = if Some(i) == aot {
                Some(ComponentType::Aot)
            } else {
                match e.kind {
                    Some(ComponentType::Aot) | Some(ComponentType::Pipe) | None => None,
                    k => k,
                }
            };
            Component {
                name: c.name(),
                od: c.od,
                id: c.id,
                length: c.len,
                kind,
                youngs_modulus: e.youngs_modulus,
                density: e.density,
                linear_mass: c.wt_per_len,
                stiffness: e.stiffness,
                mass: e.mass,
                inclination: e.inclination,
                sensitive: c.is_sensitive().then_some(true),
                acceleration_limit_g: e.acceleration_limit_g,
            }
        })
        .collect();
    let mut well = to_si_well(&opts.well, opts.units);
    if let Some(st) = &stations {
        well.survey = Some(st.iter().map(|s| s.0.clone()).collect());
    }
    let case = dto::Case {
        units: Some(Units::Si),
        string,
        aot: to_si_aot(&opts.aot, opts.units),
        well,
        ends: None,
        model: None,
        output: None,
        transfer: None,
    };
    // The engine's own rules, reported against the document.
    if let Err(v) = CaseParts::from(&case).to_spec().validate() {
        for x in v {
            let pointer = map_pointer(&x.pointer, &comps, stations.as_deref());
            errors.add(pointer, x.message);
        }
        return Err(errors.0);
    }
    Ok(case)
}

/// A case pointer (`/string/3/id`) as a document path.
fn map_pointer(
    pointer: &str,
    comps: &[TubularComponent],
    stations: Option<&[(SurveyStation, String)]>,
) -> String {
    let parts: Vec<&str> = pointer.trim_start_matches('/').split('/').collect();
    match parts.as_slice() {
        ["string"] => comps[0]
            .path
            .rsplit_once('/')
            .map_or("/tubular".into(), |p| p.0.to_string()),
        ["string", i, field] => match i.parse::<usize>().ok().and_then(|i| comps.get(i)) {
            Some(c) => {
                let f = match *field {
                    "od" => "od".to_string(),
                    "id" => "id".to_string(),
                    "length" => "len".to_string(),
                    "linear_mass" => "wtPerLen".to_string(),
                    other => format!("customData/aosd:component/aosd:{}", camel(other)),
                };
                format!("{}/{f}", c.path)
            }
            None => pointer.to_string(),
        },
        ["well", "survey", i, field] if stations.is_some() => {
            match i
                .parse::<usize>()
                .ok()
                .and_then(|i| stations.and_then(|s| s.get(i)))
            {
                Some((_, path)) => {
                    let f = match *field {
                        "inclination" => "incl",
                        "azimuth" => "azi",
                        f => f,
                    };
                    format!("{path}/{f}")
                }
                None => pointer.to_string(),
            }
        }
        _ => pointer.to_string(),
    }
}

fn camel(snake: &str) -> String {
    let mut out = String::new();
    let mut up = false;
    for ch in snake.chars() {
        if ch == '_' {
            up = true;
        } else if up {
            out.extend(ch.to_uppercase());
            up = false;
        } else {
            out.push(ch);
        }
    }
    out
}

/// XML-escape text and attribute values.
fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c => o.push(c),
        }
    }
    o
}

/// A `typeTubularComp` for a component, from its kind and name (`other` when unsure).
pub fn tubular_type_for(c: &Component) -> &'static str {
    if c.kind == Some(ComponentType::Aot) {
        return "other";
    }
    let n = c.name.to_lowercase();
    let w = |x: &str| has_word(&n, x);
    if n.contains("heavy") || w("hwdp") {
        "heavy weight drill pipe"
    } else if n.contains("drillpipe") || n.contains("drill pipe") || w("dp") {
        "drill pipe"
    } else if w("nmdc") || n.contains("non-mag") || n.contains("nonmag") {
        "non-magnetic collar"
    } else if n.contains("motor") {
        "motor"
    } else if w("ubho") || n.contains("orient") {
        "sub-orienting"
    } else if n.contains("float") {
        "sub-float"
    } else if n.contains("crossover") || n.contains("x-over") || w("xo") {
        "sub-crossover"
    } else if n.contains("shock") {
        "sub-shock"
    } else if w("jar") {
        "jar"
    } else if n.contains("stabili") {
        "stabilizer"
    } else if n.contains("collar") || w("dc") {
        "drill collar"
    } else {
        "other"
    }
}

/// Write a case's string as a WITSML 1.4.1.1 `tubulars` document, in the case's units.
pub fn export_tubulars(case: &dto::Case) -> String {
    let field = case.units.unwrap_or_default() == Units::Field;
    let (len_u, dia_u, lm_u, p_u, rho_u, k_u, m_u) = if field {
        ("ft", "in", "lbm/ft", "psi", "lbm/ft3", "lbf/in", "lbm")
    } else {
        ("m", "m", "kg/m", "Pa", "kg/m3", "N/m", "kg")
    };
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<tubulars xmlns=\"{NAMESPACE}\" version=\"{VERSION}\">\n"
    ));
    x.push_str(
        "  <tubular uidWell=\"aosd-well\" uidWellbore=\"aosd-wellbore\" uid=\"aosd-string\">\n",
    );
    x.push_str("    <nameWell>aosd</nameWell>\n    <nameWellbore>aosd</nameWellbore>\n");
    x.push_str("    <name>drill string exported by aosd</name>\n");
    x.push_str("    <typeTubularAssy>drilling</typeTubularAssy>\n");
    for (i, c) in case.string.iter().enumerate() {
        let ty = tubular_type_for(c);
        x.push_str(&format!("    <tubularComponent uid=\"c{}\">\n", i + 1));
        x.push_str(&format!("      <typeTubularComp>{ty}</typeTubularComp>\n"));
        x.push_str(&format!("      <sequence>{}</sequence>\n", i + 1));
        x.push_str(&format!(
            "      <description>{}</description>\n",
            esc(&c.name)
        ));
        x.push_str(&format!("      <id uom=\"{dia_u}\">{}</id>\n", c.id));
        x.push_str(&format!("      <od uom=\"{dia_u}\">{}</od>\n", c.od));
        x.push_str(&format!("      <len uom=\"{len_u}\">{}</len>\n", c.length));
        if let Some(m) = c.linear_mass {
            x.push_str(&format!("      <wtPerLen uom=\"{lm_u}\">{m}</wtPerLen>\n"));
        }
        let mut ext = String::new();
        let mut el = |name: &str, uom: Option<&str>, v: String| {
            let u = uom.map_or(String::new(), |u| format!(" uom=\"{u}\""));
            ext.push_str(&format!("          <aosd:{name}{u}>{v}</aosd:{name}>\n"));
        };
        match c.kind {
            Some(ComponentType::Aot) => el("type", None, "aot".into()),
            Some(ComponentType::Spring) => el("type", None, "spring".into()),
            Some(ComponentType::Mass) => el("type", None, "mass".into()),
            Some(ComponentType::Pipe) | None => {}
        }
        if let Some(v) = c.youngs_modulus {
            el("youngsModulus", Some(p_u), v.to_string());
        }
        if let Some(v) = c.density {
            el("density", Some(rho_u), v.to_string());
        }
        if let Some(v) = c.stiffness {
            el("stiffness", Some(k_u), v.to_string());
        }
        if let Some(v) = c.mass {
            el("mass", Some(m_u), v.to_string());
        }
        if let Some(v) = c.inclination {
            el("inclination", Some("dega"), v.to_string());
        }
        // Explicit, so the type rules of the import cannot change it.
        let sensitive = c.sensitive.unwrap_or(false);
        if c.sensitive.is_some() || SENSITIVE_TYPES.contains(&ty) || names_sensitive(&c.name) {
            el("sensitive", None, sensitive.to_string());
        }
        if let Some(v) = c.acceleration_limit_g {
            el("accelerationLimitG", None, v.to_string());
        }
        if !ext.is_empty() {
            x.push_str("      <customData>\n");
            x.push_str(&format!(
                "        <aosd:component xmlns:aosd=\"{AOSD_NAMESPACE}\">\n"
            ));
            x.push_str(&ext);
            x.push_str("        </aosd:component>\n      </customData>\n");
        }
        x.push_str("    </tubularComponent>\n");
    }
    x.push_str("  </tubular>\n</tubulars>\n");
    x
}

fn names_sensitive(name: &str) -> bool {
    ["mwd", "lwd", "ubho"].iter().any(|w| has_word(name, w))
}

/// Write a case's survey as a WITSML 1.4.1.1 `trajectorys` document (md in the case's
/// length unit, angles in dega); `None` when the case has no survey.
pub fn export_trajectory(case: &dto::Case) -> Option<String> {
    let survey = case.well.survey.as_ref()?;
    let len_u = if case.units.unwrap_or_default() == Units::Field {
        "ft"
    } else {
        "m"
    };
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<trajectorys xmlns=\"{NAMESPACE}\" version=\"{VERSION}\">\n"
    ));
    x.push_str(
        "  <trajectory uidWell=\"aosd-well\" uidWellbore=\"aosd-wellbore\" uid=\"aosd-survey\">\n",
    );
    x.push_str("    <nameWell>aosd</nameWell>\n    <nameWellbore>aosd</nameWellbore>\n");
    x.push_str("    <name>survey exported by aosd</name>\n");
    for (i, s) in survey.iter().enumerate() {
        x.push_str(&format!("    <trajectoryStation uid=\"s{}\">\n", i + 1));
        x.push_str("      <typeTrajStation>unknown</typeTrajStation>\n");
        x.push_str(&format!("      <md uom=\"{len_u}\">{}</md>\n", s.md));
        x.push_str(&format!(
            "      <incl uom=\"dega\">{}</incl>\n",
            s.inclination
        ));
        x.push_str(&format!("      <azi uom=\"dega\">{}</azi>\n", s.azimuth));
        x.push_str("    </trajectoryStation>\n");
    }
    x.push_str("  </trajectory>\n</trajectorys>\n");
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::case::ComponentSpec;
    use crate::engine::response;

    const TABLE3: &str = include_str!("../tests/data/witsml/table3-tubulars.xml");
    const BASELINE_FIELD: &str = include_str!("../cases/aot3-baseline-field.json");
    const BASELINE_SI: &str = include_str!("../cases/aot3-baseline.json");

    fn baseline() -> dto::Case {
        serde_json::from_str(BASELINE_FIELD).unwrap()
    }

    fn options_from(case: &dto::Case) -> ImportOptions {
        ImportOptions {
            units: case.units.unwrap_or_default(),
            aot: case.aot.clone(),
            well: case.well.clone(),
            aot_sequence: None,
            tubular_uid: None,
            trajectory_uid: None,
        }
    }

    /// Engine component specs, compared exactly through their Debug form (f64 Debug
    /// prints the shortest exact representation).
    fn specs(case: &dto::Case) -> Vec<String> {
        CaseParts::from(case)
            .to_spec()
            .string
            .iter()
            .map(|c: &ComponentSpec| format!("{c:?}"))
            .collect()
    }

    fn pointers(e: &[FieldError]) -> Vec<&str> {
        e.iter().map(|x| x.pointer.as_str()).collect()
    }

    #[test]
    fn table_3_written_by_hand_maps_to_the_baseline_components() {
        let base = baseline();
        let imported = import(TABLE3, None, &options_from(&base)).expect("imports");
        assert_eq!(imported.units, Some(Units::Si));
        assert_eq!(specs(&imported), specs(&base));
        assert_eq!(imported.string[8].kind, Some(ComponentType::Aot));
        assert_eq!(imported.string[8].name, "AOT-3");
    }

    #[test]
    fn table_3_solves_to_the_same_profile_as_the_baseline_case() {
        let base = baseline();
        let mut imported = import(TABLE3, None, &options_from(&base)).expect("imports");
        // The station spacing is an output setting, not part of WITSML: the same 30 ft.
        imported.model = base.model.clone();
        imported.output = Some(dto::Output {
            spacing: Some(Units::Field.system().to_si(Quantity::Length, 30.0)),
            points: None,
        });
        let a = CaseParts::from(&base).to_spec().validate().unwrap();
        let b = CaseParts::from(&imported).to_spec().validate().unwrap();
        let pa = response::solve(&a).unwrap();
        let pb = response::solve(&b).unwrap();
        assert_eq!(pa.stations.len(), pb.stations.len());
        assert!(pa.stations.len() > 400, "{} stations", pa.stations.len());
        for (x, y) in pa.stations.iter().zip(&pb.stations) {
            assert!(
                (x.distance_from_bit - y.distance_from_bit).abs()
                    <= 1e-12 * (1.0 + x.distance_from_bit)
            );
            let (ux, uy) = (x.displacement(), y.displacement());
            assert!(
                (ux - uy).abs() <= 1e-9 * ux.abs().max(1e-30),
                "at {} m: {ux} vs {uy}",
                x.distance_from_bit
            );
        }
    }

    #[test]
    fn export_then_import_gives_the_same_components() {
        for json in [BASELINE_FIELD, BASELINE_SI] {
            let mut case: dto::Case = serde_json::from_str(json).unwrap();
            // Exercise every extension field too.
            case.string[2].youngs_modulus = Some(if case.units == Some(Units::Field) {
                29e6
            } else {
                2.0e11
            });
            case.string[2].density = Some(if case.units == Some(Units::Field) {
                490.0
            } else {
                7850.0
            });
            case.string[5].kind = Some(ComponentType::Spring);
            case.string[5].stiffness = Some(1.5e5);
            case.string[6].kind = Some(ComponentType::Mass);
            case.string[6].mass = Some(120.0);
            case.string[7].linear_mass = Some(19.5);
            case.string[7].inclination = Some(88.5);
            case.string[1].acceleration_limit_g = Some(15.0);
            case.string[0].name = "Bit <PDC> & \"nozzles\"".into();
            let xml = export_tubulars(&case);
            let back = import(&xml, None, &options_from(&case)).expect("re-imports");
            assert_eq!(specs(&back), specs(&case), "{xml}");
        }
    }

    #[test]
    fn a_survey_round_trips_through_a_trajectory_document() {
        let mut case = baseline();
        case.well.survey = Some(vec![
            SurveyStation {
                md: 0.0,
                inclination: 0.0,
                azimuth: 0.0,
            },
            SurveyStation {
                md: 3000.0,
                inclination: 0.0,
                azimuth: 0.0,
            },
            SurveyStation {
                md: 6000.0,
                inclination: 60.0,
                azimuth: 75.5,
            },
            SurveyStation {
                md: 13212.3,
                inclination: 88.0,
                azimuth: 80.0,
            },
        ]);
        let traj = export_trajectory(&case).unwrap();
        let mut opts = options_from(&case);
        opts.well.survey = None;
        let back = import(&export_tubulars(&case), Some(&traj), &opts).unwrap();
        let a = CaseParts::from(&case).to_spec().well.survey.unwrap();
        let b = CaseParts::from(&back).to_spec().well.survey.unwrap();
        assert_eq!(format!("{a:?}"), format!("{b:?}"));
        // Both at once is ambiguous.
        let e = import(TABLE3, Some(&traj), &options_from(&case)).unwrap_err();
        assert_eq!(pointers(&e), ["/well/survey"]);
        assert!(export_trajectory(&baseline()).is_none());
    }

    #[test]
    fn trajectory_stations_in_radians_and_unordered_are_read() {
        let xml = format!(
            r#"<trajectorys xmlns="{NAMESPACE}" version="1.4.1.1"><trajectory uid="t">
            <trajectoryStation uid="b"><md uom="m">100</md><incl uom="rad">0.5</incl><azi uom="dega">-10</azi></trajectoryStation>
            <trajectoryStation uid="a"><md uom="ft">0</md><incl uom="dega">0</incl><azi uom="dega">0</azi></trajectoryStation>
            </trajectory></trajectorys>"#
        );
        let s = parse_trajectory(&xml, None).unwrap();
        assert_eq!(s[0].1, "/trajectory/trajectoryStation[2]");
        assert!((s[1].0.inclination - 0.5f64.to_degrees()).abs() < 1e-12);
        assert!((s[1].0.azimuth - 350.0).abs() < 1e-12);
        let bad = xml.replace(r#"<incl uom="rad">0.5</incl>"#, "");
        let e = parse_trajectory(&bad, None).unwrap_err();
        assert_eq!(pointers(&e), ["/trajectory/trajectoryStation[1]/incl"]);
    }

    #[test]
    fn bad_documents_name_the_element_and_say_what_is_wrong() {
        let base = baseline();
        let opts = options_from(&base);
        // Not XML at all.
        let e = import("<tubulars", None, &opts).unwrap_err();
        assert_eq!(pointers(&e), ["/"]);
        assert!(
            e[0].message.contains("not well-formed XML"),
            "{}",
            e[0].message
        );
        // Wrong namespace.
        let e = import(
            &TABLE3.replace(NAMESPACE, "http://example.com/x"),
            None,
            &opts,
        )
        .unwrap_err();
        assert_eq!(pointers(&e), ["/"]);
        assert!(e[0].message.contains(NAMESPACE));
        // A bad number, a bad unit, a missing od, an id ≥ od: all at once.
        let doc = TABLE3
            .replacen(r#"<od uom="in">6.75</od>"#, r#"<od uom="in">six</od>"#, 1)
            .replacen(
                r#"<len uom="ft">3.15</len>"#,
                r#"<len uom="furlong">3.15</len>"#,
                1,
            )
            .replacen(r#"<od uom="in">6.63</od>"#, "", 1);
        let e = import(&doc, None, &opts).unwrap_err();
        assert_eq!(
            pointers(&e),
            [
                "/tubular/tubularComponent[2]/od",
                "/tubular/tubularComponent[3]/len/@uom",
                "/tubular/tubularComponent[5]/od",
            ],
            "{e:?}"
        );
        assert!(e[0].message.contains("\"six\" is not a number"));
        assert!(e[1].message.contains("furlong") && e[1].message.contains("ft"));
        assert!(e[2].message.contains("missing"));
        // Physical rules come back from the engine against the same paths.
        let doc = TABLE3.replacen(r#"<id uom="in">4.75</id>"#, r#"<id uom="in">7.0</id>"#, 1);
        let e = import(&doc, None, &opts).unwrap_err();
        assert_eq!(pointers(&e), ["/tubular/tubularComponent[2]/id"]);
        assert!(e[0].message.contains("smaller than od"), "{}", e[0].message);
        // Bad operating parameters keep their JSON pointers.
        let mut o2 = opts.clone();
        o2.aot.frequency = -1.0;
        let e = import(TABLE3, None, &o2).unwrap_err();
        assert_eq!(pointers(&e), ["/aot/frequency"]);
    }

    #[test]
    fn sequence_orders_the_string_from_the_bit() {
        let xml = format!(
            r#"<tubulars xmlns="{NAMESPACE}" version="1.4.1.1"><tubular uid="t">
            <tubularComponent uid="x"><typeTubularComp>drill pipe</typeTubularComp><sequence>3</sequence><od uom="m">0.127</od><id uom="m">0.108</id><len uom="m">3000</len><wtPerLen uom="lbm/ft">19.5</wtPerLen></tubularComponent>
            <tubularComponent uid="y"><typeTubularComp>other</typeTubularComp><sequence>2</sequence><description>Agitator</description><od uom="mm">171.45</od><id uom="cm">7.1</id><len uom="m">4.3</len></tubularComponent>
            <tubularComponent uid="z"><typeTubularComp>bit PDC fixed cutter</typeTubularComp><sequence>1</sequence><od uom="in">8.5</od><id uom="in">2.25</id><len uom="ft">1</len></tubularComponent>
            </tubular></tubulars>"#
        );
        let c = import(&xml, None, &options_from(&baseline())).unwrap();
        let names: Vec<&str> = c.string.iter().map(|x| x.name.as_str()).collect();
        assert_eq!(
            names,
            ["bit PDC fixed cutter 1", "Agitator", "drill pipe 3"]
        );
        assert_eq!(c.string[1].kind, Some(ComponentType::Aot));
        assert!((c.string[1].od - 0.17145).abs() < 1e-15);
        assert!((c.string[2].linear_mass.unwrap() - 19.5 * POUND / FOOT).abs() < 1e-12);
        // Duplicate and partial numbering are refused.
        let dup = xml.replace("<sequence>2</sequence>", "<sequence>3</sequence>");
        let e = import(&dup, None, &options_from(&baseline())).unwrap_err();
        assert_eq!(pointers(&e), ["/tubular/tubularComponent[2]/sequence"]);
        let partial = xml.replace("<sequence>2</sequence>", "");
        let e = import(&partial, None, &options_from(&baseline())).unwrap_err();
        assert_eq!(pointers(&e), ["/tubular/tubularComponent[2]/sequence"]);
    }

    #[test]
    fn the_aot_is_identified_by_the_documented_rules() {
        let comp = |seq: u32, ty: &str, desc: &str| {
            format!(
                r#"<tubularComponent><typeTubularComp>{ty}</typeTubularComp><sequence>{seq}</sequence><description>{desc}</description><od uom="in">6.75</od><id uom="in">2.81</id><len uom="ft">14</len></tubularComponent>"#
            )
        };
        let doc = |parts: &[String]| {
            format!(
                r#"<tubulars xmlns="{NAMESPACE}" version="1.4.1.1"><tubular>{}</tubular></tubulars>"#,
                parts.concat()
            )
        };
        let opts = options_from(&baseline());
        let aot_of = |xml: &str, o: &ImportOptions| {
            import(xml, None, o).map(|c| {
                c.string
                    .iter()
                    .position(|x| x.kind == Some(ComponentType::Aot))
                    .unwrap()
            })
        };
        // Keyword beats the shock sub; "Float Sub" does not say AOT.
        let xml = doc(&[
            comp(1, "sub-float", "Float Sub"),
            comp(2, "sub-shock", "Shock tool"),
            comp(3, "other", "Axial Oscillation Tool"),
        ]);
        assert_eq!(aot_of(&xml, &opts).unwrap(), 2);
        // The one shock sub when no name says so.
        let xml = doc(&[
            comp(1, "sub-float", "Float Sub"),
            comp(2, "sub-shock", "Shock tool"),
        ]);
        assert_eq!(aot_of(&xml, &opts).unwrap(), 1);
        // Nothing recognisable: an error that says what to do.
        let xml = doc(&[
            comp(1, "sub-float", "Float Sub"),
            comp(2, "drill pipe", "DP"),
        ]);
        let e = aot_of(&xml, &opts).unwrap_err();
        assert_eq!(pointers(&e), ["/tubular"]);
        assert!(e[0].message.contains("aot_sequence"));
        // Two agitators: ambiguous, both named; aot_sequence settles it.
        let xml = doc(&[
            comp(1, "other", "Agitator A"),
            comp(2, "other", "agitator B"),
        ]);
        let e = aot_of(&xml, &opts).unwrap_err();
        assert!(
            e[0].message.contains("tubularComponent[1]")
                && e[0].message.contains("tubularComponent[2]")
        );
        let mut o = opts.clone();
        o.aot_sequence = Some(2);
        assert_eq!(aot_of(&xml, &o).unwrap(), 1);
        o.aot_sequence = Some(7);
        assert_eq!(pointers(&aot_of(&xml, &o).unwrap_err()), ["aot_sequence"]);
        // The word rule.
        assert!(names_an_aot("AOT-3") && names_an_aot("6-3/4in aot") && names_an_aot("Oscillator"));
        assert!(!names_an_aot("Float Sub") && !names_an_aot("chaotic") && !names_an_aot("taot"));
    }

    #[test]
    fn the_sample_tubular_of_another_library_is_read() {
        // welleng's tests/test_data/witsml/tubular.xml (WITSML 1.4.1.1, components out
        // of order, SI units), with a drill-pipe "AOT" marked by aot_sequence.
        let xml = r#"<?xml version="1.0" encoding="UTF-8"?>
<tubulars xmlns="http://www.witsml.org/schemas/1series" version="1.4.1.1">
  <tubular uidWell="W1" uidWellbore="WB1" uid="T1">
    <nameWell>Test-Field-A</nameWell><nameWellbore>A-1</nameWellbore><name>8.5in BHA</name>
    <tubularComponent uid="tc2"><sequence>2</sequence><typeTubularComp>drill pipe</typeTubularComp>
      <od uom="m">0.127</od><id uom="m">0.108</id><len uom="m">3000</len><wtPerLen uom="kg/m">29.05</wtPerLen></tubularComponent>
    <tubularComponent uid="tc1"><sequence>1</sequence><typeTubularComp>bit</typeTubularComp>
      <od uom="m">0.2159</od><id uom="m">0.05</id><len uom="m">0.3</len></tubularComponent>
  </tubular>
</tubulars>"#;
        let comps = parse_tubulars(xml, None).unwrap();
        assert_eq!(comps[0].path, "/tubular/tubularComponent[2]");
        assert_eq!(comps[1].wt_per_len, Some(29.05));
        let mut o = options_from(&baseline());
        o.aot_sequence = Some(2);
        let c = import(xml, None, &o).unwrap();
        assert_eq!(c.string[1].kind, Some(ComponentType::Aot));
    }
}
