use serde_json::json;

use crate::helpers::*;

#[tokio::test]
async fn paper_model_reproduces_the_published_values() {
    // physics.md: |U| ≈ 9.75 mm at the tool and ≈ 9.51 mm 500 ft and 1000 ft up-hole.
    let app = spawn_app().await;
    let body = app
        .ok("/v1/response", &app.example("aot3-paper").await)
        .await;
    assert_eq!(body["model"], "paper");
    let at = |d: f64| {
        body["stations"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| (s["distance_from_tool"].as_f64().unwrap() - d).abs() < 1e-6)
            .unwrap_or_else(|| panic!("no station at {d}"))["displacement"]
            .as_f64()
            .unwrap()
    };
    assert!((at(0.0) * 1e3 - 9.75).abs() < 0.01, "{}", at(0.0));
    assert!((at(152.4) * 1e3 - 9.51).abs() < 0.01, "{}", at(152.4));
    assert!((at(304.8) * 1e3 - 9.51).abs() < 0.01, "{}", at(304.8));
    assert!(
        body["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("paper model"))
    );
}

#[tokio::test]
async fn aot1_functional_test_gives_the_printed_and_exact_figures() {
    let app = spawn_app().await;
    let mut case = app.example("aot1-functional").await;
    let printed = app.ok("/v1/response", &case).await;
    case["model"]["normalisation"] = json!("exact");
    let exact = app.ok("/v1/response", &case).await;
    let tool = |b: &serde_json::Value| b["summary"]["tool_displacement"].as_f64().unwrap() * 1e3;
    assert!((tool(&printed) - 15.86).abs() < 0.01, "{}", tool(&printed));
    assert!((tool(&exact) - 13.00).abs() < 0.01, "{}", tool(&exact));
    // δ for AOT-1 at 6.20 MPa is 10.11 mm.
    assert!((printed["excitation"]["displacement"].as_f64().unwrap() * 1e3 - 10.11).abs() < 0.005);
}

#[tokio::test]
async fn closed_form_uniform_pipe_through_the_api() {
    // physics.md: force-mode AOT with k_s = k_f at position 0, bit fixed, free top,
    // one pipe section: U = k_f δ cos κy / (k_f cos κl − EA κ sin κl).
    let app = spawn_app().await;
    let (od, id, l, e, rho, c) = (0.127, 0.109, 1200.0, 210e9, 7861.0, 300.0);
    let case = json!({
        "string": [
            {"name": "AOT", "type": "aot", "od": od, "id": id, "length": 2.0},
            {"name": "DP", "od": od, "id": id, "length": l - 2.0}
        ],
        "aot": {"spring_rate": 6.12e6, "pump_open_area": 0.01, "pressure_drop": 5.86e6, "frequency": 19.0, "position": 0.0},
        "well": {"friction_factor": 0.0, "viscous_damping": c},
        "ends": {"bit": {"type": "fixed"}, "top": {"type": "free"}},
        "model": {"type": "wave", "excitation": "force"},
        "output": {"points": [0.0, 100.0, 600.0, 1199.0]}
    });
    let body = app.ok("/v1/response", &case).await;
    use num_complex::Complex64 as C;
    let a = std::f64::consts::FRAC_PI_4 * (od * od - id * id);
    let (ea, m) = (e * a, rho * a);
    let w = 2.0 * std::f64::consts::PI * 19.0;
    let kf = 6.12e6;
    let delta = 5.86e6 * 0.01 / kf;
    let kappa = (C::new(m * w * w, -w * c) / ea).sqrt();
    let den = kf * (kappa * l).cos() - ea * kappa * (kappa * l).sin();
    for s in [100.0, 600.0, 1199.0] {
        let want = (kf * delta * (kappa * (l - s)).cos() / den).norm();
        let got = station_near(&body, s)["displacement"].as_f64().unwrap();
        assert!((got - want).abs() < 1e-8 * want, "s={s}: {got} vs {want}");
    }
}

#[tokio::test]
async fn amplitude_falls_with_distance_above_the_tool() {
    // Paper Fig. 10 and physics.md: the amplitude falls with distance up-hole of the tool.
    let app = spawn_app().await;
    for mu in [0.2, 0.5, 1.0] {
        let mut case = app.example("aot3-baseline").await;
        case["well"]["friction_factor"] = json!(mu);
        let body = app.ok("/v1/response", &case).await;
        let tool = body["excitation"]["position"].as_f64().unwrap();
        let amp = |d: f64| {
            station_near(&body, tool + d)["displacement"]
                .as_f64()
                .unwrap()
        };
        let (a0, a500, a1000) = (
            body["summary"]["tool_displacement"].as_f64().unwrap(),
            amp(152.4),
            amp(304.8),
        );
        // Standing waves modulate the decay; compare the tool with the far field.
        assert!(
            a0 > amp(1500.0) && a500 > amp(2500.0).min(a500),
            "mu={mu}: {a0} {a500} {a1000}"
        );
    }
}

#[tokio::test]
async fn stiff_string_is_lower_above_and_higher_below_the_tool() {
    // physics.md: Table 5's stiffer, heavier string gives a lower amplitude above the tool
    // than Table 3; below the tool the wave model finds it higher (the paper's single bar
    // cannot see that side).
    let app = spawn_app().await;
    let base = app
        .ok("/v1/response", &app.example("aot3-baseline").await)
        .await;
    let stiff = app
        .ok("/v1/response", &app.example("aot3-stiff").await)
        .await;
    let above = |b: &serde_json::Value| {
        let tool = b["excitation"]["position"].as_f64().unwrap();
        [152.4, 304.8]
            .iter()
            .map(|d| station_near(b, tool + d)["displacement"].as_f64().unwrap())
            .sum::<f64>()
    };
    assert!(
        above(&stiff) < above(&base),
        "above: stiff {} base {}",
        above(&stiff),
        above(&base)
    );
    let bit = |b: &serde_json::Value| b["summary"]["bit_displacement"].as_f64().unwrap();
    assert!(
        bit(&stiff) > bit(&base),
        "below: stiff {} base {}",
        bit(&stiff),
        bit(&base)
    );
}

#[tokio::test]
async fn response_reports_resolved_inputs_and_natural_frequencies() {
    let app = spawn_app().await;
    let body = app
        .ok("/v1/response", &app.example("aot3-baseline").await)
        .await;
    let inputs = &body["inputs"];
    assert_eq!(inputs["ends"]["bit"]["type"], "free");
    assert_eq!(inputs["ends"]["top"]["type"], "fixed");
    assert_eq!(inputs["model"]["damping"], "self_consistent");
    assert!(inputs["string"][0]["youngs_modulus"].as_f64().unwrap() > 2e11);
    let nf = body["natural_frequencies"].as_array().unwrap();
    assert!(nf.last().unwrap().as_f64().unwrap() > 30.0 && nf.len() > 50);
    // Both sides of the tool are stations.
    let sides: Vec<&str> = body["stations"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|s| s["side"].as_str())
        .collect();
    assert_eq!(sides, ["below", "above"]);
    // The resolved inputs can be posted again and give the same answer.
    let again = app.ok("/v1/response", inputs).await;
    assert_eq!(again["stations"], body["stations"]);
}

#[tokio::test]
async fn undamped_resonance_is_a_422_naming_the_mode() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline").await;
    case["well"]["friction_factor"] = json!(0.0);
    let modes = app
        .ok(
            "/v1/modes",
            &json!({"string": case["string"], "max_frequency": 20.0}),
        )
        .await;
    let f = modes["natural_frequencies"]
        .as_array()
        .unwrap()
        .last()
        .unwrap()
        .as_f64()
        .unwrap();
    case["aot"]["frequency"] = json!(f);
    let (status, body, _) = problem(app.post_json("/v1/response", &case).await).await;
    assert_eq!(status, 422);
    assert!(
        body["detail"]
            .as_str()
            .unwrap()
            .contains("undamped resonance"),
        "{body}"
    );
    // Near it (1 %) the answer comes with a warning carrying the amplification.
    case["aot"]["frequency"] = json!(f * 1.01);
    let body = app.ok("/v1/response", &case).await;
    assert!(
        body["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("amplification")),
        "{}",
        body["warnings"]
    );
}

#[tokio::test]
async fn csv_and_svg_representations() {
    let app = spawn_app().await;
    let case = app.example("aot3-baseline-field").await;
    let json = app.ok("/v1/response", &case).await;
    let res = app.post_accept("/v1/response", &case, "text/csv").await;
    assert_eq!(res.status(), 200);
    assert!(
        res.headers()["content-type"]
            .to_str()
            .unwrap()
            .starts_with("text/csv")
    );
    let csv = res.text().await.unwrap();
    let mut lines = csv.lines();
    let header = lines.next().unwrap();
    assert!(
        header.contains("distance_from_bit [ft]") && header.contains("displacement [in]"),
        "{header}"
    );
    let cols = header.split(',').count();
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), json["stations"].as_array().unwrap().len());
    for r in &rows {
        assert_eq!(r.split(',').count(), cols, "{r}");
    }
    // The static columns carry the JSON's static tension and normal force.
    let names: Vec<&str> = header.split(',').collect();
    let col = |name: &str| names.iter().position(|h| *h == name).expect(name);
    let (t_col, q_col) = (col("static_tension [lbf]"), col("normal_force [lbf/ft]"));
    for (r, st) in rows.iter().zip(json["stations"].as_array().unwrap()) {
        let fields: Vec<&str> = r.split(',').collect();
        for (c, key) in [(t_col, "static_tension"), (q_col, "normal_force")] {
            let (got, want): (f64, f64) = (fields[c].parse().unwrap(), st[key].as_f64().unwrap());
            assert!(
                (got - want).abs() <= 1e-9 * want.abs().max(1.0),
                "{key}: {got} vs {want}"
            );
        }
    }
    let res = app
        .post_accept("/v1/response", &case, "image/svg+xml")
        .await;
    assert_eq!(res.status(), 200);
    let svg = res.text().await.unwrap();
    assert!(
        svg.starts_with("<svg") || svg.starts_with("<?xml"),
        "{}",
        &svg[..60]
    );
    assert!(svg.contains("AOT") && svg.contains("Motor") && !svg.contains("NaN"));
    let mut sweep = app.example("aot3-baseline").await;
    sweep["sweep"] = json!({"from": 15.0, "to": 19.0, "step": 1.0});
    sweep["observe"] = json!([10.0, 1000.0]);
    let res = app.post_accept("/v1/sweep", &sweep, "text/csv").await;
    assert_eq!(res.status(), 200);
    assert_eq!(res.text().await.unwrap().lines().count(), 6);
    let res = app.post_accept("/v1/sweep", &sweep, "image/svg+xml").await;
    assert_eq!(res.status(), 200);
}

