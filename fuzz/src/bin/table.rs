//! AFL target: the CSV table reader and the signals built from what it accepts.
fn main() {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = dir.path().join("t.csv");
    afl::fuzz!(|data: &[u8]| {
        exo_cosim_fuzz::parsers::table_case(data, &path);
    });
}
