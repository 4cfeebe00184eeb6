//! The well through the API: normal force models, the static string (hook load, drag,
//! per-station tension and normal force), the weight transfer and the placement ranked
//! by delivered weight on bit.

use serde_json::{Value, json};

use crate::helpers::*;

const G: f64 = 9.80665;
const LBF: f64 = 4.4482216152605;
const FT: f64 = 0.3048;

/// Responses of the service before the soft-string model was wired in (commit 5e87029),
/// for every example and three variants (survey with mud, inclined with a component
/// override, force excitation with viscous damping); written by
/// `tests/data/well/gen-golden.py` against that build.
const GOLDEN: &str = include_str!("../data/well/inclination-golden.json");

fn build_survey() -> Value {
    json!([
        {"md": 0.0, "inclination": 0.0, "azimuth": 0.0},
        {"md": 2000.0, "inclination": 0.0, "azimuth": 0.0},
        {"md": 2900.0, "inclination": 90.0, "azimuth": 0.0},
        {"md": 4027.1, "inclination": 90.0, "azimuth": 0.0}
    ])
}

/// A 3000 m string of 5" × 4.25" pipe with a 5 m AOT at the bit, in mud.
fn simple(inclination: f64, mu: f64) -> Value {
    json!({
        "string": [
            {"name": "AOT", "type": "aot", "od": 0.127, "id": 0.108, "length": 5.0},
            {"name": "DP", "od": 0.127, "id": 0.108, "length": 2995.0}
        ],
        "aot": {"spring_rate": 6.12e6, "pump_open_area": 0.01, "pressure_drop": 5.86e6, "frequency": 19.0},
        "well": {"friction_factor": mu, "mud_density": 1200.0, "inclination": inclination,
                 "viscous_damping": 100.0}
    })
}

