//! Soft-string torque and drag (Johancsik, Friesen & Dawson 1984, "Torque and drag in
//! directional wells — prediction and measurement", SPE 11380 / JPT June 1984).
//!
//! The string is a cable lying on the low or high side of the hole: no bending
//! stiffness, contact along its whole length, Coulomb friction μ times the contact
//! (normal) force. It is integrated from the bit upward, element by element.
//!
//! **Sign conventions.** `s` is the distance from the bit (up the string), `md =
//! hole_depth − s`; the axial load `T` is **tension-positive**; at the bit
//! `T(0) = −WOB` (weight on bit is compression, WOB > 0 on bottom). Per element of
//! length Δs, from its lower (bit-side) end to its upper end,
//!
//! ```text
//! T_top = T_bottom + w_b ΔTVD + σ μ q_N Δs,        w_b = m g (1 − ρ_mud/ρ_steel)
//! q_N   = √[ (T̄ Δα sin θ̄ / Δs)² + (T̄ Δθ / Δs + w_b sin θ̄)² ]          (Johancsik)
//! ```
//!
//! with Johancsik's Δθ, Δα the increase of inclination and azimuth going **up** the
//! element (θ_top − θ_bottom), θ̄ the mean inclination, ΔTVD the element's vertical
//! height (w_b ΔTVD = w_b cos θ̄ Δs to second order, exact for the weight), and the
//! friction sign σ = +1 pulling out of the hole (friction opposes upward motion and adds
//! tension above), σ = −1 running in or sliding (the string moves down), σ = 0 rotating
//! (the friction goes into torque, `ΔM = μ q_N r Δs` with r = od/2). In a build section
//! (inclination increasing with depth, Δθ < 0) tension lifts the pipe off the low side
//! and the two terms of q_N oppose; in a drop section they add.
//!
//! The normal force is evaluated in its vector form, `q_N = |T̄ Δt/Δs + w_b ĝ⊥|`, with
//! the unit tangents t of the minimum-curvature path at the element's ends (Δt = t_bottom
//! − t_top), ĝ the downward vertical and ĝ⊥ its part normal to the mean tangent.
//! Since `Δt = −(Δθ e_θ + sin θ̄ Δα e_α)` to first order and `ĝ⊥ = −sin θ̄ e_θ`, this is
//! Johancsik's expression (tested against [`johancsik_normal_force`]); it avoids the
//! ill-defined azimuth change of an element that starts from vertical. T̄ is the mean of
//! the element's end tensions (the implicit trapezoidal rule, iterated to convergence),
//! so the scheme is second order in Δs.
//!
//! Elements are at most `max_segment` long (default 10 m), never cross a component
//! joint or a survey station, and turn by at most 5°. A component's own `inclination`
//! overrides the survey along it (a straight section). A lumped-mass component adds its
//! buoyed weight W as a point load `ΔT = W cos θ + σ μ W sin θ`. Buckling, viscous drag
//! and the contact of a stiff BHA are outside the model.
//!
//! The hook load is the tension at the top of the string (s = L; at the surface when
//! `hole_depth` equals the string length). Drag is usually quoted relative to the
//! rotating (frictionless) string weight, [`SoftString::free_weight`].

use super::survey::{self, Survey, Vec3};
use crate::engine::case::{Case, ComponentKind, Inclination, Violation};
use crate::engine::search::first_not;
use crate::engine::units::G;

/// Longest element of the integration, m.
pub const DEFAULT_MAX_SEGMENT: f64 = 10.0;
/// Largest change of direction along one element, degrees.
pub const MAX_SEGMENT_TURN_DEG: f64 = 5.0;

/// What the string is doing, which sets the sign of the friction term.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Operation {
    /// Drilling in slide mode (no rotation, the string moves down): σ = −1.
    #[default]
    Sliding,
    /// Running in the hole (slack-off): σ = −1.
    TrippingIn,
    /// Pulling out of the hole (pick-up): σ = +1.
    TrippingOut,
    /// Rotating (on or off bottom) without axial motion: no axial friction (σ = 0); the
    /// friction becomes torque.
    Rotating,
}

impl Operation {
    /// The sign σ of the friction term in `dT/ds = w_b cos θ + σ μ q_N`.
    pub fn friction_sign(self) -> f64 {
        match self {
            Operation::Sliding | Operation::TrippingIn => -1.0,
            Operation::TrippingOut => 1.0,
            Operation::Rotating => 0.0,
        }
    }
}

/// Settings of one soft-string calculation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options {
    /// Friction factor μ; `None` takes the case's `well.friction_factor`.
    pub friction_factor: Option<f64>,
    /// Weight on bit, N (compression at the bit; 0 off bottom; negative is a pull).
    pub wob: f64,
    /// Operation (sign of the friction).
    pub operation: Operation,
    /// Torque at the bit, N·m (added to the friction torque when rotating).
    pub bit_torque: f64,
    /// Longest integration element, m (default [`DEFAULT_MAX_SEGMENT`]).
    pub max_segment: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            friction_factor: None,
            wob: 0.0,
            operation: Operation::Sliding,
            bit_torque: 0.0,
            max_segment: DEFAULT_MAX_SEGMENT,
        }
    }
}

