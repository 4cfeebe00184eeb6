use serde_json::json;

use crate::helpers::*;

#[tokio::test]
async fn baseline_scan_is_finite_nontrivial_and_matches_a_plain_response_at_the_tool() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline").await;
    let plain = app.ok("/v1/response", &case).await;
    let tool = plain["excitation"]["position"].as_f64().unwrap();
    case["scan"] = json!({"positions": [100.0, 400.0, tool, 1500.0, 3000.0]});
    // The scan on the case's own mesh, so the figures are comparable exactly.
    case["criteria"] = json!({"element_length": 6.0});
    let body = app.ok("/v1/placement", &case).await;
    let cands = body["candidates"].as_array().unwrap();
    assert_eq!(cands.len(), 5);
    let lens: Vec<f64> = cands
        .iter()
        .map(|c| c["effective_length"].as_f64().unwrap())
        .collect();
    assert!(lens.iter().all(|l| l.is_finite() && *l >= 0.0));
    assert!(
        lens.iter().cloned().fold(0.0, f64::max)
            > lens.iter().cloned().fold(f64::INFINITY, f64::min)
    );
    let at_tool = &cands[2];
    let a = at_tool["bit_displacement"].as_f64().unwrap();
    let b = plain["summary"]["bit_displacement"].as_f64().unwrap();
    assert!((a - b).abs() <= 1e-9 * b, "{a} vs {b}");
    let g = at_tool["max_sensitive_acceleration_g"].as_f64().unwrap();
    let g0 = plain["summary"]["max_sensitive_acceleration_g"]
        .as_f64()
        .unwrap();
    assert!((g - g0).abs() <= 1e-6 * g0, "{g} vs {g0}");
    // The best is the feasible argmax of the score, and it carries a profile.
    let best = &body["best"];
    let top = cands
        .iter()
        .filter(|c| c["feasible"].as_bool().unwrap())
        .map(|c| c["score"].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((best["score"].as_f64().unwrap() - top).abs() <= 1e-12 * top.abs());
    assert!(!best["stations"].as_array().unwrap().is_empty());
}

#[tokio::test]
async fn unhostable_candidates_are_reported_not_dropped() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline").await;
    case["scan"] = json!({"positions": [0.1, 5000.0, 1000.0]});
    let body = app.ok("/v1/placement", &case).await;
    let cands = body["candidates"].as_array().unwrap();
    assert_eq!(cands.len(), 3);
    assert!(!cands[0]["feasible"].as_bool().unwrap() && cands[0]["reason"].is_string());
    assert!(!cands[1]["feasible"].as_bool().unwrap() && cands[1]["reason"].is_string());
}

#[tokio::test]
async fn too_many_candidates_is_a_422_that_says_the_limit() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline").await;
    case["scan"] = json!({"from": 40.0, "to": 4000.0, "step": 0.1});
    let (status, body, pointers) = problem(app.post_json("/v1/placement", &case).await).await;
    assert_eq!(status, 422);
    assert!(
        pointers.iter().any(|p| p.starts_with("/scan")),
        "{pointers:?}"
    );
    assert!(body.to_string().contains("5000"), "{body}");
    case["scan"] = json!({"from": 40.0});
    let (status, _, pointers) = problem(app.post_json("/v1/placement", &case).await).await;
    assert_eq!((status, pointers), (422, vec!["/scan".to_string()]));
}

#[tokio::test]
async fn placement_csv_and_svg() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline-field").await;
    case["scan"] = json!({"from": 200.0, "to": 10000.0, "step": 400.0});
    let res = app.post_accept("/v1/placement", &case, "text/csv").await;
    assert_eq!(res.status(), 200);
    let csv = res.text().await.unwrap();
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .starts_with("position [ft],feasible")
    );
    assert_eq!(csv.lines().count(), 1 + 25);
    let res = app
        .post_accept("/v1/placement", &case, "image/svg+xml")
        .await;
    assert_eq!(res.status(), 200);
    let svg = res.text().await.unwrap();
    assert!(svg.contains("best") && !svg.contains("NaN"));
}
