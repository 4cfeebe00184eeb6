use std::time::{Duration, Instant};

use crate::helpers::*;

#[tokio::test]
async fn health_readiness_and_metrics() {
    let app = spawn_app().await;
    assert_eq!(app.get("/healthz").await.status(), 200);
    assert_eq!(app.get("/readyz").await.status(), 200);
    let case = app.example("aot3-baseline").await;
    app.ok("/v1/response", &case).await;
    let m = app.get("/metrics").await.text().await.unwrap();
    assert!(
        m.contains(
            "aosd_http_requests_total{route=\"/v1/response\",method=\"POST\",status=\"200\"} 1"
        ),
        "{m}"
    );
    assert!(m.contains("aosd_solver_duration_seconds_count{kind=\"response\"} 1"));
    assert!(m.contains("aosd_computations_in_flight 0"));
}

#[tokio::test]
async fn request_ids_are_returned() {
    let app = spawn_app().await;
    let res = app.get("/healthz").await;
    assert!(res.headers().get("x-request-id").is_some());
    let res = app
        .client
        .get(app.url("/healthz"))
        .header("x-request-id", "abc-123")
        .send()
        .await
        .unwrap();
    assert_eq!(res.headers()["x-request-id"], "abc-123");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn healthz_stays_fast_while_heavy_requests_run() {
    let app = spawn_app().await;
    let mut case = app.example("aot3-baseline").await;
    // A heavy case: a fine mesh makes each solve tens of milliseconds.
    case["model"]["element_length"] = serde_json::json!(0.2);
    let mut heavy = Vec::new();
    for _ in 0..6 {
        let c = app.client.clone();
        let url = app.url("/v1/response");
        let body = case.clone();
        heavy.push(tokio::spawn(async move {
            c.post(url).json(&body).send().await.map(|r| r.status())
        }));
    }
    tokio::time::sleep(Duration::from_millis(20)).await;
    let mut worst = Duration::ZERO;
    for _ in 0..20 {
        let t = Instant::now();
        assert_eq!(app.get("/healthz").await.status(), 200);
        worst = worst.max(t.elapsed());
    }
    for h in heavy {
        assert_eq!(h.await.unwrap().unwrap(), 200);
    }
    // Generous bound: the point is that health checks never wait for the solver pool.
    assert!(
        worst < Duration::from_millis(250),
        "worst /healthz {worst:?}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn past_the_compute_queue_a_request_gets_503_with_retry_after() {
    // One compute thread and one place in its queue: of six heavy requests sent at
    // once, the first runs, the next waits and the rest are refused.
    let config = aosd::http::config::Config {
        compute_concurrency: Some(1),
        max_queue: 1,
        reply_cache: 0,
        ..Default::default()
    };
    let app = spawn_with(config).await;
    let mut case = app.example("aot3-baseline").await;
    case["model"]["element_length"] = serde_json::json!(0.2);
    let mut sent = Vec::new();
    for k in 0..6 {
        let c = app.client.clone();
        let url = app.url("/v1/response");
        let mut body = case.clone();
        body["aot"]["frequency"] = serde_json::json!(19.0 + 0.01 * f64::from(k));
        sent.push(tokio::spawn(async move {
            c.post(url).json(&body).send().await.unwrap()
        }));
    }
    let (mut ok, mut refused) = (0, 0);
    for h in sent {
        let res = h.await.unwrap();
        match res.status().as_u16() {
            200 => ok += 1,
            503 => {
                refused += 1;
                let retry = res
                    .headers()
                    .get("retry-after")
                    .expect("Retry-After on 503");
                assert!(retry.to_str().unwrap().parse::<u64>().unwrap() >= 1);
                let (_, body, pointers) = problem(res).await;
                assert!(pointers.is_empty());
                let detail = body["detail"].as_str().unwrap();
                assert!(detail.contains("busy"), "{detail}");
            }
            s => panic!("status {s}"),
        }
    }
    assert!(ok >= 2 && refused >= 1, "{ok} answered, {refused} refused");
    let metrics = app.get("/metrics").await.text().await.unwrap();
    let rejected: u64 = metrics
        .lines()
        .find_map(|l| l.strip_prefix("aosd_computations_rejected_total "))
        .expect("rejected counter")
        .parse()
        .unwrap();
    assert_eq!(rejected, refused);
    // The pool is free again afterwards.
    assert_eq!(app.post_json("/v1/response", &case).await.status(), 200);
}

#[tokio::test]
async fn a_client_over_its_rate_gets_429_with_retry_after_and_health_is_not_limited() {
    let config = aosd::http::config::Config {
        rate_limit: 1,
        rate_burst: 3,
        ..Default::default()
    };
    let app = spawn_with(config).await;
    let mut statuses = Vec::new();
    for _ in 0..8 {
        let res = app.get("/v1/examples").await;
        statuses.push(res.status().as_u16());
        if res.status() == 429 {
            let retry = res
                .headers()
                .get("retry-after")
                .expect("Retry-After on 429");
            assert!(retry.to_str().unwrap().parse::<u64>().unwrap() >= 1);
            // problem() checks the problem+json media type and members.
            let (s, body, pointers) = problem(res).await;
            assert_eq!(s, 429);
            assert!(pointers.is_empty());
            assert!(body["detail"].as_str().unwrap().contains("retry after"));
        }
    }
    // A burst of 3 at 1 request/s: the first three pass, the rest (sent within a second)
    // are refused.
    assert_eq!(&statuses[..3], &[200, 200, 200], "{statuses:?}");
    assert!(statuses[3..].iter().all(|&s| s == 429), "{statuses:?}");
    // Health and readiness are outside /v1 and never limited.
    for _ in 0..10 {
        assert_eq!(app.get("/healthz").await.status(), 200);
    }
}

#[tokio::test]
async fn bearer_token_guards_the_api_when_configured() {
    let config = aosd::http::config::Config {
        auth_token: Some("s3cret".into()),
        ..Default::default()
    };
    let app = spawn_with(config).await;
    let (s, body, _) = problem(app.get("/v1/examples").await).await;
    assert_eq!(s, 401);
    assert!(!body.to_string().contains("s3cret"));
    assert_eq!(app.get("/healthz").await.status(), 200);
    let ok = app
        .client
        .get(app.url("/v1/examples"))
        .bearer_auth("s3cret")
        .send()
        .await
        .unwrap();
    assert_eq!(ok.status(), 200);
}
