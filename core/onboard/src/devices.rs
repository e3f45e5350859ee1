//! Opens every device a hardware file names (docs/hardware-file.md), for
//! `budde drive` and the TUI's run screen on the robot. Each failure says
//! which device, where, and what to check.

use budde_core::config::hardware::{CanLink, HardwareFile};
use budde_wire::slcan::Bitrate;
use budde_wire::vcu::VcuDbc;

use crate::drive::{Devices, Operator};
use crate::joystick::Joystick;
use crate::lidar::LidarDriver;
use crate::links::{GnssLink, TetherLink};
use crate::speech::Speech;
use crate::vcu_link::VcuLink;
use crate::wirelog::WireTap;

/// Opens the devices of `hw` (read from `hw_path`, whose folder the DBC
/// file is relative to); `sensor_height_m` is the robot's LiDAR height;
/// with `tap` on, every device's traffic is logged.
pub fn open(
    hw: &HardwareFile,
    hw_path: &std::path::Path,
    sensor_height_m: f64,
    tap: &WireTap,
) -> Result<Devices, String> {
    let (Some(msop), Some(difop)) = (hw.lidar.msop_addr(), hw.lidar.difop_addr()) else {
        return Err(format!(
            "lidar.bind `{}` is not an IP address",
            hw.lidar.bind
        ));
    };
    let lidar = LidarDriver::start(msop, difop, sensor_height_m, tap)
        .map_err(|e| format!("cannot listen for the LiDAR on {msop} and {difop}: {e}"))?;
    let tether = TetherLink::open(&hw.tether.port, hw.tether.baud, tap).map_err(|e| {
        format!(
            "cannot open the tether's serial port {}: {e} (is the MCU plugged in, and may this user open it? see docs/onboard.md)",
            hw.tether.port
        )
    })?;
    let dbc_path = hw_path
        .parent()
        .unwrap_or(std::path::Path::new("."))
        .join(&hw.vcu.dbc);
    let dbc_text =
        budde_core::limits::read_to_string_bounded(&dbc_path, budde_core::limits::MAX_CONFIG_BYTES)
            .map_err(|e| format!("cannot read the VCU's DBC file {}: {e}", dbc_path.display()))?;
    let dbc = VcuDbc::parse(&dbc_text).map_err(|e| format!("{}: {e}", dbc_path.display()))?;
    let bitrate = Bitrate::from_bits_per_s(hw.vcu.bitrate)
        .ok_or_else(|| format!("vcu.bitrate {} is not a CAN bit rate", hw.vcu.bitrate))?;
    let vcu = match hw.vcu.can_link() {
        Some(CanLink::Slcan { port, baud }) => {
            VcuLink::open_slcan(port, baud, bitrate, dbc, tap)
                .map_err(|e| format!("cannot open the SLCAN adapter {port}: {e}"))?
        }
        Some(CanLink::Socketcan { interface }) => {
            return Err(format!(
                "vcu.transport = \"socketcan\" ({interface}) is not built into this version: connect the VCU through an SLCAN (USB-CAN) adapter and set transport = \"slcan\" (docs/onboard.md)"
            ));
        }
        None => {
            return Err(
                "the [vcu] table misses its transport's fields (see `budde validate`)".into(),
            );
        }
    };
    let gnss = match &hw.gnss {
        Some(g) => Some(
            GnssLink::open(&g.port, g.baud, tap)
                .map_err(|e| format!("cannot open the GNSS receiver {}: {e}", g.port))?,
        ),
        None => None,
    };
    let argv = hw
        .speech
        .as_ref()
        .map(|s| s.command.clone())
        .unwrap_or_default();
    let speech = Speech::start(&argv)
        .map_err(|e| format!("cannot start the speech command `{}`: {e}", argv.join(" ")))?;
    let joystick = match &hw.joystick {
        Some(j) => Some(
            Joystick::start(&j.device, j.ack_button)
                .map_err(|e| format!("cannot open the joystick {}: {e}", j.device))?,
        ),
        None => None,
    };
    Ok(Devices {
        lidar,
        tether,
        vcu,
        gnss,
        speech,
        joystick,
        operator: Operator::default(),
        tap: tap.clone(),
    })
}
