//! `"model": {"type": "time_domain"}` through the API: true Coulomb friction integrated in
//! time, its comparison with the wave model, units, options, histories and renderings.

use serde_json::{Value, json};

use aosd::engine::time_domain::{self, TimeOptions};
use aosd::http::convert::CaseParts;

use crate::helpers::*;

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn arr(v: &Value) -> &Vec<Value> {
    v.as_array().unwrap_or_else(|| panic!("not an array: {v}"))
}

/// The station just up-hole of the tool.
fn tool_above(body: &Value) -> &Value {
    arr(&body["stations"])
        .iter()
        .find(|s| s["side"] == "above" && num(&s["distance_from_tool"]).abs() < 1e-9)
        .expect("tool station")
}

/// The baseline example (Table 3, AOT-3 at 19 Hz) in the time domain with the
/// comparison, at friction factor `mu`.
async fn baseline_compared(app: &TestApp, mu: f64) -> (Value, Value) {
    let mut case = app.example("aot3-baseline").await;
    case["well"]["friction_factor"] = json!(mu);
    case["model"] = json!({"type": "time_domain", "compare": true});
    let body = app.ok("/v1/response", &case).await;
    (case, body)
}

/// The engine's headline (module docs of `engine::time_domain`, test
/// `headline_baseline_wave_versus_time_domain`) through HTTP: `(|U|_td − |U|_wave)/δ`
/// at the tool (up-hole side) and at the bit, the largest difference and where, and the
/// length above the tool vibrating at ≥ 1 % δ in each model:
///
/// | μ   | tool    | bit     | largest               | ≥ 1 % δ: td / wave |
/// |-----|---------|---------|-----------------------|--------------------|
/// | 0.2 | −0.30 % | −0.09 % | +3.9 % (1765 m above) | 2055 m / 1725 m    |
/// | 0.5 | +0.48 % | +1.99 % | +5.7 % (875 m above)  | 1065 m / 855 m     |
///
/// The reply is also checked against the engine called directly on the same case
/// (identical numbers), and for internal consistency: difference = td − wave per
/// station, the comparison's time-domain amplitude is the station's displacement.
#[tokio::test]
async fn baseline_comparison_reproduces_the_engine_headline() {
    let app = spawn_app().await;
    struct Want {
        mu: f64,
        tool: f64,
        bit: f64,
        largest: f64,
        largest_at: f64,
        reach_td: f64,
        reach_wave: f64,
    }
    for w in [
        Want {
            mu: 0.2,
            tool: -0.0030,
            bit: -0.0007,
            largest: 0.039,
            largest_at: 1765.0,
            reach_td: 2055.0,
            reach_wave: 1725.0,
        },
        Want {
            mu: 0.5,
            tool: 0.0049,
            bit: 0.0199,
            largest: 0.057,
            largest_at: 875.0,
            reach_td: 1065.0,
            reach_wave: 855.0,
        },
    ] {
        let (case, body) = baseline_compared(&app, w.mu).await;
        assert_eq!(body["model"], "time_domain");
        let delta = num(&body["excitation"]["displacement"]);
        assert!((delta - 9.575e-3).abs() < 1e-6, "δ {delta}");
        let solver = &body["solver"];
        assert_eq!(solver["converged"], true, "μ {}: {solver}", w.mu);
        assert_eq!(solver["iterations"], solver["periods"]);
        assert_eq!(solver["size"], solver["elements"]);
        assert!(num(&solver["steady_change"]) < 1e-4);
        assert!(num(&solver["time_step"]) > 0.0);
        let energy = &solver["energy"];
        assert!(num(&energy["relative_mismatch"]).abs() < 1e-3, "{energy}");
        assert!(num(&energy["friction_dissipation"]) > 0.0);
        assert_eq!(energy["viscous_dissipation"], json!(0.0));

        let stations = arr(&body["stations"]);
        let cmp = &body["comparison"];
        let rows = arr(&cmp["stations"]);
        assert_eq!(rows.len(), stations.len());
        assert_eq!(cmp["wave_solver"]["converged"], true);
        for (st, row) in stations.iter().zip(rows) {
            assert_eq!(st["distance_from_bit"], row["distance_from_bit"]);
            assert_eq!(st["side"], row["side"]);
            let (td, wave) = (
                num(&row["time_domain_displacement"]),
                num(&row["wave_displacement"]),
            );
            assert!((td - num(&st["displacement"])).abs() <= 1e-15);
            assert!((num(&row["difference"]) - (td - wave)).abs() <= 1e-15);
            assert!((num(&row["relative_to_delta"]) - (td - wave) / delta).abs() < 1e-12);
            // Per-station time-domain extras, finite and sensible.
            let peak = num(&st["peak_displacement"]);
            assert!(peak >= 0.0 && num(&st["mean_displacement"]).is_finite());
            assert!(num(&st["peak_velocity"]) >= 0.0);
        }
        let rel = |s: &Value| num(&s["relative_to_delta"]);
        let tool = rows
            .iter()
            .find(|r| r["side"] == "above" && num(&r["distance_from_tool"]).abs() < 1e-9)
            .unwrap();
        let bit = &rows[0];
        assert_eq!(bit["distance_from_bit"], json!(0.0));
        let summary = &cmp["summary"];
        println!(
            "μ {}: tool {:+.3} % δ, bit {:+.3} % δ, largest {:+.3} % δ at {:.0} m above the tool; ≥ 1 % δ: td {:.0} m, wave {:.0} m; {} periods",
            w.mu,
            100.0 * rel(tool),
            100.0 * rel(bit),
            100.0 * num(&summary["largest_relative_to_delta"]),
            num(&summary["largest_at_distance_from_tool"]),
            num(&summary["vibrating_length_time_domain"]),
            num(&summary["vibrating_length_wave"]),
            solver["periods"]
        );
        assert!(
            (rel(tool) - w.tool).abs() < 5e-5,
            "μ {} tool {}",
            w.mu,
            rel(tool)
        );
        assert!(
            (rel(bit) - w.bit).abs() < 5e-5,
            "μ {} bit {}",
            w.mu,
            rel(bit)
        );
        assert!(
            (num(&summary["largest_relative_to_delta"]) - w.largest).abs() < 5e-4,
            "{summary}"
        );
        assert!((num(&summary["largest_at_distance_from_tool"]) - w.largest_at).abs() < 5.1);
        assert!((num(&summary["vibrating_length_time_domain"]) - w.reach_td).abs() < 5.1);
        assert!((num(&summary["vibrating_length_wave"]) - w.reach_wave).abs() < 5.1);
        assert!((num(&summary["threshold"]) - 0.01 * delta).abs() < 1e-15);
        // The largest is the largest.
        let worst = rows
            .iter()
            .map(|r| num(&r["difference"]).abs())
            .fold(0.0, f64::max);
        assert!((worst - num(&summary["largest_difference"]).abs()).abs() <= 1e-18);
        // Summary figures are the stations' first harmonic.
        assert_eq!(
            body["summary"]["tool_displacement"],
            tool_above(&body)["displacement"]
        );
        assert_eq!(
            body["summary"]["bit_displacement"],
            stations[0]["displacement"]
        );

        // The engine, called directly on the same case, gives the same numbers.
        let dto: aosd::http::dto::Case = serde_json::from_value(case.clone()).unwrap();
        let engine_case = CaseParts::from(&dto).to_spec().validate().unwrap();
        let td = time_domain::solve(&engine_case, &TimeOptions::default()).unwrap();
        let at_tool = td.probe(engine_case.aot.position, true).norm();
        let at_bit = td.probe(0.0, false).norm();
        assert!((at_tool - num(&tool_above(&body)["displacement"])).abs() < 1e-15);
        assert!((at_bit - num(&stations[0]["displacement"])).abs() < 1e-15);
        assert_eq!(td.periods as u64, solver["periods"].as_u64().unwrap());
    }
}

