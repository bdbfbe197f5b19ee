//! # arm26: OpenSim's arm26 elbow plant in plain Rust
//!
//! The plant of Ibarra, Moussa and Lauber (ACC 2024): the OpenSim `arm26` model with
//! the shoulder held at 0, a forearm turning about the elbow (`r_elbow_flex`), driven
//! by six Thelen 2003 muscles (TRIlong, TRIlat, TRImed, BIClong, BICshort, BRA) and by
//! a robot torque on the elbow. Everything is read from the `.osim` file
//! ([`osim`]), and each part follows OpenSim 4.6's implementation:
//!
//! * [`wrap`]: wrap cylinders and ellipsoids (`WrapCylinder`, `WrapEllipsoid`);
//! * [`path`]: muscle paths (`GeometryPath::applyWrapObjects`), lengths and moment
//!   arms (`MomentArmSolver`);
//! * [`muscle`]: `Thelen2003Muscle` (activation, force-length, force-velocity,
//!   passive, tendon, fixed-width pennation, equilibrium at initialization);
//! * [`body`]: forearm kinematics and dynamics about the elbow (no clamping of the
//!   coordinate range, as in OpenSim);
//! * [`model`]: the plant, its state, outputs, and an error-controlled implicit
//!   integrator landing exactly on communication points.
//!
//! ```
//! use arm26::{Arm26Model, Inputs};
//! let model = Arm26Model::default(); // embedded reference/arm26.osim
//! let mut s = model.equilibrate(0.5, 0.0, &[0.05; 6]).unwrap();
//! let u = Inputs { tau_robot: 0.0, excitation: [0.05, 0.05, 0.05, 0.3, 0.3, 0.3] };
//! for _ in 0..10 {
//!     let out = model.advance(&mut s, 1e-3, &u).unwrap();
//!     assert!(out.tau_human.is_finite());
//! }
//! ```

#![warn(missing_docs)]

pub mod body;
pub mod error;
pub mod geom;
pub mod model;
pub mod muscle;
pub mod osim;
pub mod path;
pub mod path_table;
pub mod wrap;

pub use error::Error;
pub use model::{
    Arm26Model, EvalCache, GeometryCache, Inputs, Outputs, State, Stats, Tolerances, ELBOW,
    MUSCLES, N_MUSCLES,
};
pub use osim::ARM26_OSIM;
