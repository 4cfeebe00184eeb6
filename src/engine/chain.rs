//! The string as a chain of nodes along s joined by links: exact bar elements, point
//! springs (in-line springs, the AOT in force mode) and displacement jumps (the AOT in
//! displacement mode). Lumped masses sit on nodes. Both the response and the natural
//! frequencies are solved on a chain; only the element length differs.

use super::case::{Case, ComponentKind, Excitation};

/// A node: a point of the string.
#[derive(Debug, Clone, Copy)]
pub struct Node {
    /// Distance from the bit, m.
    pub s: f64,
    /// Lumped mass on the node, kg.
    pub mass: f64,
}

/// A uniform bar element.
#[derive(Debug, Clone, Copy)]
pub struct Bar {
    /// Length, m.
    pub h: f64,
    /// Axial rigidity, N.
    pub ea: f64,
    /// Linear mass, kg/m.
    pub m: f64,
    /// Normal contact force per length, N/m (for Coulomb damping).
    pub q: f64,
    /// Component index.
    pub comp: usize,
}

/// What joins node i to node i+1.
#[derive(Debug, Clone, Copy)]
pub enum Link {
    /// A bar element.
    Bar(Bar),
    /// A zero-length spring `N = k (U⁺ − U⁻) − force`, component index.
    Spring {
        /// Stiffness, N/m.
        k: f64,
        /// Pulse force carried by the spring, N (F_p for a force-mode AOT, else 0).
        force: f64,
        /// Component index.
        comp: usize,
    },
    /// A prescribed jump `U⁺ − U⁻ = delta`, N continuous.
    Jump {
        /// δ, m.
        delta: f64,
        /// Component index.
        comp: usize,
    },
}

/// Nodes and the links between consecutive ones.
#[derive(Debug, Clone)]
pub struct Chain {
    /// Nodes from the bit up.
    pub nodes: Vec<Node>,
    /// `links[i]` joins `nodes[i]` and `nodes[i+1]`.
    pub links: Vec<Link>,
}

/// How the AOT appears in the chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ToolAs {
    /// Its excitation: a jump δ or a spring k_s carrying F_p (the response).
    Source,
    /// Undamped modes: its pipe body, plus k_s in series in force mode.
    Structure,
}

impl Chain {
    /// Build the chain of `case` with elements no longer than `h_max` (use `f64::INFINITY`
    /// for one element per uniform piece).
    pub fn build(case: &Case, h_max: f64, excitation: Excitation, tool: ToolAs) -> Chain {
        // Room for every element and point link, so the vectors never regrow.
        let capacity = if h_max.is_finite() {
            case.components
                .iter()
                .map(|c| (c.length / h_max).ceil() as usize + 3)
                .sum::<usize>()
        } else {
            3 * case.components.len()
        };
        let mut nodes = Vec::with_capacity(capacity + 1);
        nodes.push(Node { s: 0.0, mass: 0.0 });
        let mut chain = Chain {
            nodes,
            links: Vec::with_capacity(capacity),
        };
        let aot = case.aot;
        for (ci, c) in case.components.iter().enumerate() {
            let (split, link) = match c.kind {
                ComponentKind::Pipe => (None, None),
                ComponentKind::Aot => {
                    let link = match (excitation, tool) {
                        (Excitation::Displacement, ToolAs::Source) => Some(Link::Jump {
                            delta: aot.delta(),
                            comp: ci,
                        }),
                        (Excitation::Force, ToolAs::Source) => Some(Link::Spring {
                            k: aot.spring_rate,
                            force: aot.force(),
                            comp: ci,
                        }),
                        (Excitation::Force, ToolAs::Structure) => Some(Link::Spring {
                            k: aot.spring_rate,
                            force: 0.0,
                            comp: ci,
                        }),
                        (Excitation::Displacement, ToolAs::Structure) => None,
                    };
                    (link.map(|_| aot.position), link)
                }
                ComponentKind::Spring { stiffness } => (
                    Some(c.start + 0.5 * c.length),
                    Some(Link::Spring {
                        k: stiffness,
                        force: 0.0,
                        comp: ci,
                    }),
                ),
                ComponentKind::Mass { .. } => (Some(c.start + 0.5 * c.length), None),
            };
            match split {
                None => chain.push_body(case, ci, c.start, c.end(), h_max),
                Some(p) => {
                    chain.push_body(case, ci, c.start, p, h_max);
                    if let Some(link) = link {
                        chain.nodes.push(Node { s: p, mass: 0.0 });
                        chain.links.push(link);
                    }
                    if let ComponentKind::Mass { mass } = c.kind {
                        chain.nodes.last_mut().expect("nodes").mass += mass;
                    }
                    chain.push_body(case, ci, p, c.end(), h_max);
                }
            }
        }
        chain
    }

    /// Append bar elements covering [a, b] of component `ci`.
    fn push_body(&mut self, case: &Case, ci: usize, a: f64, b: f64, h_max: f64) {
        let len = b - a;
        if len <= 1e-12 {
            return;
        }
        let c = &case.components[ci];
        let n = if h_max.is_finite() {
            (len / h_max).ceil().max(1.0) as usize
        } else {
            1
        };
        let q_uniform = case.normal_force(c, a);
        self.push_pieces(case, ci, (a, b), (len / n as f64, n), q_uniform);
    }

    /// Append `n` bars of length `h` of component `ci` from `a`, with their massless
    /// upper nodes (the last at `b`). Each takes the normal force at its middle where
    /// the component's varies, else `q`.
    fn push_pieces(
        &mut self,
        case: &Case,
        ci: usize,
        (a, b): (f64, f64),
        (h, n): (f64, usize),
        q: f64,
    ) {
        let c = &case.components[ci];
        let survey = case.normal_force_varies(c);
        for k in 0..n {
            let s0 = a + h * k as f64;
            let q = if survey {
                case.normal_force(c, s0 + 0.5 * h)
            } else {
                q
            };
            self.links.push(Link::Bar(Bar {
                h,
                ea: c.ea(),
                m: c.linear_mass,
                q,
                comp: ci,
            }));
            self.nodes.push(Node {
                s: if k + 1 == n { b } else { s0 + h },
                mass: 0.0,
            });
        }
    }

    /// This chain with bar link `i` cut into `parts[i]` equal elements (at least one;
    /// other links and node masses as they are). A piece of a component whose normal
    /// force varies samples it at its own middle, as [`Chain::build`] does.
    pub fn subdivide(&self, case: &Case, parts: &[usize]) -> Chain {
        debug_assert_eq!(parts.len(), self.links.len());
        let total: usize = parts.iter().map(|&k| k.max(1)).sum();
        let mut fine = Chain {
            nodes: Vec::with_capacity(total + 1),
            links: Vec::with_capacity(total),
        };
        fine.nodes.push(self.nodes[0]);
        for (i, link) in self.links.iter().enumerate() {
            let end = self.nodes[i + 1];
            let k = parts[i].max(1);
            match *link {
                Link::Bar(b) if k > 1 => {
                    let span = (self.nodes[i].s, end.s);
                    fine.push_pieces(case, b.comp, span, (b.h / k as f64, k), b.q);
                    // The upper node keeps its lumped mass.
                    *fine.nodes.last_mut().expect("pieces pushed") = end;
                }
                _ => {
                    fine.links.push(*link);
                    fine.nodes.push(end);
                }
            }
        }
        fine
    }

    /// Number of bar elements.
    pub fn bar_count(&self) -> usize {
        self.links
            .iter()
            .filter(|l| matches!(l, Link::Bar(_)))
            .count()
    }
}
