//! AFL target: the modelDescription.xml reader and the queries the master makes.
fn main() {
    afl::fuzz!(|data: &[u8]| {
        if let Ok(text) = std::str::from_utf8(data) {
            exo_cosim_fuzz::parsers::model_description_case(text);
        }
    });
}
