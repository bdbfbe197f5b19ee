//! SSP 1.0 (System Structure and Parameterization, Modelica Association, 2019): the
//! standard file for a system of connected FMUs, so a run can go to another tool
//! (fmpy, OMSimulator, OSP libcosim, Dymola, easySSP) and come back.
//!
//! An `.ssp` is a zip archive with `SystemStructure.ssd` at its root (one `<System>`
//! of `<Component>`s, each an FMU by its `source`, with `<Connectors>` and the
//! `<Connections>` between them), the FMUs (here under `resources/`), and parameter
//! values in `.ssv` files bound by `<ParameterBindings>`.
//!
//! How a scenario run maps onto it ([`export`]):
//!
//! | scenario                              | SSP                                                     |
//! |---------------------------------------|---------------------------------------------------------|
//! | instance `[fmu.NAME]`                 | `<Component name="NAME" source="resources/FILE.fmu">`    |
//! | connection `a.y -> b.u`               | `<Connection startElement="a" startConnector="y" …>`    |
//! | parameters, overrides                 | `<ssv:Parameter name="NAME.var">` in `resources/RUN.ssv` |
//! | `constant` source on an input         | the same: the input's start value (FMI 2.0 allows it)   |
//! | `[experiment]` start, stop            | `<DefaultExperiment startTime stopTime>`                |
//! | step, algorithm, order                | an annotation of type [`ANNOTATION_TYPE`] (SSP 1.0 has no step) |
//!
//! Every variable that a connection, a binding or the recording uses becomes a
//! connector of its component, with its type and unit; units get their `<BaseUnit>`
//! from the FMU's `<UnitDefinitions>`. What SSP cannot express (sine, multisine and
//! table sources, identification, use of identified values) is refused by name.
//!
//! And back ([`import`]): `orchestrator run|check FILE.ssp` reads an SSP 1.0 archive
//! written by any tool as a scenario of one run, and `extends = "FILE.ssp"` lets a
//! scenario file add the step, algorithm, recording and metrics.

pub mod export;
pub mod import;
mod xml_out;

pub use export::{export_run, Exported};
pub use import::scenario_table;

/// Namespace of `SystemStructure.ssd` elements (SSP 1.0).
pub const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
/// Namespace of the common types (connector types, units, annotations).
pub const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
/// Namespace of `.ssv` parameter values.
pub const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// Type of the annotation that carries what SSP 1.0 has no place for: the communication
/// step, the master algorithm and the exchange order of the run. Tools that do not know
/// it ignore it, as SSP 1.0 section 2.3 (Annotations) requires.
pub const ANNOTATION_TYPE: &str = "org.exo-cosim.experiment";
/// Namespace of the elements inside that annotation.
pub const NS_EXO: &str = "urn:exo-cosim:ssp:experiment:1";
