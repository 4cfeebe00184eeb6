//! The well modules wired into the damping and the placement: the soft-string normal
//! force model of `Case::normal_force`, the static string of a profile, the weight
//! transfer with the wave model's amplitudes, and the moved string of a placement.

use crate::engine::case::{
    Case, CaseSpec, Inclination, NormalForceModel, SurveyStation, samples::baseline,
};
use crate::engine::chain::{Chain, Link, ToolAs};
use crate::engine::placement::{self, Criteria, RankBy, Scan};
use crate::engine::units::G;
use crate::engine::well::soft_string::{Operation, buoyancy_factor};
use crate::engine::well::transfer::Slide;
use crate::engine::{response, wave};

fn st(md: f64, inclination: f64, azimuth: f64) -> SurveyStation {
    SurveyStation {
        md,
        inclination,
        azimuth,
    }
}

/// Vertical to 2000 m, a 3°/30 m build to 90° at 2900 m, horizontal to the bit at
/// 4027.1 m: the baseline's tool (762 m from the bit) is in the lateral, the build
/// 1127–2027 m from the bit.
fn build_survey() -> Vec<SurveyStation> {
    vec![
        st(0.0, 0.0, 0.0),
        st(2000.0, 0.0, 0.0),
        st(2900.0, 90.0, 0.0),
        st(4027.1, 90.0, 0.0),
    ]
}

fn with(
    mut spec: CaseSpec,
    model: NormalForceModel,
    wob: f64,
    op: Operation,
) -> Result<Case, Vec<crate::engine::case::Violation>> {
    spec.well.normal_force = Some(model);
    spec.well.weight_on_bit = Some(wob);
    spec.well.operation = Some(op);
    spec.validate()
}

fn bar_q(case: &Case, h: f64) -> Vec<(f64, f64)> {
    let chain = Chain::build(case, h, case.wave_options().excitation, ToolAs::Source);
    let mut s = 0.0;
    let mut out = Vec::new();
    for (i, l) in chain.links.iter().enumerate() {
        if let Link::Bar(b) = l {
            out.push((s + 0.5 * b.h, b.q));
        }
        s = chain.nodes[i + 1].s;
    }
    out
}

/// The chain's q before the soft-string model was wired in, verbatim: once per body
/// piece at its lower end `a` for a uniform inclination or a component override, at
/// each element's middle `a + h k + h/2` along a survey (the piece's start `a` is the
/// first node of its run of equal elements).
fn legacy_q(case: &Case, h_max: f64) -> Vec<f64> {
    let chain = Chain::build(case, h_max, case.wave_options().excitation, ToolAs::Source);
    let q = |c: &crate::engine::case::Component, at: f64| {
        let buoyancy = (1.0 - case.well.mud_density / c.density).max(0.0);
        let inc = c
            .inclination
            .unwrap_or_else(|| case.well.inclination_at_md(case.well.hole_depth - at));
        c.linear_mass * G * buoyancy * inc.to_radians().sin().abs()
    };
    let same_run = |j: usize, b: &crate::engine::chain::Bar| {
        j > 0
            && chain.nodes[j].mass == 0.0
            && matches!(chain.links[j - 1], Link::Bar(p) if p.comp == b.comp && p.h.to_bits() == b.h.to_bits())
    };
    let mut out = Vec::new();
    for (i, l) in chain.links.iter().enumerate() {
        if let Link::Bar(b) = l {
            let c = &case.components[b.comp];
            let mut j = i;
            while same_run(j, b) {
                j -= 1;
            }
            let a = chain.nodes[j].s;
            let survey =
                matches!(case.well.inclination, Inclination::Survey(_)) && c.inclination.is_none();
            let at = if survey {
                a + b.h * (i - j) as f64 + 0.5 * b.h
            } else {
                a
            };
            out.push(q(c, at));
        }
    }
    out
}

