//! The bad-input catalogue: one table of distinct bad requests across every endpoint,
//! each with the status it must get and the JSON pointers its problem body must name.
//!
//! For every entry the test checks the status, that the body is an RFC 9457 problem
//! (`application/problem+json`, `status` equal to the HTTP status, `type`, `title`,
//! `detail`), the exact set of `errors[].pointer` (none for transport errors), that the
//! body carries no internals (panics, source paths, Rust paths), and then that the server
//! still answers `/healthz` and solves the baseline case correctly (δ = 9.575 mm).
//! Mismatches are collected and reported together, so one run shows every one.

use std::collections::BTreeSet;

use aosd::http::config::Config;
use reqwest::Method;
use serde_json::{Value, json};

use crate::helpers::*;

/// The baseline case (paper Table 3 string with AOT-3), as served by `/v1/examples`.
const BASELINE: &str = include_str!("../../cases/aot3-baseline.json");

/// δ = ΔP·A_p/k_s of the baseline, m.
const BASELINE_DELTA: f64 = 5.86e6 * 0.010 / 6.12e6;

/// Substrings a problem body must never contain: they would leak internals.
const INTERNALS: &[&str] = &[
    "panicked",
    "panic",
    "src/",
    ".rs:",
    "aosd::",
    "::",
    "RUST_BACKTRACE",
    "thread '",
    "/root/",
    "/home/",
    "/work/",
    "/tmp/",
    "target/",
    // Rust type names in serde's messages
    "struct ",
    "expected f64",
    "expected u32",
    "usize",
    "Vec<",
    "Option<",
];

/// What a request carries.
enum Payload {
    /// No body.
    Empty,
    /// Bytes as they are.
    Raw(Vec<u8>),
    /// A JSON value, serialised.
    Json(Value),
}

/// One bad request and what it must get.
struct Bad {
    name: String,
    method: Method,
    path: String,
    content_type: Option<&'static str>,
    accept: Option<&'static str>,
    body: Payload,
    status: u16,
    /// The exact set of pointers in `errors[]` (empty: no `errors` member).
    pointers: Vec<&'static str>,
}

impl Bad {
    fn bytes(&self) -> Vec<u8> {
        match &self.body {
            Payload::Empty => Vec::new(),
            Payload::Raw(b) => b.clone(),
            Payload::Json(v) => serde_json::to_vec(v).unwrap(),
        }
    }

    fn with_accept(mut self, accept: &'static str) -> Bad {
        self.accept = Some(accept);
        self
    }
}

fn base() -> Value {
    serde_json::from_str(BASELINE).unwrap()
}

fn case(f: impl FnOnce(&mut Value)) -> Value {
    let mut c = base();
    f(&mut c);
    c
}

/// A valid modes request (the baseline plus `max_frequency` 40 Hz), then `f`.
fn modes(f: impl FnOnce(&mut Value)) -> Value {
    case(|c| {
        c["max_frequency"] = json!(40.0);
        f(c)
    })
}

/// A valid sweep request (10–20 Hz, quadratic law, 500 ft above the tool), then `f`.
fn sweep(f: impl FnOnce(&mut Value)) -> Value {
    case(|c| {
        c["sweep"] =
            json!({"from": 10.0, "to": 20.0, "step": 1.0, "pressure_law": {"type": "quadratic"}});
        c["observe"] = json!([917.2]);
        f(c)
    })
}

/// A valid placement request (a coarse range scan), then `f`.
fn placement(f: impl FnOnce(&mut Value)) -> Value {
    case(|c| {
        c["scan"] = json!({"from": 40.0, "to": 3500.0, "step": 500.0});
        f(c)
    })
}

/// The baseline text with `from` replaced (which must occur) by `to`.
fn text_with(from: &str, to: &str) -> Vec<u8> {
    assert!(BASELINE.contains(from), "{from:?} is not in the baseline");
    BASELINE.replacen(from, to, 1).into_bytes()
}

/// A valid placement request as text with `from` replaced (which must occur) by `to`.
fn placement_text(from: &str, to: &str) -> Vec<u8> {
    let text = serde_json::to_string_pretty(&placement(|_| {})).unwrap();
    assert!(
        text.contains(from),
        "{from:?} is not in the placement request"
    );
    text.replacen(from, to, 1).into_bytes()
}

