//! The onboard runtime (docs/onboard.md): the device drivers on the robot's
//! wires, the real-time loop that feeds them to the same `Stack::tick` a dry
//! run uses, and the hardware-in-the-loop twin that plays the robot's devices
//! from the simulator over the same wires.

pub mod devices;
pub mod drive;
pub mod joystick;
pub mod latest;
pub mod lidar;
pub mod links;
pub mod replay;
pub mod serial;
pub mod speech;
pub mod stats;
pub mod twin;
pub mod twin_vcu;
pub mod vcu_link;
pub mod wirelog;
