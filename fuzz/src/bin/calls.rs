//! AFL target: sequences of FMI calls on the three FMUs (first byte: which; then two
//! bytes per call), with hostile values, steps and FMU states.
use exo_cosim_fuzz::with_model;

fn main() {
    afl::fuzz!(|data: &[u8]| {
        with_model(data, &mut |t, rest| t.calls_case(rest));
    });
}