/// Buoyancy factor `1 − ρ_mud/ρ_steel` (clamped at 0 for mud denser than the pipe).
pub fn buoyancy_factor(mud_density: f64, steel_density: f64) -> f64 {
    (1.0 - mud_density / steel_density).max(0.0)
}

/// Johancsik's normal force per length, N/m, for an element of length `ds` (m) with
/// axial load `tension` (N, tension +), buoyed weight `w` (N/m), mean inclination
/// `inc_mean`, and increases `d_inc`, `d_azi` of inclination and azimuth going up the
/// element (radians): `√[(T Δα sin θ̄)² + (T Δθ + w Δs sin θ̄)²] / Δs`.
pub fn johancsik_normal_force(
    tension: f64,
    d_inc: f64,
    d_azi: f64,
    inc_mean: f64,
    w: f64,
    ds: f64,
) -> f64 {
    let s = inc_mean.sin();
    (tension * d_azi * s).hypot(tension * d_inc + w * ds * s) / ds
}

/// One integration element of the string (geometry and weight).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Lower (bit-side) end, distance from the bit, m.
    pub s0: f64,
    /// Upper end, m.
    pub s1: f64,
    /// Index of the component it belongs to.
    pub component: usize,
    /// Buoyed weight per length w_b, N/m.
    pub buoyed_weight: f64,
    /// Contact radius for torque, m (od/2).
    pub radius: f64,
    /// Unit tangent (down-hole) at the lower end.
    pub tangent_bottom: Vec3,
    /// Unit tangent at the upper end.
    pub tangent_top: Vec3,
    /// Vertical height of the element, m (TVD of the lower end − TVD of the upper end).
    pub height: f64,
}

impl Segment {
    /// Length, m.
    pub fn length(&self) -> f64 {
        self.s1 - self.s0
    }
    /// Middle, distance from the bit, m.
    pub fn middle(&self) -> f64 {
        0.5 * (self.s0 + self.s1)
    }
    /// Normal force per length, N/m, at mean axial load `tension` (N).
    pub fn normal_force(&self, tension: f64) -> f64 {
        self.contact().at(tension)
    }

    /// The parts of [`Self::normal_force`] that do not depend on the tension: the
    /// integration iterates on each element's tension, and its geometry (an arc angle,
    /// two norms) costs more than the rest.
    fn contact(&self) -> Contact {
        // Δt/Δs, scaled from the chord 2 sin(β/2) to the arc angle β so that its size
        // is the arc's curvature (Johancsik's angle differences), not the chord's.
        let dt = survey::sub(self.tangent_bottom, self.tangent_top);
        let chord = survey::norm(dt);
        let arc = if chord > 0.0 {
            survey::angle_between(self.tangent_bottom, self.tangent_top) / chord
        } else {
            1.0
        };
        let t = survey::normalise(survey::add(self.tangent_bottom, self.tangent_top));
        // ĝ⊥ = ĝ − (ĝ·t) t with ĝ = (0, 0, 1).
        let g = survey::sub([0.0, 0.0, 1.0], survey::scale(t, t[2]));
        Contact {
            straight: chord == 0.0,
            dt,
            arc,
            ds: self.length(),
            weight: survey::scale(g, self.buoyed_weight),
        }
    }
}

/// An element's normal force as a function of its tension (see [`Segment::contact`]).
#[derive(Debug, Clone, Copy)]
struct Contact {
    /// The two tangents are the same: no tension term.
    straight: bool,
    dt: Vec3,
    arc: f64,
    ds: f64,
    /// The buoyed weight's part across the pipe, N/m.
    weight: Vec3,
}

impl Contact {
    /// |T κ + w ĝ⊥|, N/m.
    fn at(&self, tension: f64) -> f64 {
        let k = survey::scale(self.dt, self.arc * tension / self.ds);
        survey::norm(survey::add(k, self.weight))
    }
}

/// A lumped weight on a node.
#[derive(Debug, Clone, Copy, PartialEq)]
struct PointLoad {
    /// Node index.
    node: usize,
    /// Buoyed weight, N.
    weight: f64,
    /// Contact radius, m.
    radius: f64,
}

/// Where a node is.
#[derive(Debug, Clone, Copy, PartialEq)]
struct NodeGeom {
    s: f64,
    md: f64,
    inclination: f64,
    azimuth: f64,
    tvd: f64,
    tangent: Vec3,
}

/// The static string in its hole, ready to integrate for any WOB, operation and
/// friction: the geometry is computed once.
#[derive(Debug, Clone)]
pub struct SoftStringModel {
    nodes: Vec<NodeGeom>,
    segments: Vec<Segment>,
    points: Vec<PointLoad>,
    friction_factor: f64,
}

/// A node of the result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Node {
    /// Distance from the bit, m.
    pub s: f64,
    /// Measured depth, m.
    pub md: f64,
    /// Inclination, degrees.
    pub inclination: f64,
    /// Azimuth, degrees.
    pub azimuth: f64,
    /// True vertical depth, m.
    pub tvd: f64,
    /// Static axial load, N (tension +).
    pub tension: f64,
    /// Torque, N·m.
    pub torque: f64,
}

