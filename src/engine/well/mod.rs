//! The well and the static string in it: the survey ([`survey`], minimum curvature),
//! soft-string torque and drag ([`soft_string`], Johancsik et al. 1984) and the weight
//! that reaches the bit when axial vibration lowers the friction ([`transfer`]).
//!
//! Conventions are the engine's: `s` is the distance from the bit along the string, the
//! bit is at measured depth `well.hole_depth`, so `md = hole_depth − s`; tension is
//! positive; SI throughout.

pub mod soft_string;
pub mod survey;
pub mod transfer;

#[cfg(test)]
mod coupling_tests;
