//! The packaging logic behind `cargo fmu` and `cargo xtask model-description`, as a
//! library so that tests can check it: what goes into each `.fmu`, the generated
//! `documentation/index.html`, and the committed `modelDescription/*.xml`.
#![warn(missing_docs)]

pub mod documentation;
pub mod package;

pub use package::{fmu_specs, package_fmu, workspace_root, FmuSpec, PROFILE};
