//! AFL target: the scenario parser and the plan of every run (see `parsers`).
fn main() {
    let root = exo_cosim_fuzz::root();
    let text = std::fs::read_to_string(
        root.join("orchestrator/tests/fixtures/testfmu/modelDescription.xml"),
    )
    .expect("the test FMU's modelDescription.xml");
    let md = fmi2_schema::model_description::ModelDescription::parse(&text, "fixture")
        .expect("the fixture parses");
    let dir = tempfile::tempdir().expect("a temporary folder");
    let dir = dir.path();
    afl::fuzz!(|data: &[u8]| {
        if let Ok(text) = std::str::from_utf8(data) {
            exo_cosim_fuzz::parsers::scenario_case(text, dir, &md);
        }
    });
}
