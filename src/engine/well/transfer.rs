//! Weight transfer while sliding, with and without the axial vibration of an AOT.
//!
//! **The friction model.** Where the string slides down the hole at the steady velocity
//! `v_s > 0` and vibrates axially at the same time, `x(t) = X sin ωt`, its velocity
//! against the wall is `v(t) = v_s + V cos ωt` with `V = ωX`. Coulomb friction acts
//! against the instantaneous velocity, `F(t) = −μ N sgn v(t)`, so the force that the
//! slow (static) equilibrium feels is its average over a cycle:
//!
//! ```text
//! ⟨sgn v⟩ = (time with v > 0 − time with v < 0) / period
//! v < 0  ⇔  cos φ < −v_s/V  (φ = ωt),  for a fraction (π − 2 asin(v_s/V)) / (2π)
//! ⟨sgn v⟩ = 1 − 2 (π − 2 asin(v_s/V)) / (2π) = (2/π) asin(v_s/V)
//! ```
//!
//! so the effective friction factor is
//!
//! ```text
//! μ_eff = μ · (2/π) · asin(v_s / V)    for V > v_s,        μ_eff = μ    for V ≤ v_s
//! ```
//!
//! (for V ≤ v_s the velocity never reverses and the full friction acts all the time).
//! μ_eff → μ·(2/π)·v_s/V for V ≫ v_s: a string that vibrates much faster than it slides
//! carries almost no axial friction. This is the classical rigid-contact result for
//! longitudinal vibration superposed on sliding (Littmann, Storck & Wallaschek 2001,
//! "Sliding friction in the presence of ultrasonic oscillations: superposition of
//! longitudinal oscillations", Archive of Applied Mechanics 71, 549–554; the same limit
//! in Teidelt, Starcevic & Popov 2012, Tribology Letters 48, 51–62). It assumes a rigid
//! contact (no tangential compliance, so no micro-slip), the normal force unchanged by
//! the vibration, and no stiction: it is an **upper bound** on the friction reduction.
//! With the wave model's amplitudes (a few mm at 10–30 Hz, V ≈ 0.1–0.5 m/s) and a slide
//! driven by the rate of penetration (v_s ≈ 10⁻³–10⁻² m/s), μ_eff is a few percent of μ
//! wherever the string vibrates.
//!
//! **The weight transfer.** The driller slacks off `ΔH` below the rotating (free,
//! frictionless) string weight `H_free` (Johancsik et al. measure drag from it), so the
//! hook load is `H = H_free − ΔH` (a slack-off beyond `H_free` would push at the top,
//! hook load < 0: accepted for idealised cases, though a rig needs a push-down system
//! for it). The weight on bit is the WOB for which the sliding
//! soft-string integration ([`super::soft_string`], σ = −1) from the bit reaches that
//! hook load at the top: `T_top(WOB) = H`. `T_top` falls strictly with WOB and
//! `T_top(ΔH) ≤ H_free − ΔH` (friction only takes load away), so the root lies in
//! [0, ΔH]; it is found by the Illinois variant of regula falsi. When even WOB = 0 needs
//! more than ΔH, the string hangs up in the hole: no weight reaches the bit (WOB = 0,
//! `sliding = false`). The calculation runs twice on the same string: with μ, and with
//! `μ_eff(s)` from the vibration amplitude X(s) at each element's middle.

use super::soft_string::{Operation, SoftString, SoftStringModel};
use crate::engine::case::{Case, Violation};
use crate::engine::units::{Quantity, UnitSystem};

/// Effective Coulomb friction factor when a harmonic velocity of amplitude
/// `velocity_amplitude` (V = ωX, m/s) is superposed on a steady slide at
/// `slide_velocity` (v_s > 0, m/s): `μ (2/π) asin(v_s/V)` for V > v_s, else `μ`.
pub fn effective_friction(mu: f64, slide_velocity: f64, velocity_amplitude: f64) -> f64 {
    if velocity_amplitude > slide_velocity {
        mu * std::f64::consts::FRAC_2_PI * (slide_velocity / velocity_amplitude).asin()
    } else {
        mu
    }
}

