//! One error type for the API, rendered as RFC 9457 `application/problem+json`, and the
//! JSON extractor whose rejections use it (with a pointer to the offending field).

use axum::body::Bytes;
use axum::extract::{FromRequest, Request};
use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::de::DeserializeOwned;

use super::dto::{FieldError, Problem};
use crate::engine::case::Violation;

/// Media type of problem details.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// Everything a request can fail with. Each variant's status is in `status()`.
#[derive(Debug, Clone)]
pub enum ApiError {
    /// 400: the body is not JSON (syntax error, truncated, too deeply nested).
    MalformedJson(String),
    /// 415: the body is not declared as JSON.
    UnsupportedMediaType(String),
    /// 413: the body exceeds the configured limit.
    PayloadTooLarge(String),
    /// 422: the request is JSON but not a valid case; every bad field named.
    Invalid(String, Vec<FieldError>),
    /// 422: a valid case the physics cannot answer (undamped resonance).
    Unsolvable(String),
    /// 404.
    NotFound(String),
    /// 406: no representation the client accepts.
    NotAcceptable(String),
    /// 401: a bearer token is required.
    Unauthorized(String),
    /// 429: this client sends too fast; retry after the given seconds.
    TooManyRequests(u64),
    /// 503: the server is at its concurrency limit or timed out; retry after seconds.
    Overloaded(String, u64),
    /// 500: a bug; the detail never carries internals.
    Internal,
}

impl ApiError {
    /// The HTTP status.
    pub fn status(&self) -> StatusCode {
        match self {
            ApiError::MalformedJson(_) => StatusCode::BAD_REQUEST,
            ApiError::UnsupportedMediaType(_) => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            ApiError::PayloadTooLarge(_) => StatusCode::PAYLOAD_TOO_LARGE,
            ApiError::Invalid(..) | ApiError::Unsolvable(_) => StatusCode::UNPROCESSABLE_ENTITY,
            ApiError::NotFound(_) => StatusCode::NOT_FOUND,
            ApiError::NotAcceptable(_) => StatusCode::NOT_ACCEPTABLE,
            ApiError::Unauthorized(_) => StatusCode::UNAUTHORIZED,
            ApiError::TooManyRequests(_) => StatusCode::TOO_MANY_REQUESTS,
            ApiError::Overloaded(..) => StatusCode::SERVICE_UNAVAILABLE,
            ApiError::Internal => StatusCode::INTERNAL_SERVER_ERROR,
        }
    }

    /// Validation violations → 422 naming every field.
    pub fn invalid(violations: Vec<Violation>) -> Self {
        let n = violations.len();
        ApiError::Invalid(
            format!(
                "the case is not valid: {n} field{} to fix",
                if n == 1 { "" } else { "s" }
            ),
            violations
                .into_iter()
                .map(|v| FieldError {
                    pointer: v.pointer,
                    message: v.message,
                })
                .collect(),
        )
    }

    /// The problem document.
    pub fn problem(&self) -> Problem {
        let (slug, title, detail, errors) = match self {
            ApiError::MalformedJson(d) => ("malformed-json", "Malformed JSON", d.clone(), vec![]),
            ApiError::UnsupportedMediaType(d) => (
                "unsupported-media-type",
                "Unsupported media type",
                d.clone(),
                vec![],
            ),
            ApiError::PayloadTooLarge(d) => {
                ("payload-too-large", "Payload too large", d.clone(), vec![])
            }
            ApiError::Invalid(d, e) => ("invalid-input", "Invalid input", d.clone(), e.clone()),
            ApiError::Unsolvable(d) => {
                ("unsolvable", "The case cannot be solved", d.clone(), vec![])
            }
            ApiError::NotFound(d) => ("not-found", "Not found", d.clone(), vec![]),
            ApiError::NotAcceptable(d) => ("not-acceptable", "Not acceptable", d.clone(), vec![]),
            ApiError::Unauthorized(d) => ("unauthorized", "Unauthorized", d.clone(), vec![]),
            ApiError::TooManyRequests(s) => (
                "too-many-requests",
                "Too many requests",
                format!("this client is over its request rate; retry after {s} s"),
                vec![],
            ),
            ApiError::Overloaded(d, _) => ("overloaded", "Service overloaded", d.clone(), vec![]),
            ApiError::Internal => (
                "internal",
                "Internal error",
                "the server failed to answer this request; it has been logged".to_string(),
                vec![],
            ),
        };
        Problem {
            kind: format!("urn:aosd:problem:{slug}"),
            title: title.into(),
            status: self.status().as_u16(),
            detail,
            errors,
        }
    }
}

