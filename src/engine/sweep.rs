//! Frequency sweeps: the amplitude at chosen stations over a grid of pulse frequencies,
//! with the pressure drop constant, quadratic in f (the valve is an orifice and
//! f ∝ flow rate, so ΔP ∝ f²), or interpolated from a functional test's (f, ΔP) table.

use num_complex::Complex64 as C;

use super::case::{Case, Model, Violation};
use super::paper;
use super::response::{self, SolveError};
use super::units::{Quantity, UnitSystem};
use super::wave;

/// Most frequencies one sweep may solve.
pub const MAX_SWEEP_POINTS: usize = 2_000;
/// Most observed stations.
pub const MAX_OBSERVE: usize = 200;

/// How ΔP follows the frequency.
#[derive(Debug, Clone, PartialEq)]
pub enum PressureLaw {
    /// The case's ΔP at every frequency.
    Constant,
    /// `ΔP = ΔP_ref (f / f_ref)²`.
    Quadratic {
        /// f_ref, Hz.
        reference_frequency: f64,
        /// ΔP_ref, Pa.
        reference_pressure_drop: f64,
    },
    /// Linear interpolation in a table of (f Hz, ΔP Pa), f increasing.
    Table(Vec<(f64, f64)>),
}

impl PressureLaw {
    /// ΔP at frequency `f`, Pa (`base` is the case's ΔP, for the constant law).
    pub fn pressure_drop(&self, f: f64, base: f64) -> f64 {
        match self {
            PressureLaw::Constant => base,
            PressureLaw::Quadratic {
                reference_frequency,
                reference_pressure_drop,
            } => reference_pressure_drop * (f / reference_frequency).powi(2),
            PressureLaw::Table(points) => {
                let i = points
                    .partition_point(|p| p.0 <= f)
                    .clamp(1, points.len() - 1);
                let (a, b) = (points[i - 1], points[i]);
                let t = ((f - a.0) / (b.0 - a.0)).clamp(0.0, 1.0);
                a.1 + t * (b.1 - a.1)
            }
        }
    }
}

/// A sweep as asked for (SI).
#[derive(Debug, Clone)]
pub struct SweepSpec {
    /// First frequency, Hz.
    pub from: f64,
    /// Last frequency, Hz (included when the step lands on it).
    pub to: f64,
    /// Step, Hz.
    pub step: f64,
    /// Pressure law.
    pub law: PressureLaw,
    /// Observed stations, distance from the bit, m.
    pub observe: Vec<f64>,
}

impl SweepSpec {
    /// The frequency grid.
    pub fn frequencies(&self) -> Vec<f64> {
        let n = ((self.to - self.from) / self.step + 1e-9).floor() as usize;
        (0..=n).map(|k| self.from + k as f64 * self.step).collect()
    }

    /// Check the sweep against the case; pointers are under `/sweep` and `/observe`.
    pub fn validate(&self, case: &Case) -> Vec<Violation> {
        self.validate_in(case, UnitSystem::Si)
    }

