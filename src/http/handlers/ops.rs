//! Liveness, readiness and metrics.

use axum::extract::State;
use axum::http::header;
use axum::response::IntoResponse;

use crate::http::dto::Health;
use crate::http::state::App;

/// Liveness: the process answers. Never touches the computation pool.
#[utoipa::path(get, path = "/healthz", tag = "operations",
    responses((status = 200, description = "Alive", body = Health)))]
pub async fn healthz() -> axum::Json<Health> {
    axum::Json(Health {
        status: "ok".into(),
        version: env!("CARGO_PKG_VERSION").into(),
    })
}

/// Readiness: the service takes requests (it holds no external dependency, so ready
/// once serving).
#[utoipa::path(get, path = "/readyz", tag = "operations",
    responses((status = 200, description = "Ready", body = Health)))]
pub async fn readyz() -> axum::Json<Health> {
    axum::Json(Health {
        status: "ready".into(),
        version: env!("CARGO_PKG_VERSION").into(),
    })
}

/// Prometheus metrics (text exposition format 0.0.4).
#[utoipa::path(get, path = "/metrics", tag = "operations",
    responses((status = 200, description = "Metrics", body = String, content_type = "text/plain")))]
pub async fn metrics(State(app): State<App>) -> impl IntoResponse {
    (
        [(
            header::CONTENT_TYPE,
            "text/plain; version=0.0.4; charset=utf-8",
        )],
        {
            use std::sync::atomic::Ordering::Relaxed;
            let mut text = app.metrics.render(app.waiting());
            text.push_str(&format!(
                "# HELP aosd_reply_cache_hits_total Replies served from the cache.\n# TYPE aosd_reply_cache_hits_total counter\naosd_reply_cache_hits_total {}\n# HELP aosd_reply_cache_misses_total Cache look-ups that had to solve.\n# TYPE aosd_reply_cache_misses_total counter\naosd_reply_cache_misses_total {}\n",
                app.cache.hits.load(Relaxed),
                app.cache.misses.load(Relaxed)
            ));
            text
        },
    )
}
