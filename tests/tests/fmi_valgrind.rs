//! valgrind memcheck over the harness `fmi_valgrind_harness` driving both FMU binaries:
//! no invalid read or write, no use of uninitialised memory, no definite leak.

use std::process::Command;

use tests::binaries::{library, Fmu};

#[test]
fn memcheck_is_clean_over_many_instantiate_step_reset_free_cycles() {
    let harness = env!("CARGO_BIN_EXE_fmi_valgrind_harness");
    let ctrl = library(Fmu::Controller);
    let arm = library(Fmu::Arm);
    let out = Command::new("valgrind")
        .args([
            "--tool=memcheck",
            "--error-exitcode=99",
            "--leak-check=full",
            "--show-leak-kinds=definite",
            "--errors-for-leak-kinds=definite",
            "--track-origins=yes",
        ])
        .arg(harness)
        .arg(&ctrl)
        .arg(&arm)
        .arg("10")
        .output()
        .expect("valgrind must be installed (.ci/run installs it): apt-get install valgrind");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "valgrind reported problems (exit {:?}):\n{stdout}\n{stderr}",
        out.status.code()
    );
    assert!(
        stdout.contains("rounds x 2 passes done"),
        "harness did not finish:\n{stdout}\n{stderr}"
    );
    assert!(stderr.contains("ERROR SUMMARY: 0 errors"), "{stderr}");
    // Print valgrind's summary so the test log shows what was measured.
    for line in stderr.lines().filter(|l| {
        l.contains("ERROR SUMMARY")
            || l.contains("definitely lost")
            || l.contains("total heap usage")
    }) {
        println!("{line}");
    }
}
