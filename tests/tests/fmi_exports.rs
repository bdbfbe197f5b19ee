//! Each FMU binary exports exactly the 34 functions of the FMI 2.0 co-simulation API and
//! no other symbol, as `nm -D --defined-only` sees it.

use std::collections::BTreeSet;
use std::process::Command;

use tests::binaries::{library, Fmu};

#[test]
fn binaries_export_only_the_fmi2_functions() {
    let expected: BTreeSet<&str> = fmi2_sys::COSIMULATION_FUNCTIONS.into_iter().collect();
    for fmu in Fmu::ALL {
        let path = library(fmu);
        let out = Command::new("nm")
            .args(["-D", "--defined-only"])
            .arg(&path)
            .output()
            .expect("nm (binutils) must be installed: apt-get install binutils");
        assert!(
            out.status.success(),
            "nm failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = String::from_utf8(out.stdout).unwrap();
        let mut names = BTreeSet::new();
        for line in text.lines().filter(|l| !l.trim().is_empty()) {
            // "<address> <type> <name>"
            let fields: Vec<&str> = line.split_whitespace().collect();
            let (kind, name) = (fields[fields.len() - 2], fields[fields.len() - 1]);
            assert_eq!(
                kind,
                "T",
                "{}: {line:?} is not a function in .text",
                fmu.name()
            );
            names.insert(name.to_string());
        }
        let names: BTreeSet<&str> = names.iter().map(String::as_str).collect();
        assert_eq!(
            names,
            expected,
            "{} exports {:?} beyond / misses {:?}",
            fmu.name(),
            names.difference(&expected).collect::<Vec<_>>(),
            expected.difference(&names).collect::<Vec<_>>()
        );
    }
}
