//! Elbow plants for the arm FMU.
//!
//! - [`muscle_plant`]: the paper's plant, OpenSim's arm26 forearm moved by six Thelen 2003
//!   muscles (physics in the `arm26` crate), stepped per communication step;
//! - [`human_torque`]: the smooth parametric human torque that drives the point mass;
//! - [`point_mass`]: the paper's eq. 23, `I th'' = tau_robot + tau_human - G sin(th)`,
//!   integrated by RK4 inside each communication step (the controller's nominal model,
//!   kept for theory tests);
//! - [`fmu`]: the arm FMU's variable table and model hooks ([`ArmFmu`]), exported by the
//!   `fmu-arm` cdylib; its structural parameter `model` chooses the plant;
//! - [`subject`]: strength per muscle and a load in the hand (`strength.<m>`,
//!   `hand_load_mass`);
//! - [`sensor`]: what the controller reads, an encoder with noise and a filtered
//!   difference for the velocity (`theta_measured`, `theta_dot_measured`).
#![warn(missing_docs)]

pub mod error;
pub mod fmu;
pub mod human_torque;
pub mod muscle_plant;
pub mod point_mass;
pub mod sensor;
pub mod subject;

pub use error::ArmError;
pub use fmu::{ArmFmu, ArmVars, MODEL_ARM26, MODEL_POINT_MASS};
