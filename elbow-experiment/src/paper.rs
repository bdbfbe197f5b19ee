//! The no-argument run: the paper's scenario, with the project's FMUs built and
//! packaged first when they are missing or older than their sources.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::SystemTime;

use cosim::scenario::Scenario;

/// Building the FMUs before the paper's run failed.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    /// The scenario names an FMU path that does not resolve.
    #[error(transparent)]
    Scenario(#[from] cosim::Error),
    /// `cargo fmu` could not be started, failed, or did not write an FMU.
    #[error("building the FMUs with `{command}` failed: {message}")]
    Command {
        /// The command run.
        command: String,
        /// Why.
        message: String,
    },
}

/// Workspace crates whose sources go into the FMUs (missing ones are skipped).
const FMU_SOURCES: &[&str] = &[
    "fmi2-sys",
    "fmi2-slave",
    "controller-model",
    "arm-model",
    "arm26",
    "fmu-controller",
    "fmu-arm",
    "patient-model",
    "fmu-patient",
    "lmi",
    "elbow-lmi",
    "linalg",
    "xtask",
    "modelDescription",
];

/// The workspace root (this crate's parent folder, fixed at compile time).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the elbow-experiment crate lives in the workspace")
        .to_owned()
}

/// `scenarios/paper.toml`.
pub fn paper_scenario() -> PathBuf {
    workspace_root().join("scenarios").join("paper.toml")
}

/// `results/paper`.
pub fn paper_out() -> PathBuf {
    workspace_root().join("results").join("paper")
}

fn newest_mtime(dir: &Path, newest: &mut SystemTime) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        let name = e.file_name();
        if name == "target" || name.to_string_lossy().starts_with('.') {
            continue;
        }
        if p.is_dir() {
            newest_mtime(&p, newest);
        } else if let Ok(m) = e.metadata().and_then(|m| m.modified()) {
            *newest = (*newest).max(m);
        }
    }
}

/// The newest modification time among the FMUs' sources.
fn sources_mtime(root: &Path) -> SystemTime {
    let mut newest = SystemTime::UNIX_EPOCH;
    for c in FMU_SOURCES {
        newest_mtime(&root.join(c), &mut newest);
    }
    for f in ["Cargo.toml", "Cargo.lock"] {
        if let Ok(m) = std::fs::metadata(root.join(f)).and_then(|m| m.modified()) {
            newest = newest.max(m);
        }
    }
    newest
}

/// Runs `cargo fmu` (with the cargo that runs us, from `$CARGO`) when an FMU of the
/// scenario is missing or older than the sources; returns whether it did.
pub fn ensure_fmus(scenario: &Scenario, quiet: bool) -> Result<bool, BuildError> {
    let root = workspace_root();
    let src = sources_mtime(&root);
    let mut stale = Vec::new();
    for spec in scenario.fmu.values() {
        let p = scenario.resolve_path(&spec.path)?;
        let fresh = std::fs::metadata(&p)
            .and_then(|m| m.modified())
            .map(|m| m >= src)
            .unwrap_or(false);
        if !fresh {
            stale.push(p);
        }
    }
    if stale.is_empty() {
        return Ok(false);
    }
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let command = format!("{} fmu", PathBuf::from(&cargo).display());
    if !quiet {
        eprintln!(
            "building the FMUs ({} missing or older than their sources): {command}",
            stale
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let status = Command::new(&cargo)
        .arg("fmu")
        .current_dir(&root)
        .status()
        .map_err(|e| BuildError::Command {
            command: command.clone(),
            message: e.to_string(),
        })?;
    if !status.success() {
        return Err(BuildError::Command {
            command,
            message: format!("{status}"),
        });
    }
    for p in &stale {
        if !p.exists() {
            return Err(BuildError::Command {
                command,
                message: format!("it did not write {}", p.display()),
            });
        }
    }
    Ok(true)
}
