//! `POST /v1/sweep`: amplitude at chosen stations against frequency.

use axum::extract::State;
use axum::http::HeaderMap;
use axum::response::Response;

use crate::engine::case::Case;
use crate::engine::sweep::{self, SweepSpec};
use crate::http::cache::Cached;
use crate::http::convert::{self, CaseParts};
use crate::http::dto::{Problem, SweepBody, SweepRequest};
use crate::http::error::{ApiBody, ApiError};
use crate::http::handlers::{body, cached};
use crate::http::negotiate::{Repr, negotiate};
use crate::http::render;
use crate::http::state::App;

/// Sweep the pulse frequency with the pressure drop constant, quadratic in f, or from a
/// functional test's table, observing the amplitude at the given stations.
#[utoipa::path(post, path = "/v1/sweep", tag = "analysis",
    request_body(content = SweepRequest),
    responses(
        (status = 200, description = "Amplitude against frequency", 
            content((SweepBody = "application/json"), (String = "text/csv"), (String = "image/svg+xml"))),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 406, description = "Unsupported Accept", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid case or sweep (every bad field named)", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "At the concurrency limit", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn post_sweep(
    State(app): State<App>,
    headers: HeaderMap,
    body_in: ApiBody<SweepRequest>,
) -> Result<Response, ApiError> {
    let req = body_in.value;
    let repr = negotiate(&headers, &[Repr::Json, Repr::Csv, Repr::Svg])?;
    let units = req.units.unwrap_or_default();
    let (case, s) = prepare(&req)?;
    let app2 = app.clone();
    cached(&app, "/v1/sweep", repr, body_in.raw, || async move {
        // Rendered on the compute pool too: a sweep's reply can be large, and the
        // async workers are kept for I/O.
        app2.compute("sweep", move |cancel| -> Result<Cached, ApiError> {
            let result = sweep::sweep_with(&case, &s, Some(cancel))
                .map_err(|e| ApiError::Unsolvable(e.to_string()))?;
            if result.cancelled {
                // Never remember a partial sweep.
                return Err(ApiError::Overloaded("the sweep was cancelled".into(), 1));
            }
            let sys = units.system();
            Ok(body(
                repr,
                || serde_json::to_vec(&convert::sweep_body(&result, &s, units)).unwrap_or_default(),
                || render::sweep_csv(&result, &s.observe, sys),
                || render::sweep_svg(&result, &s.observe, sys),
            ))
        })
        .await?
    })
    .await
}

/// The request in engine terms (SI), validated: the case and the sweep. The one
/// mapping the handler and the fuzz tests share.
pub fn prepare(req: &SweepRequest) -> Result<(Case, SweepSpec), ApiError> {
    let units = req.units.unwrap_or_default();
    let parts = CaseParts {
        units,
        string: &req.string,
        aot: Some(&req.aot),
        well: Some(&req.well),
        ends: req.ends.as_ref(),
        model: req.model.as_ref(),
        output: req.output.as_ref(),
    };
    let misuse = convert::model_type_violations(req.model.as_ref(), false, "/v1/sweep");
    let case = crate::http::handlers::validate_with(parts.to_spec(), units, misuse)?;
    let spec = convert::sweep_spec(&req.sweep, &req.observe, &case, units);
    let mut violations = spec.validate_in(&case, units.system());
    if !violations.is_empty() {
        violations.dedup();
        return Err(ApiError::invalid(violations));
    }
    Ok((case, spec))
}
