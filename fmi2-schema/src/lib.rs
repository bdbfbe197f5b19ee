//! FMI 2.0 `modelDescription.xml` for both sides of the standard, written once:
//!
//! - [`vocabulary`]: the base types, causalities, variabilities and `initial` of a
//!   scalar variable, spelled as the schema spells them; the slave writes them, the
//!   master reads them;
//! - [`model_description`]: the reader a master needs, lenient with what FMI tools
//!   write and strict with what the standard forbids;
//! - [`writer`]: indented XML elements with escaped attributes, for a slave's generator;
//! - [`units`]: unit conversion between two declared units;
//! - [`xml_depth`]: a guard against XML nested deep enough to overflow a parser's stack.
#![warn(missing_docs)]

pub mod error;
pub mod model_description;
pub mod units;
pub mod vocabulary;
pub mod writer;
pub mod xml_depth;

pub use error::{quoted, Error};
pub use model_description::ModelDescription;
pub use vocabulary::{Causality, Initial, VarType, Variability};