/// Vibration amplitude X(s) along the string: linear between the given points, zero
/// outside them (no vibration where none is given).
#[derive(Debug, Clone, PartialEq)]
pub struct Amplitudes {
    s: Vec<f64>,
    x: Vec<f64>,
}

impl Amplitudes {
    /// From (s, X) pairs (m, m), in any order; every value must be finite and X ≥ 0.
    /// Violations point at `/amplitudes/{i}`.
    pub fn new(pairs: &[(f64, f64)]) -> Result<Amplitudes, Vec<Violation>> {
        let mut bad = Vec::new();
        for (i, &(s, x)) in pairs.iter().enumerate() {
            if !s.is_finite() || !x.is_finite() || x < 0.0 {
                bad.push(Violation {
                    pointer: format!("/amplitudes/{i}"),
                    message: format!(
                        "an amplitude point needs a finite position and a finite amplitude ≥ 0, got ({s}, {x})"
                    ),
                });
            }
        }
        if !bad.is_empty() {
            return Err(bad);
        }
        let mut v = pairs.to_vec();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        Ok(Amplitudes {
            s: v.iter().map(|p| p.0).collect(),
            x: v.iter().map(|p| p.1).collect(),
        })
    }

    /// X at `s`, m.
    pub fn at(&self, s: f64) -> f64 {
        let n = self.s.len();
        if n == 0 || s < self.s[0] || s > self.s[n - 1] {
            return 0.0;
        }
        let i = self.s.partition_point(|&p| p <= s);
        if i >= n {
            return self.x[n - 1];
        }
        if i == 0 {
            return self.x[0];
        }
        let (s0, s1) = (self.s[i - 1], self.s[i]);
        if s1 - s0 <= 0.0 {
            return self.x[i].max(self.x[i - 1]);
        }
        self.x[i - 1] + (self.x[i] - self.x[i - 1]) * (s - s0) / (s1 - s0)
    }
}

/// The slide being asked about.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Slide {
    /// Slack-off ΔH below the free (rotating) string weight, N (≥ 0).
    pub slack_off: f64,
    /// Steady sliding velocity v_s, m/s (> 0; e.g. the rate of penetration).
    pub slide_velocity: f64,
    /// Angular frequency ω of the vibration, rad/s (> 0).
    pub omega: f64,
    /// Friction factor μ; `None` takes the case's.
    pub friction_factor: Option<f64>,
}

/// The weight on bit for one friction distribution.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Weight on bit, N (0 when the string hangs up).
    pub wob: f64,
    /// Whether the slack-off overcomes the drag (false: the string hangs up, WOB = 0).
    pub sliding: bool,
    /// The soft-string profile at that WOB.
    pub profile: SoftString,
}

/// Weight transfer with and without the vibration.
#[derive(Debug, Clone, PartialEq)]
pub struct Transfer {
    /// Free (rotating, frictionless) string weight H_free, N.
    pub free_weight: f64,
    /// The hook load while sliding, H_free − ΔH, N.
    pub hook_load: f64,
    /// With the full friction μ.
    pub without_vibration: Outcome,
    /// With μ_eff(s) from the vibration.
    pub with_vibration: Outcome,
}

impl Transfer {
    /// Extra weight on bit that the vibration delivers, N.
    pub fn gain(&self) -> f64 {
        self.with_vibration.wob - self.without_vibration.wob
    }
}

