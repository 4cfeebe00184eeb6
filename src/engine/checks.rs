//! The checks physics.md requires of every implementation, each against an analytic
//! case, a second method or a published number.

use num_complex::Complex64 as C;

use super::case::samples::{baseline, uniform};
use super::case::*;
use super::modes::ModeCounter;
use super::response::{self, Side};
use super::wave;

fn wave_opts(case: &Case) -> WaveOptions {
    case.wave_options()
}

/// physics.md: uniform pipe, bit fixed, force-mode AOT (k_s = k_f) at the bottom, free
/// top, constant damping c: U = k_f δ cos κy / (k_f cos κl − EA κ sin κl), y = l − s.
fn closed_form_case(viscous: f64, friction: f64, damping: DampingMode) -> (Case, f64) {
    let l = 1500.0;
    let mut spec = uniform(l, friction);
    spec.aot.position = Some(0.0);
    spec.bit = Some(EndSpec {
        kind: EndType::Fixed,
        stiffness: None,
        mass: None,
    });
    spec.top = Some(EndSpec {
        kind: EndType::Free,
        stiffness: None,
        mass: None,
    });
    spec.well.viscous_damping = Some(viscous);
    spec.model.excitation = Some(Excitation::Force);
    spec.model.damping = Some(damping);
    let case = spec.validate().unwrap();
    (case, l)
}

fn check_closed_form(case: &Case, l: f64, c: f64) {
    let comp = &case.components[1];
    let (ea, m) = (comp.ea(), comp.linear_mass);
    let w = case.aot.omega();
    let kf = case.aot.spring_rate;
    let delta = case.aot.delta();
    let kappa = (C::new(m * w * w, -w * c) / ea).sqrt();
    let den = kf * (kappa * l).cos() - ea * kappa * (kappa * l).sin();
    let sol = wave::solve(case, &wave_opts(case), None).unwrap();
    for s in [0.0, 1.0, 10.0, 333.3, 777.0, 1200.0, 1500.0] {
        let want = kf * delta * (kappa * (l - s)).cos() / den;
        let got = sol.probe(s, true).u;
        assert!(
            (got - want).norm() <= 1e-8 * want.norm().max(1e-6 * delta),
            "s={s}: got {got}, want {want}"
        );
    }
}

#[test]
fn uniform_pipe_matches_the_closed_form_undamped() {
    let (case, l) = closed_form_case(0.0, 0.0, DampingMode::Paper);
    check_closed_form(&case, l, 0.0);
}

#[test]
fn uniform_pipe_matches_the_closed_form_with_viscous_damping() {
    let (case, l) = closed_form_case(400.0, 0.0, DampingMode::Paper);
    check_closed_form(&case, l, 400.0);
}

#[test]
fn uniform_pipe_matches_the_closed_form_with_paper_coulomb_damping() {
    // X = δ everywhere makes c = 4 μ m g / (π ω δ) constant.
    let (case, l) = closed_form_case(0.0, 0.3, DampingMode::Paper);
    let comp = &case.components[1];
    let c = 4.0 * 0.3 * comp.linear_mass * units::G
        / (std::f64::consts::PI * case.aot.omega() * case.aot.delta());
    check_closed_form(&case, l, c);
}

use super::units;