/// Buoyed weight per metre of the 5" × 4.25" pipe in 1200 kg/m³ mud, N/m.
fn buoyed() -> f64 {
    let a = std::f64::consts::FRAC_PI_4 * (0.127f64.powi(2) - 0.108f64.powi(2));
    7861.0 * a * G * (1.0 - 1200.0 / 7861.0)
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// The figures were recorded before the soft-string normal force existed (5e87029) and
/// re-recorded with `gen-golden.py --uniform` when the two-point elements moved every
/// wave answer by the old mesh's error (3e-4 of the peak). Later solver work moves
/// answers within the solver's own tolerance (1e-6 δ on the amplitudes) but not their
/// bits; so against the recording the check is that tolerance, and between the
/// implicit and explicit default it is bit for bit.
#[tokio::test]
async fn the_default_normal_force_leaves_every_example_unchanged() {
    let app = spawn_app().await;
    let golden: Value = serde_json::from_str(GOLDEN).unwrap();
    for (name, g) in golden.as_object().unwrap() {
        // The recording was made on the uniform mesh (the graded default moves the
        // answers within the mesh error, ~1e-4 of the peak force here).
        let mut g = g.clone();
        let request = &mut g["request"];
        if request["model"]["type"] != "paper" {
            request["model"]["mesh"] = json!("uniform");
        }
        let mut explicit = g["request"].clone();
        explicit["well"]["normal_force"] = json!("inclination");
        let implicit_body = app.ok("/v1/response", &g["request"]).await;
        for req in [g["request"].clone(), explicit] {
            let body = app.ok("/v1/response", &req).await;
            assert_eq!(body["stations"], implicit_body["stations"], "{name}");
            let st = body["stations"].as_array().unwrap();
            let want = g["stations"].as_array().unwrap();
            assert_eq!(st.len(), want.len(), "{name}");
            let delta = num(&body["excitation"]["displacement"]);
            let force_scale = want.iter().map(|w| num(&w[4]).abs()).fold(0.0, f64::max);
            for (s, w) in st.iter().zip(want) {
                assert_eq!(
                    num(&s["distance_from_bit"]).to_bits(),
                    num(&w[0]).to_bits(),
                    "{name}"
                );
                let (u, u0) = (num(&s["displacement"]), num(&w[1]));
                assert!((u - u0).abs() <= 1e-5 * delta, "{name}: {s} vs {w}");
                if u0 > 1e-3 * delta {
                    assert!(
                        (num(&s["phase"]) - num(&w[2])).abs() < 1e-2,
                        "{name}: {s} vs {w}"
                    );
                }
                let (n, n0) = (num(&s["axial_force"]), num(&w[4]));
                assert!((n - n0).abs() <= 1e-5 * force_scale, "{name}: {s} vs {w}");
            }
            // Roots are refined to 1e-12 relative: agreement to 1e-10.
            let (f, f0) = (
                body["natural_frequencies"].as_array().unwrap(),
                g["natural_frequencies"].as_array().unwrap(),
            );
            assert_eq!(f.len(), f0.len(), "{name}");
            for (a, b) in f.iter().zip(f0) {
                assert!(
                    (num(a) - num(b)).abs() <= 1e-10 * num(b).abs(),
                    "{name}: {a} vs {b}"
                );
            }
            assert!(num(&body["solver"]["residual"]) < 1e-6, "{name}");
            assert_eq!(body["inputs"]["well"]["normal_force"], "inclination");
            assert_eq!(body["inputs"]["well"]["operation"], "sliding");
            assert_eq!(
                num(&body["inputs"]["well"]["weight_on_bit"]).to_bits(),
                0f64.to_bits()
            );
            if body["model"] == "wave" {
                assert!(st.iter().all(|s| s["static_tension"].is_number()));
                assert!(st.iter().all(|s| s["normal_force"].is_number()));
                assert!(body["well"]["hook_load"].is_number());
            } else {
                assert!(st.iter().all(|s| s.get("static_tension").is_none()));
                assert!(body.get("well").is_none());
            }
        }
    }
}

#[tokio::test]
async fn a_straight_horizontal_soft_string_at_zero_wob_gives_the_same_profile() {
    let app = spawn_app().await;
    let base = app.example("aot3-baseline").await;
    let a = app.ok("/v1/response", &base).await;
    let mut soft = base.clone();
    soft["well"]["normal_force"] = json!("soft_string");
    let b = app.ok("/v1/response", &soft).await;
    assert_eq!(b["inputs"]["well"]["normal_force"], "soft_string");
    assert_eq!(b["well"]["normal_force"], "soft_string");
    let (sa, sb) = (
        a["stations"].as_array().unwrap(),
        b["stations"].as_array().unwrap(),
    );
    let peak = sa
        .iter()
        .map(|s| num(&s["displacement"]))
        .fold(0.0, f64::max);
    assert_eq!(sa.len(), sb.len());
    for (x, y) in sa.iter().zip(sb) {
        let (u, v) = (num(&x["displacement"]), num(&y["displacement"]));
        assert!((u - v).abs() <= 1e-9 * peak, "{x} vs {y}");
        let (p, q) = (num(&x["normal_force"]), num(&y["normal_force"]));
        assert!((p - q).abs() <= 1e-12 * p, "{p} vs {q}");
        assert_eq!(x["static_tension"], y["static_tension"]);
    }
}

#[tokio::test]
async fn a_vertical_well_hangs_its_buoyed_weight() {
    let app = spawn_app().await;
    let w = buoyed();
    for model in ["inclination", "soft_string"] {
        for (op, wob) in [
            ("sliding", 0.0),
            ("tripping_out", 0.0),
            ("tripping_in", 40e3),
        ] {
            let mut case = simple(0.0, 0.3);
            case["well"]["normal_force"] = json!(model);
            case["well"]["operation"] = json!(op);
            case["well"]["weight_on_bit"] = json!(wob);
            let body = app.ok("/v1/response", &case).await;
            let well = &body["well"];
            let want = w * 3000.0 - wob;
            assert!(
                (num(&well["hook_load"]) - want).abs() <= 1e-9 * want,
                "{model} {op}: {well}"
            );
            assert!((num(&well["free_weight"]) - w * 3000.0).abs() <= 1e-9 * w * 3000.0);
            assert!(num(&well["friction_drag"]).abs() <= 1e-6, "{well}");
            assert_eq!(well["operation"], op);
            assert!((num(&well["weight_on_bit"]) - wob).abs() < 1e-9);
            // The tension 1000 m up from the bit, and no contact anywhere.
            let s = station_near(&body, 1000.0);
            assert!((num(&s["static_tension"]) - (w * 1000.0 - wob)).abs() < 1e-6 * w * 1000.0);
            assert!(
                body["stations"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .all(|s| num(&s["normal_force"]).abs() < 1e-9)
            );
        }
    }
}

/// A published worked example in field units ("How to calculate overpull on a drill
/// pipe", J. Whitehouse): 10,000 ft of 25 lb/ft drill pipe in 20 ppg mud, steel at
/// 65.5 ppg, buoyancy factor (65.5 − 20)/65.5 = 0.6947, hook load 250,000 × 0.6947 =
/// 173,675 lb. The example rounds the factor to four digits; the exact factor gives
/// 173,664 lb, 0.006 % lower.
#[tokio::test]
async fn the_published_vertical_hook_load_example_in_field_units() {
    let app = spawn_app().await;
    // 65.5 ppg in lb/ft³ (7.480519 gal/ft³).
    let steel = 65.5 * 7.480_519;
    let pipe = |name: &str, length: f64, kind: &str| {
        json!({"name": name, "type": kind, "od": 5.0, "id": 4.276, "length": length,
               "linear_mass": 25.0, "density": steel})
    };
    let case = json!({
        "units": "field",
        "string": [pipe("AOT", 5.0, "aot"), pipe("DP", 9995.0, "pipe")],
        "aot": {"spring_rate": 35000.0, "pump_open_area": 15.5, "pressure_drop": 850.0, "frequency": 19.0},
        "well": {"friction_factor": 0.25, "mud_density": 20.0, "inclination": 0.0,
                 "viscous_damping": 2.0, "normal_force": "soft_string"}
    });
    let body = app.ok("/v1/response", &case).await;
    let hook = num(&body["well"]["hook_load"]);
    let exact = 250_000.0 * (65.5 - 20.0) / 65.5;
    assert!(
        (hook - exact).abs() <= 1e-6 * exact,
        "hook load {hook} lbf vs {exact}"
    );
    assert!(
        (hook - 173_675.0).abs() <= 1e-4 * 173_675.0,
        "hook load {hook} lbf vs the published 173,675"
    );
}

#[tokio::test]
async fn a_horizontal_string_drags_mu_times_its_buoyed_weight() {
    let app = spawn_app().await;
    let (w, mu) = (buoyed(), 0.25);
    for model in ["inclination", "soft_string"] {
        for (op, sign) in [("tripping_out", 1.0), ("sliding", -1.0)] {
            let mut case = simple(90.0, mu);
            case["well"]["normal_force"] = json!(model);
            case["well"]["operation"] = json!(op);
            let body = app.ok("/v1/response", &case).await;
            let well = &body["well"];
            let drag = mu * w * 3000.0;
            assert!(
                (num(&well["hook_load"]) - sign * drag).abs() <= 1e-9 * drag,
                "{model} {op}: {well}"
            );
            assert!((num(&well["friction_drag"]) - drag).abs() <= 1e-9 * drag);
            assert!(num(&well["free_weight"]).abs() <= 1e-6 * drag);
            assert!((num(&well["max_normal_force"]) - w).abs() <= 1e-9 * w);
        }
    }
}

#[tokio::test]
async fn in_a_build_section_the_soft_string_changes_the_normal_force_and_the_damping() {
    let app = spawn_app().await;
    let mut base = app.example("aot3-baseline").await;
    base["well"]["survey"] = build_survey();
    base["well"]["mud_density"] = json!(1200.0);
    let incl = app.ok("/v1/response", &base).await;
    let mut slide = base.clone();
    slide["well"]["normal_force"] = json!("soft_string");
    let slide = app.ok("/v1/response", &slide).await;
    let mut pull = base.clone();
    pull["well"]["normal_force"] = json!("soft_string");
    pull["well"]["operation"] = json!("tripping_out");
    let pull = app.ok("/v1/response", &pull).await;
    let q = |b: &Value| num(&station_near(b, 1580.0)["normal_force"]);
    assert!(q(&slide) > 1.05 * q(&incl) && q(&pull) < 0.95 * q(&incl));
    // Sliding presses the build harder (more Coulomb damping: less vibration gets through
    // into the string above it); pulling out lifts it (more gets through).
    let envelope = |b: &Value| {
        b["stations"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|s| num(&s["distance_from_bit"]) >= 2100.0)
            .map(|s| num(&s["displacement"]))
            .fold(0.0, f64::max)
    };
    let (e0, e1, e2) = (envelope(&incl), envelope(&slide), envelope(&pull));
    assert!(e1 < 0.95 * e0 && e2 > 1.02 * e0, "{e0} {e1} {e2}");
    // The same static string in both models (same WOB and operation).
    assert_eq!(incl["well"]["hook_load"], slide["well"]["hook_load"]);
    assert!(num(&pull["well"]["hook_load"]) > num(&incl["well"]["hook_load"]));
}

#[tokio::test]
async fn the_aot_raises_the_weight_on_bit_and_without_friction_changes_nothing() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline").await;
    case["well"]["survey"] = build_survey();
    case["well"]["mud_density"] = json!(1200.0);
    case["transfer"] = json!({"slack_off": 150e3, "slide_velocity": 30.0 / 3600.0});
    for model in ["inclination", "soft_string"] {
        case["well"]["normal_force"] = json!(model);
        let body = app.ok("/v1/response", &case).await;
        let t = &body["weight_transfer"];
        let (a, b) = (num(&t["wob_without_aot"]), num(&t["wob_with_aot"]));
        println!("{model}: WOB {a:.0} N without the AOT, {b:.0} N with it: {t}");
        assert!(b >= a && b > a + 10e3, "{t}");
        assert!((num(&t["gain"]) - (b - a)).abs() < 1e-6);
        assert!(b <= 150e3 + 1e-6);
        assert!((num(&t["hook_load"]) - (num(&t["free_weight"]) - 150e3)).abs() < 1e-6);
        assert!(num(&t["reduced_friction_length"]) > 0.0);
        assert_eq!(num(&t["friction_factor"]).to_bits(), 0.2f64.to_bits());
        assert_eq!(body["inputs"]["transfer"]["friction_factor"], json!(0.2));
    }
    // μ = 0 in the transfer: all the slack-off reaches the bit either way.
    let mut free = case.clone();
    free["transfer"]["friction_factor"] = json!(0.0);
    let t = app.ok("/v1/response", &free).await["weight_transfer"].clone();
    assert_eq!(t["wob_with_aot"], t["wob_without_aot"]);
    assert!((num(&t["wob_with_aot"]) - 150e3).abs() < 1e-6);
    // μ = 0 in the well (damped by viscosity alone): the same.
    let mut free = case.clone();
    free["well"]["friction_factor"] = json!(0.0);
    free["well"]["viscous_damping"] = json!(200.0);
    let t = app.ok("/v1/response", &free).await["weight_transfer"].clone();
    assert_eq!(t["wob_with_aot"], t["wob_without_aot"]);
    assert_eq!(num(&t["gain"]).to_bits(), 0f64.to_bits());
}

#[tokio::test]
async fn placement_ranked_by_delivered_wob_returns_the_argmax() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline").await;
    case["well"]["survey"] = build_survey();
    case["well"]["mud_density"] = json!(1200.0);
    case["well"]["normal_force"] = json!("soft_string");
    case["scan"] = json!({"positions": [100.0, 762.0, 1500.0, 2500.0, 3500.0]});
    // The default ranking, with no transfer: no WOB figures.
    let plain = app.ok("/v1/placement", &case).await;
    assert_eq!(plain["rank_by"], "effective_length");
    for c in plain["candidates"].as_array().unwrap() {
        assert!(c.get("delivered_wob").is_none());
        if c["feasible"] == true {
            assert_eq!(c["score"], c["effective_length"]);
        }
    }
    case["transfer"] = json!({"slack_off": 150e3, "slide_velocity": 30.0 / 3600.0});
    case["criteria"] = json!({"rank_by": "delivered_wob"});
    let body = app.ok("/v1/placement", &case).await;
    assert_eq!(body["rank_by"], "delivered_wob");
    let cands = body["candidates"].as_array().unwrap();
    let best = cands
        .iter()
        .filter(|c| c["feasible"] == true)
        .max_by(|a, b| num(&a["delivered_wob"]).total_cmp(&num(&b["delivered_wob"])))
        .unwrap();
    assert_eq!(body["best"]["position"], best["position"]);
    for c in cands.iter().filter(|c| c["feasible"] == true) {
        assert_eq!(c["score"], c["delivered_wob"]);
        assert!(num(&c["delivered_wob"]) >= num(&c["wob_without_aot"]));
    }
    assert!(body["best"]["stations"][0]["static_tension"].is_number());
    // The CSV carries the WOB columns and the score's unit.
    let csv = app
        .post_accept("/v1/placement", &case, "text/csv")
        .await
        .text()
        .await
        .unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.contains("score [N]")
            && header.contains("delivered_wob [N]")
            && header.contains("wob_without_aot [N]")
            && header.ends_with(",reason"),
        "{header}"
    );
    // The transfer alone does not change the default ranking.
    case["criteria"] = json!({});
    let with_t = app.ok("/v1/placement", &case).await;
    assert_eq!(with_t["best"]["position"], plain["best"]["position"]);
    for (a, b) in plain["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .zip(with_t["candidates"].as_array().unwrap())
    {
        assert_eq!(a["score"], b["score"]);
    }
}