#[test]
fn the_default_normal_force_is_the_legacy_formula_bit_for_bit() {
    let mut survey = baseline();
    survey.well.survey = Some(build_survey());
    survey.well.mud_density = Some(1200.0);
    let mut inclined = baseline();
    inclined.well.inclination = Some(60.0);
    inclined.string[1].inclination = Some(85.0);
    for spec in [baseline(), survey, inclined] {
        let mut explicit = spec.clone();
        explicit.well.normal_force = Some(NormalForceModel::Inclination);
        for case in [spec.validate().unwrap(), explicit.validate().unwrap()] {
            assert!(case.well.soft_string.is_none());
            for h in [3.0, 10.0, 30.0] {
                let got: Vec<f64> = bar_q(&case, h).into_iter().map(|p| p.1).collect();
                let want = legacy_q(&case, h);
                assert_eq!(got.len(), want.len());
                for (a, b) in got.iter().zip(&want) {
                    assert_eq!(a.to_bits(), b.to_bits(), "{a} vs {b}");
                }
            }
        }
    }
}

#[test]
fn a_straight_horizontal_soft_string_at_zero_wob_is_the_inclination_model() {
    for op in [Operation::Sliding, Operation::TrippingOut] {
        let a = baseline().validate().unwrap();
        let b = with(baseline(), NormalForceModel::SoftString, 0.0, op).unwrap();
        assert!(b.well.soft_string.is_some());
        let (qa, qb) = (bar_q(&a, 3.0), bar_q(&b, 3.0));
        for (x, y) in qa.iter().zip(&qb) {
            assert!((x.1 - y.1).abs() <= 1e-12 * x.1, "{x:?} {y:?}");
        }
        let (sa, sb) = (
            wave::solve(&a, &a.wave_options(), None).unwrap(),
            wave::solve(&b, &b.wave_options(), None).unwrap(),
        );
        let peak = sa.u.iter().map(|u| u.norm()).fold(0.0, f64::max);
        for (x, y) in sa.u.iter().zip(&sb.u) {
            assert!((x - y).norm() <= 1e-9 * peak, "{x} vs {y}");
        }
    }
}

#[test]
fn in_a_build_section_compression_presses_and_tension_lifts_the_pipe() {
    let mut spec = baseline();
    spec.well.survey = Some(build_survey());
    spec.well.mud_density = Some(1200.0);
    let incl = spec.clone().validate().unwrap();
    let slide = with(
        spec.clone(),
        NormalForceModel::SoftString,
        0.0,
        Operation::Sliding,
    )
    .unwrap();
    let pull = with(
        spec.clone(),
        NormalForceModel::SoftString,
        0.0,
        Operation::TrippingOut,
    )
    .unwrap();
    let mid = 1577.0; // the build's middle, 45°
    let c = &incl.components[incl.component_at(mid)];
    let (q0, q_slide, q_pull) = (
        incl.normal_force(c, mid),
        slide.normal_force(&slide.components[slide.component_at(mid)], mid),
        pull.normal_force(&pull.components[pull.component_at(mid)], mid),
    );
    // Sliding drags the lateral into compression, which pushes the pipe onto the low
    // side of the build (q up); pulling out puts it in tension, which lifts it (q down).
    assert!(
        q_slide > 1.05 * q0 && q_pull < 0.95 * q0,
        "{q0} {q_slide} {q_pull}"
    );
    // Straight sections keep w_b |sin θ|.
    for s in [300.0, 3000.0] {
        let ci = incl.component_at(s);
        let want = incl.normal_force(&incl.components[ci], s);
        let got = pull.normal_force(&pull.components[ci], s);
        assert!(
            (got - want).abs() <= 1e-9 * (1.0 + want),
            "{s}: {got} vs {want}"
        );
    }
    // More normal force in the build is more Coulomb damping there: the vibration that
    // gets through the build into the (undamped, vertical) string above it is smaller
    // when sliding than with the inclination model, larger when pulling out. Standing
    // waves modulate it station by station; compare the envelope above the build.
    let envelope = |case: &Case| {
        response::solve(case)
            .unwrap()
            .stations
            .iter()
            .filter(|s| s.distance_from_bit >= 2100.0)
            .map(|s| s.displacement())
            .fold(0.0, f64::max)
    };
    let (e0, e1, e2) = (envelope(&incl), envelope(&slide), envelope(&pull));
    println!(
        "peak |U| above the build: inclination {e0:.4e} m, sliding {e1:.4e} m, pulling out {e2:.4e} m"
    );
    assert!(e1 < 0.95 * e0 && e2 > 1.02 * e0, "{e0} {e1} {e2}");
}

