//! `POST /v1/modes`: natural frequencies (and mode shapes) of the undamped string.

use axum::extract::State;

use crate::engine::case::{Excitation, Violation};
use crate::engine::modes::ModeCounter;
use crate::engine::response;
use crate::engine::units::Quantity;
use crate::http::convert::CaseParts;
use crate::http::dto::{Mode, ModesBody, ModesRequest, Problem};
use crate::http::error::{ApiError, ApiJson};
use crate::http::negotiate::{Repr, negotiate};
use crate::http::state::App;

/// Highest `max_frequency` accepted, Hz.
pub const MAX_MODES_FREQUENCY: f64 = 500.0;
/// Most modes returned.
pub const MAX_MODES: usize = 2_000;
/// Most modes returned with shapes.
pub const MAX_MODE_SHAPES: usize = 200;

/// Every natural frequency of the undamped string below `max_frequency` (counted by
/// Wittrick–Williams, so none is missed), with mode shapes on request. The AOT is its
/// pipe body; in force excitation its spring k_s is in series (lower frequencies).
#[utoipa::path(post, path = "/v1/modes", tag = "analysis",
    request_body(content = ModesRequest),
    responses(
        (status = 200, description = "Natural frequencies", body = ModesBody),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 406, description = "Unsupported Accept (JSON only)", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid input (every bad field named)", body = Problem, content_type = "application/problem+json"),
        (status = 503, description = "At the concurrency limit", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn post_modes(
    State(app): State<App>,
    headers: axum::http::HeaderMap,
    ApiJson(req): ApiJson<ModesRequest>,
) -> Result<axum::Json<ModesBody>, ApiError> {
    negotiate(&headers, &[Repr::Json])?;
    let units = req.units.unwrap_or_default();
    let parts = CaseParts {
        units,
        string: &req.string,
        aot: req.aot.as_ref(),
        well: req.well.as_ref(),
        ends: req.ends.as_ref(),
        model: req.model.as_ref(),
        output: req.output.as_ref(),
    };
    let mut spec = parts.to_spec();
    spec.structure_only = req.aot.is_none();
    // time_domain is accepted: the undamped modes do not depend on the damping model
    // (its time options have no role here); time options without it are refused.
    let mut violations =
        crate::http::convert::model_type_violations(req.model.as_ref(), true, "/v1/modes");
    let fmax = req.max_frequency;
    if !(fmax.is_finite() && fmax > 0.0 && fmax <= MAX_MODES_FREQUENCY) {
        violations.push(Violation {
            pointer: "/max_frequency".into(),
            message: format!("max_frequency must be in (0, {MAX_MODES_FREQUENCY}] Hz, got {fmax}"),
        });
    }
    let case = match spec.validate_in(units.system()) {
        Ok(c) if violations.is_empty() => c,
        Ok(_) => return Err(ApiError::invalid(violations)),
        Err(mut v) => {
            v.extend(violations);
            return Err(ApiError::invalid(v));
        }
    };
    let shapes = req.mode_shapes.unwrap_or(false);
    let sys = units.system();
    let body = app
        .compute("modes", move |_| -> Result<ModesBody, ApiError> {
            let excitation = case.wave_options().excitation;
            let counter = ModeCounter::new(&case, excitation);
            // A cheap count first: refuse absurd requests before bisecting them.
            let count = counter.count_below(2.0 * std::f64::consts::PI * fmax);
            if count > MAX_MODES {
                return Err(ApiError::invalid(vec![Violation {
                    pointer: "/max_frequency".into(),
                    message: format!(
                        "{count} modes lie below {fmax} Hz; at most {MAX_MODES} are returned, lower max_frequency"
                    ),
                }]));
            }
            if shapes && count > MAX_MODE_SHAPES {
                return Err(ApiError::invalid(vec![Violation {
                    pointer: "/mode_shapes".into(),
                    message: format!(
                        "{count} modes lie below {fmax} Hz; shapes are returned for at most {MAX_MODE_SHAPES}, lower max_frequency"
                    ),
                }]));
            }
            let modes = counter.frequencies_below(fmax);
            let stations = shapes.then(|| {
                response::wave_stations(&case)
                    .into_iter()
                    .map(|(s, _, _)| s)
                    .collect::<Vec<f64>>()
            });
            let mut list = Vec::with_capacity(modes.frequencies.len());
            for (i, &f) in modes.frequencies.iter().enumerate() {
                let shape = stations
                    .as_ref()
                    .map(|st| ModeCounter::shape(&case, excitation, f, st));
                list.push(Mode {
                    number: i + 1,
                    frequency: f,
                    shape,
                });
            }
            let mut warnings = Vec::new();
            if modes.rigid_body {
                warnings.push("neither end holds the string: mode 1 is the rigid-body mode at 0 Hz".into());
            }
            if excitation == Excitation::Force {
                warnings.push("force excitation: the AOT spring k_s is in series, which lowers every frequency".into());
            }
            Ok(ModesBody {
                units,
                natural_frequencies: modes.frequencies,
                modes: list,
                rigid_body: modes.rigid_body,
                stations: stations.map(|st| st.iter().map(|&s| sys.from_si(Quantity::Length, s)).collect()),
                warnings,
            })
        })
        .await??;
    Ok(axum::Json(body))
}
