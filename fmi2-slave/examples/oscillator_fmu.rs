//! The example oscillator as a real FMU binary (`cargo build --example oscillator_fmu`),
//! loaded by fmi2-slave's own C-ABI tests.
fmi2_slave::export_fmu!(fmi2_slave::example::Oscillator);
