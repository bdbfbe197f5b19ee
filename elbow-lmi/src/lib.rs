//! The paper's elbow problem stated with the `lmi` toolbox, and the `lmi` command line.
//!
//! | module | what it holds |
//! | --- | --- |
//! | [`njoint`] | the n-joint tracking-error and observer models of section III |
//! | [`elbow`] | the paper's elbow problem (section IV), the API the controller FMU calls |
//! | [`robust`] | the elbow's uncertainty polytope over ranges of `m` and `l` |
//! | [`problem`] | TOML/JSON problem and gain files of the `lmi` CLI |
#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod coupled;
pub mod elbow;
pub mod njoint;
pub mod problem;
pub mod robust;