/// Render a problem with its status and content type.
pub fn problem_response(status: StatusCode, problem: &Problem) -> Response {
    let body = serde_json::to_vec(problem).unwrap_or_else(|_| b"{}".to_vec());
    let mut res = (status, body).into_response();
    res.headers_mut()
        .insert(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON));
    res
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let mut res = problem_response(self.status(), &self.problem());
        let retry = match self {
            ApiError::Overloaded(_, s) | ApiError::TooManyRequests(s) => Some(s),
            _ => None,
        };
        if let Some(s) = retry {
            res.headers_mut()
                .insert(header::RETRY_AFTER, HeaderValue::from(s));
        }
        if matches!(self, ApiError::Unauthorized(_)) {
            res.headers_mut().insert(
                header::WWW_AUTHENTICATE,
                HeaderValue::from_static("Bearer realm=\"aosd\""),
            );
        }
        res
    }
}

/// A JSON body decoded like [`ApiJson`], with its raw bytes kept (the reply cache is
/// keyed by them).
pub struct ApiBody<T> {
    /// The decoded value.
    pub value: T,
    /// The body as received.
    pub raw: Bytes,
}

impl<S, T> FromRequest<S> for ApiBody<T>
where
    T: DeserializeOwned,
    S: Send + Sync,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        let raw = json_bytes(req, state).await?;
        Ok(ApiBody {
            value: decode(&raw)?,
            raw,
        })
    }
}

/// A JSON body, decoded with the path of any failure, so a wrong type or a missing field
/// comes back as a 422 naming `/string/3/od`, and malformed JSON as a 400.
pub struct ApiJson<T>(pub T);

impl<S, T> FromRequest<S> for ApiJson<T>
where
    T: DeserializeOwned,
    S: Send + Sync,
{
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &S) -> Result<Self, Self::Rejection> {
        let bytes = json_bytes(req, state).await?;
        decode(&bytes).map(ApiJson)
    }
}

/// The body of a request declared as JSON (415 otherwise; 413 past the limit).
async fn json_bytes<S: Send + Sync>(req: Request, state: &S) -> Result<Bytes, ApiError> {
    let ct = req
        .headers()
        .get(header::CONTENT_TYPE)
        .and_then(|v| v.to_str().ok())
        .unwrap_or("")
        .to_string();
    if !is_json(&ct) {
        return Err(ApiError::UnsupportedMediaType(format!(
            "send the body as application/json (got {})",
            if ct.is_empty() {
                "no Content-Type".to_string()
            } else {
                format!("Content-Type {ct}")
            }
        )));
    }
    let bytes = Bytes::from_request(req, state).await.map_err(|e| {
        if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::PayloadTooLarge(format!("the body exceeds the server's limit: {e}"))
        } else {
            ApiError::MalformedJson(format!("the body could not be read: {e}"))
        }
    })?;
    Ok(bytes)
}

fn is_json(ct: &str) -> bool {
    let essence = ct
        .split(';')
        .next()
        .unwrap_or("")
        .trim()
        .to_ascii_lowercase();
    essence == "application/json"
        || (essence.starts_with("application/") && essence.ends_with("+json"))
}

