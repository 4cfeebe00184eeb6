//! The built-in cases: the paper's tables, embedded in the binary.

use axum::extract::Path;
use axum::response::{IntoResponse, Response};

use crate::http::dto::{ExampleInfo, ExampleList, ExampleQuery, Problem};
use crate::http::error::ApiError;
use crate::http::negotiate::{Repr, negotiate};

/// One built-in case.
pub struct Example {
    /// Name in the URL.
    pub name: &'static str,
    /// Title.
    pub title: &'static str,
    /// Description.
    pub description: &'static str,
    /// The JSON, ready to POST.
    pub json: &'static str,
}

/// Every built-in case.
pub const EXAMPLES: &[Example] = &[
    Example {
        name: "aot3-baseline",
        title: "Table 3 baseline string with AOT-3 (SI)",
        description: "The paper's parametric-study string (Table 3: bit, motor, MWD subs, 2 NMDC, 2400 ft of 5\" drill pipe, AOT-3, drill pipe to surface; 4027 m) driven by AOT-3 (Table 4: k_s 6.12 MN/m, A_p 0.010 m², ΔP 5.86 MPa, 19 Hz), μ = 0.2, wave model.",
        json: include_str!("../../../cases/aot3-baseline.json"),
    },
    Example {
        name: "aot3-baseline-field",
        title: "Table 3 baseline string with AOT-3 (field units)",
        description: "The same case as aot3-baseline in oilfield units (ft, in, psi, lbf/in, in²), as Table 3 prints it.",
        json: include_str!("../../../cases/aot3-baseline-field.json"),
    },
    Example {
        name: "aot3-stiff",
        title: "Table 5 stiff string with AOT-3",
        description: "Table 5: 1000 ft of 5.5\" heavy-weight drill pipe above AOT-3 instead of drill pipe; the paper finds a slightly lower amplitude above the tool than the baseline.",
        json: include_str!("../../../cases/aot3-stiff.json"),
    },
    Example {
        name: "aot3-paper",
        title: "The published model on Table 4 (AOT-3)",
        description: "Model 1 as printed: a 457.2 m bar of 5\" × 4.28\" drill pipe tied by k_f1 = 26.3 MN/m to AOT-3 at 19 Hz, μ = 0.2; the paper's figures are ≈ 9.75 mm at the tool and ≈ 9.51 mm 500 and 1000 ft up-hole.",
        json: include_str!("../../../cases/aot3-paper.json"),
    },
    Example {
        name: "aot1-functional",
        title: "AOT-1 functional test (Table 1)",
        description: "Surface functional test of AOT-1 (2.13 m, k_s 6.13 MN/m, A_p 0.01 m², ΔP 6.20 MPa, 19 Hz), paper model, undamped: 15.86 mm at the tool with the printed normalisation (13.00 mm exact).",
        json: include_str!("../../../cases/aot1-functional.json"),
    },
    Example {
        name: "aot2-functional",
        title: "AOT-2 functional test (Table 2)",
        description: "Surface functional test of AOT-2 (4.72 m, k_s 4.5 MN/m, A_p 0.006 m², ΔP 3.2 MPa, 6.07 Hz), paper model, undamped.",
        json: include_str!("../../../cases/aot2-functional.json"),
    },
];

/// List the built-in cases.
#[utoipa::path(get, path = "/v1/examples", tag = "examples",
    responses(
        (status = 200, description = "The built-in cases", body = ExampleList),
        (status = 406, description = "Unsupported Accept (JSON only)", body = Problem, content_type = "application/problem+json")))]
pub async fn list_examples(
    headers: axum::http::HeaderMap,
) -> Result<axum::Json<ExampleList>, ApiError> {
    negotiate(&headers, &[Repr::Json])?;
    Ok(axum::Json(ExampleList {
        examples: EXAMPLES
            .iter()
            .map(|e| ExampleInfo {
                name: e.name.into(),
                title: e.title.into(),
                description: e.description.into(),
            })
            .collect(),
    }))
}

/// One built-in case, ready to POST to /v1/response.
#[utoipa::path(get, path = "/v1/examples/{name}", tag = "examples",
    params(("name" = String, Path, description = "Example name, e.g. aot3-baseline"), ExampleQuery),
    responses(
        (status = 200, description = "The case (JSON), or its string as a WITSML tubulars document with ?format=witsml",
            content((crate::http::dto::Case = "application/json"), (String = "application/xml"))),
        (status = 406, description = "Accept excludes the format's media type", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Unknown format", body = Problem, content_type = "application/problem+json"),
        (status = 404, description = "No such example", body = Problem, content_type = "application/problem+json")))]
pub async fn get_example(
    Path(name): Path<String>,
    headers: axum::http::HeaderMap,
    axum::extract::Query(q): axum::extract::Query<ExampleQuery>,
) -> Result<Response, ApiError> {
    let e = EXAMPLES.iter().find(|e| e.name == name).ok_or_else(|| {
        ApiError::NotFound(format!(
            "no example named {name:?}; the examples are {}",
            EXAMPLES
                .iter()
                .map(|e| e.name)
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })?;
    match q.format.as_deref() {
        None | Some("json") => negotiate(&headers, &[Repr::Json]).map(|_| ())?,
        Some("witsml") => negotiate(&headers, &[Repr::Xml]).map(|_| ())?,
        Some(_) => {}
    }
    match q.format.as_deref() {
        None | Some("json") => Ok((
            [(axum::http::header::CONTENT_TYPE, "application/json")],
            e.json,
        )
            .into_response()),
        Some("witsml") => {
            let case: crate::http::dto::Case =
                serde_json::from_str(e.json).map_err(|_| ApiError::Internal)?;
            Ok((
                [(axum::http::header::CONTENT_TYPE, "application/xml")],
                crate::witsml::export_tubulars(&case),
            )
                .into_response())
        }
        Some(other) => Err(ApiError::invalid(vec![crate::engine::case::Violation {
            pointer: "/format".into(),
            message: format!("format must be json or witsml, got {other:?}"),
        }])),
    }
}

/// Map WITSML 1.4.1.1 documents (tubulars, optionally a trajectory) to a case, ready to
/// POST to the other endpoints. Bad XML or an unmappable component gives a 422 whose
/// pointers name the element, e.g. `/tubular/tubularComponent[3]/od`.
#[utoipa::path(post, path = "/v1/import/witsml", tag = "examples",
    request_body(content = crate::http::dto::WitsmlImport),
    responses(
        (status = 200, description = "The case (SI)", body = crate::http::dto::Case),
        (status = 400, description = "Malformed JSON", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not JSON", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "The documents do not map to a valid case (every bad element named)", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn import_witsml(
    crate::http::error::ApiJson(req): crate::http::error::ApiJson<crate::http::dto::WitsmlImport>,
) -> Result<axum::Json<crate::http::dto::Case>, ApiError> {
    let opts = crate::witsml::ImportOptions {
        units: req.units.unwrap_or_default(),
        aot: req.aot,
        well: req.well,
        aot_sequence: req.aot_sequence,
        tubular_uid: None,
        trajectory_uid: None,
    };
    crate::witsml::import(&req.tubulars, req.trajectory.as_deref(), &opts)
        .map(axum::Json)
        .map_err(|e| {
            ApiError::Invalid(
                format!(
                    "the WITSML documents do not map to a valid case: {} field(s) to fix",
                    e.len()
                ),
                e,
            )
        })
}