#[test]
fn a_profile_reports_the_static_string_for_both_models() {
    let mut spec = baseline();
    spec.well.inclination = Some(0.0);
    spec.well.mud_density = Some(1200.0);
    spec.well.viscous_damping = Some(100.0);
    spec.well.weight_on_bit = Some(20e3);
    let case = spec.validate().unwrap();
    let p = response::solve(&case).unwrap();
    let ss = p.static_load.as_ref().expect("static string");
    let w: f64 = case
        .components
        .iter()
        .map(|c| c.linear_mass * G * buoyancy_factor(1200.0, c.density) * c.length)
        .sum();
    assert!(
        (ss.hook_load() - (w - 20e3)).abs() <= 1e-9 * w,
        "{} vs {w}",
        ss.hook_load()
    );
    // The soft-string model stores the same solution in the case.
    let mut spec2 = spec.clone();
    spec2.well.normal_force = Some(NormalForceModel::SoftString);
    let c2 = spec2.validate().unwrap();
    let p2 = response::solve(&c2).unwrap();
    assert_eq!(
        (p2.static_load.as_ref().unwrap().hook_load()).to_bits(),
        (ss.hook_load()).to_bits()
    );
}

#[test]
fn the_vibration_never_lowers_the_delivered_weight_and_without_friction_changes_nothing() {
    let mut spec = baseline();
    spec.well.survey = Some(build_survey());
    spec.well.mud_density = Some(1200.0);
    for model in [NormalForceModel::Inclination, NormalForceModel::SoftString] {
        let case = with(spec.clone(), model, 0.0, Operation::Sliding).unwrap();
        let p = response::solve(&case).unwrap();
        let slide = Slide {
            slack_off: 150e3,
            slide_velocity: 30.0 / 3600.0,
            omega: case.aot.omega(),
            friction_factor: None,
        };
        let t = p.weight_transfer(&case, &slide).unwrap();
        println!(
            "{model:?}: WOB {:.1} kN without, {:.1} kN with the AOT",
            t.without_vibration.wob / 1e3,
            t.with_vibration.wob / 1e3
        );
        assert!(t.with_vibration.wob >= t.without_vibration.wob);
        assert!(t.gain() > 0.0);
        let free = p
            .weight_transfer(
                &case,
                &Slide {
                    friction_factor: Some(0.0),
                    ..slide
                },
            )
            .unwrap();
        assert_eq!(
            (free.with_vibration.wob).to_bits(),
            (free.without_vibration.wob).to_bits()
        );
        assert!((free.with_vibration.wob - 150e3).abs() < 1e-6);
    }
    // Bad slides are named under /transfer.
    let case = spec.validate().unwrap();
    let e = response::weight_transfer_with(
        &case,
        &[],
        &Slide {
            slack_off: -1.0,
            slide_velocity: 0.0,
            omega: 1.0,
            friction_factor: None,
        },
    )
    .unwrap_err();
    let p: Vec<&str> = e.iter().map(|v| v.pointer.as_str()).collect();
    assert_eq!(p, ["/transfer/slack_off", "/transfer/slide_velocity"]);
}

