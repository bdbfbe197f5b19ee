//! Shared helpers of the integration tests: building the C test FMU and running
//! scenarios written inline.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

pub mod fault;

/// The fixture folder of the C test FMU.
pub fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/testfmu")
}

/// Builds the C test FMU as an unpacked FMU folder `dir/<name>` and returns it.
/// `cflags` are passed to the C compiler (e.g. `-DOMIT_GET_STRING_STATUS`).
pub fn build_test_fmu(dir: &Path, name: &str, cflags: &[&str]) -> PathBuf {
    let root = dir.join(name);
    let bin = root.join("binaries/linux64");
    std::fs::create_dir_all(&bin).unwrap();
    std::fs::copy(
        fixture().join("modelDescription.xml"),
        root.join("modelDescription.xml"),
    )
    .unwrap();
    let cc = std::env::var("CC").unwrap_or_else(|_| "gcc".into());
    let out = Command::new(cc)
        .args(["-shared", "-fPIC", "-O2", "-fvisibility=hidden", "-o"])
        .arg(bin.join("testfmu.so"))
        .arg(fixture().join("testfmu.c"))
        .args(cflags)
        .arg("-lm")
        .output()
        .expect("a C compiler (gcc) is needed to build the test FMU");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    root
}

/// Zips an unpacked FMU folder into `dest` (an .fmu archive).
pub fn zip_fmu(folder: &Path, dest: &Path) {
    use std::io::Write;
    let f = std::fs::File::create(dest).unwrap();
    let mut z = zip::ZipWriter::new(f);
    let opts = zip::write::SimpleFileOptions::default();
    fn walk(
        base: &Path,
        dir: &Path,
        z: &mut zip::ZipWriter<std::fs::File>,
        opts: zip::write::SimpleFileOptions,
    ) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(base).unwrap().to_string_lossy().into_owned();
            if p.is_dir() {
                z.add_directory(rel + "/", opts).unwrap();
                walk(base, &p, z, opts);
            } else {
                z.start_file(rel, opts).unwrap();
                z.write_all(&std::fs::read(&p).unwrap()).unwrap();
            }
        }
    }
    walk(folder, folder, &mut z, opts);
    z.finish().unwrap();
}

/// Writes `text` as `dir/scenario.toml` and returns the path.
pub fn write_scenario(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("scenario.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// Runs the scenario at `path` into `dir/out` with the library; returns the result.
pub fn run(path: &Path, dir: &Path) -> cosim::Result<cosim::runner::ScenarioReport> {
    let s = cosim::scenario::Scenario::load(path)?;
    cosim::runner::run_scenario(
        &s,
        &cosim::runner::Options {
            out: dir.join("out"),
            quiet: true,
            methods: elbow_experiment::methods(),
            in_memory: false,
        },
    )
}

/// Reads a CSV written by the orchestrator: header and rows of f64.
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|v| v.parse::<f64>().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    (header, rows)
}

/// `orchestrator run FILE --out OUT --quiet` through the binary; its summary.json
/// (the test fails with the binary's output when the run fails).
pub fn run_binary(file: &Path, out: &Path) -> serde_json::Value {
    let status = Command::new(env!("CARGO_BIN_EXE_orchestrator"))
        .arg("run")
        .arg(file)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "orchestrator run {} failed:\n{}\n{}",
        file.display(),
        String::from_utf8_lossy(&status.stdout),
        String::from_utf8_lossy(&status.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// The `[[run]]` table named `name` of the scenario file `path` (its own runs, not
/// those it extends).
pub fn run_table(path: &Path, name: &str) -> toml::Table {
    let base: toml::Table = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    base["run"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["name"].as_str() == Some(name))
        .unwrap_or_else(|| panic!("no run {name} in {}", path.display()))
        .as_table()
        .unwrap()
        .clone()
}

/// Writes `dir/name` extending `base` with only `runs`, `stop` seconds long and no
/// figures (a short version of a project scenario); returns its path.
pub fn shortened(
    base: &Path,
    runs: Vec<toml::Table>,
    stop: f64,
    dir: &Path,
    name: &str,
) -> PathBuf {
    let mut child = toml::Table::new();
    child.insert("extends".into(), base.to_str().unwrap().into());
    child.insert("figure".into(), toml::Value::Array(Vec::new()));
    let mut experiment = toml::Table::new();
    experiment.insert("stop".into(), stop.into());
    child.insert("experiment".into(), experiment.into());
    child.insert(
        "run".into(),
        toml::Value::Array(runs.into_iter().map(toml::Value::Table).collect()),
    );
    let file = dir.join(name);
    std::fs::write(&file, toml::to_string(&child).unwrap()).unwrap();
    file
}
