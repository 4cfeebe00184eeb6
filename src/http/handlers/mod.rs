//! One file per endpoint group.

pub mod examples;
pub mod modes;
pub mod ops;
pub mod placement;
pub mod response;
pub mod sweep;

use axum::http::header;
use axum::response::{IntoResponse, Response};

use super::cache::Cached;
use super::error::ApiError;
use super::negotiate::Repr;
use super::state::App;
use super::station_json;

/// A cached or fresh reply as an HTTP response.
pub fn reply(c: Cached) -> Response {
    ([(header::CONTENT_TYPE, c.content_type)], c.body).into_response()
}

/// Serve `route` for this representation and body from the cache, or run `solve` and
/// remember what it gives.
pub async fn cached<F, Fut>(
    app: &App,
    route: &'static str,
    repr: Repr,
    raw: axum::body::Bytes,
    solve: F,
) -> Result<Response, ApiError>
where
    F: FnOnce() -> Fut,
    Fut: std::future::Future<Output = Result<Cached, ApiError>>,
{
    if let Some(hit) = app.cache.get(route, repr as u8, &raw) {
        return Ok(reply(hit));
    }
    let fresh = solve().await?;
    app.cache.put(route, repr as u8, raw, fresh.clone());
    Ok(reply(fresh))
}

/// JSON bytes of a profile reply, written into a buffer sized for it up front (a profile
/// runs to hundreds of kB): the station table by [`station_json`], the rest by serde;
/// the same bytes as `serde_json::to_vec`, in less time.
pub fn profile_json(mut reply: crate::http::dto::ResponseBody) -> Vec<u8> {
    let stations = std::mem::take(&mut reply.stations);
    // ~370 bytes per station (more with the time-domain fields).
    station_json::with_stations(&reply, &stations, 4096 + 512 * stations.len())
}

/// A reply body in the chosen representation.
pub fn body(
    repr: Repr,
    json: impl FnOnce() -> Vec<u8>,
    csv: impl FnOnce() -> String,
    svg: impl FnOnce() -> String,
) -> Cached {
    match repr {
        Repr::Json => Cached {
            content_type: "application/json",
            body: json().into(),
        },
        Repr::Csv => Cached {
            content_type: "text/csv; charset=utf-8",
            body: csv().into(),
        },
        Repr::Svg => Cached {
            content_type: "image/svg+xml",
            body: svg().into(),
        },
        // No analysis endpoint offers XML.
        Repr::Xml => Cached {
            content_type: "application/json",
            body: json().into(),
        },
    }
}

/// Validate the case and add the model-type violations (time_domain here, time-domain
/// options without it), every one at once.
pub fn validate_with(
    spec: crate::engine::case::CaseSpec,
    units: crate::http::dto::Units,
    misuse: Vec<crate::engine::case::Violation>,
) -> Result<crate::engine::case::Case, ApiError> {
    match spec.validate_in(units.system()) {
        Ok(v) if misuse.is_empty() => Ok(v),
        Ok(_) => Err(ApiError::invalid(misuse)),
        Err(mut v) => {
            v.extend(misuse);
            Err(ApiError::invalid(v))
        }
    }
}