/// POST a JSON value.
fn post(name: &str, path: &str, body: Value, status: u16, pointers: &[&'static str]) -> Bad {
    Bad {
        name: name.into(),
        method: Method::POST,
        path: path.into(),
        content_type: Some("application/json"),
        accept: None,
        body: Payload::Json(body),
        status,
        pointers: pointers.to_vec(),
    }
}

/// POST raw bytes with a content type (or none).
fn raw(
    name: &str,
    path: &str,
    content_type: Option<&'static str>,
    body: impl Into<Vec<u8>>,
    status: u16,
    pointers: &[&'static str],
) -> Bad {
    Bad {
        name: name.into(),
        method: Method::POST,
        path: path.into(),
        content_type,
        accept: None,
        body: Payload::Raw(body.into()),
        status,
        pointers: pointers.to_vec(),
    }
}

/// A request without a body.
fn bare(name: &str, method: Method, path: &str, status: u16) -> Bad {
    Bad {
        name: name.into(),
        method,
        path: path.into(),
        content_type: None,
        accept: None,
        body: Payload::Empty,
        status,
        pointers: vec![],
    }
}

const R: &str = "/v1/response";
const M: &str = "/v1/modes";
const S: &str = "/v1/sweep";
const P: &str = "/v1/placement";
const JSON: Option<&str> = Some("application/json");

/// Every bad request.
#[rustfmt::skip]
fn catalogue() -> Vec<Bad> {
    let half = &BASELINE.as_bytes()[..BASELINE.len() / 2];
    let modes_text = serde_json::to_string(&modes(|_| {})).unwrap();
    let deep_seq = format!("{{\"string\": {}", "[".repeat(100_000));
    let deep_map = format!("{}1{}", "{\"a\":".repeat(5_000), "}".repeat(5_000));
    let many_components: Vec<Value> = (0..3_000)
        .map(|i| {
            let mut c = json!({"name": format!("c{i}"), "od": 0.127, "id": 0.109, "length": 1.0});
            if i == 10 {
                c["type"] = json!("aot");
            }
            c
        })
        .collect();
    let points_30k: Vec<f64> = (0..30_000).map(|i| f64::from(i) * 0.1).collect();
    let points_200k: Vec<f64> = (0..200_000).map(|i| f64::from(i) * 0.01 + 0.001).collect();
    let positions_6k: Vec<f64> = (0..6_000).map(|i| 40.0 + f64::from(i) * 0.5).collect();
    let observe_300: Vec<f64> = (0..300).map(|i| 10.0 * f64::from(i)).collect();
    let padded = format!("{{\"units\": \"si\", \"pad\": \"{}\"}}", "x".repeat((1 << 20) + 1));
    let long_name = "n".repeat(10_000);
    let pd = "\"pressure_drop\": 5.86e6";
    let paper = json!({"type": "paper", "bar": {"length": 457.2}, "fitting_stiffness": 26.3e6});

    vec![
        // ---- malformed and truncated JSON: 400, no pointers
        raw("empty body", R, JSON, "", 400, &[]),
        raw("whitespace only", R, JSON, " \n\t ", 400, &[]),
        raw("truncated case (first half)", R, JSON, half, 400, &[]),
        raw("unterminated array", R, JSON, "{\"string\": [", 400, &[]),
        raw("trailing garbage after the case", R, JSON, format!("{BASELINE} xyz"), 400, &[]),
        raw("two requests back to back", M, JSON, format!("{modes_text}{modes_text}"), 400, &[]),
        raw("single quotes", R, JSON, "{'string': []}", 400, &[]),
        raw("trailing comma", R, JSON, text_with("\"frequency\": 19.0}", "\"frequency\": 19.0,}"), 400, &[]),
        raw("comment in JSON", R, JSON, format!("// case\n{BASELINE}"), 400, &[]),
        raw("byte order mark", R, JSON, [b"\xEF\xBB\xBF".as_slice(), BASELINE.as_bytes()].concat(), 400, &[]),
        raw("invalid UTF-8 in a name", R, JSON, [b"{\"string\":[{\"name\":\"\xFF\xFE\"".as_slice(), b"}]}"].concat(), 400, &[]),
        raw("raw control character in a string", R, JSON, text_with("\"Bit\"", "\"B\u{1}it\""), 400, &[]),
        raw("NaN literal", R, JSON, text_with(pd, "\"pressure_drop\": NaN"), 400, &[]),
        raw("Infinity literal", S, JSON, text_with("\"spring_rate\": 6.12e6", "\"spring_rate\": Infinity"), 400, &[]),
        raw("-Infinity literal", M, JSON, modes_text.replacen("\"max_frequency\":40.0", "\"max_frequency\":-Infinity", 1), 400, &[]),
        raw("hex number", R, JSON, text_with("\"frequency\": 19.0", "\"frequency\": 0x13"), 400, &[]),
        raw("leading plus sign", R, JSON, text_with("\"frequency\": 19.0", "\"frequency\": +19"), 400, &[]),
        raw("top-level arrays nested 10000 deep", S, JSON, "[".repeat(10_000), 400, &[]),
        // ---- well-formed JSON the schema refuses where serde_json sees a syntax error
        raw("number 1e400", R, JSON, text_with(pd, "\"pressure_drop\": 1e400"), 422, &["/aot/pressure_drop"]),
        raw("number -1e400 in a length", P, JSON, placement_text("\"length\": 731.52", "\"length\": -1e400"), 422, &["/string/7/length"]),
        raw("number 1.8e308", R, JSON, text_with("\"frequency\": 19.0", "\"frequency\": 1.8e308"), 422, &["/aot/frequency"]),
        raw("lone surrogate escape", R, JSON, text_with("\"Bit\"", "\"\\ud800\""), 422, &["/string/0/name"]),
        raw("sequences nested 100000 deep (unterminated)", R, JSON, deep_seq, 400, &[]),
        raw("objects nested 5000 deep", M, JSON, deep_map, 422, &["/a"]),
        // ---- content types: 415
        raw("text/plain", R, Some("text/plain"), BASELINE, 415, &[]),
        raw("no content type", R, None, BASELINE, 415, &[]),
        raw("form encoded", S, Some("application/x-www-form-urlencoded"), "string=1", 415, &[]),
        raw("application/xml", M, Some("application/xml"), "<case/>", 415, &[]),
        raw("multipart", P, Some("multipart/form-data; boundary=x"), "--x--", 415, &[]),
        raw("json lookalike media type", R, Some("application/jsonp"), BASELINE, 415, &[]),
        // ---- bodies past the 1 MiB limit: 413
        raw("1 MiB + padding", R, JSON, padded, 413, &[]),
        post("200000 output points (> 1 MiB)", R, case(|c| c["output"] = json!({"points": points_200k})), 413, &[]),
        // ---- unsupported Accept: 406
        post("Accept application/xml", R, base(), 406, &[]).with_accept("application/xml"),
        post("Accept csv with q=0", R, base(), 406, &[]).with_accept("text/csv;q=0"),
        post("Accept text/html on sweep", S, sweep(|_| {}), 406, &[]).with_accept("text/html"),
        post("Accept image/png on placement", P, placement(|_| {}), 406, &[]).with_accept("image/png"),
        post("Accept text/csv on modes (JSON only)", M, modes(|_| {}), 406, &[]).with_accept("text/csv"),
        bare("Accept text/csv on the example list", Method::GET, "/v1/examples", 406).with_accept("text/csv"),
        bare("Accept application/xml on a JSON example", Method::GET, "/v1/examples/aot3-baseline", 406).with_accept("application/xml"),
        bare("Accept application/json on a WITSML export", Method::GET, "/v1/examples/aot3-baseline?format=witsml", 406).with_accept("application/json"),
        // ---- wrong methods: 405 with Allow
        bare("GET /v1/response", Method::GET, R, 405),
        bare("PUT /v1/modes", Method::PUT, M, 405),
        bare("DELETE /v1/sweep", Method::DELETE, S, 405),
        bare("PATCH /v1/placement", Method::PATCH, P, 405),
        bare("POST an example", Method::POST, "/v1/examples/aot3-baseline", 405),
        bare("DELETE the example list", Method::DELETE, "/v1/examples", 405),
        bare("POST /healthz", Method::POST, "/healthz", 405),
        bare("OPTIONS /v1/response", Method::OPTIONS, R, 405),
        // ---- unknown routes and examples: 404
        bare("unknown example", Method::GET, "/v1/examples/nope", 404),
        bare("example name with traversal", Method::GET, "/v1/examples/%2E%2E%2Fetc%2Fpasswd", 404),
        bare("10000-character example name", Method::GET, &format!("/v1/examples/{long_name}"), 404),
        bare("example name in the wrong case", Method::GET, "/v1/examples/AOT3-BASELINE", 404),
        bare("unknown version", Method::POST, "/v2/response", 404),
        bare("trailing slash", Method::POST, "/v1/response/", 404),
        bare("unknown route", Method::GET, "/v1/nothing-here", 404),
        // ---- top level of the wrong kind: 422 at the root
        post("array instead of a case", R, json!([]), 422, &["/"]),
        post("string instead of a case", R, json!("case"), 422, &["/"]),
        post("null instead of a case", M, json!(null), 422, &["/"]),
        // ---- wrong types: 422 at the field
        post("string is an object", R, case(|c| c["string"] = json!({"name": "x"})), 422, &["/string"]),
        post("od is a word", R, case(|c| c["string"][2]["od"] = json!("thick")), 422, &["/string/2/od"]),
        post("od is null", R, case(|c| c["string"][0]["od"] = json!(null)), 422, &["/string/0/od"]),
        post("name is a number", R, case(|c| c["string"][0]["name"] = json!(5)), 422, &["/string/0/name"]),
        post("name is a deep object", R, case(|c| c["string"][1]["name"] = json!({"a": {"b": {"c": [1, [2, [3]]]}}})), 422, &["/string/1/name"]),
        post("component is a number", R, case(|c| c["string"][4] = json!(7)), 422, &["/string/4"]),
        post("aot is a number", R, case(|c| c["aot"] = json!(5)), 422, &["/aot"]),
        post("friction factor is a bool", R, case(|c| c["well"]["friction_factor"] = json!(true)), 422, &["/well/friction_factor"]),
        post("pressure drop is \"NaN\"", R, case(|c| c["aot"]["pressure_drop"] = json!("NaN")), 422, &["/aot/pressure_drop"]),
        post("frequency is \"Infinity\"", S, sweep(|c| c["aot"]["frequency"] = json!("Infinity")), 422, &["/aot/frequency"]),
        post("units is a number", R, case(|c| c["units"] = json!(5)), 422, &["/units"]),
        post("component type is a number", R, case(|c| c["string"][3]["type"] = json!(5)), 422, &["/string/3/type"]),
        post("model type is a bool", R, case(|c| c["model"]["type"] = json!(true)), 422, &["/model/type"]),
        post("max_iterations negative", R, case(|c| c["model"]["max_iterations"] = json!(-1)), 422, &["/model/max_iterations"]),
        post("max_iterations 1e10", R, case(|c| c["model"]["max_iterations"] = json!(1e10)), 422, &["/model/max_iterations"]),
        post("sensitive is \"yes\"", R, case(|c| c["string"][1]["sensitive"] = json!("yes")), 422, &["/string/1/sensitive"]),
        post("output points is a word", R, case(|c| c["output"] = json!({"points": "all"})), 422, &["/output/points"]),
        raw("duplicate key", R, JSON, text_with("\"units\": \"si\",", "\"units\": \"si\", \"units\": \"field\","), 422, &["/units"]),
        // ---- missing fields: 422 at the missing field
        post("no string", R, case(|c| drop(c.as_object_mut().unwrap().remove("string"))), 422, &["/string"]),
        post("no aot", R, case(|c| drop(c.as_object_mut().unwrap().remove("aot"))), 422, &["/aot"]),
        post("no well", P, placement(|c| drop(c.as_object_mut().unwrap().remove("well"))), 422, &["/well"]),
        post("component without od", R, case(|c| drop(c["string"][0].as_object_mut().unwrap().remove("od"))), 422, &["/string/0/od"]),
        post("aot without spring rate", R, case(|c| drop(c["aot"].as_object_mut().unwrap().remove("spring_rate"))), 422, &["/aot/spring_rate"]),
        post("survey station without azimuth", R, case(|c| c["well"]["survey"] = json!([{"md": 0.0, "inclination": 0.0}])), 422, &["/well/survey/0/azimuth"]),
        post("end without type", R, case(|c| c["ends"] = json!({"bit": {"stiffness": 1e6}})), 422, &["/ends/bit/type"]),
        // ---- unknown fields and enum values: 422 at the field
        post("unknown top-level field", R, case(|c| c["colour"] = json!("red")), 422, &["/colour"]),
        post("misspelt component field", R, case(|c| c["string"][1]["odd"] = json!(0.1)), 422, &["/string/1/odd"]),
        post("unknown model type", R, case(|c| c["model"]["type"] = json!("magic")), 422, &["/model/type"]),
        post("unknown units", R, case(|c| c["units"] = json!("imperial")), 422, &["/units"]),
        post("unknown component type", R, case(|c| c["string"][3]["type"] = json!("drillpipe")), 422, &["/string/3/type"]),
        post("unknown end type", R, case(|c| c["ends"] = json!({"bit": {"type": "clamped"}})), 422, &["/ends/bit/type"]),
        post("unknown excitation", R, case(|c| c["model"]["excitation"] = json!("velocity")), 422, &["/model/excitation"]),
        post("unknown damping", R, case(|c| c["model"]["damping"] = json!("none")), 422, &["/model/damping"]),
        post("unknown normalisation", R, case(|c| { c["model"] = paper.clone(); c["model"]["normalisation"] = json!("rough"); }), 422, &["/model/normalisation"]),
        // ---- non-physical numbers: 422 at the field
        post("id greater than od", R, case(|c| c["string"][3]["id"] = json!(0.5)), 422, &["/string/3/id"]),
        post("id equal to od", R, case(|c| c["string"][4]["id"] = json!(0.168)), 422, &["/string/4/id"]),
        post("negative od", R, case(|c| c["string"][0]["od"] = json!(-0.216)), 422, &["/string/0/od"]),
        post("negative length", R, case(|c| c["string"][5]["length"] = json!(-1.0)), 422, &["/string/5/length"]),
        post("zero length pipe", R, case(|c| c["string"][7]["length"] = json!(0.0)), 422, &["/string/7/length"]),
        post("length -1e308", M, modes(|c| c["string"][9]["length"] = json!(-1e308)), 422, &["/string/9/length"]),
        post("one component 40 km long", R, case(|c| c["string"][9]["length"] = json!(40_000.0)), 422, &["/string/9/length"]),
        post("string 32 km long in total", R, case(|c| { c["string"][7]["length"] = json!(16_000.0); c["string"][9]["length"] = json!(16_000.0); }), 422, &["/string"]),
        post("zero Young's modulus", R, case(|c| c["string"][0]["youngs_modulus"] = json!(0.0)), 422, &["/string/0/youngs_modulus"]),
        post("spring without stiffness", R, case(|c| c["string"][6]["type"] = json!("spring")), 422, &["/string/6/stiffness"]),
        post("zero frequency", R, case(|c| c["aot"]["frequency"] = json!(0.0)), 422, &["/aot/frequency"]),
        post("frequency 1e308", R, case(|c| c["aot"]["frequency"] = json!(1e308)), 422, &["/aot/frequency"]),
        post("pressure drop -1e308", R, case(|c| c["aot"]["pressure_drop"] = json!(-1e308)), 422, &["/aot/pressure_drop"]),
        post("pressure drop 1e300", R, case(|c| c["aot"]["pressure_drop"] = json!(1e300)), 422, &["/aot/pressure_drop"]),
        post("negative spring rate", R, case(|c| c["aot"]["spring_rate"] = json!(-6.12e6)), 422, &["/aot/spring_rate"]),
        post("negative friction", R, case(|c| c["well"]["friction_factor"] = json!(-0.2)), 422, &["/well/friction_factor"]),
        post("negative mud density", R, case(|c| c["well"]["mud_density"] = json!(-1.0)), 422, &["/well/mud_density"]),
        post("inclination 200 degrees", R, case(|c| c["well"]["inclination"] = json!(200.0)), 422, &["/well/inclination"]),
        post("inclination and survey both", R, case(|c| { c["well"]["inclination"] = json!(80.0); c["well"]["survey"] = json!([{"md": 0.0, "inclination": 0.0, "azimuth": 0.0}]); }), 422, &["/well/inclination"]),
        post("empty survey", R, case(|c| c["well"]["survey"] = json!([])), 422, &["/well/survey"]),
        post("survey md not increasing", R, case(|c| c["well"]["survey"] = json!([{"md": 0.0, "inclination": 0.0, "azimuth": 0.0}, {"md": 0.0, "inclination": 10.0, "azimuth": 0.0}])), 422, &["/well/survey/1/md"]),
        post("hole shallower than the string", R, case(|c| c["well"]["hole_depth"] = json!(1000.0)), 422, &["/well/hole_depth"]),
        post("spring end without stiffness", R, case(|c| c["ends"] = json!({"top": {"type": "spring"}})), 422, &["/ends/top/stiffness"]),
        post("mass_spring end without mass", R, case(|c| c["ends"] = json!({"bit": {"type": "mass_spring", "stiffness": 1e6}})), 422, &["/ends/bit/mass"]),
        post("zero x_floor", R, case(|c| c["model"]["x_floor"] = json!(0.0)), 422, &["/model/x_floor"]),
        post("tolerance 1", R, case(|c| c["model"]["tolerance"] = json!(1.0)), 422, &["/model/tolerance"]),
        post("zero max_iterations", R, case(|c| c["model"]["max_iterations"] = json!(0)), 422, &["/model/max_iterations"]),
        post("element length 1 mm", R, case(|c| c["model"]["element_length"] = json!(0.001)), 422, &["/model/element_length"]),
        post("more than 200000 elements", R, case(|c| c["model"]["element_length"] = json!(0.015)), 422, &["/model/element_length"]),
        post("paper model without bar", R, case(|c| c["model"] = json!({"type": "paper", "fitting_stiffness": 26.3e6})), 422, &["/model/bar"]),
        post("paper model without fitting stiffness", R, case(|c| c["model"] = json!({"type": "paper", "bar": {"length": 457.2}})), 422, &["/model/fitting_stiffness"]),
        // ---- AOT count and position
        post("no AOT", R, case(|c| c["string"][8]["type"] = json!("pipe")), 422, &["/string"]),
        post("two AOTs", R, case(|c| c["string"][2]["type"] = json!("aot")), 422, &["/string"]),
        post("empty string", R, case(|c| c["string"] = json!([])), 422, &["/string"]),
        post("tool position below the tool", R, case(|c| c["aot"]["position"] = json!(100.0)), 422, &["/aot/position"]),
        post("tool position above the tool", R, case(|c| c["aot"]["position"] = json!(770.0)), 422, &["/aot/position"]),
        post("tool position negative", R, case(|c| c["aot"]["position"] = json!(-5.0)), 422, &["/aot/position"]),
        // ---- oversized arrays within the body limit
        post("3000 components", R, case(|c| c["string"] = json!(many_components)), 422, &["/string"]),
        post("30000 output points", R, case(|c| c["output"] = json!({"points": points_30k})), 422, &["/output/points"]),
        post("output spacing 0", R, case(|c| c["output"]["spacing"] = json!(0.0)), 422, &["/output/spacing"]),
        post("output spacing 1 mm (400000 stations)", R, case(|c| c["output"]["spacing"] = json!(0.001)), 422, &["/output/spacing"]),
        post("output point past the top", R, case(|c| c["output"] = json!({"points": [5000.0]})), 422, &["/output/points/0"]),
        // ---- modes
        post("modes: no max_frequency", M, case(|_| {}), 422, &["/max_frequency"]),
        post("modes: max_frequency as a string", M, modes(|c| c["max_frequency"] = json!("40")), 422, &["/max_frequency"]),
        post("modes: max_frequency 0", M, modes(|c| c["max_frequency"] = json!(0.0)), 422, &["/max_frequency"]),
        post("modes: max_frequency negative", M, modes(|c| c["max_frequency"] = json!(-1.0)), 422, &["/max_frequency"]),
        post("modes: max_frequency 1e9", M, modes(|c| c["max_frequency"] = json!(1e9)), 422, &["/max_frequency"]),
        post("modes: more than 2000 modes below 500 Hz", M, json!({"string": [{"name": "AOT", "type": "aot", "od": 0.171, "id": 0.071, "length": 4.0}, {"name": "DP", "od": 0.127, "id": 0.109, "length": 28_996.0}], "max_frequency": 499.0}), 422, &["/max_frequency"]),
        post("modes: shapes for more than 200 modes", M, modes(|c| { c["max_frequency"] = json!(400.0); c["mode_shapes"] = json!(true); }), 422, &["/mode_shapes"]),
        post("modes: mode_shapes \"yes\"", M, modes(|c| c["mode_shapes"] = json!("yes")), 422, &["/mode_shapes"]),
        post("modes: two AOTs", M, modes(|c| c["string"][2]["type"] = json!("aot")), 422, &["/string"]),
        post("modes: empty string", M, json!({"string": [], "max_frequency": 40.0}), 422, &["/string"]),
        // ---- sweep
        post("sweep: step 0", S, sweep(|c| c["sweep"]["step"] = json!(0.0)), 422, &["/sweep/step"]),
        post("sweep: negative step", S, sweep(|c| c["sweep"]["step"] = json!(-1.0)), 422, &["/sweep/step"]),
        post("sweep: 9991 frequencies", S, sweep(|c| c["sweep"] = json!({"from": 1.0, "to": 1000.0, "step": 0.1})), 422, &["/sweep/step"]),
        post("sweep: from above to", S, sweep(|c| c["sweep"]["from"] = json!(30.0)), 422, &["/sweep/to"]),
        post("sweep: from 0", S, sweep(|c| c["sweep"]["from"] = json!(0.0)), 422, &["/sweep/from"]),
        post("sweep: to 1e308", S, sweep(|c| c["sweep"]["to"] = json!(1e308)), 422, &["/sweep/to"]),
        post("sweep: empty observe", S, sweep(|c| c["observe"] = json!([])), 422, &["/observe"]),
        post("sweep: observe past the top", S, sweep(|c| c["observe"] = json!([1e6])), 422, &["/observe/0"]),
        post("sweep: observe 300 stations", S, sweep(|c| c["observe"] = json!(observe_300)), 422, &["/observe"]),
        post("sweep: no observe", S, sweep(|c| drop(c.as_object_mut().unwrap().remove("observe"))), 422, &["/observe"]),
        post("sweep: no grid", S, sweep(|c| drop(c.as_object_mut().unwrap().remove("sweep"))), 422, &["/sweep"]),
        post("sweep: unknown pressure law", S, sweep(|c| c["sweep"]["pressure_law"] = json!({"type": "cubic"})), 422, &["/sweep/pressure_law/type"]),
        post("sweep: table of one point", S, sweep(|c| c["sweep"]["pressure_law"] = json!({"type": "table", "points": [[10.0, 2e6]]})), 422, &["/sweep/pressure_law/points"]),
        post("sweep: table frequencies decreasing", S, sweep(|c| c["sweep"]["pressure_law"] = json!({"type": "table", "points": [[5.0, 2e6], [30.0, 6e6], [25.0, 5e6]]})), 422, &["/sweep/pressure_law/points/2/0"]),
        // Inside an internally tagged enum serde buffers the value, so a decode error
        // there is named at the enum's object, not deeper.
        post("sweep: table row of three", S, sweep(|c| c["sweep"]["pressure_law"] = json!({"type": "table", "points": [[5.0, 2e6, 1.0]]})), 422, &["/sweep/pressure_law/points/0"]),
        post("sweep: table value not a number", S, sweep(|c| c["sweep"]["pressure_law"] = json!({"type": "table", "points": [[5.0, 2e6], [30.0, "6e6"]]})), 422, &["/sweep/pressure_law/points/1/1"]),
        post("sweep: reference frequency a string", S, sweep(|c| c["sweep"]["pressure_law"]["reference_frequency"] = json!("19")), 422, &["/sweep/pressure_law/reference_frequency"]),
        post("sweep: unknown field in the pressure law", S, sweep(|c| c["sweep"]["pressure_law"]["exponent"] = json!(2)), 422, &["/sweep/pressure_law/exponent"]),
        post("sweep: pressure law without type", S, sweep(|c| c["sweep"]["pressure_law"] = json!({"reference_frequency": 19.0})), 422, &["/sweep/pressure_law/type"]),
        post("sweep: table without points", S, sweep(|c| c["sweep"]["pressure_law"] = json!({"type": "table"})), 422, &["/sweep/pressure_law"]),
        post("sweep: points on a quadratic law", S, sweep(|c| c["sweep"]["pressure_law"]["points"] = json!([[5.0, 2e6], [30.0, 6e6]])), 422, &["/sweep/pressure_law"]),
        post("sweep: negative reference frequency", S, sweep(|c| c["sweep"]["pressure_law"]["reference_frequency"] = json!(-1.0)), 422, &["/sweep/pressure_law/reference_frequency"]),
        // ---- placement
        post("placement: no scan", P, case(|_| {}), 422, &["/scan"]),
        post("placement: empty scan", P, placement(|c| c["scan"] = json!({})), 422, &["/scan"]),
        post("placement: scan from only", P, placement(|c| c["scan"] = json!({"from": 40.0})), 422, &["/scan"]),
        post("placement: positions and range both", P, placement(|c| c["scan"]["positions"] = json!([100.0])), 422, &["/scan"]),
        post("placement: empty positions", P, placement(|c| c["scan"] = json!({"positions": []})), 422, &["/scan/positions"]),
        post("placement: 6000 positions", P, placement(|c| c["scan"] = json!({"positions": positions_6k})), 422, &["/scan/positions"]),
        post("placement: position as a word", P, placement(|c| c["scan"] = json!({"positions": ["top"]})), 422, &["/scan/positions/0"]),
        post("placement: step 0", P, placement(|c| c["scan"]["step"] = json!(0.0)), 422, &["/scan/step"]),
        post("placement: 39601 candidates", P, placement(|c| c["scan"] = json!({"from": 40.0, "to": 4000.0, "step": 0.1})), 422, &["/scan/step"]),
        post("placement: range across all doubles", P, placement(|c| c["scan"] = json!({"from": -1e308, "to": 1e308, "step": 1e300})), 422, &["/scan/step"]),
        post("placement: to below from", P, placement(|c| c["scan"]["to"] = json!(10.0)), 422, &["/scan/to"]),
        post("placement: paper model", P, placement(|c| c["model"] = paper.clone()), 422, &["/model/type"]),
        post("placement: zero min displacement", P, placement(|c| c["criteria"] = json!({"min_displacement": 0.0})), 422, &["/criteria/min_displacement"]),
        post("placement: both thresholds", P, placement(|c| c["criteria"] = json!({"min_displacement": 0.001, "min_velocity": 0.1})), 422, &["/criteria/min_velocity"]),
        post("placement: scan element 1 mm", P, placement(|c| c["criteria"] = json!({"element_length": 0.001})), 422, &["/criteria/element_length"]),
        post("placement: unknown criterion", P, placement(|c| c["criteria"] = json!({"max_g": 5.0})), 422, &["/criteria/max_g"]),
        post("placement: no AOT", P, placement(|c| c["string"][8]["type"] = json!("pipe")), 422, &["/string"]),
    ]
}

/// The server is alive and still solves the baseline right: δ = 9.575 mm and the same
/// summary as the first solve. Returns that summary.
async fn still_well(
    app: &TestApp,
    baseline: &Value,
    first: Option<&Value>,
) -> Result<Value, String> {
    let res = app.get("/healthz").await;
    if res.status() != 200 {
        return Err(format!("/healthz answered {}", res.status()));
    }
    let body: Value = res.json().await.map_err(|e| e.to_string())?;
    if body["status"] != "ok" {
        return Err(format!("/healthz body {body}"));
    }
    let res = app.post_json(R, baseline).await;
    if res.status() != 200 {
        return Err(format!("the baseline answered {}", res.status()));
    }
    let body: Value = res.json().await.map_err(|e| e.to_string())?;
    let d = body["excitation"]["displacement"]
        .as_f64()
        .unwrap_or(f64::NAN);
    if (d - BASELINE_DELTA).abs() > 1e-9 || (d * 1e3 - 9.575).abs() > 5e-4 {
        return Err(format!("the baseline's δ is {d} m, not 9.575 mm"));
    }
    if body["stations"].as_array().map_or(0, Vec::len) < 400 {
        return Err("the baseline profile lost its stations".into());
    }
    if first.is_some_and(|f| *f != body["summary"]) {
        return Err(format!(
            "the baseline's summary changed: {}",
            body["summary"]
        ));
    }
    Ok(body["summary"].clone())
}

/// Check one answer against its entry; the problems found, if any.
async fn check(e: &Bad, res: reqwest::Response) -> Vec<String> {
    let mut out = Vec::new();
    let status = res.status().as_u16();
    if status != e.status {
        out.push(format!("status {status}, expected {}", e.status));
    }
    let headers = res.headers().clone();
    let ct = headers
        .get("content-type")
        .and_then(|v| v.to_str().ok())
        .unwrap_or("")
        .to_string();
    if !ct.starts_with("application/problem+json") {
        out.push(format!("content-type {ct:?}, not application/problem+json"));
    }
    if status == 405 && headers.get("allow").is_none() {
        out.push("405 without an Allow header".into());
    }
    let text = res.text().await.unwrap_or_default();
    for bad in INTERNALS {
        if text.contains(bad) {
            out.push(format!("the body contains {bad:?}: {text}"));
        }
    }
    let Ok(body) = serde_json::from_str::<Value>(&text) else {
        out.push(format!("the body is not JSON: {:.300}", text));
        return out;
    };
    if body["status"].as_u64() != Some(u64::from(status)) {
        out.push(format!(
            "problem status {} for HTTP {status}",
            body["status"]
        ));
    }
    for k in ["type", "title", "detail"] {
        if body[k].as_str().is_none_or(str::is_empty) {
            out.push(format!("problem without {k}"));
        }
    }
    let got: BTreeSet<String> = body["errors"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|x| x["pointer"].as_str().unwrap_or("<none>").to_string())
                .collect()
        })
        .unwrap_or_default();
    let want: BTreeSet<String> = e.pointers.iter().map(|s| s.to_string()).collect();
    if got != want {
        out.push(format!(
            "pointers {got:?}, expected {want:?} ({:.400})",
            body.to_string()
        ));
    }
    if let Some(errors) = body["errors"].as_array() {
        for x in errors {
            if x["message"].as_str().is_none_or(str::is_empty) {
                out.push(format!("an error without a message: {x}"));
            }
        }
    }
    out
}

