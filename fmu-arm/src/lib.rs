//! The arm FMU binary: the elbow plant ([`arm_model::ArmFmu`]), exported as the 34
//! functions of the FMI 2.0 co-simulation API and nothing else.
fmi2_slave::export_fmu!(arm_model::ArmFmu);
