//! What is specific to the paper's elbow experiment, beside the generic `cosim`
//! library: [`identify`], the rigid-pendulum fit of the forearm's inertia and gravity
//! torque that `[[identification]]` stages of the paper's scenarios name
//! (`model = "rigid_pendulum"`), and [`paper`], the no-argument run of `scenarios/paper.toml`
//! with the project's FMUs built first.
//!
//! The `orchestrator` binary composes the two: it offers [`methods`] to every scenario.
#![warn(missing_docs)]

pub mod identify;
pub mod paper;

/// The identification methods of the experiment, for `cosim`'s runner and sweeps.
pub fn methods() -> cosim::identification::Methods {
    cosim::identification::Methods::none().with(identify::RigidPendulum)
}