/// Every time-domain default is echoed in `inputs.model`, in the request's units.
#[tokio::test]
async fn time_options_defaults_are_echoed_in_both_unit_systems() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline").await;
    case["model"] = json!({"type": "time_domain"});
    let body = app.ok("/v1/response", &case).await;
    let m = &body["inputs"]["model"];
    assert_eq!(m["type"], "time_domain");
    assert_eq!(m["element_length"], json!(1.0));
    assert_eq!(m["cfl"], json!(0.9));
    assert_eq!(m["max_periods"], 400);
    assert_eq!(m["steady_tolerance"], json!(1e-4));
    assert_eq!(m["history_at"], json!([]));
    assert_eq!(m["compare"], false);
    assert_eq!(m["excitation"], "displacement");
    assert_eq!(m["damping"], "self_consistent");
    assert!(body.get("comparison").is_none() && body.get("histories").is_none());
    // Field: 1 m is 3.2808 ft.
    let mut field = app.example("aot3-baseline-field").await;
    field["model"] = json!({"type": "time_domain", "history_at": [3000.0]});
    let fb = app.ok("/v1/response", &field).await;
    let m = &fb["inputs"]["model"];
    assert!(
        (num(&m["element_length"]) - 1.0 / 0.3048).abs() < 1e-9,
        "{m}"
    );
    assert!(
        (num(&arr(&m["history_at"])[0]) - 3000.0).abs() < 1e-9,
        "{m}"
    );
    assert_eq!(fb["units"], "field");
}