    /// [`Self::validate`] for a request made in `units` (the messages quote them).
    pub fn validate_in(&self, case: &Case, units: UnitSystem) -> Vec<Violation> {
        let pa = |x: f64| units.show(Quantity::Pressure, x);
        let len = |x: f64| units.show(Quantity::Length, x);
        let mut v = Vec::new();
        let mut fail = |p: &str, m: String| {
            v.push(Violation {
                pointer: p.into(),
                message: m,
            })
        };
        let fmax = super::case::MAX_FREQUENCY;
        let ok_f = |x: f64| x.is_finite() && x > 0.0 && x <= fmax;
        if !ok_f(self.from) {
            fail(
                "/sweep/from",
                format!("from must be in (0, {fmax}] Hz, got {}", self.from),
            );
        }
        if !ok_f(self.to) || self.to < self.from {
            fail(
                "/sweep/to",
                format!("to must be in [from, {fmax}] Hz, got {}", self.to),
            );
        }
        if !(self.step.is_finite() && self.step > 0.0) {
            fail(
                "/sweep/step",
                format!("step must be > 0 Hz, got {}", self.step),
            );
        } else if ok_f(self.from) && ok_f(self.to) && self.to >= self.from {
            let n = (self.to - self.from) / self.step + 1.0;
            if n > MAX_SWEEP_POINTS as f64 {
                fail(
                    "/sweep/step",
                    format!(
                        "the sweep would solve {n:.0} frequencies; at most {MAX_SWEEP_POINTS} are allowed"
                    ),
                );
            }
        }
        match &self.law {
            PressureLaw::Constant => {}
            PressureLaw::Quadratic {
                reference_frequency,
                reference_pressure_drop,
            } => {
                if !ok_f(*reference_frequency) {
                    fail(
                        "/sweep/pressure_law/reference_frequency",
                        format!(
                            "reference_frequency must be in (0, {fmax}] Hz, got {reference_frequency}"
                        ),
                    );
                }
                if !(reference_pressure_drop.is_finite()
                    && *reference_pressure_drop > 0.0
                    && *reference_pressure_drop <= 1e9)
                {
                    fail(
                        "/sweep/pressure_law/reference_pressure_drop",
                        format!(
                            "reference_pressure_drop must be in (0, {}], got {}",
                            pa(1e9),
                            pa(*reference_pressure_drop)
                        ),
                    );
                }
            }
            PressureLaw::Table(points) => {
                if points.len() < 2 || points.len() > MAX_SWEEP_POINTS {
                    fail(
                        "/sweep/pressure_law/points",
                        format!(
                            "a pressure table needs 2 to {MAX_SWEEP_POINTS} points, got {}",
                            points.len()
                        ),
                    );
                } else {
                    for (i, &(f, dp)) in points.iter().enumerate() {
                        if !ok_f(f) || (i > 0 && f <= points[i - 1].0) {
                            fail(
                                &format!("/sweep/pressure_law/points/{i}/0"),
                                format!(
                                    "table frequencies must be positive and strictly increasing, got {f}"
                                ),
                            );
                        }
                        if !(dp.is_finite() && dp > 0.0 && dp <= 1e9) {
                            fail(
                                &format!("/sweep/pressure_law/points/{i}/1"),
                                format!(
                                    "table pressure drops must be in (0, {}], got {}",
                                    pa(1e9),
                                    pa(dp)
                                ),
                            );
                        }
                    }
                    let (lo, hi) = (points[0].0, points[points.len() - 1].0);
                    if self.from < lo - 1e-12 || self.to > hi + 1e-12 {
                        fail(
                            "/sweep/pressure_law/points",
                            format!(
                                "the table covers {lo} to {hi} Hz but the sweep runs {} to {} Hz; extend the table or narrow the sweep",
                                self.from, self.to
                            ),
                        );
                    }
                }
            }
        }
        if self.observe.is_empty() || self.observe.len() > MAX_OBSERVE {
            fail(
                "/observe",
                format!(
                    "observe needs 1 to {MAX_OBSERVE} stations, got {}",
                    self.observe.len()
                ),
            );
        }
        let (lo, hi) = match case.model {
            Model::Paper(p) => (case.aot.position, case.aot.position + p.length),
            Model::Wave(_) => (0.0, case.length()),
        };
        for (i, &s) in self.observe.iter().enumerate().take(MAX_OBSERVE) {
            if !(s.is_finite() && s >= lo - 1e-9 && s <= hi + 1e-9) {
                fail(
                    &format!("/observe/{i}"),
                    format!(
                        "observed stations must lie in [{}, {}] from the bit, got {}",
                        len(lo),
                        len(hi),
                        len(s)
                    ),
                );
            }
        }
        v
    }
}

/// One frequency of a sweep.
#[derive(Debug, Clone)]
pub struct SweepPoint {
    /// f, Hz.
    pub frequency: f64,
    /// ΔP used, Pa.
    pub pressure_drop: f64,
    /// δ at this ΔP, m.
    pub delta: f64,
    /// U at each observed station (up-hole side at a jump), m.
    pub values: Vec<C>,
    /// Whether the self-consistent damping converged.
    pub converged: bool,
}

/// A solved sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The frequencies solved, ascending.
    pub points: Vec<SweepPoint>,
    /// Natural frequencies of the string within the sweep range, Hz.
    pub natural_frequencies: Vec<f64>,
    /// Warnings with numbers.
    pub warnings: Vec<String>,
    /// Whether the sweep stopped early because it was cancelled.
    pub cancelled: bool,
}

/// Run a validated sweep. Frequencies on an undamped resonance are skipped with a
/// warning. Each frequency is solved cold (from its coarse mesh): a warm start from the
/// previous frequency's amplitudes skips that coarse start and was measured about 4×
/// slower on the baseline, for the same answers to 1e-6 δ.
pub fn sweep(case: &Case, spec: &SweepSpec) -> Result<Sweep, SolveError> {
    sweep_with(case, spec, None)
}

