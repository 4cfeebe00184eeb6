//! `POST /v1/placement`: scan tool positions and rank them.

use axum::extract::State;
use axum::http::HeaderMap;
use axum::response::Response;

use crate::engine::case::{Case, Violation};
use crate::engine::placement::{self, Criteria, RankBy, Scan};
use crate::engine::units::Quantity as Q;
use crate::http::cache::Cached;
use crate::http::convert::{self, CaseParts};
use crate::http::dto::{PlacementBody, PlacementRequest, Problem, RankByType};
use crate::http::error::{ApiBody, ApiError};
use crate::http::handlers::{body, cached};
use crate::http::negotiate::{Repr, negotiate};
use crate::http::render;
use crate::http::state::App;

/// The request in engine terms (SI), validated: the case, the scan and the criteria.
/// The one mapping the handler and the fuzz tests share.
pub fn prepare(req: &PlacementRequest) -> Result<(Case, Scan, Criteria), ApiError> {
    let units = req.units.unwrap_or_default();
    let sys = units.system();
    let parts = CaseParts {
        units,
        string: &req.string,
        aot: Some(&req.aot),
        well: Some(&req.well),
        ends: req.ends.as_ref(),
        model: req.model.as_ref(),
        output: req.output.as_ref(),
    };
    let to_si = |q: Q, v: f64| sys.to_si(q, v);
    let scan = match (
        &req.scan.positions,
        req.scan.from,
        req.scan.to,
        req.scan.step,
    ) {
        (Some(p), None, None, None) => {
            Scan::Positions(p.iter().map(|&x| to_si(Q::Length, x)).collect())
        }
        (None, Some(from), Some(to), Some(step)) => Scan::Range {
            from: to_si(Q::Length, from),
            to: to_si(Q::Length, to),
            step: to_si(Q::Length, step),
        },
        _ => {
            return Err(ApiError::invalid(vec![Violation {
                pointer: "/scan".into(),
                message: "give either positions, or from, to and step".into(),
            }]));
        }
    };
    let c = req.criteria.clone().unwrap_or_default();
    let criteria = Criteria {
        min_displacement: c.min_displacement.map(|v| to_si(Q::Displacement, v)),
        min_velocity: c.min_velocity.map(|v| to_si(Q::Velocity, v)),
        acceleration_limit_g: c.acceleration_limit_g,
        element_length: c.element_length.map(|v| to_si(Q::Length, v)),
        rank_by: match c.rank_by {
            None | Some(RankByType::EffectiveLength) => RankBy::EffectiveLength,
            Some(RankByType::DeliveredWob) => RankBy::DeliveredWob,
        },
        transfer: req.transfer.as_ref().map(|t| convert::slide(t, units, 0.0)),
    };
    let misuse =
        crate::http::convert::model_type_violations(req.model.as_ref(), false, "/v1/placement");
    let case = crate::http::handlers::validate_with(parts.to_spec(), units, misuse)?;
    let mut violations = scan.validate_in(&case, units.system());
    violations.extend(criteria.validate_in(&case, units.system()));
    if !violations.is_empty() {
        return Err(ApiError::invalid(violations));
    }
    Ok((case, scan, criteria))
}

/// Move the AOT along the string (the bit depth stays; the tool's length comes out of
/// the top component), solve the wave model at every candidate, and rank them by the
/// length of string vibrating above the threshold (or, with `criteria.rank_by:
/// "delivered_wob"` and a `transfer` slide, by the weight on bit the slide delivers with
/// the tool's vibration), with sensitive components' acceleration limits as
/// constraints. Returns every candidate and the best one's full profile.
///
/// `Accept: text/csv` gives the candidate table, `Accept: image/svg+xml` a plot.
#[utoipa::path(post, path = "/v1/placement", tag = "analysis",
    request_body(content = PlacementRequest),
    responses(
        (status = 200, description = "Every candidate, ranked, and the best profile",
            content((PlacementBody = "application/json"), (String = "text/csv"), (String = "image/svg+xml"))),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 406, description = "Unsupported Accept", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid case, scan or criteria; more than 5000 candidates", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "At the concurrency limit", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn post_placement(
    State(app): State<App>,
    headers: HeaderMap,
    body_in: ApiBody<PlacementRequest>,
) -> Result<Response, ApiError> {
    let req = body_in.value;
    let repr = negotiate(&headers, &[Repr::Json, Repr::Csv, Repr::Svg])?;
    let units = req.units.unwrap_or_default();
    let sys = units.system();
    let (case, scan, criteria) = prepare(&req)?;
    let threads = app.config.concurrency().min(
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1),
    );
    let app2 = app.clone();
    cached(&app, "/v1/placement", repr, body_in.raw, || async move {
        // Rendered on the compute pool too: the async workers are kept for I/O.
        app2.compute("placement", move |cancel| -> Result<Cached, ApiError> {
            let result = placement::scan_with(&case, &scan, &criteria, threads, Some(cancel));
            if result.cancelled {
                // Never remember a partial scan.
                return Err(ApiError::Overloaded("the scan was cancelled".into(), 1));
            }
            Ok(body(
                repr,
                || {
                    serde_json::to_vec(&convert::placement_body(&case, &result, units))
                        .unwrap_or_default()
                },
                || render::placement_csv(&result, sys),
                || render::placement_svg(&case, &result, sys),
            ))
        })
        .await?
    })
    .await
}