#[tokio::test]
async fn field_units_round_trip() {
    let app = spawn_app().await;
    let wob_lbf = 9000.0;
    let si = {
        let mut c = simple(0.0, 0.3);
        c["well"]["weight_on_bit"] = json!(wob_lbf * LBF);
        c["transfer"] = json!({"slack_off": 20000.0 * LBF, "slide_velocity": 0.01 * FT});
        c["output"] = json!({"points": [1000.0]});
        c
    };
    let field = json!({
        "units": "field",
        "string": [
            {"name": "AOT", "type": "aot", "od": 5.0, "id": 0.108 / 0.0254, "length": 5.0 / FT},
            {"name": "DP", "od": 5.0, "id": 0.108 / 0.0254, "length": 2995.0 / FT}
        ],
        "aot": {"spring_rate": 6.12e6 / (LBF / 0.0254), "pump_open_area": 0.01 / 0.0254f64.powi(2),
                "pressure_drop": 5.86e6 / 6894.757293168, "frequency": 19.0},
        "well": {"friction_factor": 0.3, "mud_density": 1200.0 / 119.826427, "inclination": 0.0,
                 "viscous_damping": 100.0 / (LBF / (FT * FT)), "weight_on_bit": wob_lbf},
        "transfer": {"slack_off": 20000.0, "slide_velocity": 0.01},
        "output": {"points": [1000.0 / FT]}
    });
    let (a, b) = (
        app.ok("/v1/response", &si).await,
        app.ok("/v1/response", &field).await,
    );
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-9 * x.abs().max(y.abs()).max(1e-12);
    for k in ["hook_load", "free_weight", "weight_on_bit"] {
        assert!(
            close(num(&a["well"][k]) / LBF, num(&b["well"][k])),
            "{k}: {} vs {}",
            a["well"][k],
            b["well"][k]
        );
    }
    for k in [
        "wob_with_aot",
        "wob_without_aot",
        "slack_off",
        "free_weight",
    ] {
        let (x, y) = (
            num(&a["weight_transfer"][k]) / LBF,
            num(&b["weight_transfer"][k]),
        );
        assert!((x - y).abs() <= 1e-6 * x.abs().max(1.0), "{k}: {x} vs {y}");
    }
    assert!(close(
        num(&a["weight_transfer"]["slide_velocity"]) / FT,
        num(&b["weight_transfer"]["slide_velocity"])
    ));
    let sa = station_near(&a, 1000.0);
    let sb = station_near(&b, 1000.0 / FT);
    assert!(close(
        num(&sa["static_tension"]) / LBF,
        num(&sb["static_tension"])
    ));
    // The echo gives back what was sent.
    assert!(close(num(&b["inputs"]["well"]["weight_on_bit"]), wob_lbf));
    assert!(close(num(&b["inputs"]["transfer"]["slack_off"]), 20000.0));
    // Normal force per length: lbf/ft.
    let mut inc = field.clone();
    inc["well"]["inclination"] = json!(90.0);
    let mut inc_si = si.clone();
    inc_si["well"]["inclination"] = json!(90.0);
    let (a, b) = (
        app.ok("/v1/response", &inc_si).await,
        app.ok("/v1/response", &inc).await,
    );
    let (qa, qb) = (
        num(&station_near(&a, 1000.0)["normal_force"]),
        num(&station_near(&b, 1000.0 / FT)["normal_force"]),
    );
    assert!(close(qa / (LBF / FT), qb), "{qa} N/m vs {qb} lbf/ft");
    assert!((qa - buoyed()).abs() < 1e-9 * qa);
}

