//! Integration tests: the real server on an ephemeral loopback port, over reqwest.

mod helpers;

mod catalogue;
mod errors;
mod examples;
mod openapi;
mod ops;
mod placement;
mod response;
mod sweep_modes;
mod time_domain;
mod well;