/// A request in field units gives the same physics as the same request in SI: every
/// length, diameter, stiffness, area and pressure converted exactly, stations and
/// histories at the same places; displacements (in), velocities (ft/s), forces (lbf),
/// energies (ft·lbf) and distances (ft) convert back.
#[tokio::test]
async fn field_units_give_the_same_physics_as_si() {
    const FT: f64 = 0.3048;
    const IN: f64 = 0.0254;
    const LBF: f64 = 4.448_221_615_260_5;
    const PSI: f64 = 6_894.757_293_168;
    let app = spawn_app().await;
    let (od, id) = (0.127, 0.109);
    let (bha_od, bha_id) = (0.171, 0.071);
    let points = [0.0, 50.0, 200.0, 400.0, 599.0];
    let history = [30.5, 300.0];
    let si = json!({
        "units": "si",
        "string": [
            {"name": "BHA", "od": bha_od, "id": bha_id, "length": 30.0},
            {"name": "AOT", "type": "aot", "od": bha_od, "id": bha_id, "length": 1.0},
            {"name": "DP", "od": od, "id": id, "length": 569.0}
        ],
        "aot": {"spring_rate": 6.12e6, "pump_open_area": 0.01, "pressure_drop": 5.86e6, "frequency": 19.0},
        "well": {"friction_factor": 0.3, "viscous_damping": 20.0},
        "model": {"type": "time_domain", "compare": true, "history_at": history},
        "output": {"points": points}
    });
    let field = json!({
        "units": "field",
        "string": [
            {"name": "BHA", "od": bha_od / IN, "id": bha_id / IN, "length": 30.0 / FT},
            {"name": "AOT", "type": "aot", "od": bha_od / IN, "id": bha_id / IN, "length": 1.0 / FT},
            {"name": "DP", "od": od / IN, "id": id / IN, "length": 569.0 / FT}
        ],
        "aot": {"spring_rate": 6.12e6 / (LBF / IN), "pump_open_area": 0.01 / (IN * IN),
                "pressure_drop": 5.86e6 / PSI, "frequency": 19.0},
        "well": {"friction_factor": 0.3, "viscous_damping": 20.0 / (LBF / FT / FT)},
        "model": {"type": "time_domain", "compare": true,
                  "history_at": history.iter().map(|x| x / FT).collect::<Vec<_>>()},
        "output": {"points": points.iter().map(|x| x / FT).collect::<Vec<_>>()}
    });
    let a = app.ok("/v1/response", &si).await;
    let b = app.ok("/v1/response", &field).await;
    let delta = num(&a["excitation"]["displacement"]);
    assert!((num(&b["excitation"]["displacement"]) * IN - delta).abs() < 1e-9 * delta);
    let (sa, sb) = (arr(&a["stations"]), arr(&b["stations"]));
    assert_eq!(sa.len(), sb.len());
    let close = |x: f64, y: f64, scale: f64, what: &str| {
        assert!((x - y).abs() <= 1e-4 * scale, "{what}: {x} vs {y}");
    };
    let vel = 2.0 * std::f64::consts::PI * 19.0 * delta;
    for (x, y) in sa.iter().zip(sb) {
        close(
            num(&x["distance_from_bit"]),
            num(&y["distance_from_bit"]) * FT,
            1.0,
            "s",
        );
        for key in ["displacement", "peak_displacement", "mean_displacement"] {
            close(num(&x[key]), num(&y[key]) * IN, delta, key);
        }
        close(
            num(&x["peak_velocity"]),
            num(&y["peak_velocity"]) * FT,
            vel,
            "peak_velocity",
        );
        let force_scale = 6.12e6 * delta;
        close(
            num(&x["axial_force"]),
            num(&y["axial_force"]) * LBF,
            force_scale,
            "axial_force",
        );
    }
    let (ca, cb) = (
        arr(&a["comparison"]["stations"]),
        arr(&b["comparison"]["stations"]),
    );
    for (x, y) in ca.iter().zip(cb) {
        close(
            num(&x["difference"]),
            num(&y["difference"]) * IN,
            delta,
            "difference",
        );
        close(
            num(&x["relative_to_delta"]),
            num(&y["relative_to_delta"]),
            1.0,
            "relative",
        );
    }
    let (ea, eb) = (&a["solver"]["energy"], &b["solver"]["energy"]);
    let work = num(&ea["excitation_work"]);
    close(work, num(&eb["excitation_work"]) * FT * LBF, work, "work");
    let (ha, hb) = (arr(&a["histories"]), arr(&b["histories"]));
    assert_eq!(ha.len(), 2);
    for (x, y) in ha.iter().zip(hb) {
        close(
            num(&x["distance_from_bit"]),
            num(&y["distance_from_bit"]) * FT,
            1.0,
            "h s",
        );
        for (p, q) in arr(&x["displacement"]).iter().zip(arr(&y["displacement"])) {
            close(num(p), num(q) * IN, delta, "history");
        }
        assert_eq!(x["time"], y["time"]);
    }
}

