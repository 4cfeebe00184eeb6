//! Content negotiation: JSON by default, CSV or SVG when the client asks for them.

use axum::http::{HeaderMap, HeaderValue, header};
use axum::response::{IntoResponse, Response};

use super::error::ApiError;

/// A representation of a result.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Repr {
    /// `application/json`.
    Json,
    /// `text/csv`: the station (or candidate, or frequency) table, header first.
    Csv,
    /// `image/svg+xml`: a plot.
    Svg,
    /// `application/xml`: a WITSML document (examples exported with `?format=witsml`).
    Xml,
}

impl Repr {
    fn media(self) -> &'static str {
        match self {
            Repr::Json => "application/json",
            Repr::Csv => "text/csv",
            Repr::Svg => "image/svg+xml",
            Repr::Xml => "application/xml",
        }
    }
}

/// Pick the best of `offered` for the request's `Accept` (q-values honoured; no Accept
/// header, `*/*` or `application/*` mean JSON). None acceptable → 406.
pub fn negotiate(headers: &HeaderMap, offered: &[Repr]) -> Result<Repr, ApiError> {
    let Some(accept) = headers.get(header::ACCEPT) else {
        return Ok(offered[0]);
    };
    let accept = accept.to_str().unwrap_or("");
    if accept.trim().is_empty() {
        return Ok(offered[0]);
    }
    // Scores in thousandths of q (q has at most three decimals, RFC 9110).
    let mut best: Option<(u32, usize, Repr)> = None;
    for range in accept.split(',') {
        let mut parts = range.split(';');
        let media = parts.next().unwrap_or("").trim().to_ascii_lowercase();
        let mut q = 1.0f32;
        for p in parts {
            if let Some(v) = p.trim().strip_prefix("q=") {
                q = v.trim().parse().unwrap_or(0.0);
            }
        }
        if q <= 0.0 {
            continue;
        }
        for (rank, &r) in offered.iter().enumerate() {
            let m = r.media();
            let (ty, _) = m.split_once('/').unwrap_or((m, ""));
            let matches = media == m
                || media == "*/*"
                || media == format!("{ty}/*")
                || (r == Repr::Json && media == "application/problem+json");
            // Specific matches beat wildcards at equal q; earlier offers break ties.
            if matches {
                let score = (q * 1000.0).round() as u32 * 2 + u32::from(media == m);
                if best.is_none_or(|(s, k, _)| score > s || (score == s && rank < k)) {
                    best = Some((score, rank, r));
                }
            }
        }
    }
    best.map(|(_, _, r)| r).ok_or_else(|| {
        ApiError::NotAcceptable(format!(
            "this resource is available as {}; the request accepts only {accept}",
            offered
                .iter()
                .map(|r| r.media())
                .collect::<Vec<_>>()
                .join(", ")
        ))
    })
}

/// A text body with its media type.
pub fn text(repr: Repr, body: String) -> Response {
    let ct = match repr {
        Repr::Csv => "text/csv; charset=utf-8",
        Repr::Svg => "image/svg+xml",
        Repr::Json => "application/json",
        Repr::Xml => "application/xml",
    };
    let mut res = body.into_response();
    res.headers_mut()
        .insert(header::CONTENT_TYPE, HeaderValue::from_static(ct));
    res
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pick(accept: &str) -> Result<Repr, ApiError> {
        let mut h = HeaderMap::new();
        h.insert(header::ACCEPT, HeaderValue::from_str(accept).unwrap());
        negotiate(&h, &[Repr::Json, Repr::Csv, Repr::Svg])
    }

    #[test]
    fn accept_header_selects_the_representation() {
        assert_eq!(pick("text/csv").unwrap(), Repr::Csv);
        assert_eq!(pick("image/svg+xml").unwrap(), Repr::Svg);
        assert_eq!(pick("*/*").unwrap(), Repr::Json);
        assert_eq!(pick("text/csv;q=0.5, image/svg+xml").unwrap(), Repr::Svg);
        assert_eq!(pick("text/*").unwrap(), Repr::Csv);
        assert_eq!(
            pick("application/json, text/csv;q=0.9").unwrap(),
            Repr::Json
        );
        assert!(pick("application/xml").is_err());
        let mut h = HeaderMap::new();
        h.insert(
            header::ACCEPT,
            HeaderValue::from_static("text/xml, application/xml"),
        );
        assert_eq!(negotiate(&h, &[Repr::Xml]).unwrap(), Repr::Xml);
        assert!(pick("text/csv;q=0").is_err());
    }
}
