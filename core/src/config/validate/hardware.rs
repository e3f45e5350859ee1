//! Checks of a hardware file (docs/hardware-file.md): the value rules of
//! `config::rules::HARDWARE`, then what ties fields together (two UDP ports,
//! the fields of the VCU's transport, device paths), the robot file it
//! belongs to and its DBC file.
//!
//! Device paths (`port`, `device`) are checked as text only: they name
//! devices outside the project, which validation never opens.

use super::{Validator, absolute, is_robot_file, robot_files};
use crate::config::diagnostic::{Diagnostic, nearest};
use crate::config::paths::{normalise, project_root_of};
use crate::config::rules::{
    self, Bound, Broken, DEVICE_TIMEOUT_MAX_S, EVDEV_KEY_MAX, LIDAR_TIMEOUT_MIN_S, Violation,
};
use crate::config::{CanTransport, HardwareFile, Source};
use std::path::Path;
use std::sync::Arc;

impl Validator {
    /// Loads and checks a hardware file, and the robot file it names; the
    /// file is returned only when it has no error of its own.
    pub fn hardware(&mut self, path: &Path) -> Option<Arc<HardwareFile>> {
        let key = normalise(&absolute(path));
        if let Some(h) = self.hardware.get(&key) {
            return h.clone();
        }
        let loaded = self.read(&key).and_then(|src| self.hardware_src(&src));
        self.hardware.insert(key, loaded.clone());
        loaded
    }

    fn hardware_src(&mut self, src: &Source) -> Option<Arc<HardwareFile>> {
        let (hw, out) = check_text(src);
        let mut ok = !out.iter().any(Diagnostic::is_error);
        out.into_iter().for_each(|d| self.push(d));
        let hw = hw?;
        ok &= self.hardware_robot(src, &hw);
        ok &= self.hardware_dbc(src, &hw);
        ok.then(|| Arc::new(hw))
    }

    /// `robot` names a robot file of the project, `missions/robots/<robot>.toml`,
    /// which is then validated too.
    fn hardware_robot(&mut self, src: &Source, hw: &HardwareFile) -> bool {
        let dir = project_root_of(&src.path).join("missions").join("robots");
        let name = hw.robot.as_str();
        let known: Vec<String> = robot_files(&dir)
            .iter()
            .filter_map(|p| Some(p.file_stem()?.to_str()?.to_owned()))
            .collect();
        let suggest = |name: &str| match nearest(name, known.iter().map(String::as_str)) {
            Some(n) => format!("did you mean `{n}`?"),
            None if known.is_empty() => {
                "the project has no robot file in missions/robots/: add one".to_string()
            }
            None => format!("robots of this project: {}", known.join(", ")),
        };
        let file = dir.join(format!("{name}.toml"));
        let problem = if name.is_empty()
            || name.contains(['/', '\\'])
            || name.starts_with('.')
            || name.ends_with(".toml")
        {
            let stem = Path::new(name)
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or_default();
            Some((
                format!("`robot` = {name:?} is not a robot name"),
                format!(
                    "write the name of the robot file without folder or `.toml` (robot = \"yape\" for missions/robots/yape.toml); {}",
                    suggest(stem)
                ),
            ))
        } else if !file.is_file() {
            Some((
                format!("there is no robot file missions/robots/{name}.toml"),
                suggest(name),
            ))
        } else if !is_robot_file(&file) {
            Some((
                format!("missions/robots/{name}.toml is not a robot file"),
                suggest(name),
            ))
        } else {
            None
        };
        match problem {
            Some((message, help)) => {
                self.push(
                    src.error_at("robot", "hardware::unknown-robot", message)
                        .with_help(help),
                );
                false
            }
            None => {
                let _ = self.robot(&file);
                true
            }
        }
    }

    /// `vcu.dbc` exists inside the project (the rule of every path written in
    /// a file), symbolic links resolved, and is a file.
    fn hardware_dbc(&mut self, src: &Source, hw: &HardwareFile) -> bool {
        let written = hw.vcu.dbc.as_str();
        let Some(path) = self.reference(src, "vcu.dbc", written) else {
            return false;
        };
        let root = project_root_of(&src.path);
        if let (Ok(real), Ok(real_root)) = (path.canonicalize(), root.canonicalize())
            && !real.starts_with(&real_root)
        {
            self.push(
                src.error_at(
                    "vcu.dbc",
                    "ref::outside-project",
                    format!("`{written}` leads out of the project tree through a symbolic link"),
                )
                .with_help("keep the DBC file inside the project: copy it rather than link it"),
            );
            return false;
        }
        if !path.is_file() {
            self.push(
                src.error_at(
                    "vcu.dbc",
                    "hardware::dbc-not-file",
                    format!("`{written}` is a folder, not a DBC file"),
                )
                .with_help("name the VCU's .dbc file, relative to this file"),
            );
            return false;
        }
        true
    }
}