/// Decode JSON with the failing path as a JSON pointer.
///
/// 400 exactly when the body is not one well-formed JSON value (syntax, truncation,
/// trailing characters, not UTF-8, nested past serde_json's depth limit); otherwise a 422
/// naming the field, also where serde_json calls the error a syntax error (a number out
/// of range such as `1e400`, a number where a string value is expected).
pub fn decode<T: DeserializeOwned>(bytes: &[u8]) -> Result<T, ApiError> {
    use serde_json::error::Category;
    // A valid body decodes at half the cost without tracking the path (2.4 against
    // 5.2 µs for the baseline case); only a bad one is decoded again to name the field.
    if let Ok(v) = serde_json::from_slice(bytes) {
        return Ok(v);
    }
    let de = &mut serde_json::Deserializer::from_slice(bytes);
    let err = match serde_path_to_error::deserialize(&mut *de) {
        Ok(v) => {
            return match de.end() {
                Ok(()) => Ok(v),
                Err(e) => Err(ApiError::MalformedJson(format!(
                    "the body is not valid JSON: {e}"
                ))),
            };
        }
        Err(err) => err,
    };
    let mut pointer = pointer_of(err.path());
    let inner = err.into_inner();
    let class = inner.classify();
    let message = inner.to_string();
    // Why the body is not well-formed JSON, if it is not.
    let malformed = || -> Option<String> {
        if let Err(e) = std::str::from_utf8(bytes) {
            return Some(format!("the body is not UTF-8: {e}"));
        }
        serde_json::from_slice::<serde::de::IgnoredAny>(bytes)
            .err()
            .map(|e| e.to_string())
    };
    let message = match class {
        Category::Eof | Category::Io => {
            return Err(ApiError::MalformedJson(format!(
                "the body is not valid JSON: {message}"
            )));
        }
        Category::Syntax | Category::Data => {
            if let Some(why) = malformed() {
                let why = if class == Category::Syntax {
                    message
                } else {
                    why
                };
                return Err(ApiError::MalformedJson(format!(
                    "the body is not valid JSON: {why}"
                )));
            }
            if class == Category::Syntax {
                message.replacen(
                    "expected value",
                    "expected a value of the documented type",
                    1,
                )
            } else {
                public_message(&message)
            }
        }
    };
    // A missing or duplicate field is reported at its parent object (unknown fields
    // already carry their own key in the path).
    if let Some(rest) = message
        .strip_prefix("missing field `")
        .or_else(|| message.strip_prefix("duplicate field `"))
        && let Some(name) = rest.split('`').next()
    {
        pointer = format!("{pointer}/{}", escape_pointer(name));
    }
    if pointer.is_empty() {
        pointer = "/".into();
    }
    Err(ApiError::Invalid(
        "the request does not match the schema".into(),
        vec![FieldError { pointer, message }],
    ))
}

/// serde's message in the API's words: JSON types, not Rust type names (`struct Aot`,
/// `f64`, `u32`).
fn public_message(message: &str) -> String {
    let mut out = message.to_string();
    if let Some(i) = out.find("expected struct ") {
        let start = i + "expected ".len();
        let name_end = out[start + "struct ".len()..]
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .map_or(out.len(), |k| start + "struct ".len() + k);
        out.replace_range(start..name_end, "an object");
    }
    for (rust, json) in [
        ("expected f64", "expected a number"),
        (
            "expected u32",
            "expected a whole number from 0 to 4294967295",
        ),
        ("expected usize", "expected a non-negative whole number"),
    ] {
        if let Some(rest) = out.strip_prefix(rust) {
            out = format!("{json}{rest}");
        } else {
            out = out.replace(&format!(", {rust}"), &format!(", {json}"));
        }
    }
    out
}

fn escape_pointer(s: &str) -> String {
    s.replace('~', "~0").replace('/', "~1")
}

fn pointer_of(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for seg in path.iter() {
        match seg {
            Segment::Seq { index } => out.push_str(&format!("/{index}")),
            Segment::Map { key } => out.push_str(&format!("/{}", escape_pointer(key))),
            Segment::Enum { .. } | Segment::Unknown => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::http::dto::Case;

    #[test]
    fn wrong_types_name_the_field() {
        let body = br#"{"string":[{"name":"a","od":"big","id":0.1,"length":1}],"aot":{"spring_rate":1,"pump_open_area":1,"pressure_drop":1,"frequency":1},"well":{"friction_factor":0}}"#;
        let Err(ApiError::Invalid(_, e)) = decode::<Case>(body) else {
            panic!()
        };
        assert_eq!(e[0].pointer, "/string/0/od");
    }

    #[test]
    fn missing_and_unknown_fields_name_the_field() {
        let body = br#"{"string":[{"name":"a","id":0.1,"length":1}],"aot":{"spring_rate":1,"pump_open_area":1,"pressure_drop":1,"frequency":1},"well":{"friction_factor":0}}"#;
        let Err(ApiError::Invalid(_, e)) = decode::<Case>(body) else {
            panic!()
        };
        assert_eq!(e[0].pointer, "/string/0/od");
        let body = br#"{"string":[],"aot":{"spring_rate":1,"pump_open_area":1,"pressure_drop":1,"frequency":1,"frequncy":2},"well":{"friction_factor":0}}"#;
        let Err(ApiError::Invalid(_, e)) = decode::<Case>(body) else {
            panic!()
        };
        assert_eq!(e[0].pointer, "/aot/frequncy");
    }

    #[test]
    fn malformed_json_is_a_400() {
        let Err(e) = decode::<Case>(b"{\"string\": [") else {
            panic!()
        };
        assert_eq!(e.status(), StatusCode::BAD_REQUEST);
        let deep = "[".repeat(10_000);
        let Err(e) = decode::<Case>(deep.as_bytes()) else {
            panic!()
        };
        assert_eq!(e.status(), StatusCode::BAD_REQUEST);
    }
}
