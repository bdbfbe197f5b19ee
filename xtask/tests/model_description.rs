//! The committed `modelDescription/*.xml` must be exactly what the variable tables
//! generate.

use xtask::{fmu_specs, workspace_root};

#[test]
fn committed_model_descriptions_match_the_variable_tables() {
    let dir = workspace_root().join("modelDescription");
    let mut stale = Vec::new();
    for spec in fmu_specs().expect("variable tables") {
        let path = dir.join(spec.committed_file());
        match std::fs::read_to_string(&path) {
            Ok(text) if text == spec.xml => {}
            Ok(_) => stale.push(format!("{} differs from the code", path.display())),
            Err(e) => stale.push(format!("{} cannot be read: {e}", path.display())),
        }
    }
    assert!(
        stale.is_empty(),
        "{}\nrun `cargo xtask model-description` and commit the result",
        stale.join("\n")
    );
}

#[test]
fn model_descriptions_parse_and_name_their_identifier() {
    for spec in fmu_specs().expect("variable tables") {
        assert!(spec.xml.starts_with("<?xml"), "{}", spec.model_identifier);
        assert!(spec
            .xml
            .contains(&format!("modelIdentifier=\"{}\"", spec.model_identifier)));
    }
}