/// Bad time options give 422 naming the fields of `model` (not the engine's `/time/...`),
/// all at once; time options without `time_domain` are refused; `time_domain` is refused
/// by sweep and placement (`/model/type`) and accepted by modes (the same undamped modes).
#[tokio::test]
async fn bad_time_options_are_named_under_model() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline").await;
    case["model"] = json!({
        "type": "time_domain", "element_length": 0.0, "cfl": 1.5, "max_periods": 0,
        "steady_tolerance": 0.0, "history_at": [-1.0, 100.0, 1e6]
    });
    let (status, body, pointers) = problem(app.post_json("/v1/response", &case).await).await;
    assert_eq!(status, 422, "{body}");
    assert_eq!(
        pointers,
        [
            "/model/element_length",
            "/model/cfl",
            "/model/max_periods",
            "/model/steady_tolerance",
            "/model/history_at/0",
            "/model/history_at/2"
        ],
        "{body}"
    );
    // The work bound names max_periods.
    case["model"] = json!({"type": "time_domain", "element_length": 0.5});
    let (status, body, pointers) = problem(app.post_json("/v1/response", &case).await).await;
    assert_eq!(
        (status, pointers),
        (422, vec!["/model/max_periods".to_string()]),
        "{body}"
    );
    // Time options with the wave model.
    case["model"] = json!({"type": "wave", "cfl": 0.5, "compare": true});
    let (status, body, pointers) = problem(app.post_json("/v1/response", &case).await).await;
    assert_eq!(status, 422, "{body}");
    assert_eq!(pointers, ["/model/cfl", "/model/compare"]);
    // No damping at all: no steady state to reach.
    case["model"] = json!({"type": "time_domain"});
    case["well"]["friction_factor"] = json!(0.0);
    let (status, body, _) = problem(app.post_json("/v1/response", &case).await).await;
    assert_eq!(status, 422, "{body}");
    assert!(
        body["detail"].as_str().unwrap().contains("no damping"),
        "{body}"
    );
    case["well"]["friction_factor"] = json!(0.2);
    // Sweep and placement refuse the model, naming /model/type.
    let mut sweep = case.clone();
    sweep["sweep"] = json!({"from": 10.0, "to": 12.0, "step": 1.0});
    sweep["observe"] = json!([917.2]);
    let (status, body, pointers) = problem(app.post_json("/v1/sweep", &sweep).await).await;
    assert_eq!(
        (status, pointers),
        (422, vec!["/model/type".to_string()]),
        "{body}"
    );
    let mut placement = case.clone();
    placement["scan"] = json!({"positions": [500.0, 900.0]});
    let (status, body, pointers) = problem(app.post_json("/v1/placement", &placement).await).await;
    assert_eq!(
        (status, pointers),
        (422, vec!["/model/type".to_string()]),
        "{body}"
    );
    // Modes accept it and give the wave model's modes.
    let mut modes = case.clone();
    modes["max_frequency"] = json!(5.0);
    let td_modes = app.ok("/v1/modes", &modes).await;
    modes["model"] = json!({"type": "wave"});
    let wave_modes = app.ok("/v1/modes", &modes).await;
    assert_eq!(
        td_modes["natural_frequencies"],
        wave_modes["natural_frequencies"]
    );
}

