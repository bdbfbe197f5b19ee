//! The paper's elbow controller and human-torque observer (Ibarra, Moussa, Lauber,
//! ACC 2024, section IV), as plain Rust physics.
//!
//! - [`mod@reference`]: the desired trajectory `th_d(t)` and its derivatives;
//! - [`premise`]: `z = sin(x)/x` and the convex memberships of the sector `[z_min, z_max]`;
//! - [`law`]: the computed-torque law (eq. 24) with PDC feedback;
//! - [`observer`]: the Takagi-Sugeno observer estimating `tau_h`, discretised exactly
//!   over each communication step;
//! - [`mod@expm`] (`lmi::expm`, re-exported): the exponential of a small matrix (Pade,
//!   scaling and squaring) and the power-of-two balancing that keeps its degree low;
//! - [`gains`]: the `F_k` and `L_i` gains;
//! - [`design`]: their synthesis (LMIs, with the `lmi` crate) or the check of user gains,
//!   with certified decay rates and the largest stable communication step;
//! - [`assist`]: assist-as-needed (error band, assistance level adapted per cycle from
//!   the human-torque estimate, trajectory adaptation);
//! - [`controller`]: the whole controller as one FMU sees it (inputs, outputs, step);
//! - [`fmu`]: its FMI 2.0 variable table and model hooks ([`ControllerFmu`]), exported by
//!   the `fmu-controller` cdylib.
#![warn(missing_docs)]

pub mod assist;
pub mod controller;
pub mod design;
pub mod error;
pub mod fmu;
pub mod gains;
pub mod law;
pub mod nominal;
pub mod observer;
pub mod premise;
pub mod reference;

pub use error::ControllerError;
pub use fmu::{ControllerFmu, ControllerVars};
pub use lmi::expm;