/// [`sweep`], stopping between frequencies when `cancel` turns true (the client went
/// away); the frequencies solved so far are returned with a warning and `cancelled`.
pub fn sweep_with(
    case: &Case,
    spec: &SweepSpec,
    cancel: Option<&std::sync::atomic::AtomicBool>,
) -> Result<Sweep, SolveError> {
    let freqs = spec.frequencies();
    let fmax = freqs.last().copied().unwrap_or(spec.to);
    let natural = response::string_frequencies(case, fmax * 1.02 + 1e-9)?;
    let damped = case.is_damped();
    let mut warnings = Vec::new();
    let mut points = Vec::with_capacity(freqs.len());
    let mut skipped = Vec::new();
    let mut cancelled = false;
    for &f in &freqs {
        if cancel.is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed)) {
            cancelled = true;
            warnings.push(format!(
                "cancelled after {} of {} frequencies",
                points.len(),
                freqs.len()
            ));
            break;
        }
        let mut c = case.clone();
        c.aot.frequency = f;
        c.aot.pressure_drop = spec.law.pressure_drop(f, case.aot.pressure_drop);
        let mut local = Vec::new();
        if response::resonance_check(f, &natural, damped, &mut local).is_err() {
            skipped.push(f);
            continue;
        }
        let point = match c.model {
            Model::Wave(opts) => {
                let sol = match wave::solve(&c, &opts, None) {
                    Ok(s) => s,
                    Err(_) => {
                        skipped.push(f);
                        continue;
                    }
                };
                let values = spec.observe.iter().map(|&s| sol.probe(s, true).u).collect();
                let converged = sol.convergence.converged;
                SweepPoint {
                    frequency: f,
                    pressure_drop: c.aot.pressure_drop,
                    delta: c.aot.delta(),
                    values,
                    converged,
                }
            }
            Model::Paper(_) => {
                let (bar, load, options) = response::paper_inputs(&c).expect("paper");
                let ds: Vec<f64> = spec
                    .observe
                    .iter()
                    .map(|&s| (s - c.aot.position).clamp(0.0, bar.length))
                    .collect();
                match paper::solve(&bar, &load, &options, &ds) {
                    Ok(sol) => SweepPoint {
                        frequency: f,
                        pressure_drop: c.aot.pressure_drop,
                        delta: c.aot.delta(),
                        values: sol.stations.iter().map(|s| s.displacement).collect(),
                        converged: sol.converged,
                    },
                    Err(_) => {
                        skipped.push(f);
                        continue;
                    }
                }
            }
        };
        if !point.converged {
            warnings.push(format!(
                "non-convergence at {f} Hz: the self-consistent damping did not reach its tolerance"
            ));
        }
        points.push(point);
    }
    if !skipped.is_empty() {
        warnings.push(format!(
            "undamped resonance: {} frequencies were skipped because they sit on natural frequencies of an undamped string: {:?} Hz",
            skipped.len(),
            skipped
        ));
    }
    let lo = freqs.first().copied().unwrap_or(spec.from);
    Ok(Sweep {
        cancelled,
        points,
        natural_frequencies: natural
            .into_iter()
            .filter(|&x| x >= lo && x <= fmax)
            .collect(),
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::case::samples::baseline;

    #[test]
    fn pressure_laws_give_the_documented_values() {
        assert!((PressureLaw::Constant.pressure_drop(7.0, 5.0) - 5.0).abs() < 1e-12);
        let q = PressureLaw::Quadratic {
            reference_frequency: 19.0,
            reference_pressure_drop: 5.86e6,
        };
        assert!((q.pressure_drop(9.5, 0.0) - 5.86e6 / 4.0).abs() < 1e-6);
        let t = PressureLaw::Table(vec![(10.0, 2e6), (20.0, 6e6)]);
        assert!((t.pressure_drop(15.0, 0.0) - 4e6).abs() < 1e-6);
    }

    #[test]
    fn sweep_with_quadratic_pressure_rises_with_frequency_overall() {
        // physics.md / paper Fig. 11: with ΔP ∝ f² the amplitude 500 ft above the tool
        // rises with frequency, though standing waves make it non-monotonic in places.
        let case = baseline().validate().unwrap();
        let spec = SweepSpec {
            from: 10.0,
            to: 20.0,
            step: 0.5,
            law: PressureLaw::Quadratic {
                reference_frequency: 19.0,
                reference_pressure_drop: 5.86e6,
            },
            observe: vec![case.aot.position + 152.4],
        };
        assert!(spec.validate(&case).is_empty());
        let s = sweep(&case, &spec).unwrap();
        assert_eq!(s.points.len(), 21);
        let amp: Vec<f64> = s.points.iter().map(|p| p.values[0].norm()).collect();
        assert!(amp[20] > 2.0 * amp[0], "{amp:?}");
        for p in &s.points {
            assert!(p.values.iter().all(|v| v.is_finite()));
        }
    }

    #[test]
    fn sweep_validation_names_fields() {
        let case = baseline().validate().unwrap();
        let spec = SweepSpec {
            from: 20.0,
            to: 10.0,
            step: 0.0,
            law: PressureLaw::Table(vec![(10.0, 1e6)]),
            observe: vec![-1.0],
        };
        let p: Vec<String> = spec
            .validate(&case)
            .into_iter()
            .map(|v| v.pointer)
            .collect();
        for want in [
            "/sweep/to",
            "/sweep/step",
            "/sweep/pressure_law/points",
            "/observe/0",
        ] {
            assert!(p.iter().any(|x| x == want), "missing {want} in {p:?}");
        }
    }
}