/// The loads on one element of the result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SegmentLoad {
    /// Lower end, distance from the bit, m.
    pub s0: f64,
    /// Upper end, m.
    pub s1: f64,
    /// Component index.
    pub component: usize,
    /// Buoyed weight per length, N/m.
    pub buoyed_weight: f64,
    /// Normal (contact) force per length q_N, N/m.
    pub normal_force: f64,
    /// Friction factor used on this element.
    pub friction_factor: f64,
}

/// The result of a soft-string calculation: the load at every node and the normal
/// force on every element, from the bit up.
#[derive(Debug, Clone, PartialEq)]
pub struct SoftString {
    /// The operation.
    pub operation: Operation,
    /// Weight on bit, N.
    pub wob: f64,
    /// Nodes from the bit (s = 0) to the top (s = L).
    pub nodes: Vec<Node>,
    /// Elements, `segments[i]` between `nodes[i]` and `nodes[i + 1]`.
    pub segments: Vec<SegmentLoad>,
    /// Hook load of the same string hanging free with no friction and no WOB, N: the
    /// buoyed weight projected on the vertical (Σ w_b ΔTVD), the reference "rotating
    /// weight" that drag and slack-off are measured from. The same for every
    /// integration of a model, whatever its friction, WOB and operation.
    pub free_weight: f64,
}

impl SoftString {
    /// Hook load: the tension at the top of the string, N.
    pub fn hook_load(&self) -> f64 {
        self.nodes.last().map_or(0.0, |n| n.tension)
    }
    /// Torque at the top of the string, N·m.
    pub fn surface_torque(&self) -> f64 {
        self.nodes.last().map_or(0.0, |n| n.torque)
    }
    /// Index of the element containing `s` (the lower one at a node; clamped to the
    /// string).
    fn segment_at(&self, s: f64) -> usize {
        let i = self.segments.partition_point(|g| g.s1 < s);
        i.min(self.segments.len().saturating_sub(1))
    }
    /// Normal force per length q_N at `s`, N/m (piecewise constant per element).
    pub fn q_at(&self, s: f64) -> f64 {
        self.segments
            .get(self.segment_at(s))
            .map_or(0.0, |g| g.normal_force)
    }
    /// q_N at `s` on component `component`, N/m: at a joint, the element of that
    /// component (the wave model asks per component, as `Case::normal_force` does).
    pub fn q_in(&self, component: usize, s: f64) -> f64 {
        let i = self.segment_at(s);
        let pick = |j: usize| {
            self.segments
                .get(j)
                .filter(|g| g.component == component && s >= g.s0 - 1e-9 && s <= g.s1 + 1e-9)
        };
        pick(i)
            .or_else(|| pick(i + 1))
            .or_else(|| i.checked_sub(1).and_then(pick))
            .or(self.segments.get(i))
            .map_or(0.0, |g| g.normal_force)
    }
    /// Axial load at `s`, N (linear between nodes).
    pub fn tension_at(&self, s: f64) -> f64 {
        self.tension_in(self.nodes.partition_point(|x| x.s < s), s)
    }
    /// [`tension_at`](Self::tension_at) of each of `s`, in order. Where they ascend (a
    /// profile's stations do) the node is found by stepping on from the last one's
    /// instead of a binary search each: the same node, so the same value.
    pub fn tensions_along(&self, s: impl Iterator<Item = f64>) -> Vec<f64> {
        let n = &self.nodes;
        let mut i = 0;
        s.map(|s| {
            // Every node before the last answer lies below s: walk on from it. Behind
            // it (or NaN), bisect.
            let walk = (i == 0 || n[i - 1].s < s).then_some(i);
            i = first_not(n, walk, |x| x.s < s);
            self.tension_in(i, s)
        })
        .collect()
    }
    /// The load at `s` where node `i` is the first at or above it.
    fn tension_in(&self, i: usize, s: f64) -> f64 {
        let n = &self.nodes;
        if n.is_empty() {
            return 0.0;
        }
        if i == 0 {
            return n[0].tension;
        }
        if i >= n.len() {
            return n[n.len() - 1].tension;
        }
        let (a, b) = (n[i - 1], n[i]);
        a.tension + (b.tension - a.tension) * (s - a.s) / (b.s - a.s)
    }
    /// (s at the element middle, q_N) pairs from the bit up, m and N/m.
    pub fn profile(&self) -> Vec<(f64, f64)> {
        self.segments
            .iter()
            .map(|g| (0.5 * (g.s0 + g.s1), g.normal_force))
            .collect()
    }
}

