use serde_json::json;

use crate::helpers::*;

#[tokio::test]
async fn invalid_fields_are_all_named_at_once() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline").await;
    case["string"][3]["id"] = json!(0.5);
    case["string"][5]["length"] = json!(-1.0);
    case["aot"]["frequency"] = json!(0.0);
    case["well"]["friction_factor"] = json!(-0.2);
    let (status, _, pointers) = problem(app.post_json("/v1/response", &case).await).await;
    assert_eq!(status, 422);
    for p in [
        "/string/3/id",
        "/string/5/length",
        "/aot/frequency",
        "/well/friction_factor",
    ] {
        assert!(
            pointers.iter().any(|x| x == p),
            "{p} missing from {pointers:?}"
        );
    }
}

#[tokio::test]
async fn messages_quote_values_in_the_units_of_the_request() {
    let app = spawn_app().await;
    let message = |body: &serde_json::Value, pointer: &str| {
        body["errors"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["pointer"] == pointer)
            .map(|e| e["message"].as_str().unwrap().to_string())
            .unwrap_or_else(|| panic!("{pointer} missing from {body}"))
    };
    // Field units: the 6 3/4" motor given a 9" bore, a 0.001 ft element, ΔP −5 psi.
    let mut field = app.example("aot3-baseline-field").await;
    field["string"][1]["id"] = json!(9.0);
    field["model"] = json!({"element_length": 0.001});
    field["aot"]["pressure_drop"] = json!(-5.0);
    let (status, body, _) = problem(app.post_json("/v1/response", &field).await).await;
    assert_eq!(status, 422);
    assert_eq!(
        message(&body, "/string/1/id"),
        "id must be smaller than od (9 in ≥ 6.75 in)"
    );
    let m = message(&body, "/model/element_length");
    assert!(m.ends_with("got 0.001 ft"), "{m}");
    assert!(m.contains("0.0328083989501 ft"), "{m}");
    assert_eq!(
        message(&body, "/aot/pressure_drop"),
        "pressure_drop must be > 0 psi, got -5 psi"
    );
    // The time-domain options too: a history station past the top of a 13,212 ft string.
    let mut td = app.example("aot3-baseline-field").await;
    td["model"] = json!({"type": "time_domain", "history_at": [20000.0]});
    let (status, body, _) = problem(app.post_json("/v1/response", &td).await).await;
    assert_eq!(status, 422);
    let m = message(&body, "/model/history_at/0");
    assert!(
        m.ends_with("in [0, 13212.3 ft] from the bit, got 20000 ft"),
        "{m}"
    );
    // Sweep, placement and weight transfer in field units.
    let mut sweep = app.example("aot3-baseline-field").await;
    sweep["sweep"] = json!({"from": 15.0, "to": 19.0, "step": 1.0});
    sweep["observe"] = json!([20000.0]);
    let (_, body, _) = problem(app.post_json("/v1/sweep", &sweep).await).await;
    let m = message(&body, "/observe/0");
    assert!(
        m.ends_with("[0 ft, 13212.3 ft] from the bit, got 20000 ft"),
        "{m}"
    );
    let mut scan = app.example("aot3-baseline-field").await;
    scan["scan"] = json!({"from": 3000.0, "to": 1000.0, "step": 100.0});
    let (_, body, _) = problem(app.post_json("/v1/placement", &scan).await).await;
    assert_eq!(
        message(&body, "/scan/to"),
        "to must be at least from (3000 ft), got 1000 ft"
    );
    let mut slide = app.example("aot3-baseline-field").await;
    slide["transfer"] = json!({"slack_off": -1000.0, "slide_velocity": 0.05});
    let (_, body, _) = problem(app.post_json("/v1/response", &slide).await).await;
    let m = message(&body, "/transfer/slack_off");
    assert!(m.ends_with("got -1000 lbf"), "{m}");
    // SI: the same rules, in SI units.
    let mut si = app.example("aot3-baseline").await;
    si["string"][1]["id"] = json!(0.3);
    let (_, body, _) = problem(app.post_json("/v1/response", &si).await).await;
    assert_eq!(
        message(&body, "/string/1/id"),
        "id must be smaller than od (0.3 m ≥ 0.171 m)"
    );
}

