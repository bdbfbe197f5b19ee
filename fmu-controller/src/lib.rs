//! The controller FMU binary: the paper's computed-torque controller with PDC feedback and
//! its Takagi-Sugeno human-torque observer ([`controller_model::ControllerFmu`]), exported
//! as the 34 functions of the FMI 2.0 co-simulation API and nothing else.
fmi2_slave::export_fmu!(controller_model::ControllerFmu);
