//! LMI synthesis for Takagi-Sugeno models with Clarabel: PDC controllers, observers,
//! robust designs over parameter polytopes, and the certificates that prove given gains.
//! It knows TS models, not elbows: the paper's elbow problem, stated with this crate, is
//! `elbow-lmi` (which also holds the `lmi` command line and its file formats).
//!
//! One concept per module:
//!
//! | module | what it holds |
//! | --- | --- |
//! | [`ts`] | premises, memberships (eq. 2), vertex models (eq. 4) |
//! | [`linexpr`] | affine matrix expressions in the decision variables |
//! | [`sdp`] | the SDP builder on Clarabel (PSD-triangle cones, status checks) |
//! | [`scaling`] | balancing of state, input and time so the LMIs are well conditioned |
//! | [`pdc`] | the synthesis LMIs (6)-(7), Tanaka relaxation, decay, disk, gain bound |
//! | [`controller`] | PDC controller synthesis with objectives |
//! | [`observer`] | TS observer synthesis, LMI (19) |
//! | [`check`] | certificates: common Lyapunov matrix, largest decay rate |
//! | [`robust`] | parameter polytopes, H-infinity (bounded real lemma), input bounds |
//! | [`sampled`] | sampled-data spectral radius and the largest stable step |
//! | [`expm`] | the exponential of a small fixed-size matrix (Padé, scaling and squaring) and its power-of-two balancing |
//!
//! BLAS/LAPACK for Clarabel's PSD cones come from the workspace's `linalg/` crates
//! (pure Rust on nalgebra): nothing native is linked.
#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod check;
pub mod controller;
pub mod coupled;
pub mod error;
pub mod expm;
#[cfg(test)]
mod fixtures;
pub mod linexpr;
pub mod observer;
pub mod pdc;
pub mod robust;
pub mod sampled;
pub mod scaling;
pub mod sdp;
pub mod ts;

pub use error::LmiError;