#[tokio::test]
async fn zero_or_two_aots_are_refused() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline").await;
    case["string"][8]["type"] = json!("pipe");
    let (status, body, pointers) = problem(app.post_json("/v1/response", &case).await).await;
    assert_eq!((status, pointers), (422, vec!["/string".to_string()]));
    assert!(
        body["errors"][0]["message"]
            .as_str()
            .unwrap()
            .contains("exactly one")
    );
    case["string"][8]["type"] = json!("aot");
    case["string"][2]["type"] = json!("aot");
    let (status, _, _) = problem(app.post_json("/v1/response", &case).await).await;
    assert_eq!(status, 422);
}

#[tokio::test]
async fn decode_errors_name_the_field() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline").await;
    case["string"][2]["od"] = json!("thick");
    let (status, _, pointers) = problem(app.post_json("/v1/response", &case).await).await;
    assert_eq!((status, pointers), (422, vec!["/string/2/od".to_string()]));
    let mut case = app.example("aot3-baseline").await;
    case["model"]["type"] = json!("magic");
    let (status, _, pointers) = problem(app.post_json("/v1/response", &case).await).await;
    assert_eq!((status, pointers), (422, vec!["/model/type".to_string()]));
    let mut case = app.example("aot3-baseline").await;
    case["aot"].as_object_mut().unwrap().remove("spring_rate");
    let (status, _, pointers) = problem(app.post_json("/v1/response", &case).await).await;
    assert_eq!(
        (status, pointers),
        (422, vec!["/aot/spring_rate".to_string()])
    );
}

#[tokio::test]
async fn transport_errors_are_problems() {
    let app = spawn_app().await;
    let (s, _, _) = problem(
        app.post_raw("/v1/response", "application/json", "{\"string\": [")
            .await,
    )
    .await;
    assert_eq!(s, 400);
    let (s, _, _) = problem(app.post_raw("/v1/response", "text/plain", "{}").await).await;
    assert_eq!(s, 415);
    let big = format!("{{\"pad\": \"{}\"}}", "x".repeat(2 << 20));
    let (s, _, _) = problem(app.post_raw("/v1/response", "application/json", big).await).await;
    assert_eq!(s, 413);
    let (s, _, _) = problem(app.get("/v1/nothing-here").await).await;
    assert_eq!(s, 404);
    let res = app.get("/v1/response").await;
    assert!(res.headers().get("allow").is_some());
    let (s, _, _) = problem(res).await;
    assert_eq!(s, 405);
    let case = app.example("aot3-baseline").await;
    let (s, _, _) = problem(
        app.post_accept("/v1/response", &case, "application/xml")
            .await,
    )
    .await;
    assert_eq!(s, 406);
}

#[tokio::test]
async fn huge_numbers_and_nan_like_values_are_refused_cleanly() {
    let app = spawn_app().await;
    let text = app
        .get("/v1/examples/aot3-baseline")
        .await
        .text()
        .await
        .unwrap();
    let huge = text.replace("\"pressure_drop\": 5.86e6", "\"pressure_drop\": 1e400");
    let (s, _, _) = problem(app.post_raw("/v1/response", "application/json", huge).await).await;
    assert!(s == 400 || s == 422, "{s}");
    let nan = text.replace("\"pressure_drop\": 5.86e6", "\"pressure_drop\": NaN");
    let (s, _, _) = problem(app.post_raw("/v1/response", "application/json", nan).await).await;
    assert_eq!(s, 400);
    let mut case = app.example("aot3-baseline").await;
    case["aot"]["pressure_drop"] = json!(1e300);
    let (s, _, p) = problem(app.post_json("/v1/response", &case).await).await;
    assert_eq!((s, p), (422, vec!["/aot/pressure_drop".to_string()]));
}
