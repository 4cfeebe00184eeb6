//! The physics engine: pure functions over validated domain types, no HTTP in it.
//!
//! `case` holds the inputs and their validation, `paper` the published model (Model 1),
//! `wave` the multi-section wave model (Model 2) on the `chain` of exact `element`s,
//! `modes` the natural frequencies, `response` the profile and its warnings, `sweep`
//! frequency sweeps.

pub mod case;
pub mod chain;
#[cfg(test)]
mod checks;
pub mod element;
pub mod modes;
pub mod paper;
pub mod placement;
#[cfg(test)]
mod proptests;
pub mod response;
mod search;
#[cfg(test)]
mod second_method;
pub mod sweep;
pub mod time_domain;
pub mod tridiag;
pub mod units;
pub mod wave;
pub mod well;
