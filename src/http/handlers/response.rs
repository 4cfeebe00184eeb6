//! `POST /v1/response`: a case → the steady-state profile along the string.

use axum::extract::State;
use axum::http::HeaderMap;
use axum::response::Response;

use crate::engine::case::Case as ECase;
use crate::engine::response::{self, TimeProfileError};
use crate::engine::time_domain::{TimeError, TimeOptions};
use crate::http::convert::{self, CaseParts};
use crate::http::dto::{Case, Problem, ResponseBody, Units};
use crate::http::error::{ApiBody, ApiError};
use crate::http::handlers::{body, cached};
use crate::http::negotiate::{Repr, negotiate};
use crate::http::render;
use crate::http::state::App;

/// Solve a case: displacement, phase, velocity, acceleration and axial force at every
/// station, the natural frequencies below 2f, warnings, and the resolved inputs.
///
/// `"model": {"type": "time_domain"}` integrates the string in time with true Coulomb
/// friction until the periodic steady state: the stations carry the first harmonic (as
/// the wave model's) plus `peak_displacement`, `mean_displacement` and `peak_velocity`;
/// `solver` reports periods, the steady-state change, the time step and the energy
/// balance; `history_at` adds `histories`; `compare: true` adds `comparison` (the wave
/// model per station). Not reaching the steady state within `max_periods` is a 200 with
/// a warning.
///
/// `Accept: text/csv` gives the station table, `Accept: image/svg+xml` a plot.
#[utoipa::path(post, path = "/v1/response", tag = "analysis",
    request_body(content = Case, description = "A case (see the examples)"),
    responses(
        (status = 200, description = "The profile", 
            content((ResponseBody = "application/json"), (String = "text/csv"), (String = "image/svg+xml"))),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 406, description = "Unsupported Accept", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid case (every bad field named) or undamped resonance", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "At the concurrency limit; retry after Retry-After seconds", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn post_response(
    State(app): State<App>,
    headers: HeaderMap,
    req: ApiBody<Case>,
) -> Result<Response, ApiError> {
    let repr = negotiate(&headers, &[Repr::Json, Repr::Csv, Repr::Svg])?;
    let case = req.value;
    let parts = CaseParts::from(&case);
    let units = parts.units;
    let misuse = convert::model_type_violations(case.model.as_ref(), true, "/v1/response");
    let valid = crate::http::handlers::validate_with(parts.to_spec(), misuse)?;
    if let Some((opts, compare)) = convert::time_options(case.model.as_ref(), units) {
        let v = opts.validate(&valid);
        if !v.is_empty() {
            return Err(ApiError::invalid(convert::time_violations(v)));
        }
        return time_domain(app, repr, req.raw, valid, opts, compare, units).await;
    }
    let app2 = app.clone();
    cached(&app, "/v1/response", repr, req.raw, || async move {
        let (valid, profile) = app2
            .compute("response", move |_| {
                let p = response::solve(&valid);
                (valid, p)
            })
            .await?;
        let profile = profile.map_err(|e| ApiError::Unsolvable(e.to_string()))?;
        let sys = units.system();
        Ok(body(
            repr,
            || {
                serde_json::to_vec(&convert::response_body(&valid, &profile, units))
                    .unwrap_or_default()
            },
            || render::profile_csv(&valid, &profile, sys),
            || render::profile_svg(&valid, &profile, sys),
        ))
    })
    .await
}

/// The time-domain branch of `POST /v1/response`: solved on the blocking pool, replies
/// cached like the wave model's.
async fn time_domain(
    app: App,
    repr: Repr,
    raw: axum::body::Bytes,
    valid: ECase,
    opts: TimeOptions,
    compare: bool,
    units: Units,
) -> Result<Response, ApiError> {
    let app2 = app.clone();
    cached(&app, "/v1/response", repr, raw, || async move {
        let (valid, opts, tp) = app2
            .compute("response_time_domain", move |cancel| {
                let tp = response::solve_time_domain_with(&valid, &opts, compare, Some(cancel));
                (valid, opts, tp)
            })
            .await?;
        let tp = tp.map_err(|e| match e {
            TimeProfileError::Time(TimeError::InvalidOptions(v)) => {
                ApiError::invalid(convert::time_violations(v))
            }
            // The client went away (or the request timed out): never remembered.
            TimeProfileError::Time(TimeError::Cancelled { .. }) => {
                ApiError::Overloaded("the time-domain solve was cancelled".into(), 1)
            }
            other => ApiError::Unsolvable(other.to_string()),
        })?;
        let sys = units.system();
        Ok(body(
            repr,
            || {
                serde_json::to_vec(&convert::time_response_body(
                    &valid, &tp, &opts, compare, units,
                ))
                .unwrap_or_default()
            },
            || render::time_profile_csv(&valid, &tp, sys),
            || render::time_profile_svg(&valid, &tp, sys),
        ))
    })
    .await
}