/// The slide's own rules (before any string is integrated): pointers `/slack_off`,
/// `/slide_velocity`, `/omega`, `/friction_factor`; values quoted in `units`.
pub fn check(slide: &Slide, units: UnitSystem) -> Vec<Violation> {
    let mut v = Vec::new();
    let mut need = |ok: bool, pointer: &str, message: String| {
        if !ok {
            v.push(Violation {
                pointer: pointer.into(),
                message,
            });
        }
    };
    need(
        slide.slack_off.is_finite() && slide.slack_off >= 0.0,
        "/slack_off",
        format!(
            "slack_off must be a finite force ≥ 0, got {}",
            units.show(Quantity::Force, slide.slack_off)
        ),
    );
    need(
        slide.slide_velocity.is_finite() && slide.slide_velocity > 0.0,
        "/slide_velocity",
        format!(
            "slide_velocity must be a finite velocity > 0 (the string slides down), got {}",
            units.show(Quantity::Velocity, slide.slide_velocity)
        ),
    );
    need(
        slide.omega.is_finite() && slide.omega > 0.0,
        "/omega",
        format!(
            "omega must be a finite angular frequency > 0, got {}",
            slide.omega
        ),
    );
    if let Some(mu) = slide.friction_factor {
        need(
            mu.is_finite() && mu >= 0.0,
            "/friction_factor",
            format!("friction_factor must be finite and ≥ 0, got {mu}"),
        );
    }
    v
}

/// The weight on bit reached while sliding with hook load `free_weight − slack_off`,
/// friction factor `friction(i)` on element i.
pub fn wob_for_slack_off(
    model: &SoftStringModel,
    slack_off: f64,
    friction: impl Fn(usize) -> f64,
) -> Outcome {
    let run = |wob: f64| model.integrate(wob, Operation::Sliding, 0.0, |i, _| friction(i));
    let at_zero = run(0.0);
    // Every integration of the model carries its free weight (friction and WOB aside).
    let free = at_zero.free_weight;
    let target = free - slack_off;
    let f0 = at_zero.hook_load() - target;
    if f0 <= 0.0 {
        return Outcome {
            wob: 0.0,
            sliding: f0 == 0.0,
            profile: at_zero,
        };
    }
    let (mut a, mut fa) = (0.0, f0);
    let (mut b, mut fb) = (slack_off, run(slack_off).hook_load() - target);
    if fb >= 0.0 {
        // Only without friction (T_top = free − WOB exactly).
        return Outcome {
            wob: slack_off,
            sliding: true,
            profile: run(slack_off),
        };
    }
    let tol = 1e-10 * (free.abs() + slack_off) + 1e-9;
    let mut side = 0i8;
    for _ in 0..200 {
        let c = (a * fb - b * fa) / (fb - fa);
        let fc = run(c).hook_load() - target;
        if fc.abs() <= tol || (b - a).abs() <= tol {
            a = c;
            break;
        }
        if fc > 0.0 {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        } else {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        }
    }
    Outcome {
        wob: a,
        sliding: true,
        profile: run(a),
    }
}

/// Weight transfer on `model`'s string: the WOB for `slide.slack_off` with the full
/// friction and with the friction lowered by the vibration amplitudes `amplitudes`
/// ((s, X) pairs, m; e.g. from the wave solution's profile).
pub fn weight_transfer(
    model: &SoftStringModel,
    amplitudes: &[(f64, f64)],
    slide: &Slide,
) -> Result<Transfer, Vec<Violation>> {
    let mut bad = check(slide, UnitSystem::Si);
    let x = match Amplitudes::new(amplitudes) {
        Ok(x) => Some(x),
        Err(v) => {
            bad.extend(v);
            None
        }
    };
    let Some(x) = x.filter(|_| bad.is_empty()) else {
        return Err(bad);
    };
    let mu = slide.friction_factor.unwrap_or(model.friction_factor());
    let mu_eff: Vec<f64> = model
        .segments()
        .iter()
        .map(|g| effective_friction(mu, slide.slide_velocity, slide.omega * x.at(g.middle())))
        .collect();
    let without_vibration = wob_for_slack_off(model, slide.slack_off, |_| mu);
    let free = without_vibration.profile.free_weight;
    Ok(Transfer {
        free_weight: free,
        hook_load: free - slide.slack_off,
        without_vibration,
        with_vibration: wob_for_slack_off(model, slide.slack_off, |i| mu_eff[i]),
    })
}

