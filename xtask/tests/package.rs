//! An FMU archive holds what the standard and the issue ask, under the right names.

use std::io::Read;

use xtask::{fmu_specs, package_fmu};

#[test]
fn archive_layout_and_reproducibility() {
    let dir = std::env::temp_dir().join(format!("xtask-package-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let library = dir.join("libfake.so");
    std::fs::write(&library, b"\x7fELF not really").unwrap();
    for spec in fmu_specs().unwrap() {
        let out = dir.join(format!("{}.fmu", spec.model_identifier));
        package_fmu(&spec, &library, &out).unwrap();
        let first = std::fs::read(&out).unwrap();
        let mut zip = zip::ZipArchive::new(std::io::Cursor::new(&first)).unwrap();
        let mut names: Vec<String> = zip.file_names().map(String::from).collect();
        names.sort();
        assert_eq!(
            names,
            [
                format!("binaries/linux64/{}.so", spec.model_identifier),
                "documentation/index.html".to_string(),
                "modelDescription.xml".to_string(),
            ]
        );
        let mut xml = String::new();
        zip.by_name("modelDescription.xml")
            .unwrap()
            .read_to_string(&mut xml)
            .unwrap();
        assert_eq!(xml, spec.xml);
        let mut so = Vec::new();
        zip.by_name(&format!("binaries/linux64/{}.so", spec.model_identifier))
            .unwrap()
            .read_to_end(&mut so)
            .unwrap();
        assert_eq!(so, b"\x7fELF not really");
        // Same inputs, same bytes.
        package_fmu(&spec, &library, &out).unwrap();
        assert_eq!(std::fs::read(&out).unwrap(), first);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn missing_library_says_how_to_build_it() {
    let spec = fmu_specs().unwrap().remove(0);
    let err = package_fmu(
        &spec,
        std::path::Path::new("/nonexistent/libfmu_controller.so"),
        &std::env::temp_dir().join("never.fmu"),
    )
    .unwrap_err();
    assert!(
        err.contains("cargo build --profile dist -p fmu-controller"),
        "{err}"
    );
}