#[test]
fn moving_the_tool_integrates_the_moved_string_again() {
    let mut spec = baseline();
    spec.well.survey = Some(build_survey());
    spec.well.mud_density = Some(1200.0);
    let case = with(spec, NormalForceModel::SoftString, 30e3, Operation::Sliding).unwrap();
    let moved = placement::moved_case(&case, 1500.0).unwrap();
    let ss = moved.well.soft_string.as_ref().unwrap();
    // Its elements follow the moved components (the tool is where it now is)…
    let tool = &moved.components[moved.aot_index];
    let g = ss
        .segments
        .iter()
        .find(|g| g.s0 >= tool.start - 1e-9 && g.s1 <= tool.end() + 1e-9)
        .expect("an element in the tool");
    assert_eq!(g.component, moved.aot_index);
    // …and match a fresh integration of the moved string.
    let mut fresh = moved.clone();
    fresh.well.soft_string = None;
    let again =
        crate::engine::well::soft_string::solve(&fresh, &fresh.soft_string_options()).unwrap();
    assert_eq!((again.hook_load()).to_bits(), (ss.hook_load()).to_bits());
    assert!(!std::sync::Arc::ptr_eq(
        ss,
        case.well.soft_string.as_ref().unwrap()
    ));
}

#[test]
fn ranking_by_delivered_wob_picks_the_candidate_that_delivers_most() {
    let mut spec = baseline();
    spec.well.survey = Some(build_survey());
    spec.well.mud_density = Some(1200.0);
    let case = spec.validate().unwrap();
    let slide = Slide {
        slack_off: 150e3,
        slide_velocity: 30.0 / 3600.0,
        omega: 0.0,
        friction_factor: None,
    };
    let criteria = Criteria {
        rank_by: RankBy::DeliveredWob,
        transfer: Some(slide),
        ..Default::default()
    };
    assert!(criteria.validate(&case).is_empty());
    let scan = Scan::Positions(vec![100.0, 762.0, 1500.0, 2500.0, 3500.0]);
    let out = placement::scan_with(&case, &scan, &criteria, 2, None);
    let best = out.best.expect("a best candidate");
    let argmax = out
        .candidates
        .iter()
        .enumerate()
        .filter(|(_, c)| c.feasible)
        .max_by(|a, b| {
            a.1.delivered_wob
                .unwrap()
                .total_cmp(&b.1.delivered_wob.unwrap())
        })
        .unwrap()
        .0;
    assert_eq!(best, argmax);
    for c in out.candidates.iter().filter(|c| c.feasible) {
        assert_eq!((c.score).to_bits(), (c.delivered_wob.unwrap()).to_bits());
        assert!(c.delivered_wob.unwrap() >= c.wob_without_aot.unwrap());
    }
    // Without a transfer block the ranking cannot be asked for.
    let bad = Criteria {
        rank_by: RankBy::DeliveredWob,
        ..Default::default()
    };
    assert_eq!(bad.validate(&case)[0].pointer, "/criteria/rank_by");
    // The default ranking is unchanged by a transfer block: same best, same scores.
    let plain = placement::scan_with(&case, &scan, &Criteria::default(), 2, None);
    let with_t = placement::scan_with(
        &case,
        &scan,
        &Criteria {
            transfer: Some(slide),
            ..Default::default()
        },
        2,
        None,
    );
    assert_eq!(plain.best, with_t.best);
    for (a, b) in plain.candidates.iter().zip(&with_t.candidates) {
        assert_eq!((a.score).to_bits(), (b.score).to_bits());
        assert!(a.delivered_wob.is_none());
        assert!(!b.feasible || b.delivered_wob.is_some());
    }
}

#[test]
fn bad_well_fields_are_named() {
    let mut spec = baseline();
    spec.well.weight_on_bit = Some(-1.0);
    let e = spec.validate().unwrap_err();
    assert_eq!(e[0].pointer, "/well/weight_on_bit");
    let mut spec = baseline();
    spec.well.weight_on_bit = Some(f64::NAN);
    assert_eq!(
        spec.validate().unwrap_err()[0].pointer,
        "/well/weight_on_bit"
    );
}