impl SoftStringModel {
    /// Build the geometry of `case`'s string in its well with elements of at most
    /// `max_segment` m. Fails only on a survey the minimum-curvature method cannot
    /// follow (see [`survey::validate`]) or a non-positive `max_segment`.
    pub fn new(case: &Case, max_segment: f64) -> Result<SoftStringModel, Vec<Violation>> {
        if !(max_segment.is_finite() && max_segment > 0.0) {
            return Err(vec![Violation {
                pointer: "/well/max_segment".into(),
                message: format!("max_segment must be a positive length, got {max_segment}"),
            }]);
        }
        let path = match &case.well.inclination {
            Inclination::Uniform(deg) => Survey::straight(*deg, 0.0),
            Inclination::Survey(st) => Survey::new(st)?,
        };
        let hole = case.well.hole_depth;
        let length = case.length();
        let station_s: Vec<f64> = path
            .stations()
            .iter()
            .map(|p| hole - p.md)
            .filter(|&s| s > 1e-9 && s < length - 1e-9)
            .collect();
        // About one element per max_segment plus the cuts (capped: a tiny max_segment
        // only grows the vectors as it goes).
        let expected = ((length / max_segment).min(1e6) as usize)
            + case.components.len()
            + station_s.len()
            + 2;
        let mut model = SoftStringModel {
            nodes: Vec::with_capacity(expected),
            segments: Vec::with_capacity(expected),
            points: Vec::new(),
            friction_factor: case.well.friction_factor,
        };
        // A node as a component of `inclination` sees it, and the path's own tangent there.
        let node_at = |s: f64, inclination: Option<f64>| {
            let p = path.at(hole - s);
            let (inc, t) = match inclination {
                Some(deg) => (
                    deg,
                    survey::tangent(deg.to_radians(), p.azimuth.to_radians()),
                ),
                None => (p.inclination, p.tangent),
            };
            let node = NodeGeom {
                s,
                md: hole - s,
                inclination: inc,
                azimuth: p.azimuth,
                tvd: p.tvd(),
                tangent: t,
            };
            (node, p.tangent)
        };
        let (first, mut path_tangent) =
            node_at(0.0, case.components.first().and_then(|c| c.inclination));
        model.nodes.push(first);
        let turn_max = MAX_SEGMENT_TURN_DEG.to_radians();
        for (ci, c) in case.components.iter().enumerate() {
            let b = buoyancy_factor(case.well.mud_density, c.density);
            let w = c.linear_mass * G * b;
            let radius = 0.5 * c.od;
            let mass_at = match c.kind {
                ComponentKind::Mass { mass } => Some((c.start + 0.5 * c.length, mass * G * b)),
                _ => None,
            };
            // Breakpoints inside the component.
            let mut cuts: Vec<f64> = vec![c.start, c.end()];
            cuts.extend(
                station_s
                    .iter()
                    .copied()
                    .filter(|&s| s > c.start + 1e-9 && s < c.end() - 1e-9),
            );
            if let Some((sm, _)) = mass_at {
                cuts.push(sm);
            }
            cuts.sort_by(f64::total_cmp);
            cuts.dedup_by(|a, b| (*a - *b).abs() <= 1e-9);
            for pair in cuts.windows(2) {
                let (a, bnd) = (pair[0], pair[1]);
                let len = bnd - a;
                if len <= 1e-9 {
                    continue;
                }
                let kappa = if c.inclination.is_some() {
                    0.0
                } else {
                    path.at(hole - 0.5 * (a + bnd)).curvature_magnitude()
                };
                let n = ((len / max_segment).ceil())
                    .max((kappa * len / turn_max).ceil())
                    .max(1.0) as usize;
                let h = len / n as f64;
                for k in 0..n {
                    let s1 = if k + 1 == n {
                        bnd
                    } else {
                        a + h * (k + 1) as f64
                    };
                    let lower = *model.nodes.last().expect("a node");
                    let (mut upper, upper_path) = node_at(s1, c.inclination);
                    // The lower node's tangent as this component sees it (the path's at
                    // the last node, which is this element's lower end).
                    let t_bottom = match c.inclination {
                        Some(deg) => survey::tangent(deg.to_radians(), lower.azimuth.to_radians()),
                        None => path_tangent,
                    };
                    let height = match c.inclination {
                        Some(deg) => deg.to_radians().cos() * (s1 - lower.s),
                        None => lower.tvd - upper.tvd,
                    };
                    if k + 1 == n && ci + 1 < case.components.len() {
                        // A joint: report the node with the component above's view.
                        let above = case.components[ci + 1].inclination;
                        if above != c.inclination {
                            upper = node_at(s1, above).0;
                        }
                    }
                    model.segments.push(Segment {
                        s0: lower.s,
                        s1,
                        component: ci,
                        buoyed_weight: w,
                        radius,
                        tangent_bottom: t_bottom,
                        tangent_top: match c.inclination {
                            Some(deg) => {
                                survey::tangent(deg.to_radians(), upper.azimuth.to_radians())
                            }
                            None => upper_path,
                        },
                        height,
                    });
                    model.nodes.push(upper);
                    path_tangent = upper_path;
                }
                if let Some((sm, weight)) = mass_at
                    && (bnd - sm).abs() <= 1e-9
                {
                    model.points.push(PointLoad {
                        node: model.nodes.len() - 1,
                        weight,
                        radius,
                    });
                }
            }
            if c.length <= 1e-9
                && let Some((_, weight)) = mass_at
            {
                model.points.push(PointLoad {
                    node: model.nodes.len() - 1,
                    weight,
                    radius,
                });
            }
        }
        Ok(model)
    }

    /// The elements, from the bit up.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The case's friction factor μ.
    pub fn friction_factor(&self) -> f64 {
        self.friction_factor
    }

    /// Integrate with the settings of `opts` (its `max_segment` is the model's).
    pub fn solve(&self, opts: &Options) -> SoftString {
        let mu = opts.friction_factor.unwrap_or(self.friction_factor);
        self.integrate(opts.wob, opts.operation, opts.bit_torque, |_, _| mu)
    }