/// Histories at the requested stations (request units): 64 samples over the last
/// period from phase 0, and their own first harmonic is the station's amplitude.
#[tokio::test]
async fn histories_are_returned_at_the_requested_stations() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline").await;
    // Table 3: the middle of AOT-3 (the default excitation point).
    let start: f64 = [0.26, 7.71, 0.96, 0.91, 18.29, 2.13, 0.91, 731.52]
        .iter()
        .sum();
    let tool = start + 4.27 / 2.0;
    let at = [0.0, tool, 1500.0];
    case["model"] = json!({"type": "time_domain", "history_at": at});
    case["output"] = json!({"points": at});
    let body = app.ok("/v1/response", &case).await;
    let hist = arr(&body["histories"]);
    assert_eq!(hist.len(), 3);
    let f = num(&body["excitation"]["frequency"]);
    let period = 1.0 / f;
    let w = 2.0 * std::f64::consts::PI * f;
    let position = num(&body["excitation"]["position"]);
    for (h, &s) in hist.iter().zip(&at) {
        assert!((num(&h["distance_from_bit"]) - s).abs() < 1e-9);
        let (t, u) = (arr(&h["time"]), arr(&h["displacement"]));
        assert_eq!((t.len(), u.len()), (64, 64));
        assert_eq!(t[0], json!(0.0));
        assert!((num(&t[63]) - period * 63.0 / 64.0).abs() < 1e-9);
        let (mut re, mut im) = (0.0, 0.0);
        for (ti, ui) in t.iter().zip(u) {
            re += num(ui) * (w * num(ti)).cos();
            im -= num(ui) * (w * num(ti)).sin();
        }
        let amp = 2.0 / 64.0 * (re * re + im * im).sqrt();
        let on_tool = (s - position).abs() < 1e-9;
        assert_eq!(h.get("side").is_some(), on_tool, "{h}");
        let station = arr(&body["stations"])
            .iter()
            .find(|st| {
                (num(&st["distance_from_bit"]) - s).abs() < 1e-9
                    && (!on_tool || st["side"] == "above")
            })
            .unwrap();
        let want = num(&station["displacement"]);
        assert!(
            (amp - want).abs() < 1e-3 * want.max(1e-6),
            "s {s}: {amp} vs {want}"
        );
    }
}