#[test]
fn fixed_free_and_free_free_frequencies_are_exact() {
    let l = 3000.0;
    for (bit, top, rigid) in [
        (EndType::Fixed, EndType::Free, false),
        (EndType::Free, EndType::Free, true),
    ] {
        let mut spec = uniform(l, 0.0);
        spec.bit = Some(EndSpec {
            kind: bit,
            stiffness: None,
            mass: None,
        });
        spec.top = Some(EndSpec {
            kind: top,
            stiffness: None,
            mass: None,
        });
        let case = spec.validate().unwrap();
        let c = &case.components[1];
        let b = (c.ea() / c.linear_mass).sqrt();
        let modes = ModeCounter::new(&case, Excitation::Displacement).frequencies_below(20.0);
        assert_eq!(modes.rigid_body, rigid);
        for (i, f) in modes.frequencies.iter().enumerate() {
            let n = i as f64 + 1.0;
            let want = if rigid {
                (n - 1.0) * b / (2.0 * l)
            } else {
                (2.0 * n - 1.0) * b / (4.0 * l)
            };
            assert!(
                (f - want).abs() <= 1e-9 * want.max(1.0),
                "mode {n}: {f} vs {want}"
            );
        }
        let expected = (0..1000)
            .filter(|&i| {
                let n = i as f64 + 1.0;
                let f = if rigid {
                    (n - 1.0) * b / (2.0 * l)
                } else {
                    (2.0 * n - 1.0) * b / (4.0 * l)
                };
                f < 20.0
            })
            .count();
        assert_eq!(modes.frequencies.len(), expected, "no mode may be missed");
    }
}

#[test]
fn free_spring_bar_roots_match_the_tabulated_values() {
    // β l tan β l = k l / EA: bit on a spring, top free.
    let table = [
        (0.1, [0.3111, 3.1731, 6.2991]),
        (1.0, [0.8603, 3.4256, 6.4373]),
        (10.0, [1.4289, 4.3058, 7.2281]),
    ];
    let l = 1000.0;
    for (alpha, roots) in table {
        let mut spec = uniform(l, 0.0);
        let case0 = spec.validate().unwrap();
        let c = &case0.components[1];
        let ea = c.ea();
        let b = (ea / c.linear_mass).sqrt();
        spec.bit = Some(EndSpec {
            kind: EndType::Spring,
            stiffness: Some(alpha * ea / l),
            mass: None,
        });
        spec.top = Some(EndSpec {
            kind: EndType::Free,
            stiffness: None,
            mass: None,
        });
        let case = spec.validate().unwrap();
        let f_max = 7.5 * b / (2.0 * std::f64::consts::PI * l);
        let modes = ModeCounter::new(&case, Excitation::Displacement).frequencies_below(f_max);
        assert_eq!(modes.frequencies.len(), 3, "alpha={alpha}");
        for (f, want) in modes.frequencies.iter().zip(roots) {
            let beta_l = 2.0 * std::f64::consts::PI * f * l / b;
            assert!(
                (beta_l - want).abs() < 6e-5,
                "alpha={alpha}: {beta_l} vs {want}"
            );
        }
    }
}

#[test]
fn baseline_string_has_63_modes_below_40_hz() {
    let case = baseline().validate().unwrap();
    let modes = ModeCounter::new(&case, Excitation::Displacement).frequencies_below(40.0);
    assert_eq!(modes.frequencies.len(), 63);
    for (f, want) in modes.frequencies.iter().zip([0.31, 0.93, 1.56, 2.18]) {
        assert!((f - want).abs() < 0.005, "{f} vs {want}");
    }
    // Force mode puts k_s in series: every frequency is lower or equal.
    let force = ModeCounter::new(&case, Excitation::Force).frequencies_below(40.0);
    for (a, b) in force.frequencies.iter().zip(&modes.frequencies) {
        assert!(a <= &(b + 1e-9));
    }
}

#[test]
fn delta_for_the_three_tools() {
    // physics.md: AOT-1 at 6.20 MPa 10.11 mm, AOT-2 4.27 mm, AOT-3 9.575 mm.
    for (k, a, dp, want) in [
        (6.13e6, 0.01, 6.20e6, 10.11),
        (4.5e6, 0.006, 3.2e6, 4.27),
        (6.12e6, 0.010, 5.86e6, 9.575),
    ] {
        let aot = Aot {
            spring_rate: k,
            pump_open_area: a,
            pressure_drop: dp,
            frequency: 19.0,
            position: 0.0,
        };
        assert!((aot.delta() * 1e3 - want).abs() < 5e-3, "{}", aot.delta());
    }
}

