//! Reply benchmarks (criterion): a baseline `POST /v1/response` without the HTTP layer,
//! so the cost a solved request adds to the engine's shows apart from the socket's.
//! `request_to_json` parses the built-in `aot3-baseline` example, validates it, solves
//! it and writes the JSON reply (156 kB) as the handler does; `json_only` writes the
//! reply of an already solved profile.
//!
//! `cargo bench --bench reply`

use std::hint::black_box;
use std::time::Duration;

use aosd::engine::case::Case as EngineCase;
use aosd::engine::response::{self, Profile};
use aosd::http::convert::{self, CaseParts};
use aosd::http::dto::{Case, Units};
use aosd::http::handlers::{self, examples::EXAMPLES};
use criterion::{Criterion, criterion_group, criterion_main};

/// The service's allocator (see `src/main.rs`), so the figures are the server's.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// A `/v1/response` request body parsed, validated and solved, as the handler does.
fn solved(raw: &[u8]) -> (EngineCase, Profile, Units) {
    let case: Case = serde_json::from_slice(raw).expect("the example parses");
    let units = CaseParts::from(&case).units;
    let (valid, _) = handlers::response::prepare(&case).expect("the example is valid");
    let profile = response::solve(&valid).expect("the example solves");
    (valid, profile, units)
}

/// The JSON reply of a solved request.
fn json((valid, profile, units): &(EngineCase, Profile, Units)) -> Vec<u8> {
    handlers::profile_json(convert::response_body(valid, profile, *units))
}

/// The JSON reply to one `/v1/response` request body, as the handler builds it.
fn reply(raw: &[u8]) -> Vec<u8> {
    json(&solved(raw))
}

fn bench_reply(c: &mut Criterion) {
    let raw = EXAMPLES
        .iter()
        .find(|e| e.name == "aot3-baseline")
        .expect("the baseline example is built in")
        .json
        .as_bytes();
    // The reply is the table of 415 stations, not an error or an empty body.
    let body = reply(raw);
    assert!(body.len() > 100_000, "a {} byte reply", body.len());
    let mut g = c.benchmark_group("baseline_reply");
    g.bench_function("request_to_json", |b| b.iter(|| reply(black_box(raw))));
    let solved = solved(raw);
    g.bench_function("json_only", |b| b.iter(|| json(black_box(&solved))));
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(3));
    targets = bench_reply
}
criterion_main!(benches);