/// Frictionless with viscous damping (linear): the time domain equals the wave model
/// within 0.5 % of the peak amplitude at every station, phasors compared (amplitude and
/// phase), through the API; the axial force amplitude too (measured 0.01 % of its peak); the comparison says
/// the same.
#[tokio::test]
async fn frictionless_viscous_case_equals_the_wave_model() {
    let app = spawn_app().await;
    let (od, id) = (0.127, 0.109);
    let mut case = json!({
        "string": [
            {"name": "DP below", "od": od, "id": id, "length": 100.0},
            {"name": "AOT", "type": "aot", "od": 0.171, "id": 0.071, "length": 2.0},
            {"name": "DP above", "od": od, "id": id, "length": 698.0}
        ],
        "aot": {"spring_rate": 6.12e6, "pump_open_area": 0.01, "pressure_drop": 5.86e6, "frequency": 19.0},
        "well": {"friction_factor": 0.0, "viscous_damping": 300.0},
        "ends": {"bit": {"type": "spring", "stiffness": 2e7}, "top": {"type": "fixed"}},
        "model": {"type": "wave"},
        "output": {"spacing": 5.0}
    });
    let wave = app.ok("/v1/response", &case).await;
    case["model"] = json!({"type": "time_domain", "compare": true});
    let td = app.ok("/v1/response", &case).await;
    assert_eq!(td["solver"]["converged"], true);
    let phasor = |s: &Value| {
        let (a, p) = (num(&s["displacement"]), num(&s["phase"]).to_radians());
        (a * p.cos(), a * p.sin())
    };
    let (sw, st) = (arr(&wave["stations"]), arr(&td["stations"]));
    assert_eq!(sw.len(), st.len());
    let peak = sw
        .iter()
        .map(|s| num(&s["displacement"]))
        .fold(0.0, f64::max);
    let npeak = sw
        .iter()
        .map(|s| num(&s["axial_force"]))
        .fold(0.0, f64::max);
    let (mut worst, mut worst_n): (f64, f64) = (0.0, 0.0);
    for (a, b) in sw.iter().zip(st) {
        assert_eq!(a["distance_from_bit"], b["distance_from_bit"]);
        let ((xa, ya), (xb, yb)) = (phasor(a), phasor(b));
        worst = worst.max(((xa - xb).powi(2) + (ya - yb).powi(2)).sqrt() / peak);
        let dn = (num(&a["axial_force"]) - num(&b["axial_force"])).abs();
        worst_n = worst_n.max(dn / npeak);
    }
    println!(
        "frictionless, viscous: max |U_td − U_wave| = {:.3} % of the peak, max ||N_td| − |N_wave|| = {:.3} % of the peak",
        100.0 * worst,
        100.0 * worst_n
    );
    assert!(worst_n < 0.005, "{worst_n}");
    assert!(worst < 0.005, "{worst}");
    let largest = num(&td["comparison"]["summary"]["largest_difference"]).abs();
    assert!(largest < 0.005 * peak, "{largest} vs {peak}");
    let e = &td["solver"]["energy"];
    assert!(num(&e["viscous_dissipation"]) > 0.0 && num(&e["friction_dissipation"]) == 0.0);
    assert!(num(&e["relative_mismatch"]).abs() < 2e-3, "{e}");
}