fn baseline_with(h: f64) -> (Case, wave::WaveSolution) {
    let mut spec = baseline();
    spec.model.element_length = Some(h);
    let case = spec.validate().unwrap();
    let sol = wave::solve(&case, &case.wave_options(), None).unwrap();
    assert!(sol.convergence.converged, "h={h}: {:?}", sol.convergence);
    (case, sol)
}

#[test]
fn wave_model_converges_in_the_mesh_and_the_default_is_within_0_1_percent() {
    let (case, fine) = baseline_with(0.25);
    let (_, default) = baseline_with(DEFAULT_ELEMENT_LENGTH);
    let (_, coarse) = baseline_with(10.0);
    let at = response::wave_stations(&case);
    let peak = at
        .iter()
        .map(|&(s, side, _)| fine.probe(s, side == Some(Side::Above)).u.norm())
        .fold(0.0, f64::max);
    let err = |sol: &wave::WaveSolution| {
        at.iter()
            .map(|&(s, side, _)| {
                let above = side == Some(Side::Above);
                (sol.probe(s, above).u - fine.probe(s, above).u).norm()
            })
            .fold(0.0, f64::max)
            / peak
    };
    let (e_default, e_coarse) = (err(&default), err(&coarse));
    assert!(e_default < 1e-3, "default mesh error {e_default}");
    assert!(
        e_coarse > e_default,
        "coarse {e_coarse} vs default {e_default}"
    );
}

#[test]
fn self_consistent_iteration_reaches_the_same_point_from_any_start() {
    // physics.md: from any start (0.01 δ … 10 δ) the iteration reaches the same point.
    // A start far below the answer sticks the whole string at first, and the front
    // where it stops moving travels out a little per step: it takes hundreds of
    // relaxed steps, which is why the solver itself starts from a coarser mesh.
    let case = baseline().validate().unwrap();
    let mut opts = case.wave_options();
    opts.max_iterations = 2_000;
    // The starts are per element of the uniform mesh (a start skips the graded one).
    opts.graded = false;
    let reference = wave::solve(&case, &opts, None).unwrap();
    let delta = case.aot.delta();
    let n = reference.chain.links.len();
    for factor in [0.01, 10.0] {
        let start = vec![factor * delta; n];
        let sol = wave::solve(&case, &opts, Some(&start)).unwrap();
        assert!(
            sol.convergence.converged,
            "start {factor}δ: {:?}",
            sol.convergence
        );
        let diff = sol
            .u
            .iter()
            .zip(&reference.u)
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        assert!(diff < 1e-5 * delta, "start {factor}δ differs by {diff}");
    }
}

#[test]
fn long_heavily_damped_string_is_finite_and_decays() {
    let mut spec = uniform(10_000.0, 0.6);
    spec.aot.position = Some(0.5);
    let case = spec.validate().unwrap();
    let p = response::solve(&case).unwrap();
    let delta = case.aot.delta();
    for st in &p.stations {
        assert!(st.u.is_finite() && st.n.is_finite());
    }
    let at = |s: f64| {
        p.stations
            .iter()
            .find(|st| (st.distance_from_bit - s).abs() < 1e-6)
            .unwrap()
            .displacement()
    };
    assert!(at(2000.0) < 0.5 * delta);
    assert!(at(6000.0) < 1e-3 * delta, "far field {}", at(6000.0));
    assert!(at(9000.0) <= at(6000.0) + 1e-12);
}

#[test]
fn displacement_jumps_by_delta_at_the_tool() {
    let case = baseline().validate().unwrap();
    let p = response::solve(&case).unwrap();
    let below = p
        .stations
        .iter()
        .find(|s| s.side == Some(Side::Below))
        .unwrap();
    let above = p
        .stations
        .iter()
        .find(|s| s.side == Some(Side::Above))
        .unwrap();
    let jump = above.u - below.u;
    assert!((jump - C::new(case.aot.delta(), 0.0)).norm() < 1e-12);
    assert!((above.n - below.n).norm() < 1e-6 * above.n.norm().max(1.0));
}