    /// Integrate with a friction factor per element, `friction(index, segment)`.
    pub fn integrate(
        &self,
        wob: f64,
        operation: Operation,
        bit_torque: f64,
        friction: impl Fn(usize, &Segment) -> f64,
    ) -> SoftString {
        let sigma = operation.friction_sign();
        let rotating = operation == Operation::Rotating;
        let mut nodes = Vec::with_capacity(self.nodes.len());
        let mut loads = Vec::with_capacity(self.segments.len());
        let first = self.nodes[0];
        let mut tension = -wob;
        let mut torque = bit_torque;
        // Σ w_b ΔTVD and the point weights' vertical parts: the frictionless, WOB-free
        // hook load.
        let mut free = 0.0;
        let mut points = self.points.iter().peekable();
        let node = |g: NodeGeom, tension: f64, torque: f64| Node {
            s: g.s,
            md: g.md,
            inclination: g.inclination,
            azimuth: g.azimuth,
            tvd: g.tvd,
            tension,
            torque,
        };
        // Point loads on the bit node (a zero-length mass first in the string).
        let mut apply_points =
            |at: usize, tension: &mut f64, torque: &mut f64, free: &mut f64, t: Vec3, mu: f64| {
                while let Some(p) = points.next_if(|p| p.node == at) {
                    let cos = t[2];
                    let sin = (1.0 - cos * cos).max(0.0).sqrt();
                    *free += p.weight * cos;
                    *tension += p.weight * cos + sigma * mu * p.weight * sin;
                    if rotating {
                        *torque += mu * p.weight * sin * p.radius;
                    }
                }
            };
        let mu0 = self.segments.first().map_or(0.0, |g| friction(0, g));
        apply_points(0, &mut tension, &mut torque, &mut free, first.tangent, mu0);
        nodes.push(node(first, tension, torque));
        for (i, g) in self.segments.iter().enumerate() {
            let mu = friction(i, g);
            let ds = g.length();
            let t0 = tension;
            let base = t0 + g.buoyed_weight * g.height;
            free += g.buoyed_weight * g.height;
            let mut t1 = base;
            let contact = g.contact();
            let mut q = contact.at(t0);
            let slides = sigma != 0.0 && mu > 0.0;
            if !slides {
                q = contact.at(0.5 * (t0 + t1));
            } else if contact.straight {
                // No bend: q_N is the weight across the pipe whatever the tension, so
                // the iteration below would end on its second step with this value.
                t1 = base + sigma * mu * q * ds;
            } else {
                for _ in 0..100 {
                    q = contact.at(0.5 * (t0 + t1));
                    let next = base + sigma * mu * q * ds;
                    let done =
                        (next - t1).abs() <= 1e-12 * (next.abs() + g.buoyed_weight * ds + 1.0);
                    t1 = next;
                    if done {
                        break;
                    }
                }
            }
            tension = t1;
            if rotating {
                torque += mu * q * g.radius * ds;
            }
            let geom = self.nodes[i + 1];
            apply_points(
                i + 1,
                &mut tension,
                &mut torque,
                &mut free,
                g.tangent_top,
                mu,
            );
            loads.push(SegmentLoad {
                s0: g.s0,
                s1: g.s1,
                component: g.component,
                buoyed_weight: g.buoyed_weight,
                normal_force: q,
                friction_factor: mu,
            });
            nodes.push(node(geom, tension, torque));
        }
        SoftString {
            operation,
            wob,
            nodes,
            segments: loads,
            free_weight: free,
        }
    }
}

/// Soft-string torque and drag of `case` with `opts`.
pub fn solve(case: &Case, opts: &Options) -> Result<SoftString, Vec<Violation>> {
    Ok(SoftStringModel::new(case, opts.max_segment)?.solve(opts))
}

