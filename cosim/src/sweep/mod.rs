//! `orchestrator sweep`: many cases of one scenario, each with other values of its
//! FMU parameters or experiment, run on every core, on shards of a cluster, resumed
//! after a crash, and summarized over the population.
//!
//! [`spec`] reads the sweep file and expands its cases, [`sample`] draws the random
//! axes, [`expr`] computes derived values, [`exec`] runs the cases on a thread pool
//! (and merges shards), [`isolate`] runs each case in a child process when asked,
//! [`table`] keeps the journal and writes `cases.csv` /
//! `cases.jsonl`, [`summary`] and [`figures`] say what the population did.
//!
//! The output folder: `journal.jsonl` (the record of every finished case, what a
//! restarted sweep resumes from), `cases.csv`, `cases.jsonl`, `summary.json`,
//! `summary.txt`, the figures, `cases/<index>/` for the cases whose CSVs were kept,
//! and while it runs `.work/` (each running case's CSVs, removed when it ends) and the
//! lock `.orchestrator.lock` of [`crate::output::Lock`].

pub mod exec;
pub mod expr;
pub mod figures;
pub mod isolate;
pub mod sample;
pub mod spec;
pub mod summary;
pub mod table;

pub use exec::{merge, run, Options, Report};
pub use spec::Sweep;
