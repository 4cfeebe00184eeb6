//! `POST /v1/response`: a case → the steady-state profile along the string.

use axum::extract::State;
use axum::http::HeaderMap;
use axum::response::Response;

use crate::engine::case::{self as ec, Case as ECase};
use crate::engine::response::{self, TimeProfileError};
use crate::engine::time_domain::{TimeError, TimeOptions};
use crate::engine::well::transfer::Slide;
use crate::http::cache::Cached;
use crate::http::convert::{self, CaseParts};
use crate::http::dto::{Case, Problem, ResponseBody, Units};
use crate::http::error::{ApiBody, ApiError};
use crate::http::handlers::{body, cached};
use crate::http::negotiate::{Repr, negotiate};
use crate::http::render;
use crate::http::state::App;

/// The request in engine terms (SI), validated: the case and its weight-transfer slide
/// (every bad field of both at once).
pub fn prepare(case: &Case) -> Result<(ec::Case, Option<Slide>), ApiError> {
    let parts = CaseParts::from(case);
    let units = parts.units;
    let valid = parts.to_spec().validate_in(units.system());
    let omega = valid.as_ref().map_or(1.0, |c| c.aot.omega());
    let slide = case
        .transfer
        .as_ref()
        .map(|t| convert::slide(t, units, omega));
    let mut violations = match &valid {
        Ok(_) => Vec::new(),
        Err(v) => v.clone(),
    };
    violations.extend(convert::model_type_violations(
        case.model.as_ref(),
        true,
        "/v1/response",
    ));
    if let Some(s) = &slide {
        violations.extend(convert::slide_violations(s, units));
        let time_domain = convert::time_options(case.model.as_ref(), units).is_some();
        if time_domain {
            violations.push(ec::Violation {
                pointer: "/transfer".into(),
                message: "the weight transfer is computed from the wave model's amplitudes; use model type \"wave\"".into(),
            });
        } else if let Ok(c) = &valid
            && matches!(c.model, ec::Model::Paper(_))
        {
            violations.push(ec::Violation {
                pointer: "/transfer".into(),
                message: "the weight transfer needs the wave model's amplitudes along the whole string; the paper model has only its bar".into(),
            });
        }
    }
    match valid {
        Ok(c) if violations.is_empty() => Ok((c, slide)),
        _ => Err(ApiError::invalid(violations)),
    }
}

/// Solve a case: displacement, phase, velocity, acceleration and axial force at every
/// station, the natural frequencies below 2f, warnings, and the resolved inputs.
///
/// With `well.normal_force: "soft_string"` the Coulomb damping's normal force comes from
/// the Johancsik soft-string model; every wave-model station reports its static tension
/// and normal force, and `well` the hook load and drag. With `transfer` the reply's
/// `weight_transfer` gives the weight on bit a slack-off delivers with and without the
/// tool's vibration.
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
    let (valid, slide) = prepare(&case)?;
    if let Some((opts, compare)) = convert::time_options(case.model.as_ref(), units) {
        let v = opts.validate_in(&valid, units.system());
        if !v.is_empty() {
            return Err(ApiError::invalid(convert::time_violations(v)));
        }
        return time_domain(app, repr, req.raw, valid, opts, compare, units).await;
    }
    let transfer_in = case.transfer.clone();
    let app2 = app.clone();
    cached(&app, "/v1/response", repr, req.raw, || async move {
        // The reply is rendered on the compute pool as well: it runs to 150 kB, which
        // would hold an async worker (and leave the cache the profile was made in).
        app2.compute("response", move |_| -> Result<Cached, ApiError> {
            let profile =
                response::solve(&valid).map_err(|e| ApiError::Unsolvable(e.to_string()))?;
            let transfer = slide
                .as_ref()
                .map(|s| profile.weight_transfer(&valid, s))
                .transpose()
                .map_err(ApiError::invalid)?;
            let sys = units.system();
            Ok(body(
                repr,
                || {
                    let mut reply = convert::response_body(&valid, &profile, units);
                    if let (Some(t), Some(s), Some(wire)) = (&transfer, &slide, &transfer_in) {
                        let mu = s.friction_factor.unwrap_or(valid.well.friction_factor);
                        reply.weight_transfer = Some(convert::weight_transfer(t, s, mu, units));
                        reply.inputs.transfer = Some(convert::transfer_echo(wire, mu));
                    }
                    super::profile_json(reply)
                },
                || render::profile_csv(&valid, &profile, sys),
                || render::profile_svg(&valid, &profile, sys),
            ))
        })
        .await?
    })
    .await
}

/// The time-domain branch of `POST /v1/response`: solved and rendered on the compute
/// pool, replies cached like the wave model's.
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
        app2.compute(
            "response_time_domain",
            move |cancel| -> Result<Cached, ApiError> {
                let tp = response::solve_time_domain_with(&valid, &opts, compare, Some(cancel))
                    .map_err(|e| match e {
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
                        super::profile_json(convert::time_response_body(
                            &valid, &tp, &opts, compare, units,
                        ))
                    },
                    || render::time_profile_csv(&valid, &tp, sys),
                    || render::time_profile_svg(&valid, &tp, sys),
                ))
            },
        )
        .await?
    })
    .await
}
