//! The hardware file `missions/robots/<name>-hw.toml` (docs/hardware-file.md):
//! for each device of a robot, its transport and address. The robot file
//! says what the robot is; this file says where its devices are plugged in.
//!
//! The runtime loads it with [`load_hardware`], which applies every rule
//! `budde validate` applies (value rules of `config::rules::HARDWARE`, then
//! the checks of `config::validate::hardware`).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::net::{IpAddr, SocketAddr};
use std::path::Path;

use super::diagnostic::Diagnostic;

/// The robot's devices: how each is connected and where it is found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HardwareFile {
    /// Name of this hardware set-up. Example: `name = "yape-hw"`
    pub name: String,
    /// The robot this hardware belongs to: the name of its robot file `missions/robots/<robot>.toml`, without `.toml`. Example: `robot = "yape"`
    pub robot: String,
    /// The RoboSense RS16 LiDAR on Ethernet (UDP). Example: `[lidar]`
    pub lidar: LidarLink,
    /// The Smart Tether MCU on a serial line (docs/wire-tether.md). Example: `[tether]`
    pub tether: TetherLink,
    /// The balancing/speed VCU on the CAN bus (docs/wire-vcu.md). Example: `[vcu]`
    pub vcu: VcuLink,
    /// The GNSS receiver on a serial line; absent on indoor robots. Example: `[gnss]`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gnss: Option<GnssLink>,
    /// The speech synthesizer; absent (or `command = []`) for no speech. Example: `[speech]`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speech: Option<Speech>,
    /// The supervisor's acknowledgement button; absent when there is none. Example: `[joystick]`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub joystick: Option<Joystick>,
}

/// The LiDAR's UDP streams (RoboSense RS16).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LidarLink {
    /// Local IP address to listen on; `0.0.0.0` listens on every interface. Example: `bind = "0.0.0.0"`
    #[serde(default = "default_bind")]
    pub bind: String,
    /// UDP port of the data packets (MSOP), 1–65535; the RS16's factory setting is 6699. Example: `msop_port = 6699`
    #[serde(default = "default_msop_port")]
    pub msop_port: u16,
    /// UDP port of the device-info packets (DIFOP), 1–65535, not the MSOP port; the RS16's factory setting is 7788. Example: `difop_port = 7788`
    #[serde(default = "default_difop_port")]
    pub difop_port: u16,
    /// Watchdog, seconds: no full rotation for this long is a protective stop; 0.15–5 s (a rotation takes 0.1 s). Example: `timeout_s = 0.3`
    pub timeout_s: f64,
}

fn default_bind() -> String {
    "0.0.0.0".to_string()
}

fn default_msop_port() -> u16 {
    6699
}

fn default_difop_port() -> u16 {
    7788
}

/// The Smart Tether MCU's serial line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TetherLink {
    /// Serial device, an absolute path. Example: `port = "/dev/ttyACM0"`
    pub port: String,
    /// Serial rate, bits per second: a standard rate 4800–921600. Example: `baud = 115200`
    pub baud: u32,
    /// Watchdog, seconds: no frame for this long is a protective stop; above 0 and at most 5 s. Example: `timeout_s = 0.1`
    pub timeout_s: f64,
}

/// How the VCU's CAN bus reaches this computer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "lowercase")]
pub enum CanTransport {
    /// A serial-line (Lawicel SLCAN) USB-CAN adapter: needs `port` and `baud`. Example: `transport = "slcan"`
    Slcan,
    /// A Linux SocketCAN interface: needs `interface`. Example: `transport = "socketcan"`
    Socketcan,
}

