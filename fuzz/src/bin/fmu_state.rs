//! AFL target: fmi2DeSerializeFMUstate of the three FMUs (first byte: which), the
//! checksum fixed up, then fmi2SetFMUstate, steps and reads. `fmu_state seeds DIR`
//! writes valid states as seeds instead.
use exo_cosim_fuzz::with_model;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.get(1).map(String::as_str) == Some("seeds") {
        let dir = std::path::Path::new(&args[2]);
        std::fs::create_dir_all(dir).expect("the seed folder");
        for which in 0u8..3 {
            with_model(&[which], &mut |t, _| {
                for (k, mut s) in t.valid_states().into_iter().enumerate() {
                    s.insert(0, which);
                    std::fs::write(dir.join(format!("state-{which}-{k}")), s).expect("a seed");
                }
            });
        }
        return;
    }
    afl::fuzz!(|data: &[u8]| {
        with_model(data, &mut |t, rest| t.state_case(rest));
    });
}
