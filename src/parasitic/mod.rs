//! The parasitic dynamics the ideal loop leaves out (docs/spec.md section 6): an actuator
//! between the controller's command and the torque the rotor feels, and a sensor between
//! the rotor's state and what the controller measures. Pure logic, no FMI types.

pub mod actuator;
pub mod delay;
pub mod sensor;
