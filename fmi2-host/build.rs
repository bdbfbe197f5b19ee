//! Compiles the C shim that implements the variadic FMI logger callback.
fn main() {
    println!("cargo:rerun-if-changed=csrc/logger.c");
    cc::Build::new()
        .file("csrc/logger.c")
        .warnings(true)
        .compile("fmi2_host_logger");
}