/// What the file's text alone says: its value rules, its parse into the
/// typed file and the checks between its fields (no file system).
fn check_text(src: &Source) -> (Option<HardwareFile>, Vec<Diagnostic>) {
    let mut out = Vec::new();
    check_rules(src, &mut out);
    match src.parse::<HardwareFile>() {
        Ok(hw) => {
            check_hardware(src, &hw, &mut out);
            (Some(hw), out)
        }
        Err(d) => {
            // A port of 70000 does not fit its type either: its rule said it.
            if !out.iter().any(|r| (r.line, r.column) == (d.line, d.column)) {
                out.push(d);
            }
            (None, out)
        }
    }
}

/// The rules of `config::rules::HARDWARE`, on the file's values as written
/// (before their types: a port of 70000 is reported as a port, not as "not
/// a u16"). A file that is not TOML is left to the typed parse to report.
pub(super) fn check_rules(src: &Source, out: &mut Vec<Diagnostic>) {
    let Ok(table) = toml::from_str::<toml::Table>(&src.text) else {
        return;
    };
    for v in rules::violations(rules::HARDWARE, &toml::Value::Table(table)) {
        out.push(rule_diagnostic(src, &v));
    }
}

/// How `validate` words a broken hardware rule: the value, the limit, a hint.
fn rule_diagnostic(src: &Source, v: &Violation) -> Diagnostic {
    let key = v.dotted();
    let x = v.value;
    match (v.leaf(), v.rule.bound, v.broken) {
        ("msop_port" | "difop_port", _, _) => src
            .error_at(
                &key,
                "hardware::port-range",
                format!("`{key}` = {x} is not a UDP port: ports are 1–65535"),
            )
            .with_help(
                "the RS16's factory ports are 6699 (MSOP, data) and 7788 (DIFOP, device info): use the ones set in the sensor",
            ),
        ("timeout_s", _, Broken::NotFinite) => src
            .error_at(
                &key,
                "hardware::timeout-not-finite",
                format!("`{key}` must be a finite number of seconds, found {x}"),
            )
            .with_help(format!(
                "a watchdog of a few tenths of a second, above 0 and at most {DEVICE_TIMEOUT_MAX_S} s, e.g. 0.2"
            )),
        ("timeout_s", _, Broken::BelowMinimum) => src
            .error_at(
                &key,
                "hardware::timeout-below-rotation",
                format!(
                    "`{key}` = {x} s is below {LIDAR_TIMEOUT_MIN_S} s: a LiDAR rotation takes 0.1 s, so this watchdog would stop the robot on a healthy sensor"
                ),
            )
            .with_help(format!(
                "use at least {LIDAR_TIMEOUT_MIN_S} s; 0.3 s (three rotations) is the usual choice"
            )),
        ("timeout_s", _, _) => {
            let help = if x > 0.0 {
                format!(
                    "a device silent for longer than {DEVICE_TIMEOUT_MAX_S} s is noticed too late to stop safely: use a few tenths of a second"
                )
            } else {
                "a watchdog needs a positive timeout, e.g. 0.2".to_string()
            };
            src.error_at(
                &key,
                "hardware::timeout-range",
                format!(
                    "`{key}` = {x} s is outside the allowed range: above 0 and at most {DEVICE_TIMEOUT_MAX_S} s"
                ),
            )
            .with_help(help)
        }
        ("baud", Bound::OneOf(allowed), _) => src
            .error_at(
                &key,
                "hardware::baud",
                format!(
                    "`{key}` = {x} is not a standard serial rate ({})",
                    listed(allowed)
                ),
            )
            .with_help(format!(
                "did you mean {}? the device's manual gives its rate",
                closest(allowed, x)
            )),
        ("bitrate", Bound::OneOf(allowed), _) => {
            let in_kbit = allowed.iter().any(|&b| f64::from(b) == x * 1000.0);
            let help = if in_kbit {
                format!(
                    "the rate is in bit/s, not kbit/s: did you mean {}?",
                    x * 1000.0
                )
            } else {
                format!(
                    "use the rate of the VCU's bus (nearest: {}); an SLCAN adapter can only be set to these",
                    closest(allowed, x)
                )
            };
            src.error_at(
                &key,
                "hardware::bitrate",
                format!(
                    "`{key}` = {x} bit/s is not a CAN bit rate ({})",
                    listed(allowed)
                ),
            )
            .with_help(help)
        }
        ("ack_button", _, _) => src
            .error_at(
                &key,
                "hardware::key-code",
                format!("`{key}` = {x} is not an evdev key code (at most {EVDEV_KEY_MAX})"),
            )
            .with_help(
                "`evtest /dev/input/eventN` prints the code of each button pressed; BTN_SOUTH is 304",
            ),
        (_, bound, _) => src.error_at(
            &key,
            "hardware::invalid-value",
            format!("`{key}` = {x} breaks its rule ({bound:?})"),
        ),
    }
}