/// Running out of periods is a 200 with a warning carrying the numbers, not an error;
/// nothing non-finite in the reply.
#[tokio::test]
async fn exhausted_budget_is_a_warning() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline").await;
    case["model"] = json!({"type": "time_domain", "max_periods": 12});
    let res = app.post_json("/v1/response", &case).await;
    assert_eq!(res.status(), 200);
    let text = res.text().await.unwrap();
    assert!(
        !text.contains("NaN") && !text.contains("null"),
        "non-finite in the reply"
    );
    let body: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(body["solver"]["converged"], false);
    assert_eq!(body["solver"]["periods"], 12);
    let warning = arr(&body["warnings"])
        .iter()
        .map(|w| w.as_str().unwrap())
        .find(|w| w.starts_with("non-convergence"))
        .expect("a non-convergence warning");
    assert!(warning.contains("max_periods = 12"), "{warning}");
    let change = num(&body["solver"]["steady_change"]);
    assert!(change > 1e-4, "{change}");
    assert!(
        warning.contains(&format!("{change:.3e}")),
        "{warning} vs {change:e}"
    );
    // Too few periods to measure a change at all: still 200, the change is absent.
    case["model"] = json!({"type": "time_domain", "max_periods": 3});
    let body = app.ok("/v1/response", &case).await;
    assert_eq!(body["solver"]["converged"], false);
    assert!(
        body["solver"].get("steady_change").is_none(),
        "{}",
        body["solver"]
    );
    assert!(num(&body["solver"]["residual"]).is_finite());
}

/// CSV keeps the wave model's columns and adds the time-domain ones (and the comparison's);
/// SVG plots the profile (with the wave model dashed in comparison mode); a repeated
/// request is answered identically (reply cache).
#[tokio::test]
async fn csv_and_svg_render_time_domain_replies() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline-field").await;
    case["model"] = json!({"type": "time_domain", "compare": true});
    let json_body = app.ok("/v1/response", &case).await;
    let res = app.post_accept("/v1/response", &case, "text/csv").await;
    assert_eq!(res.status(), 200);
    assert!(
        res.headers()["content-type"]
            .to_str()
            .unwrap()
            .starts_with("text/csv")
    );
    let csv = res.text().await.unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), arr(&json_body["stations"]).len() + 1);
    let header: Vec<&str> = lines[0].split(',').collect();
    assert_eq!(header[0], "distance_from_bit [ft]");
    assert_eq!(header[4], "displacement [in]");
    for col in [
        "peak_displacement [in]",
        "mean_displacement [in]",
        "peak_velocity [ft/s]",
        "wave_displacement [in]",
        "difference [in]",
    ] {
        assert!(header.contains(&col), "{col} missing from {header:?}");
    }
    let svg_res = app
        .post_accept("/v1/response", &case, "image/svg+xml")
        .await;
    assert_eq!(svg_res.status(), 200);
    let svg = svg_res.text().await.unwrap();
    assert!(svg.contains("<svg") && svg.trim_end().ends_with("</svg>"));
    assert!(
        svg.contains("time domain") && svg.contains("wave model"),
        "no legend"
    );
    let again = app.ok("/v1/response", &case).await;
    assert_eq!(again, json_body);
}

/// The engine's own check, step convergence, as the issue states it: cfl 0.9 against
/// 0.45 on the baseline at μ = 0.2 changes no station's first harmonic by more than
/// 0.15 % δ (measured 0.08 % δ in `mesh_and_time_step_convergence`), here through the API.
#[tokio::test]
async fn halving_the_time_step_changes_little() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline").await;
    case["model"] = json!({"type": "time_domain", "max_periods": 150});
    let a = app.ok("/v1/response", &case).await;
    case["model"]["cfl"] = json!(0.45);
    let b = app.ok("/v1/response", &case).await;
    assert_eq!(arr(&b["stations"]).len(), arr(&a["stations"]).len());
    assert!(num(&b["solver"]["time_step"]) < 0.6 * num(&a["solver"]["time_step"]));
    let delta = num(&a["excitation"]["displacement"]);
    let worst = arr(&a["stations"])
        .iter()
        .zip(arr(&b["stations"]))
        .map(|(x, y)| {
            let (ax, px) = (num(&x["displacement"]), num(&x["phase"]).to_radians());
            let (ay, py) = (num(&y["displacement"]), num(&y["phase"]).to_radians());
            ((ax * px.cos() - ay * py.cos()).powi(2) + (ax * px.sin() - ay * py.sin()).powi(2))
                .sqrt()
        })
        .fold(0.0, f64::max)
        / delta;
    println!("cfl 0.9 → 0.45: {:.3e} δ", worst);
    assert!(worst < 0.0015, "{worst}");
}