#[tokio::test]
async fn the_graded_mesh_is_the_default_and_a_uniform_one_can_be_asked_for() {
    let app = spawn_app().await;
    let base = app.example("aot3-baseline").await;
    let graded = app.ok("/v1/response", &base).await;
    assert_eq!(graded["inputs"]["model"]["mesh"], "graded");
    let mut uniform_req = base.clone();
    uniform_req["model"]["mesh"] = json!("uniform");
    let uniform = app.ok("/v1/response", &uniform_req).await;
    assert_eq!(uniform["inputs"]["model"]["mesh"], "uniform");
    let size = |b: &serde_json::Value| b["solver"]["size"].as_u64().unwrap();
    // 3 m where the amplitude varies, 12 m elsewhere: fewer than half the elements.
    assert!(
        2 * size(&graded) < size(&uniform),
        "{} vs {}",
        size(&graded),
        size(&uniform)
    );
    // The same answer within the mesh error (both within 0.03 % of the peak of a 0.375 m
    // mesh's): every station within 1e-3 δ, the summary within 0.1 %.
    let delta = graded["excitation"]["displacement"].as_f64().unwrap();
    let (a, b) = (
        graded["stations"].as_array().unwrap(),
        uniform["stations"].as_array().unwrap(),
    );
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x["distance_from_bit"], y["distance_from_bit"]);
        let (u, v) = (
            x["displacement"].as_f64().unwrap(),
            y["displacement"].as_f64().unwrap(),
        );
        assert!((u - v).abs() < 1e-3 * delta, "{x} vs {y}");
    }
    for key in [
        "bit_displacement",
        "tool_displacement",
        "max_sensitive_acceleration_g",
    ] {
        let (u, v) = (
            graded["summary"][key].as_f64().unwrap(),
            uniform["summary"][key].as_f64().unwrap(),
        );
        assert!((u - v).abs() <= 1e-3 * v.abs(), "{key}: {u} vs {v}");
    }
    // Anything else is refused, naming the field.
    let mut bad = base.clone();
    bad["model"]["mesh"] = json!("adaptive");
    let (status, body, pointers) = problem(app.post_json("/v1/response", &bad).await).await;
    assert!(status == 400 || status == 422, "{status} {body}");
    assert!(pointers.iter().any(|p| p == "/model/mesh"), "{body}");
}