#[tokio::test]
async fn bad_well_and_transfer_fields_are_named() {
    let app = spawn_app().await;
    let base = app.example("aot3-baseline").await;
    // Negative weight on bit and a bad slide: every pointer at once.
    let mut c = base.clone();
    c["well"]["weight_on_bit"] = json!(-5.0);
    c["transfer"] = json!({"slack_off": -1.0, "slide_velocity": 0.0, "friction_factor": -0.2});
    let (status, _, p) = problem(app.post_json("/v1/response", &c).await).await;
    assert_eq!(status, 422);
    for want in [
        "/well/weight_on_bit",
        "/transfer/slack_off",
        "/transfer/slide_velocity",
        "/transfer/friction_factor",
    ] {
        assert!(p.iter().any(|x| x == want), "{want} not in {p:?}");
    }
    for (field, value, pointer) in [
        ("operation", json!("drilling"), "/well/operation"),
        ("normal_force", json!("johancsik"), "/well/normal_force"),
        ("weight_on_bit", json!("heavy"), "/well/weight_on_bit"),
    ] {
        let mut c = base.clone();
        c["well"][field] = value;
        let (status, _, p) = problem(app.post_json("/v1/response", &c).await).await;
        assert_eq!(status, 422, "{field}");
        assert_eq!(p, [pointer]);
    }
    let mut c = base.clone();
    c["transfer"] = json!({"slack_off": 1e5});
    let (status, _, p) = problem(app.post_json("/v1/response", &c).await).await;
    assert_eq!(
        (status, p),
        (422, vec!["/transfer/slide_velocity".to_string()])
    );
    // The paper model has no amplitudes along the string to transfer weight with.
    let mut c = app.example("aot3-paper").await;
    c["transfer"] = json!({"slack_off": 1e5, "slide_velocity": 0.01});
    let (status, _, p) = problem(app.post_json("/v1/response", &c).await).await;
    assert_eq!((status, p), (422, vec!["/transfer".to_string()]));
    // Placement: ranking by delivered WOB needs a slide; a bad slide is named.
    let mut c = base.clone();
    c["scan"] = json!({"positions": [762.0]});
    c["criteria"] = json!({"rank_by": "delivered_wob"});
    let (status, _, p) = problem(app.post_json("/v1/placement", &c).await).await;
    assert_eq!((status, p), (422, vec!["/criteria/rank_by".to_string()]));
    c["transfer"] = json!({"slack_off": 1e5, "slide_velocity": -1.0});
    let (status, _, p) = problem(app.post_json("/v1/placement", &c).await).await;
    assert_eq!(
        (status, p),
        (422, vec!["/transfer/slide_velocity".to_string()])
    );
    c["criteria"] = json!({"rank_by": "wob"});
    let (status, _, p) = problem(app.post_json("/v1/placement", &c).await).await;
    assert_eq!((status, p), (422, vec!["/criteria/rank_by".to_string()]));
}