/// The normal force per length along the string for the wave model's Coulomb damping:
/// the soft-string q_N(s) of `case` under `opts` (e.g. sliding with the planned WOB).
/// Use [`SoftString::q_in`] (per component) or [`SoftString::q_at`].
pub fn normal_force_profile(case: &Case, opts: &Options) -> Result<SoftString, Vec<Violation>> {
    solve(case, opts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::case::{
        AotSpec, CaseSpec, ComponentSpec, KindSpec, SurveyStation, WellSpec,
    };
    use approx::assert_relative_eq;

    fn pipe(name: &str, length: f64) -> ComponentSpec {
        ComponentSpec {
            name: name.into(),
            od: 0.127,
            id: 0.108,
            length,
            ..Default::default()
        }
    }

    /// A string of 5" pipe with a short AOT at the bottom, in the given well.
    fn case(length: f64, well: WellSpec) -> Case {
        let mut aot = pipe("AOT", 5.0);
        aot.kind = KindSpec::Aot;
        CaseSpec {
            string: vec![aot, pipe("DP", length - 5.0)],
            aot: AotSpec {
                spring_rate: 6.12e6,
                pump_open_area: 0.01,
                pressure_drop: 5.86e6,
                frequency: 19.0,
                position: None,
            },
            well,
            ..Default::default()
        }
        .validate()
        .expect("valid case")
    }

    /// The same case in mud as dense as the steel: a weightless string.
    fn weightless(mut c: Case) -> Case {
        c.well.mud_density = c.components[0].density;
        c
    }

    fn st(md: f64, inclination: f64, azimuth: f64) -> SurveyStation {
        SurveyStation {
            md,
            inclination,
            azimuth,
        }
    }

    fn buoyed(c: &Case) -> f64 {
        let p = &c.components[1];
        p.linear_mass * G * buoyancy_factor(c.well.mud_density, p.density)
    }

    #[test]
    fn a_vertical_well_hangs_its_buoyed_weight_less_the_wob() {
        let c = case(
            3000.0,
            WellSpec {
                friction_factor: 0.3,
                mud_density: Some(1200.0),
                inclination: Some(0.0),
                ..Default::default()
            },
        );
        let w = buoyed(&c);
        for op in [
            Operation::Sliding,
            Operation::TrippingIn,
            Operation::TrippingOut,
            Operation::Rotating,
        ] {
            for wob in [0.0, 50e3] {
                let r = solve(
                    &c,
                    &Options {
                        wob,
                        operation: op,
                        ..Default::default()
                    },
                )
                .unwrap();
                // No contact in a straight vertical hole: no drag, whatever μ.
                assert_relative_eq!(r.hook_load(), w * 3000.0 - wob, max_relative = 1e-12);
                assert!(r.segments.iter().all(|g| g.normal_force < 1e-9));
                assert_relative_eq!(r.tension_at(1500.0), w * 1500.0 - wob, max_relative = 1e-9);
            }
        }
        // The buoyancy factor is 1 − ρ_mud/ρ_steel.
        assert_relative_eq!(buoyancy_factor(1200.0, 7861.0), 1.0 - 1200.0 / 7861.0);
    }

    #[test]
    fn a_horizontal_section_drags_mu_times_its_buoyed_weight() {
        let mu = 0.25;
        let c = case(
            2000.0,
            WellSpec {
                friction_factor: mu,
                mud_density: Some(1100.0),
                inclination: Some(90.0),
                ..Default::default()
            },
        );
        let w = buoyed(&c);
        let model = SoftStringModel::new(&c, 10.0).unwrap();
        let wob = 20e3;
        let out = model.solve(&Options {
            wob,
            operation: Operation::TrippingOut,
            ..Default::default()
        });
        let inn = model.solve(&Options {
            wob,
            operation: Operation::Sliding,
            ..Default::default()
        });
        assert_relative_eq!(
            out.hook_load(),
            -wob + mu * w * 2000.0,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            inn.hook_load(),
            -wob - mu * w * 2000.0,
            max_relative = 1e-12
        );
        assert!(
            out.segments
                .iter()
                .all(|g| (g.normal_force - w).abs() < 1e-9 * w)
        );
        assert_relative_eq!(out.q_at(1000.0), w, max_relative = 1e-12);
        for r in [&out, &inn] {
            assert_relative_eq!(r.free_weight, 0.0, epsilon = 1e-9);
        }
        // Rotating: no drag, torque μ w r L.
        let rot = model.solve(&Options {
            operation: Operation::Rotating,
            bit_torque: 1000.0,
            ..Default::default()
        });
        assert_relative_eq!(rot.hook_load(), 0.0, epsilon = 1e-9);
        assert_relative_eq!(
            rot.surface_torque(),
            1000.0 + mu * w * 0.0635 * 2000.0,
            max_relative = 1e-12
        );
    }

    /// A weightless string (mud as dense as steel) pulled round a bend obeys the capstan
    /// equation `T_top = T_bottom e^{μβ}` (Euler–Eytelwein).
    #[test]
    fn a_weightless_string_round_a_bend_obeys_the_capstan_equation() {
        let mu = 0.3;
        let c = weightless(case(
            1000.0,
            WellSpec {
                friction_factor: mu,
                survey: Some(vec![
                    st(0.0, 0.0, 0.0),
                    st(200.0, 0.0, 0.0),
                    st(800.0, 90.0, 40.0),
                    st(1000.0, 90.0, 40.0),
                ]),
                ..Default::default()
            },
        ));
        let pull = 100e3;
        let r = solve(
            &c,
            &Options {
                wob: -pull,
                operation: Operation::TrippingOut,
                max_segment: 10.0,
                ..Default::default()
            },
        )
        .unwrap();
        let want = pull * (mu * std::f64::consts::FRAC_PI_2).exp();
        assert_relative_eq!(r.hook_load(), want, max_relative = 2e-5);
        // Running in, the same bend divides.
        let r = solve(
            &c,
            &Options {
                wob: -pull,
                operation: Operation::TrippingIn,
                ..Default::default()
            },
        )
        .unwrap();
        assert_relative_eq!(
            r.hook_load(),
            pull / (mu * std::f64::consts::FRAC_PI_2).exp(),
            max_relative = 2e-5
        );
    }

    #[test]
    fn tensions_along_a_path_are_tension_at_each_point_whatever_the_order() {
        let c = case(
            2000.0,
            WellSpec {
                friction_factor: 0.25,
                inclination: Some(60.0),
                ..Default::default()
            },
        );
        let r = solve(
            &c,
            &Options {
                wob: 20e3,
                ..Default::default()
            },
        )
        .unwrap();
        let ascending: Vec<f64> = (-2..=410).map(|k| 5.0 * f64::from(k) - 0.5).collect();
        let nodes: Vec<f64> = r.nodes.iter().map(|n| n.s).collect();
        let mixed = [
            1500.0,
            1500.0,
            10.0,
            f64::NAN,
            2500.0,
            -1.0,
            0.0,
            999.5,
            3.0,
            3.0,
            2000.0,
        ];
        for path in [
            ascending.clone(),
            ascending.into_iter().rev().collect(),
            nodes,
            mixed.to_vec(),
        ] {
            let along = r.tensions_along(path.iter().copied());
            let each: Vec<f64> = path.iter().map(|&s| r.tension_at(s)).collect();
            assert_eq!(along.len(), path.len());
            for ((a, e), s) in along.iter().zip(&each).zip(&path) {
                assert_eq!(a.to_bits(), e.to_bits(), "at s = {s}");
            }
        }
        // The load varies along this string: the test compares more than one number.
        assert!((r.tension_at(0.0) - r.tension_at(2000.0)).abs() > 1e3);
    }

    /// Pulling out of a build section in tension. With the curve radius R, inclination θ
    /// increasing with depth and `T/R > w sin θ` (tension holds the pipe on the high
    /// side) the soft-string equation is `dT/dθ + μT = −Rw (cos θ − μ sin θ)` going up,
    /// whose solution is `T(θ) = C e^{−μθ} + A cos θ + B sin θ` with
    /// `A = −2μRw/(1+μ²)`, `B = −Rw(1−μ²)/(1+μ²)`, C from the tension at the bottom of
    /// the build. Below the build: a horizontal section (tension μ w L_h at its top);
    /// above: a vertical section (plus w L_v).
    #[test]
    fn a_build_section_matches_the_closed_form_solution() {
        let mu = 0.3;
        let (lv, lb, lh) = (1000.0, 900.0, 3000.0);
        let c = case(
            lv + lb + lh,
            WellSpec {
                friction_factor: mu,
                mud_density: Some(1200.0),
                survey: Some(vec![
                    st(0.0, 0.0, 0.0),
                    st(lv, 0.0, 0.0),
                    st(lv + lb, 90.0, 0.0),
                    st(lv + lb + lh, 90.0, 0.0),
                ]),
                ..Default::default()
            },
        );
        let w = buoyed(&c);
        let r_curve = lb / std::f64::consts::FRAC_PI_2;
        // The short AOT body at the bit is part of the horizontal section; take its own
        // weight into account exactly.
        let aot = &c.components[0];
        let w_aot = aot.linear_mass * G * buoyancy_factor(1200.0, aot.density);
        let t_heel = mu * (w_aot * 5.0 + w * (lh - 5.0));
        assert!(
            t_heel / r_curve > w,
            "the test needs tension on the high side"
        );
        let a = -2.0 * mu * r_curve * w / (1.0 + mu * mu);
        let b = -r_curve * w * (1.0 - mu * mu) / (1.0 + mu * mu);
        let tp = |th: f64| a * th.cos() + b * th.sin();
        let th_b = std::f64::consts::FRAC_PI_2;
        let cst = (t_heel - tp(th_b)) * (mu * th_b).exp();
        let t_kop = cst + tp(0.0);
        let want_hook = t_kop + w * lv;
        for h in [10.0, 2.0] {
            let r = solve(
                &c,
                &Options {
                    operation: Operation::TrippingOut,
                    max_segment: h,
                    ..Default::default()
                },
            )
            .unwrap();
            assert_relative_eq!(r.tension_at(lh), t_heel, max_relative = 1e-12);
            let tol = if h > 5.0 { 1e-5 } else { 1e-6 };
            assert_relative_eq!(r.tension_at(lh + lb), t_kop, max_relative = tol);
            assert_relative_eq!(r.hook_load(), want_hook, max_relative = tol);
            // Hanging free: the buoyed weight over the vertical height, lv + R (the
            // horizontal part, AOT included, adds none), whatever the friction and mesh.
            assert_relative_eq!(r.free_weight, w * (lv + r_curve), max_relative = 1e-9);
            // q_N in the build: T̄/R − w sin θ̄ on the element about θ = 45°.
            let g = r.segments[r.segment_at(lh + 0.5 * lb)];
            let s_m = 0.5 * (g.s0 + g.s1);
            let theta = (lh + lb - s_m) / r_curve;
            let want_q = r.tension_at(s_m) / r_curve - w * theta.sin();
            assert_relative_eq!(g.normal_force, want_q, max_relative = 1e-5);
        }
    }

    #[test]
    fn the_vector_normal_force_is_johancsiks_formula() {
        // A 3D element: inclination 40° → 43°, azimuth 120° → 126° going DOWN 10 m.
        let (ds, w, t) = (10.0, 300.0, 150e3);
        let (inc_top, inc_bot, az_top, az_bot): (f64, f64, f64, f64) = (
            40f64.to_radians(),
            43f64.to_radians(),
            120f64.to_radians(),
            126f64.to_radians(),
        );
        let g = Segment {
            s0: 0.0,
            s1: ds,
            component: 0,
            buoyed_weight: w,
            radius: 0.06,
            tangent_bottom: survey::tangent(inc_bot, az_bot),
            tangent_top: survey::tangent(inc_top, az_top),
            height: 0.0,
        };
        let j = johancsik_normal_force(
            t,
            inc_top - inc_bot,
            az_top - az_bot,
            0.5 * (inc_top + inc_bot),
            w,
            ds,
        );
        assert_relative_eq!(g.normal_force(t), j, max_relative = 2e-3);
        assert_relative_eq!(
            g.normal_force(-t),
            johancsik_normal_force(
                -t,
                inc_top - inc_bot,
                az_top - az_bot,
                0.5 * (inc_top + inc_bot),
                w,
                ds
            ),
            max_relative = 2e-3
        );
        // Halve the element: the two agree to second order.
        let e1 = (g.normal_force(t) / j - 1.0).abs();
        let h = |x: f64| 0.5 * x;
        let g2 = Segment {
            tangent_bottom: survey::tangent(
                inc_top + h(inc_bot - inc_top),
                az_top + h(az_bot - az_top),
            ),
            s1: ds / 2.0,
            ..g
        };
        let j2 = johancsik_normal_force(
            t,
            h(inc_top - inc_bot),
            h(az_top - az_bot),
            inc_top + h(h(inc_bot - inc_top)),
            w,
            ds / 2.0,
        );
        let e2 = (g2.normal_force(t) / j2 - 1.0).abs();
        assert!(e2 < 0.3 * e1, "{e1} → {e2}");
    }

    #[test]
    fn compression_in_a_build_pushes_the_pipe_to_the_low_side() {
        // On bottom with a large WOB and a weightless string, q_N = |T| κ in the build.
        let c = weightless(case(
            1000.0,
            WellSpec {
                friction_factor: 0.0,
                survey: Some(vec![st(0.0, 0.0, 0.0), st(1000.0, 60.0, 0.0)]),
                ..Default::default()
            },
        ));
        let r = solve(
            &c,
            &Options {
                wob: 80e3,
                ..Default::default()
            },
        )
        .unwrap();
        let kappa = 60f64.to_radians() / 1000.0;
        assert_relative_eq!(r.q_at(500.0), 80e3 * kappa, max_relative = 1e-3);
        assert_relative_eq!(r.hook_load(), -80e3, max_relative = 1e-12);
    }

    #[test]
    fn elements_respect_joints_stations_and_the_turn_limit() {
        let c = case(
            1000.0,
            WellSpec {
                friction_factor: 0.2,
                survey: Some(vec![
                    st(0.0, 0.0, 0.0),
                    st(333.3, 0.0, 0.0),
                    st(400.0, 40.0, 10.0),
                ]),
                ..Default::default()
            },
        );
        let m = SoftStringModel::new(&c, 10.0).unwrap();
        let segs = m.segments();
        assert!(segs.iter().all(|g| g.length() <= 10.0 + 1e-9));
        // Joint at s = 5, station at s = 1000 − 333.3 and 600.
        for cut in [5.0, 1000.0 - 333.3, 600.0] {
            assert!(
                segs.iter().any(|g| (g.s0 - cut).abs() < 1e-9),
                "no node at {cut}"
            );
        }
        for g in segs {
            let turn = survey::angle_between(g.tangent_bottom, g.tangent_top).to_degrees();
            assert!(turn <= MAX_SEGMENT_TURN_DEG + 1e-9, "{turn}");
        }
        assert!(segs.windows(2).all(|p| (p[0].s1 - p[1].s0).abs() < 1e-12));
        assert_relative_eq!(segs.last().unwrap().s1, 1000.0);
        // q_in picks the component's own element at the joint.
        let r = m.solve(&Options::default());
        assert_eq!(r.segments[r.segment_at(5.0)].component, 0);
        assert!(r.q_in(1, 5.0).is_finite());
    }

    /// With a uniform inclination there is no curvature: q_N = w_b |sin θ|, what
    /// `Case::normal_force` gives, whatever the tension (so wiring the soft-string q_N
    /// into the damping changes nothing for such cases).
    #[test]
    fn a_uniform_inclination_gives_the_cases_own_normal_force() {
        use crate::engine::case::samples;
        for inc in [90.0, 60.0, 0.0] {
            let mut spec = samples::baseline();
            spec.well.inclination = Some(inc);
            spec.well.mud_density = Some(1100.0);
            let c = spec.validate().unwrap();
            let r = solve(
                &c,
                &Options {
                    wob: 40e3,
                    ..Default::default()
                },
            )
            .unwrap();
            for (i, comp) in c.components.iter().enumerate() {
                let s = comp.start + 0.5 * comp.length;
                let want = c.normal_force(comp, s);
                assert!(
                    (r.q_in(i, s) - want).abs() <= 1e-12 * (1.0 + want),
                    "θ {inc}, {}: {} vs {want}",
                    comp.name,
                    r.q_in(i, s)
                );
            }
        }
    }

    #[test]
    fn an_impossible_survey_is_a_violation_not_a_panic() {
        let mut c = case(1000.0, WellSpec::default());
        c.well.inclination = Inclination::Survey(vec![st(0.0, 0.0, 0.0), st(100.0, 180.0, 0.0)]);
        let e = solve(&c, &Options::default()).unwrap_err();
        assert_eq!(e[0].pointer, "/well/survey/1/inclination");
    }
}