/// The VCU's CAN link and frames.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct VcuLink {
    /// `"slcan"` (serial-line USB-CAN adapter) or `"socketcan"` (a Linux CAN interface). Example: `transport = "slcan"`
    pub transport: CanTransport,
    /// SLCAN only: the adapter's serial device, an absolute path. Example: `port = "/dev/ttyUSB1"`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub port: Option<String>,
    /// SLCAN only: the adapter's serial rate, bits per second, a standard rate 4800–921600. Example: `baud = 115200`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub baud: Option<u32>,
    /// SocketCAN only: the network interface, as `ip link` names it. Example: `interface = "can0"`
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interface: Option<String>,
    /// CAN bit rate, bits per second: one of 10000, 20000, 50000, 100000, 125000, 250000, 500000, 800000, 1000000. Example: `bitrate = 500000`
    pub bitrate: u32,
    /// The DBC file describing the VCU's frames, relative to this file; must exist inside the project. Example: `dbc = "yape-vcu.dbc"`
    pub dbc: String,
    /// Watchdog, seconds: no status frame for this long is a protective stop; above 0 and at most 5 s. Example: `timeout_s = 0.2`
    pub timeout_s: f64,
}

/// The GNSS receiver's serial line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GnssLink {
    /// Serial device, an absolute path. Example: `port = "/dev/ttyUSB0"`
    pub port: String,
    /// Serial rate, bits per second: a standard rate 4800–921600. Example: `baud = 9600`
    pub baud: u32,
}

/// The speech synthesizer: a program that reads utterances on its standard input.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Speech {
    /// The program and its arguments (argv, no shell); each utterance is written on its standard input, one per line; `[]` for no speech. Example: `command = ["espeak-ng", "-v", "it"]`
    pub command: Vec<String>,
}

/// The supervisor's acknowledgement button on a Linux input device.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Joystick {
    /// Linux evdev device, an absolute path. Example: `device = "/dev/input/event0"`
    pub device: String,
    /// evdev key code of the button, at most 767 (KEY_MAX); 304 is BTN_SOUTH. Example: `ack_button = 304`
    pub ack_button: u16,
}

/// The VCU's link with the fields of its transport, once validated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CanLink<'a> {
    Slcan { port: &'a str, baud: u32 },
    Socketcan { interface: &'a str },
}

impl LidarLink {
    /// The local IP address to listen on, if `bind` is one.
    pub fn bind_ip(&self) -> Option<IpAddr> {
        self.bind.parse().ok()
    }

    /// The socket address the data (MSOP) packets arrive at.
    pub fn msop_addr(&self) -> Option<SocketAddr> {
        self.bind_ip().map(|ip| SocketAddr::new(ip, self.msop_port))
    }

    /// The socket address the device-info (DIFOP) packets arrive at.
    pub fn difop_addr(&self) -> Option<SocketAddr> {
        self.bind_ip()
            .map(|ip| SocketAddr::new(ip, self.difop_port))
    }
}

impl VcuLink {
    /// The fields of the chosen transport; `None` when one is missing
    /// (`budde validate` reports it as `hardware::vcu-missing-field`).
    pub fn can_link(&self) -> Option<CanLink<'_>> {
        match self.transport {
            CanTransport::Slcan => Some(CanLink::Slcan {
                port: self.port.as_deref()?,
                baud: self.baud?,
            }),
            CanTransport::Socketcan => Some(CanLink::Socketcan {
                interface: self.interface.as_deref()?,
            }),
        }
    }
}

impl Speech {
    /// The program and its arguments, or `None` for no speech.
    pub fn argv(&self) -> Option<(&str, &[String])> {
        let (program, args) = self.command.split_first()?;
        Some((program.as_str(), args))
    }
}

/// Loads and validates a hardware file as `budde validate` does: the file's
/// own rules, its DBC file and the robot file it names (whose own findings
/// are included). `Ok` carries the file and its warnings; `Err` every
/// finding, at least one of them an error.
pub fn load_hardware(path: &Path) -> Result<(HardwareFile, Vec<Diagnostic>), Vec<Diagnostic>> {
    let mut v = super::validate::Validator::default();
    let hw = v.hardware(path);
    let report = v.finish();
    match hw {
        Some(hw) if report.error_count() == 0 => Ok(((*hw).clone(), report.diagnostics)),
        _ if report.error_count() > 0 => Err(report.diagnostics),
        _ => {
            let mut all = report.diagnostics;
            all.push(Diagnostic::error(
                path,
                "hardware::not-loaded",
                "the hardware file could not be loaded",
            ));
            Err(all)
        }
    }
}