#[tokio::test]
async fn modes_and_sweeps_take_the_soft_string_model() {
    let app = spawn_app().await;
    let mut base = app.example("aot3-baseline").await;
    base["well"]["survey"] = build_survey();
    base["well"]["mud_density"] = json!(1200.0);
    let mut soft = base.clone();
    soft["well"]["normal_force"] = json!("soft_string");
    soft["well"]["weight_on_bit"] = json!(30e3);
    // Undamped modes do not see the normal force: the same frequencies.
    let modes = |c: &Value| {
        let mut c = c.clone();
        c["max_frequency"] = json!(40.0);
        c
    };
    let (a, b) = (
        app.ok("/v1/modes", &modes(&base)).await,
        app.ok("/v1/modes", &modes(&soft)).await,
    );
    assert_eq!(a["natural_frequencies"], b["natural_frequencies"]);
    // A sweep runs the soft-string damping at every frequency: at the case's own
    // frequency it gives the response's amplitude.
    let tool = num(&app.ok("/v1/response", &soft).await["excitation"]["position"]);
    let mut sweep = soft.clone();
    sweep["sweep"] =
        json!({"from": 18.0, "to": 19.0, "step": 1.0, "pressure_law": {"type": "constant"}});
    sweep["observe"] = json!([tool + 500.0]);
    let s = app.ok("/v1/sweep", &sweep).await;
    let mut at = soft.clone();
    at["output"] = json!({"points": [tool + 500.0]});
    let r = app.ok("/v1/response", &at).await;
    let want = num(&station_near(&r, tool + 500.0)["displacement"]);
    let got = num(&s["points"][1]["displacement"][0]);
    assert!((got - want).abs() <= 1e-3 * want, "{got} vs {want}");
    let mut plain = sweep.clone();
    plain["well"] = base["well"].clone();
    let p = app.ok("/v1/sweep", &plain).await;
    assert_ne!(
        p["points"][1]["displacement"],
        s["points"][1]["displacement"]
    );
}
