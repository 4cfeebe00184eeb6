//! The HTTP service: thin glue from JSON to the engine and back.
//!
//! `router` builds every route and the OpenAPI document, `middleware` the stack,
//! `handlers` one file per endpoint group, `dto` the wire format, `convert` the units,
//! `error` the problem documents, `negotiate` and `render` the CSV and SVG forms.

pub mod cache;
pub mod config;
pub mod convert;
pub mod dto;
pub mod error;
pub mod handlers;
pub mod metrics;
pub mod middleware;
pub mod negotiate;
pub mod pool;
pub mod ratelimit;
pub mod render;
pub mod router;
pub mod server;
pub mod state;
pub mod station_json;
