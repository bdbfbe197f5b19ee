//! Elbow plants for the arm FMU.
//!
//! - [`human_torque`]: the smooth parametric human torque that drives the first plant;
//! - [`point_mass`]: the paper's eq. 23, `I th'' = tau_robot + tau_human - G sin(th)`,
//!   integrated by RK4 inside each communication step;
//! - [`fmu`]: the arm FMU's variable table and model hooks ([`ArmFmu`]), exported by the
//!   `fmu-arm` cdylib.
//!
//! Every plant answers the same questions (state at a communication point, human torque
//! there, step with the robot torque held); the arm26 muscle plant is added beside
//! [`point_mass`] under the same output names.
#![warn(missing_docs)]

pub mod fmu;
pub mod human_torque;
pub mod point_mass;

pub use fmu::{ArmFmu, ArmVars};
