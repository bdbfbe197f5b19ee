//! The fault-injecting test FMU (`examples/fault_fmu.rs`) packaged as an `.fmu`, and
//! running the real `orchestrator` binary on it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

#[path = "../fault_fmu/model.rs"]
pub mod model;

/// The example's shared library, built next to the test binary by `cargo test` (all
/// targets); built on demand with the same profile when a single test target is run.
fn library() -> PathBuf {
    static BUILD: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _guard = BUILD.lock().unwrap_or_else(|p| p.into_inner());
    let exe = std::env::current_exe().unwrap();
    let profile_dir = exe.parent().unwrap().parent().unwrap().to_owned();
    let lib = profile_dir.join("examples/libfault_fmu.so");
    if !lib.is_file() {
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let mut cmd = Command::new(cargo);
        cmd.args(["build", "-p", "orchestrator", "--example", "fault_fmu"]);
        if profile_dir.file_name().is_some_and(|n| n == "release") {
            cmd.arg("--release");
        }
        let st = cmd
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .status()
            .unwrap();
        assert!(st.success(), "building the fault FMU failed");
    }
    assert!(lib.is_file(), "{} missing", lib.display());
    lib
}

/// Packages the fault FMU as `dir/<name>.fmu`; `fault_txt` becomes
/// `resources/fault.txt` (the configuration read by fmi2Instantiate).
pub fn fault_fmu(dir: &Path, name: &str, fault_txt: Option<&str>) -> PathBuf {
    let root = dir.join(format!("{name}.unpacked"));
    let bin = root.join("binaries/linux64");
    std::fs::create_dir_all(&bin).unwrap();
    std::fs::create_dir_all(root.join("resources")).unwrap();
    let xml = fmi2_slave::model_description_xml::<model::FaultModel>().unwrap();
    std::fs::write(root.join("modelDescription.xml"), xml).unwrap();
    std::fs::copy(library(), bin.join("fault_fmu.so")).unwrap();
    if let Some(t) = fault_txt {
        std::fs::write(root.join("resources/fault.txt"), t).unwrap();
    }
    let fmu = dir.join(format!("{name}.fmu"));
    super::zip_fmu(&root, &fmu);
    std::fs::remove_dir_all(&root).unwrap();
    fmu
}

/// A scenario of two fault FMUs `a` and `b` (`b.u` fed by `a.y`), recording both
/// outputs, on the time grid `(stop, step)`; `params_a` and `params_b` are TOML inline
/// table bodies, `extra` is appended (more runs, say).
pub fn two_fmu_scenario(
    dir: &Path,
    a: &Path,
    b: &Path,
    params_a: &str,
    params_b: &str,
    (stop, step): (f64, f64),
    extra: &str,
) -> PathBuf {
    super::write_scenario(
        dir,
        &format!(
            "name = \"faults\"\n[experiment]\nstop = {stop}\nstep = {step}\n\
             [fmu.a]\npath = \"{}\"\nparameters = {{ {params_a} }}\n\
             [fmu.b]\npath = \"{}\"\nparameters = {{ {params_b} }}\n\
             [[run]]\nname = \"r\"\nconnections = [\"a.y -> b.u\"]\nrecord = [\"a.y\", \"b.y\"]\n{extra}",
            a.display(),
            b.display()
        ),
    )
}

/// Runs the orchestrator binary with `args`.
pub fn orchestrator(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_orchestrator"))
        .args(args)
        .output()
        .unwrap()
}

/// `orchestrator --quiet sweep SWEEP --out OUT --jobs JOBS --no-figures EXTRA...`.
pub fn sweep_into(sweep: &Path, out: &Path, jobs: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "--quiet",
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--jobs",
        jobs,
        "--no-figures",
    ];
    args.extend_from_slice(extra);
    orchestrator(&args)
}

/// The signal that ended the process, if one did.
pub fn signal_of(out: &Output) -> Option<i32> {
    use std::os::unix::process::ExitStatusExt;
    out.status.signal()
}

/// Every line of a text file, and whether the file ends with a line break (a
/// truncated last row does not).
pub fn lines(path: &Path) -> (Vec<String>, bool) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (
        text.lines().map(str::to_owned).collect(),
        text.ends_with('\n'),
    )
}