/// [`weight_transfer`] on `case`'s string and well, elements of at most `max_segment` m.
pub fn weight_transfer_case(
    case: &Case,
    max_segment: f64,
    amplitudes: &[(f64, f64)],
    slide: &Slide,
) -> Result<Transfer, Vec<Violation>> {
    let model = SoftStringModel::new(case, max_segment)?;
    weight_transfer(&model, amplitudes, slide)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::case::{
        AotSpec, CaseSpec, ComponentSpec, KindSpec, SurveyStation, WellSpec,
    };
    use crate::engine::units::G;
    use crate::engine::well::soft_string::{DEFAULT_MAX_SEGMENT, buoyancy_factor};
    use approx::assert_relative_eq;

    fn st(md: f64, inclination: f64, azimuth: f64) -> SurveyStation {
        SurveyStation {
            md,
            inclination,
            azimuth,
        }
    }

    /// An extended-reach profile: vertical to 800 m, 3°/30 m build to 90° at 1700 m,
    /// horizontal to 5000 m; 5" pipe with a short AOT at the bit, 1200 kg/m³ mud.
    fn erd(well: Option<WellSpec>) -> Case {
        let pipe = |name: &str, length: f64| ComponentSpec {
            name: name.into(),
            od: 0.127,
            id: 0.108,
            length,
            ..Default::default()
        };
        let mut aot = pipe("AOT", 5.0);
        aot.kind = KindSpec::Aot;
        CaseSpec {
            string: vec![aot, pipe("DP", 4995.0)],
            aot: AotSpec {
                spring_rate: 6.12e6,
                pump_open_area: 0.01,
                pressure_drop: 5.86e6,
                frequency: 19.0,
                position: None,
            },
            well: well.unwrap_or(WellSpec {
                friction_factor: 0.3,
                mud_density: Some(1200.0),
                survey: Some(vec![
                    st(0.0, 0.0, 0.0),
                    st(800.0, 0.0, 0.0),
                    st(1700.0, 90.0, 0.0),
                    st(5000.0, 90.0, 0.0),
                ]),
                ..Default::default()
            }),
            ..Default::default()
        }
        .validate()
        .expect("valid")
    }

    fn slide(slack_off: f64) -> Slide {
        Slide {
            slack_off,
            slide_velocity: 0.005,
            omega: 2.0 * std::f64::consts::PI * 19.0,
            friction_factor: None,
        }
    }

    #[test]
    fn the_effective_friction_is_the_cycle_average_of_coulomb_friction() {
        let mu = 0.3;
        assert_relative_eq!(effective_friction(mu, 0.01, 0.005), mu);
        assert_relative_eq!(effective_friction(mu, 0.01, 0.01), mu);
        // V = 2 v_s: asin(1/2) = π/6, μ_eff = μ/3.
        assert_relative_eq!(
            effective_friction(mu, 0.01, 0.02),
            mu / 3.0,
            max_relative = 1e-14
        );
        // Second method: average sgn(v_s + V cos φ) over a cycle by quadrature.
        for (vs, v) in [(0.01, 0.011), (0.01, 0.05), (0.002, 0.4), (0.3, 0.31)] {
            let n = 2_000_000;
            let mut sum = 0.0;
            for k in 0..n {
                let phi = 2.0 * std::f64::consts::PI * (k as f64 + 0.5) / n as f64;
                sum += (vs + v * phi.cos()).signum();
            }
            assert_relative_eq!(
                effective_friction(1.0, vs, v),
                sum / n as f64,
                epsilon = 2e-6
            );
        }
        // V ≫ v_s: μ (2/π) v_s/V.
        assert_relative_eq!(
            effective_friction(mu, 1e-3, 10.0),
            mu * std::f64::consts::FRAC_2_PI * 1e-4,
            max_relative = 1e-8
        );
    }

    #[test]
    fn without_vibration_both_answers_are_equal() {
        let c = erd(None);
        let m = SoftStringModel::new(&c, DEFAULT_MAX_SEGMENT).unwrap();
        let t = weight_transfer(&m, &[(0.0, 0.0), (5000.0, 0.0)], &slide(400e3)).unwrap();
        assert!(t.without_vibration.sliding);
        assert_relative_eq!(t.without_vibration.wob, t.with_vibration.wob);
        assert!(t.without_vibration.wob > 0.0 && t.without_vibration.wob < 400e3);
        // The root reproduces the hook load.
        assert_relative_eq!(
            t.without_vibration.profile.hook_load(),
            t.hook_load,
            max_relative = 1e-8
        );
        assert_relative_eq!(
            t.without_vibration.profile.nodes[0].tension,
            -t.without_vibration.wob
        );
        // Amplitudes below v_s/ω change nothing either.
        let tiny = 0.9 * 0.005 / slide(0.0).omega;
        let t2 = weight_transfer(&m, &[(0.0, tiny), (5000.0, tiny)], &slide(400e3)).unwrap();
        assert_relative_eq!(t2.with_vibration.wob, t.without_vibration.wob);
    }

    #[test]
    fn strong_vibration_removes_the_friction_where_it_vibrates() {
        let c = erd(None);
        let m = SoftStringModel::new(&c, DEFAULT_MAX_SEGMENT).unwrap();
        // The bottom 2000 m vibrate with V = ω X = 1000 v_s; the rest not at all.
        let w = slide(0.0).omega;
        let x = 1000.0 * 0.005 / w;
        let amps = [(0.0, x), (2000.0, x), (2000.001, 0.0), (5000.0, 0.0)];
        let t = weight_transfer(&m, &amps, &slide(400e3)).unwrap();
        for g in &t.with_vibration.profile.segments {
            if g.s1 < 2000.0 {
                assert!(g.friction_factor < 1e-3 * 0.3, "{}", g.friction_factor);
            } else if g.s0 > 2000.01 {
                assert_relative_eq!(g.friction_factor, 0.3);
            }
        }
        assert!(t.gain() > 0.0);
        // With the whole string vibrating that hard, nearly all the slack-off arrives.
        let all = weight_transfer(&m, &[(0.0, x), (5000.0, x)], &slide(400e3)).unwrap();
        assert_relative_eq!(all.with_vibration.wob, 400e3, max_relative = 3e-3);
        assert!(all.with_vibration.wob > t.with_vibration.wob);
    }

    #[test]
    fn a_horizontal_string_vibrating_at_twice_the_slide_speed_keeps_a_third_of_its_drag() {
        let c = erd(Some(WellSpec {
            friction_factor: 0.3,
            mud_density: Some(1200.0),
            inclination: Some(90.0),
            ..Default::default()
        }));
        let m = SoftStringModel::new(&c, DEFAULT_MAX_SEGMENT).unwrap();
        let p = &c.components[1];
        let w = p.linear_mass * G * buoyancy_factor(1200.0, p.density);
        let s = slide(500e3);
        let x = 2.0 * s.slide_velocity / s.omega;
        let t = weight_transfer(&m, &[(0.0, x), (5000.0, x)], &s).unwrap();
        // Horizontal: H_free = 0, hook = −WOB − μ w L, so WOB = ΔH − μ w L.
        assert_relative_eq!(
            t.without_vibration.wob,
            500e3 - 0.3 * w * 5000.0,
            max_relative = 1e-8
        );
        assert_relative_eq!(
            t.with_vibration.wob,
            500e3 - 0.1 * w * 5000.0,
            max_relative = 1e-8
        );
        // A slack-off smaller than the drag: the string hangs up.
        let stuck = weight_transfer(&m, &[], &slide(0.2 * w * 5000.0)).unwrap();
        assert!(!stuck.without_vibration.sliding);
        assert_relative_eq!(stuck.without_vibration.wob, 0.0);
    }

    #[test]
    fn more_vibration_never_delivers_less_weight() {
        let c = erd(None);
        let m = SoftStringModel::new(&c, DEFAULT_MAX_SEGMENT).unwrap();
        let s = slide(400e3);
        // A decaying profile from the tool at the bit, scaled.
        let shape: Vec<(f64, f64)> = (0..=50)
            .map(|k| {
                let z = 100.0 * k as f64;
                (z, 3e-3 * (-z / 1500.0).exp())
            })
            .collect();
        let mut last = f64::NEG_INFINITY;
        for k in [0.0, 0.01, 0.05, 0.2, 0.5, 1.0, 2.0, 5.0] {
            let amps: Vec<(f64, f64)> = shape.iter().map(|&(z, x)| (z, k * x)).collect();
            let t = weight_transfer(&m, &amps, &s).unwrap();
            assert!(
                t.with_vibration.wob >= last - 1e-6,
                "k = {k}: {} < {last}",
                t.with_vibration.wob
            );
            assert!(t.with_vibration.wob <= s.slack_off + 1e-6);
            last = t.with_vibration.wob;
        }
        assert!(last > weight_transfer(&m, &[], &s).unwrap().without_vibration.wob);
    }

    /// End to end on the paper's Table 3 string with AOT-3 in an extended-reach well:
    /// the wave model's amplitudes (node by node) feed the transfer.
    #[test]
    fn the_wave_models_amplitudes_raise_the_weight_on_bit() {
        use crate::engine::{case::samples, wave};
        let mut spec = samples::baseline();
        spec.well.mud_density = Some(1200.0);
        spec.well.survey = Some(vec![
            st(0.0, 0.0, 0.0),
            st(500.0, 0.0, 0.0),
            st(1400.0, 90.0, 30.0),
            st(4100.0, 90.0, 30.0),
        ]);
        spec.well.hole_depth = Some(4100.0);
        let c = spec.validate().unwrap();
        let sol = wave::solve(&c, &c.wave_options(), None).unwrap();
        let amps: Vec<(f64, f64)> = sol
            .chain
            .nodes
            .iter()
            .zip(&sol.u)
            .map(|(n, u)| (n.s, u.norm()))
            .collect();
        let s = Slide {
            slack_off: 150e3,
            slide_velocity: 30.0 / 3600.0, // 30 m/h
            omega: c.aot.omega(),
            friction_factor: None,
        };
        let t = weight_transfer_case(&c, DEFAULT_MAX_SEGMENT, &amps, &s).unwrap();
        let (a, b) = (t.without_vibration.wob, t.with_vibration.wob);
        // Without the vibration 150 kN of slack-off does not overcome the drag: the
        // string hangs up; with it, most of the slack-off reaches the bit.
        assert!(!t.without_vibration.sliding && a == 0.0, "{a}");
        assert!(
            t.with_vibration.sliding && b > 0.5 * s.slack_off && b <= s.slack_off,
            "{a} → {b}"
        );
        // Where the string vibrates (V ≫ v_s) its friction is a few percent of μ.
        let near_tool = t
            .with_vibration
            .profile
            .segments
            .iter()
            .find(|g| g.s0 > c.aot.position + 20.0)
            .unwrap();
        assert!(
            near_tool.friction_factor < 0.1 * 0.2,
            "{}",
            near_tool.friction_factor
        );
        println!(
            "Table 3 string, ERD well, slack-off 150 kN, 30 m/h: WOB {:.1} kN without, {:.1} kN with the vibration (free weight {:.1} kN)",
            a / 1e3,
            b / 1e3,
            t.free_weight / 1e3
        );
    }

    #[test]
    fn bad_inputs_are_named() {
        let c = erd(None);
        let m = SoftStringModel::new(&c, DEFAULT_MAX_SEGMENT).unwrap();
        let e = weight_transfer(
            &m,
            &[(0.0, -1.0)],
            &Slide {
                slack_off: -1.0,
                slide_velocity: 0.0,
                omega: f64::NAN,
                friction_factor: Some(-0.1),
            },
        )
        .unwrap_err();
        let p: Vec<&str> = e.iter().map(|v| v.pointer.as_str()).collect();
        assert_eq!(
            p,
            [
                "/slack_off",
                "/slide_velocity",
                "/omega",
                "/friction_factor",
                "/amplitudes/0"
            ]
        );
        let a = Amplitudes::new(&[(10.0, 2.0), (0.0, 1.0)]).unwrap();
        assert_relative_eq!(a.at(5.0), 1.5);
        assert_relative_eq!(a.at(11.0), 0.0);
    }
}
