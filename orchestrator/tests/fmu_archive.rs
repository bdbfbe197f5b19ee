//! FMU archives through the binary: errors name files inside the `.fmu`, not the
//! temporary folder it was unpacked into, and the folders a killed run leaves behind
//! are removed by the next run.

mod common;
use common::*;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The `exo-cosim-fmu-*` folders in `tmp`.
fn unpacked_in(tmp: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(tmp)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("exo-cosim-fmu-"))
        .collect();
    v.sort();
    v
}

#[test]
fn a_broken_binary_is_named_inside_the_archive() {
    let dir = tempfile::tempdir().unwrap();
    let root = build_test_fmu(dir.path(), "t", &[]);
    std::fs::write(root.join("binaries/linux64/testfmu.so"), b"not an ELF file").unwrap();
    let fmu = dir.path().join("broken.fmu");
    zip_fmu(&root, &fmu);
    let mut f = fmi2_host::Fmu::open(&fmu).unwrap();
    let e = f.load().unwrap_err().to_string();
    let expected = format!("{}#binaries/linux64/testfmu.so: cannot load", fmu.display());
    assert!(e.starts_with(&expected), "{e}");
    assert!(
        !e.contains("exo-cosim-fmu-"),
        "names the temporary folder: {e}"
    );
}

#[test]
fn an_archive_without_model_description_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let root = build_test_fmu(dir.path(), "t", &[]);
    std::fs::remove_file(root.join("modelDescription.xml")).unwrap();
    let fmu = dir.path().join("nomd.fmu");
    zip_fmu(&root, &fmu);
    let e = fmi2_host::Fmu::open(&fmu).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}: not a valid FMU archive: it has no modelDescription.xml at its root",
            fmu.display()
        )
    );
}

#[test]
fn folders_left_by_a_killed_run_are_removed_by_the_next() {
    let dir = tempfile::tempdir().unwrap();
    let tmp = dir.path().join("tmp");
    std::fs::create_dir(&tmp).unwrap();
    let root = build_test_fmu(dir.path(), "t", &[]);
    let fmu = dir.path().join("t.fmu");
    zip_fmu(&root, &fmu);
    // A run long enough to be killed in the middle.
    let scenario = write_scenario(
        dir.path(),
        &format!(
            "[experiment]\nstop = 1e6\nstep = 0.001\n[fmu.a]\npath = \"{}\"\n\
             [[run]]\nname = \"r\"\nrecord = [\"a.y\"]\n",
            fmu.display()
        ),
    );
    let out = dir.path().join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_orchestrator"))
        .arg("run")
        .arg(&scenario)
        .arg("--out")
        .arg(&out)
        .env("TMPDIR", &tmp)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait until the run has unpacked its FMU and started writing rows.
    let csv = out.join("r.csv.partial");
    let t0 = Instant::now();
    while !(csv.exists()
        && std::fs::metadata(&csv)
            .map(|m| m.len() > 0)
            .unwrap_or(false))
    {
        assert!(
            t0.elapsed() < Duration::from_secs(60),
            "the run did not start"
        );
        assert!(child.try_wait().unwrap().is_none(), "the run ended early");
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL: nothing runs in the process after it
    child.wait().unwrap();
    let left = unpacked_in(&tmp);
    assert_eq!(left.len(), 1, "{left:?}");
    assert!(left[0].starts_with(&format!("exo-cosim-fmu-{}-", child.id())));

    // The next command that unpacks an FMU removes it (and its own folder on exit).
    let o = Command::new(env!("CARGO_BIN_EXE_orchestrator"))
        .arg("info")
        .arg(&fmu)
        .env("TMPDIR", &tmp)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(unpacked_in(&tmp), Vec::<String>::new());
}

#[test]
fn in_a_reuse_scope_each_thread_unpacks_an_archive_once() {
    use fmi2_host::{Fmu, ReuseUnpacked};
    let dir = tempfile::tempdir().unwrap();
    let root = build_test_fmu(dir.path(), "t", &[]);
    let fmu = dir.path().join("t.fmu");
    zip_fmu(&root, &fmu);
    // The same FMU declaring canBeInstantiatedOnlyOncePerProcess.
    let once_root = build_test_fmu(dir.path(), "once", &[]);
    let md = once_root.join("modelDescription.xml");
    let text = std::fs::read_to_string(&md).unwrap();
    let declared = text.replace(
        "<CoSimulation ",
        "<CoSimulation canBeInstantiatedOnlyOncePerProcess=\"true\" ",
    );
    assert_ne!(declared, text);
    std::fs::write(&md, declared).unwrap();
    let once = dir.path().join("once.fmu");
    zip_fmu(&once_root, &once);

    // Without a scope: a folder per open, removed with its Fmu.
    let (a, b) = (Fmu::open(&fmu).unwrap(), Fmu::open(&fmu).unwrap());
    assert_ne!(a.root, b.root);
    let ra = a.root.clone();
    drop((a, b));
    assert!(!ra.exists());
    assert_eq!(ReuseUnpacked::held(), 0);

    let scope = ReuseUnpacked::begin();
    let mut a = Fmu::open(&fmu).unwrap();
    a.load().unwrap();
    let ra = a.root.clone();
    let described = a.model_description.clone();
    drop(a);
    assert!(ra.exists(), "the folder is kept for the next open");
    // With its model description, read once: a later open does not read the XML again
    // (the folder is this process's own, its archive unchanged).
    std::fs::remove_file(ra.join("modelDescription.xml")).unwrap();
    let mut b = Fmu::open(&fmu).unwrap();
    assert_eq!(b.root, ra);
    assert_eq!(
        format!("{:?}", b.model_description),
        format!("{described:?}")
    );
    b.load().unwrap();
    // A scope inside the scope changes nothing and removes nothing.
    drop(ReuseUnpacked::begin());
    assert_eq!(ReuseUnpacked::held(), 1);
    assert!(ra.exists());
    // Another thread has its own copy, removed when its scope ends.
    let other = {
        let fmu = fmu.clone();
        std::thread::spawn(move || {
            let _scope = ReuseUnpacked::begin();
            let f = Fmu::open(&fmu).unwrap();
            let again = Fmu::open(&fmu).unwrap();
            assert_eq!(f.root, again.root);
            f.root.clone()
        })
        .join()
        .unwrap()
    };
    assert_ne!(other, ra);
    assert!(!other.exists());
    // An FMU that may be instantiated only once per process gets a folder per open.
    let (o1, o2) = (Fmu::open(&once).unwrap(), Fmu::open(&once).unwrap());
    assert_ne!(o1.root, o2.root);
    assert_eq!(ReuseUnpacked::held(), 1);
    // An archive rewritten since is unpacked again.
    std::fs::write(root.join("resources.txt"), "new").unwrap();
    zip_fmu(&root, &fmu);
    let c = Fmu::open(&fmu).unwrap();
    assert_ne!(c.root, ra);
    assert_eq!(ReuseUnpacked::held(), 2);
    // After the scope, a folder goes with the last Fmu that holds it.
    let rc = c.root.clone();
    drop(scope);
    assert!(
        ra.exists() && rc.exists(),
        "b and c still hold their folders"
    );
    drop((b, c, o1, o2));
    assert!(!ra.exists() && !rc.exists());
}