#[tokio::test]
async fn every_bad_request_gets_its_status_and_pointers_and_the_server_stays_well() {
    // The reply cache off, so every baseline check is solved, not answered from memory.
    let app = spawn_with(Config {
        reply_cache: 0,
        ..Config::default()
    })
    .await;
    let baseline = base();
    let first = still_well(&app, &baseline, None)
        .await
        .expect("the baseline before the catalogue");
    let entries = catalogue();
    assert!(entries.len() >= 60, "only {} entries", entries.len());

    // Distinct: no two entries send the same request.
    let mut seen = BTreeSet::new();
    let mut names = BTreeSet::new();
    for e in &entries {
        let key = (
            e.method.to_string(),
            e.path.clone(),
            e.content_type,
            e.accept,
            e.bytes(),
        );
        assert!(seen.insert(key), "{}: the same request twice", e.name);
        assert!(
            names.insert(e.name.clone()),
            "{}: the same name twice",
            e.name
        );
    }

    let mut failures = Vec::new();
    let mut by_status = std::collections::BTreeMap::<u16, usize>::new();
    for e in &entries {
        let mut req = app.client.request(e.method.clone(), app.url(&e.path));
        if let Some(ct) = e.content_type {
            req = req.header("content-type", ct);
        }
        if let Some(a) = e.accept {
            req = req.header("accept", a);
        }
        if !matches!(e.body, Payload::Empty) {
            req = req.body(e.bytes());
        }
        match req.send().await {
            Ok(res) => {
                for p in check(e, res).await {
                    failures.push(format!("{} ({} {}): {p}", e.name, e.method, e.path));
                }
            }
            Err(err) => failures.push(format!(
                "{} ({} {}): no answer: {err}",
                e.name, e.method, e.path
            )),
        }
        *by_status.entry(e.status).or_default() += 1;
        if let Err(why) = still_well(&app, &baseline, Some(&first)).await {
            failures.push(format!("after {}: {why}", e.name));
        }
    }
    eprintln!(
        "catalogue: {} bad requests, by expected status {by_status:?}",
        entries.len()
    );
    assert!(
        failures.is_empty(),
        "{} of {} entries failed:\n{}",
        failures.len(),
        entries.len(),
        failures.join("\n")
    );
}

#[tokio::test]
async fn a_scan_outside_the_string_is_reported_infeasible_not_refused() {
    // api.md: every scanned position comes back, feasible or not, with the reason. A scan
    // wholly outside the string is therefore a 200 with no best, not a 4xx.
    let app = spawn_app().await;
    let body = app
        .ok(
            P,
            &placement(|c| c["scan"] = json!({"from": 5000.0, "to": 6000.0, "step": 250.0})),
        )
        .await;
    let cands = body["candidates"].as_array().unwrap();
    assert_eq!(cands.len(), 5);
    for c in cands {
        assert_eq!(c["feasible"], false, "{c}");
        assert!(c["reason"].as_str().is_some_and(|r| !r.is_empty()), "{c}");
        for k in ["position", "effective_length", "bit_displacement", "score"] {
            assert!(c[k].as_f64().is_some_and(f64::is_finite), "{k} in {c}");
        }
    }
    assert!(body["best"].is_null());
    let body = app
        .ok(
            P,
            &placement(|c| c["scan"] = json!({"positions": [-100.0, 0.0, 1e9]})),
        )
        .await;
    assert!(
        body["candidates"]
            .as_array()
            .unwrap()
            .iter()
            .all(|c| c["feasible"] == false)
    );
}