fn listed(allowed: &[u32]) -> String {
    allowed
        .iter()
        .map(u32::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

fn closest(allowed: &[u32], x: f64) -> u32 {
    allowed
        .iter()
        .copied()
        .min_by(|a, b| {
            (f64::from(*a) - x)
                .abs()
                .total_cmp(&(f64::from(*b) - x).abs())
        })
        .unwrap_or_default()
}

/// What ties the fields of one hardware file together; the file system is
/// not looked at (the robot and DBC files are checked by the [`Validator`]).
pub fn check_hardware(src: &Source, hw: &HardwareFile, out: &mut Vec<Diagnostic>) {
    let lidar = &hw.lidar;
    if lidar.msop_port == lidar.difop_port {
        out.push(
            src.error_at(
                "lidar.difop_port",
                "hardware::ports-equal",
                format!(
                    "`lidar.difop_port` = {} is also `msop_port`: the data and the device-info packets need two ports",
                    lidar.difop_port
                ),
            )
            .with_help("the RS16's factory ports are 6699 (MSOP) and 7788 (DIFOP)"),
        );
    }
    if lidar.bind_ip().is_none() {
        out.push(
            src.error_at(
                "lidar.bind",
                "hardware::bind-not-ip",
                format!("`lidar.bind` = {:?} is not an IP address", lidar.bind),
            )
            .with_help(
                "an address of this computer on the LiDAR's network, e.g. \"192.168.1.102\" (the RS16's factory destination), or \"0.0.0.0\" for every interface; not a host name",
            ),
        );
    }
    check_vcu(src, hw, out);
    check_devices(src, hw, out);
    if let Some(speech) = &hw.speech
        && let Some(program) = speech.command.first()
        && program.trim().is_empty()
    {
        out.push(
            src.error_at(
                "speech.command.0",
                "hardware::speech-empty-program",
                "`speech.command` starts with an empty program name",
            )
            .with_help(
                "name the program first, e.g. command = [\"espeak-ng\", \"-v\", \"it\"]; or command = [] for no speech",
            ),
        );
    }
}

/// The fields of the VCU's transport: required for it, unused for the other.
fn check_vcu(src: &Source, hw: &HardwareFile, out: &mut Vec<Diagnostic>) {
    let vcu = &hw.vcu;
    let name = |t: CanTransport| match t {
        CanTransport::Slcan => "slcan",
        CanTransport::Socketcan => "socketcan",
    };
    // Each transport-specific field: whether it is given, its transport,
    // and how to add it.
    let fields = [
        (
            "port",
            vcu.port.is_some(),
            CanTransport::Slcan,
            "add `port = \"/dev/ttyUSB1\"` (the adapter's serial device) to [vcu]",
        ),
        (
            "baud",
            vcu.baud.is_some(),
            CanTransport::Slcan,
            "add `baud = 115200` (the adapter's serial rate) to [vcu]",
        ),
        (
            "interface",
            vcu.interface.is_some(),
            CanTransport::Socketcan,
            "add `interface = \"can0\"` (as `ip link` names it) to [vcu]",
        ),
    ];
    let chosen = name(vcu.transport);
    for (field, given, owner, add) in fields {
        if owner == vcu.transport && !given {
            out.push(
                src.error_at(
                    "vcu.transport",
                    "hardware::vcu-missing-field",
                    format!("`transport = \"{chosen}\"` needs `vcu.{field}`, which is missing"),
                )
                .with_help(add),
            );
        } else if owner != vcu.transport && given {
            let other = name(owner);
            out.push(
                src.warning_at(
                    &format!("vcu.{field}"),
                    "hardware::vcu-unused-field",
                    format!(
                        "`vcu.{field}` is only read with `transport = \"{other}\"`: ignored with \"{chosen}\""
                    ),
                )
                .with_help(format!("remove it, or set `transport = \"{other}\"`")),
            );
        }
    }
    if vcu.transport == CanTransport::Socketcan
        && let Some(interface) = &vcu.interface
        && !is_interface_name(interface)
    {
        out.push(
            src.error_at(
                "vcu.interface",
                "hardware::interface-name",
                format!("`vcu.interface` = {interface:?} is not a Linux network interface name"),
            )
            .with_help(
                "1 to 15 characters, no `/` and no spaces, as `ip link` shows it, e.g. \"can0\"",
            ),
        );
    }
}

/// A Linux interface name: 1–15 bytes (IFNAMSIZ − 1), no `/`, no white
/// space, not `.` or `..`.
fn is_interface_name(name: &str) -> bool {
    (1..=15).contains(&name.len())
        && !name.contains('/')
        && !name.chars().any(char::is_whitespace)
        && name != "."
        && name != ".."
}

/// Device paths are absolute, and no two devices share one.
fn check_devices(src: &Source, hw: &HardwareFile, out: &mut Vec<Diagnostic>) {
    let serial_help = "write the full path, e.g. \"/dev/ttyACM0\"; a /dev/serial/by-id/… name survives replugging";
    let mut devices: Vec<(&str, &str, &str)> = vec![("tether.port", &hw.tether.port, serial_help)];
    if hw.vcu.transport == CanTransport::Slcan
        && let Some(port) = &hw.vcu.port
    {
        devices.push(("vcu.port", port, serial_help));
    }
    if let Some(gnss) = &hw.gnss {
        devices.push(("gnss.port", &gnss.port, serial_help));
    }
    if let Some(joystick) = &hw.joystick {
        devices.push((
            "joystick.device",
            &joystick.device,
            "write the full path, e.g. \"/dev/input/event0\"; a /dev/input/by-id/… name survives replugging",
        ));
    }
    for (i, &(key, path, help)) in devices.iter().enumerate() {
        if !Path::new(path).is_absolute() {
            out.push(
                src.error_at(
                    key,
                    "hardware::device-not-absolute",
                    format!("`{key}` = {path:?} is not an absolute device path"),
                )
                .with_help(help),
            );
        } else if let Some((first, _, _)) = devices[..i].iter().find(|(_, p, _)| *p == path) {
            out.push(
                src.error_at(
                    key,
                    "hardware::device-shared",
                    format!("`{key}` = {path:?} is also `{first}`: two devices cannot share one device file"),
                )
                .with_help("each device has its own port: `ls -l /dev/serial/by-id/` shows which is which"),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{ConfigKind, Severity};
    use std::path::PathBuf;

    fn repo() -> PathBuf {
        normalise(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(".."))
    }

    /// The bundled file, a valid text to break one field at a time.
    fn bundled() -> String {
        std::fs::read_to_string(repo().join("missions/robots/yape-hw.toml")).expect("bundled")
    }

    /// `text` with the line `key = …` of `[table]` ("" for the top level)
    /// replaced by `key = value`, or removed when `value` is `None`.
    fn with(text: &str, table: &str, key: &str, value: Option<&str>) -> String {
        let mut current = String::new();
        let mut done = false;
        let mut out = Vec::new();
        for l in text.lines() {
            if l.starts_with('[') {
                current = l.trim_matches(|c| c == '[' || c == ']').to_string();
            } else if !done && current == table && l.starts_with(&format!("{key} =")) {
                done = true;
                if let Some(v) = value {
                    out.push(format!("{key} = {v}"));
                }
                continue;
            }
            out.push(l.to_string());
        }
        assert!(done, "no {table}.{key}");
        out.join("\n") + "\n"
    }

    /// `text` with `line` added at the end of `[table]`.
    fn adding(text: &str, table: &str, line: &str) -> String {
        text.replace(&format!("[{table}]\n"), &format!("[{table}]\n{line}\n"))
    }

    /// (code, line, severity) of what the text alone says.
    fn findings(text: &str) -> Vec<(String, usize, Severity)> {
        let src = Source {
            path: PathBuf::from("yape-hw.toml"),
            text: text.to_string(),
        };
        let (_, out) = check_text(&src);
        out.iter()
            .map(|d| (d.code.clone(), d.line, d.severity))
            .collect()
    }

    fn line_of(text: &str, needle: &str) -> usize {
        text.lines()
            .position(|l| l.starts_with(needle))
            .map(|i| i + 1)
            .unwrap_or_else(|| panic!("no line {needle:?}"))
    }

    /// The line of `key = …` in `[table]`.
    fn line_in(text: &str, table: &str, key: &str) -> usize {
        let start = line_of(text, &format!("[{table}]"));
        start
            + text
                .lines()
                .skip(start)
                .position(|l| l.starts_with(&format!("{key} =")))
                .unwrap_or_else(|| panic!("no {table}.{key}"))
            + 1
    }

    /// The one error `text` has, as (code, line).
    fn one_error(text: &str) -> (String, usize) {
        let errors: Vec<_> = findings(text)
            .into_iter()
            .filter(|f| f.2 == Severity::Error)
            .collect();
        assert_eq!(errors.len(), 1, "{errors:?}");
        (errors[0].0.clone(), errors[0].1)
    }

    #[test]
    fn the_bundled_file_validates_without_findings() {
        let path = repo().join("missions/robots/yape-hw.toml");
        let (hw, diagnostics) = crate::config::load_hardware(&path).expect("valid");
        assert_eq!(diagnostics, Vec::new());
        assert_eq!(hw.robot, "yape");
        assert_eq!(
            hw.lidar.msop_addr(),
            Some("0.0.0.0:6699".parse().expect("addr"))
        );
        assert_eq!(
            hw.vcu.can_link(),
            Some(crate::config::CanLink::Slcan {
                port: "/dev/ttyUSB1",
                baud: 115200
            })
        );
        assert_eq!(
            hw.speech.as_ref().and_then(|s| s.argv()).map(|a| a.0),
            Some("espeak-ng")
        );
    }

    #[test]
    fn ports_are_1_to_65535_and_two() {
        let text = bundled();
        for bad in ["0", "70000", "-1"] {
            let t = with(&text, "lidar", "msop_port", Some(bad));
            assert_eq!(
                one_error(&t),
                ("hardware::port-range".into(), line_of(&t, "msop_port")),
                "msop_port = {bad}"
            );
        }
        let t = with(&text, "lidar", "difop_port", Some("6699"));
        assert_eq!(
            one_error(&t),
            ("hardware::ports-equal".into(), line_of(&t, "difop_port"))
        );
        // The defaults are the RS16's factory ports.
        let t = with(
            &with(&text, "lidar", "msop_port", None),
            "lidar",
            "difop_port",
            None,
        );
        assert_eq!(findings(&t), Vec::new());
    }

    #[test]
    fn bind_is_an_ip_address() {
        let text = bundled();
        for good in ["\"192.168.1.102\"", "\"::\""] {
            assert_eq!(
                findings(&with(&text, "lidar", "bind", Some(good))),
                Vec::new()
            );
        }
        for bad in [
            "\"lidar.local\"",
            "\"0.0.0.0:6699\"",
            "\"\"",
            "\" 0.0.0.0\"",
        ] {
            let t = with(&text, "lidar", "bind", Some(bad));
            assert_eq!(
                one_error(&t),
                ("hardware::bind-not-ip".into(), line_of(&t, "bind")),
                "bind = {bad}"
            );
        }
    }

    #[test]
    fn serial_and_can_rates_are_standard() {
        let text = bundled();
        for (table, key, bad, code) in [
            ("tether", "baud", "115201", "hardware::baud"),
            ("vcu", "baud", "100000", "hardware::baud"),
            ("gnss", "baud", "0", "hardware::baud"),
            ("vcu", "bitrate", "500", "hardware::bitrate"),
            ("vcu", "bitrate", "-500000", "hardware::bitrate"),
        ] {
            let t = with(&text, table, key, Some(bad));
            let (c, _) = one_error(&t);
            assert_eq!(c, code, "{table}.{key} = {bad}");
        }
        let src = Source {
            path: PathBuf::from("hw.toml"),
            text: with(&text, "vcu", "bitrate", Some("500")),
        };
        let (_, out) = check_text(&src);
        assert_eq!(
            out[0].help.as_deref(),
            Some("the rate is in bit/s, not kbit/s: did you mean 500000?")
        );
        let src = Source {
            path: PathBuf::from("hw.toml"),
            text: with(&text, "tether", "baud", Some("115201")),
        };
        let (_, out) = check_text(&src);
        assert!(out[0].message.contains("115201") && out[0].message.contains("921600"));
        assert_eq!(
            out[0].help.as_deref(),
            Some("did you mean 115200? the device's manual gives its rate")
        );
        for good in ["4800", "921600"] {
            assert_eq!(
                findings(&with(&text, "tether", "baud", Some(good))),
                Vec::new()
            );
        }
    }

    #[test]
    fn timeouts_are_finite_positive_and_at_most_5_s() {
        let text = bundled();
        for (table, value, code) in [
            ("tether", "nan", "hardware::timeout-not-finite"),
            ("vcu", "inf", "hardware::timeout-not-finite"),
            ("lidar", "-inf", "hardware::timeout-not-finite"),
            ("tether", "0.0", "hardware::timeout-range"),
            ("vcu", "-0.2", "hardware::timeout-range"),
            ("vcu", "5.5", "hardware::timeout-range"),
            ("lidar", "6.0", "hardware::timeout-range"),
            ("lidar", "0.1", "hardware::timeout-below-rotation"),
            ("lidar", "0.0", "hardware::timeout-range"),
        ] {
            let t = with(&text, table, "timeout_s", Some(value));
            let (c, _) = one_error(&t);
            assert_eq!(c, code, "{table}.timeout_s = {value}");
        }
        for (table, value) in [
            ("lidar", "0.15"),
            ("lidar", "5.0"),
            ("tether", "5.0"),
            ("vcu", "0.001"),
        ] {
            let t = with(&text, table, "timeout_s", Some(value));
            assert_eq!(findings(&t), Vec::new(), "{table}.timeout_s = {value}");
        }
    }

    #[test]
    fn each_transport_needs_its_fields_and_flags_the_others() {
        let text = bundled();
        for key in ["port", "baud"] {
            let t = with(&text, "vcu", key, None);
            assert_eq!(
                one_error(&t),
                (
                    "hardware::vcu-missing-field".into(),
                    line_of(&t, "transport")
                )
            );
        }
        let t = adding(&text, "vcu", "interface = \"can0\"");
        assert_eq!(
            findings(&t),
            vec![(
                "hardware::vcu-unused-field".into(),
                line_of(&t, "interface"),
                Severity::Warning
            )]
        );
        let socketcan = with(&text, "vcu", "transport", Some("\"socketcan\""));
        let mut found: Vec<_> = findings(&socketcan);
        found.sort_by_key(|f| f.1);
        assert_eq!(
            found,
            vec![
                (
                    "hardware::vcu-missing-field".into(),
                    line_of(&socketcan, "transport"),
                    Severity::Error
                ),
                (
                    "hardware::vcu-unused-field".into(),
                    line_in(&socketcan, "vcu", "port"),
                    Severity::Warning
                ),
                (
                    "hardware::vcu-unused-field".into(),
                    line_in(&socketcan, "vcu", "baud"),
                    Severity::Warning
                ),
            ]
        );
        let clean = adding(
            &with(&with(&socketcan, "vcu", "port", None), "vcu", "baud", None),
            "vcu",
            "interface = \"can0\"",
        );
        assert_eq!(findings(&clean), Vec::new());
        for bad in ["\"\"", "\"can/0\"", "\"can 0\"", "\"a-very-long-can-name\""] {
            let t = with(&clean, "vcu", "interface", Some(bad));
            assert_eq!(
                one_error(&t),
                ("hardware::interface-name".into(), line_of(&t, "interface")),
                "interface = {bad}"
            );
        }
        let t = with(&text, "vcu", "transport", Some("\"slcann\""));
        assert_eq!(one_error(&t).0, "config::unknown-variant");
    }

    #[test]
    fn device_paths_are_absolute_and_not_shared() {
        let text = bundled();
        for (table, key, bad) in [
            ("tether", "port", "\"ttyACM0\""),
            ("vcu", "port", "\"dev/ttyUSB1\""),
            ("gnss", "port", "\"\""),
            ("joystick", "device", "\"event0\""),
        ] {
            let t = with(&text, table, key, Some(bad));
            let (c, _) = one_error(&t);
            assert_eq!(c, "hardware::device-not-absolute", "{table}.{key} = {bad}");
        }
        let t = with(&text, "gnss", "port", Some("\"/dev/ttyACM0\""));
        assert_eq!(
            one_error(&t),
            (
                "hardware::device-shared".into(),
                line_in(&t, "gnss", "port")
            )
        );
        // Device paths are never looked at: none of these exist here.
        let t = with(
            &text,
            "tether",
            "port",
            Some("\"/dev/serial/by-id/usb-none-if00\""),
        );
        assert_eq!(findings(&t), Vec::new());
    }

    #[test]
    fn speech_names_a_program_or_nothing() {
        let text = bundled();
        assert_eq!(
            findings(&with(&text, "speech", "command", Some("[]"))),
            Vec::new()
        );
        for bad in ["[\"\"]", "[\" \", \"-v\", \"it\"]"] {
            let t = with(&text, "speech", "command", Some(bad));
            assert_eq!(
                one_error(&t),
                (
                    "hardware::speech-empty-program".into(),
                    line_of(&t, "command")
                ),
                "command = {bad}"
            );
        }
    }

    #[test]
    fn the_button_is_an_evdev_key_code() {
        let text = bundled();
        let t = with(&text, "joystick", "ack_button", Some("768"));
        assert_eq!(
            one_error(&t),
            ("hardware::key-code".into(), line_of(&t, "ack_button"))
        );
        assert_eq!(
            findings(&with(&text, "joystick", "ack_button", Some("767"))),
            Vec::new()
        );
    }

    #[test]
    fn unknown_keys_suggest_the_nearest() {
        let t = bundled().replace("timeout_s = 0.1", "timeout = 0.1");
        let src = Source {
            path: PathBuf::from("hw.toml"),
            text: t.clone(),
        };
        let (hw, out) = check_text(&src);
        assert!(hw.is_none());
        assert_eq!(out.len(), 1, "{out:?}");
        assert_eq!(out[0].code, "config::unknown-key");
        assert_eq!(out[0].line, line_of(&t, "timeout ="));
        assert_eq!(out[0].help.as_deref(), Some("did you mean `timeout_s`?"));
    }

    /// A project with the bundled robot, its hardware file and a DBC file.
    fn project() -> tempfile::TempDir {
        let dir = tempfile::tempdir().expect("tempdir");
        let robots = dir.path().join("missions/robots");
        std::fs::create_dir_all(&robots).expect("mkdir");
        std::fs::create_dir_all(dir.path().join("maps")).expect("mkdir");
        std::fs::copy(
            repo().join("missions/robots/yape.toml"),
            robots.join("yape.toml"),
        )
        .expect("copy robot");
        std::fs::write(robots.join("yape-vcu.dbc"), "").expect("dbc");
        std::fs::write(robots.join("yape-hw.toml"), bundled()).expect("hw");
        dir
    }

    /// Validates `text` as `missions/robots/yape-hw.toml` of `project`.
    fn validate_in(project: &Path, text: &str) -> (Option<Arc<HardwareFile>>, Vec<Diagnostic>) {
        let path = project.join("missions/robots/yape-hw.toml");
        std::fs::write(&path, text).expect("write");
        let mut v = Validator::default();
        let hw = v.hardware(&path);
        (hw, v.finish().diagnostics)
    }

    #[test]
    fn robot_names_a_robot_file_of_the_project() {
        let p = project();
        let text = bundled();
        let (hw, found) = validate_in(p.path(), &text);
        assert!(hw.is_some(), "{found:?}");
        assert_eq!(found, Vec::new());
        for (name, help) in [
            ("\"yapee\"", "did you mean `yape`?"),
            ("\"yape.toml\"", "write the name of the robot file"),
            ("\"../robots/yape\"", "write the name of the robot file"),
            ("\"yape-hw\"", "robots of this project: yape"),
            ("\"zebra\"", "robots of this project: yape"),
        ] {
            let (hw, found) = validate_in(p.path(), &with(&text, "", "robot", Some(name)));
            assert!(hw.is_none(), "robot = {name}");
            assert_eq!(found.len(), 1, "{found:?}");
            assert_eq!(
                (found[0].code.as_str(), found[0].line),
                ("hardware::unknown-robot", 5)
            );
            assert!(
                found[0].help.as_deref().is_some_and(|h| h.contains(help)),
                "robot = {name}: {:?}",
                found[0].help
            );
        }
        // The robot file's own findings are the hardware's load's too.
        let robot = p.path().join("missions/robots/yape.toml");
        let robot_text = std::fs::read_to_string(&robot).expect("robot");
        std::fs::write(&robot, robot_text.replace("k5 = -0.3", "k5 = 0.3")).expect("write");
        let hw_path = p.path().join("missions/robots/yape-hw.toml");
        std::fs::write(&hw_path, &text).expect("write");
        let errors = crate::config::load_hardware(&hw_path).expect_err("robot invalid");
        assert!(
            errors
                .iter()
                .any(|d| d.code == "robot::k5-sign" && d.file == robot),
            "{errors:?}"
        );
    }

    #[test]
    fn the_dbc_exists_inside_the_project() {
        let p = project();
        let text = bundled();
        let dbc_line = line_of(&text, "dbc");
        for (dbc, code) in [
            ("\"none.dbc\"", "ref::missing-file"),
            ("\"../../../outside.dbc\"", "ref::outside-project"),
            ("\".\"", "hardware::dbc-not-file"),
        ] {
            let (hw, found) = validate_in(p.path(), &with(&text, "vcu", "dbc", Some(dbc)));
            assert!(hw.is_none());
            assert_eq!(found.len(), 1, "{found:?}");
            assert_eq!(
                (found[0].code.as_str(), found[0].line),
                (code, dbc_line),
                "dbc = {dbc}"
            );
        }
    }

    #[cfg(unix)]
    #[test]
    fn a_dbc_linked_from_outside_the_project_is_outside() {
        let p = project();
        let outside = tempfile::tempdir().expect("tempdir");
        std::fs::write(outside.path().join("real.dbc"), "").expect("dbc");
        let robots = p.path().join("missions/robots");
        std::os::unix::fs::symlink(outside.path().join("real.dbc"), robots.join("linked.dbc"))
            .expect("symlink");
        let (hw, found) = validate_in(
            p.path(),
            &with(&bundled(), "vcu", "dbc", Some("\"linked.dbc\"")),
        );
        assert!(hw.is_none());
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].code, "ref::outside-project");
        // A link that stays inside is fine.
        std::os::unix::fs::symlink(robots.join("yape-vcu.dbc"), robots.join("inside.dbc"))
            .expect("symlink");
        let (hw, found) = validate_in(
            p.path(),
            &with(&bundled(), "vcu", "dbc", Some("\"inside.dbc\"")),
        );
        assert!(hw.is_some(), "{found:?}");
    }

    #[test]
    fn hardware_files_are_told_from_robot_files() {
        let robots = repo().join("missions/robots");
        let hw = bundled();
        assert_eq!(
            ConfigKind::detect(&robots.join("yape-hw.toml"), &hw),
            Some(ConfigKind::Hardware)
        );
        let no_schema_line: String = hw.lines().skip(1).map(|l| format!("{l}\n")).collect();
        assert_eq!(
            ConfigKind::detect(&robots.join("x.toml"), &no_schema_line),
            Some(ConfigKind::Hardware)
        );
        assert_eq!(
            ConfigKind::detect(Path::new("elsewhere/x.toml"), &no_schema_line),
            Some(ConfigKind::Hardware)
        );
        let robot = std::fs::read_to_string(robots.join("yape.toml")).expect("robot");
        let robot_no_line: String = robot.lines().skip(1).map(|l| format!("{l}\n")).collect();
        assert_eq!(
            ConfigKind::detect(&robots.join("yape.toml"), &robot_no_line),
            Some(ConfigKind::Robot)
        );
        let p = project();
        let names: Vec<_> = robot_files(&p.path().join("missions/robots"))
            .iter()
            .filter_map(|f| Some(f.file_name()?.to_str()?.to_owned()))
            .collect();
        assert_eq!(names, ["yape.toml"]);
    }

    #[test]
    fn a_site_alone_checks_clearance_for_robots_only() {
        // Validating the whole bundled tree reads the hardware file as
        // hardware, and a site's clearance does not take it for a robot.
        let report = crate::config::validate::validate_paths(&[
            repo().join("missions/robots"),
            repo().join("maps/niguarda/site.toml"),
        ]);
        assert_eq!(report.error_count(), 0, "{:?}", report.diagnostics);
    }
}
