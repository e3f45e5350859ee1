//! Single-field value rules of our TOML files, declared once (see
//! `docs/config-value-rules.md`): `budde validate` checks them and words the
//! diagnostics (`validate::limits::check_rules`, `WorldConfig::validate`), and
//! the schema generator writes them as JSON Schema keywords
//! ([`apply_to_schema`]), so an editor and `validate` agree on every bound.
//!
//! Rules that tie two fields together (`min_elevation_deg` below
//! `max_elevation_deg`, a profile against its robot, an `on_approach` cue's
//! distance) stay in the validator's code: a schema cannot say them.

use serde_json::{Map, Value};

use super::ConfigKind;

/// What a value must be.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Bound {
    /// A finite number. JSON numbers always are, so the schema says nothing.
    Finite,
    /// Finite and above zero (`exclusiveMinimum: 0`).
    Positive,
    /// Finite and zero or more (`minimum: 0`).
    NonNegative,
    /// At least this (`minimum`); NaN is left to the field's other rules.
    AtLeast(f64),
    /// At most this (`maximum`); NaN is left to the field's other rules.
    AtMost(f64),
    /// Strictly below this (`exclusiveMaximum`); NaN breaks it.
    Below(f64),
    /// Within `min ..= max` (`minimum`, `maximum`); NaN is left to the field's other rules.
    Within(f64, f64),
    /// An array of at least this many elements (`minItems`).
    MinItems(usize),
    /// An array of at most this many elements (`maxItems`).
    MaxItems(usize),
    /// One of these whole numbers (`enum`), e.g. a standard serial rate.
    OneOf(&'static [u32]),
}

/// How a value broke its [`Bound`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Broken {
    NotFinite,
    NotPositive,
    Negative,
    BelowMinimum,
    AboveMaximum,
    NotBelow,
    OutOfRange,
    TooFew { len: usize },
    TooMany { len: usize },
    NotOneOf,
}

/// One rule: the field it bounds, as a dotted path where `*` stands for every
/// element of an array (e.g. `walls.*.height_m`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldRule {
    pub path: &'static str,
    pub bound: Bound,
}

const fn rule(path: &'static str, bound: Bound) -> FieldRule {
    FieldRule { path, bound }
}

use Bound::{
    AtLeast, AtMost, Below, Finite, MaxItems, MinItems, NonNegative, OneOf, Positive, Within,
};

/// The guiding speed cap of the product (paper): no profile may exceed it.
pub const GUIDING_SPEED_CAP_MPS: f64 = 1.5;
/// The paper's bound on the handle force in normal guiding: 1 kgf.
pub const HANDLE_FORCE_MAX_N: f64 = 9.81;
/// The lowest reference force that still reads as a pull.
pub const HANDLE_FORCE_MIN_N: f64 = 1.0;

// Physical ranges (docs/limits.md "Physical ranges"). Each is far beyond any machine, building or
// person we guide, and near enough that the work a value sets (cells swept
// by a footprint, rays cast by a LiDAR, people simulated) stays bounded.
/// The largest footprint side, m: a guide fits through a hospital door.
pub const FOOTPRINT_MAX_M: f64 = 3.0;
/// The heaviest robot, kg.
pub const MASS_MAX_KG: f64 = 1000.0;
/// The most LiDAR lasers (the densest spinning LiDARs have 128).
pub const LIDAR_LASERS_MAX: f64 = 128.0;
/// The most LiDAR columns a rotation: 0.01° steps.
pub const LIDAR_COLUMNS_MAX: f64 = 36_000.0;
/// The longest LiDAR range, m.
pub const LIDAR_RANGE_MAX_M: f64 = 300.0;
/// The fastest a guide robot may be declared to go, m/s (a run).
pub const ROBOT_SPEED_MAX_MPS: f64 = 5.0;
/// The largest time constant of the speed model, s.
pub const MODEL_TIME_MAX_S: f64 = 100.0;
/// The widest margin a route may be asked to keep beyond the footprint, m.
pub const ROUTE_MARGIN_MAX_M: f64 = 2.0;
/// The longest guiding distance d0 a profile may ask for, m.
pub const D0_MAX_M: f64 = 10.0;

/// Coordinates of anything in a site are within this of the map origin, m
/// (a campus, not a continent).
pub const COORDINATE_MAX_M: f64 = 10_000.0;
/// The most wanderers in one box, and of boxes and flows in a world.
pub const WANDERERS_MAX: f64 = 200.0;
/// The most crowd groups (flows or wanderer boxes) of a world.
pub const CROWD_GROUPS_MAX: usize = 50;
/// The busiest flow, people a minute: one a second.
pub const FLOW_RATE_MAX_PER_MIN: f64 = 60.0;
/// The fastest walker, m/s.
pub const WALK_SPEED_MAX_MPS: f64 = 3.0;
/// The most walls, objects and doors of a world (each).
pub const WORLD_OBJECTS_MAX: usize = 100_000;
/// The most stops of a mission.
pub const STOPS_MAX: usize = 100;
/// The longest LOW SPEED start, s.
pub const LOW_SPEED_START_MAX_S: f64 = 600.0;

/// Whether footprint and margin sizes are inside their ranges, so that the
/// sweeps whose work grows with their square (the clearance check, the
/// start room) may run on them. Out-of-range sizes are reported by the
/// rules above; the sweeps are not started on them.
pub fn sweepable_sizes(length_m: f64, width_m: f64, margin_m: f64) -> bool {
    let within = |x: f64, max: f64| x.is_finite() && (0.0..=max).contains(&x);
    within(length_m, FOOTPRINT_MAX_M)
        && within(width_m, FOOTPRINT_MAX_M)
        && within(margin_m, ROUTE_MARGIN_MAX_M)
}

/// Profile rules, in the order `validate` reports them.
pub const PROFILE: &[FieldRule] = &[
    rule("d0_m", Positive),
    rule("force_ref_n", Positive),
    rule("speed_cap_mps", Positive),
    rule("curve_force_change_n", Finite),
    rule("low_speed_start_s", NonNegative),
    rule("low_speed_start_s", AtMost(LOW_SPEED_START_MAX_S)),
    rule("d0_m", AtMost(D0_MAX_M)),
    rule(
        "curve_force_change_n",
        Within(-HANDLE_FORCE_MAX_N, HANDLE_FORCE_MAX_N),
    ),
    rule("speed_cap_mps", AtMost(GUIDING_SPEED_CAP_MPS)),
    rule(
        "force_ref_n",
        Within(HANDLE_FORCE_MIN_N, HANDLE_FORCE_MAX_N),
    ),
];

/// Robot rules.
pub const ROBOT: &[FieldRule] = &[
    rule("mass_kg", Positive),
    rule("footprint.length_m", Positive),
    rule("footprint.width_m", Positive),
    rule("lidar.z_m", Positive),
    rule("lidar.max_range_m", Positive),
    rule("lidar.x_m", Finite),
    rule("lidar.pitch_deg", Finite),
    rule("lidar.range_noise_m", NonNegative),
    rule("lidar.lasers", AtLeast(2.0)),
    rule("lidar.columns", AtLeast(2.0)),
    rule("model.ts_s", Positive),
    rule("model.acc.zero_s", Finite),
    rule("model.acc.alpha_s", Positive),
    rule("model.acc.beta_s2", Positive),
    rule("model.dec.zero_s", Finite),
    rule("model.dec.alpha_s", Positive),
    rule("model.dec.beta_s2", Positive),
    rule("controller.kind", Within(1.0, 2.0)),
    rule("controller.q_diag.*", NonNegative),
    rule("controller.r", Positive),
    rule("controller.k.*", Finite),
    rule("controller.k5", Below(0.0)),
    rule("tether.stiffness_n_per_m", Positive),
    rule("tether.rest_length_m", Positive),
    rule("tether.travel_m", Positive),
    rule("tether.load_cell_max_n", Positive),
    rule("tether.inner_period_s", Positive),
    rule("limits.speed_max_mps", Positive),
    rule("limits.yaw_rate_max_rps", Positive),
    rule("limits.accel_max_mps2", Positive),
    rule("limits.decel_max_mps2", Positive),
    rule("limits.yaw_accel_max_rps2", Positive),
    rule("mass_kg", AtMost(MASS_MAX_KG)),
    rule("footprint.length_m", AtMost(FOOTPRINT_MAX_M)),
    rule("footprint.width_m", AtMost(FOOTPRINT_MAX_M)),
    rule("lidar.z_m", AtMost(5.0)),
    rule("lidar.max_range_m", AtMost(LIDAR_RANGE_MAX_M)),
    rule("lidar.x_m", Within(-FOOTPRINT_MAX_M, FOOTPRINT_MAX_M)),
    rule("lidar.pitch_deg", Within(-90.0, 90.0)),
    rule("lidar.min_elevation_deg", Within(-90.0, 90.0)),
    rule("lidar.max_elevation_deg", Within(-90.0, 90.0)),
    rule("lidar.range_noise_m", AtMost(1.0)),
    rule("lidar.lasers", AtMost(LIDAR_LASERS_MAX)),
    rule("lidar.columns", AtMost(LIDAR_COLUMNS_MAX)),
    rule("model.ts_s", AtMost(1.0)),
    rule(
        "model.acc.zero_s",
        Within(-MODEL_TIME_MAX_S, MODEL_TIME_MAX_S),
    ),
    rule("model.acc.alpha_s", AtMost(MODEL_TIME_MAX_S)),
    rule(
        "model.acc.beta_s2",
        AtMost(MODEL_TIME_MAX_S * MODEL_TIME_MAX_S),
    ),
    rule(
        "model.dec.zero_s",
        Within(-MODEL_TIME_MAX_S, MODEL_TIME_MAX_S),
    ),
    rule("model.dec.alpha_s", AtMost(MODEL_TIME_MAX_S)),
    rule(
        "model.dec.beta_s2",
        AtMost(MODEL_TIME_MAX_S * MODEL_TIME_MAX_S),
    ),
    rule("controller.q_diag.*", AtMost(1e9)),
    rule("controller.r", AtMost(1e9)),
    rule("tether.stiffness_n_per_m", AtMost(1e5)),
    rule("tether.rest_length_m", AtMost(10.0)),
    rule("tether.travel_m", AtMost(10.0)),
    rule("tether.load_cell_max_n", AtMost(1e4)),
    rule("limits.speed_max_mps", AtMost(ROBOT_SPEED_MAX_MPS)),
    rule("limits.yaw_rate_max_rps", AtMost(10.0)),
    rule("limits.accel_max_mps2", AtMost(10.0)),
    rule("limits.decel_max_mps2", AtMost(20.0)),
    rule("limits.yaw_accel_max_rps2", AtMost(50.0)),
];

/// The standard serial rates, bits per second.
pub const BAUD_RATES: &[u32] = &[
    4800, 9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600,
];
/// The CAN bit rates an SLCAN adapter can be set to (`S0`–`S8`), bits per second.
pub const CAN_BITRATES: &[u32] = &[
    10_000, 20_000, 50_000, 100_000, 125_000, 250_000, 500_000, 800_000, 1_000_000,
];
/// The longest watchdog timeout of a device, seconds: past it a lost device
/// is noticed too late to stop in time.
pub const DEVICE_TIMEOUT_MAX_S: f64 = 5.0;
/// The shortest LiDAR watchdog, seconds: a rotation takes 0.1 s, and one late
/// rotation must not stop the robot.
pub const LIDAR_TIMEOUT_MIN_S: f64 = 0.15;
/// The highest Linux evdev key code (`KEY_MAX`).
pub const EVDEV_KEY_MAX: u16 = 0x2ff;

/// Hardware rules (`missions/robots/<name>-hw.toml`, docs/hardware-file.md).
/// Ports are also bounded by their type (`u16`); the rule is checked on the
/// file's values before the type, so 70000 is reported as a port.
pub const HARDWARE: &[FieldRule] = &[
    rule("lidar.msop_port", Within(1.0, 65535.0)),
    rule("lidar.difop_port", Within(1.0, 65535.0)),
    rule("lidar.timeout_s", Positive),
    rule("lidar.timeout_s", AtLeast(LIDAR_TIMEOUT_MIN_S)),
    rule("lidar.timeout_s", AtMost(DEVICE_TIMEOUT_MAX_S)),
    rule("tether.baud", OneOf(BAUD_RATES)),
    rule("tether.timeout_s", Positive),
    rule("tether.timeout_s", AtMost(DEVICE_TIMEOUT_MAX_S)),
    rule("vcu.baud", OneOf(BAUD_RATES)),
    rule("vcu.bitrate", OneOf(CAN_BITRATES)),
    rule("vcu.timeout_s", Positive),
    rule("vcu.timeout_s", AtMost(DEVICE_TIMEOUT_MAX_S)),
    rule("gnss.baud", OneOf(BAUD_RATES)),
    rule("joystick.ack_button", AtMost(EVDEV_KEY_MAX as f64)),
];

/// Mission rules.
pub const MISSION: &[FieldRule] = &[
    rule("stops", MinItems(1)),
    rule("stops", MaxItems(STOPS_MAX)),
];

/// Site rules.
pub const SITE: &[FieldRule] = &[
    rule("route_margin_m", NonNegative),
    rule("route_margin_m", AtMost(ROUTE_MARGIN_MAX_M)),
    rule("gnss_datum.lat0_deg", Finite),
    rule("gnss_datum.lon0_deg", Finite),
    rule("gnss_datum.height0_m", Finite),
    rule("gnss_datum.map_from_enu_x_m", Finite),
    rule("gnss_datum.map_from_enu_y_m", Finite),
    rule("gnss_datum.map_from_enu_yaw_rad", Finite),
    rule("gnss_datum.lat0_deg", Within(-90.0, 90.0)),
    rule("gnss_datum.lon0_deg", Within(-180.0, 180.0)),
    rule("gnss_datum.height0_m", Within(-1000.0, 10_000.0)),
    rule(
        "gnss_datum.map_from_enu_x_m",
        Within(-COORDINATE_MAX_M, COORDINATE_MAX_M),
    ),
    rule(
        "gnss_datum.map_from_enu_y_m",
        Within(-COORDINATE_MAX_M, COORDINATE_MAX_M),
    ),
    rule("gnss_datum.map_from_enu_yaw_rad", Within(-10.0, 10.0)),
];

/// World rules (the simulator's `world.toml`).
pub const WORLD: &[FieldRule] = &[
    rule("ground.height_m", Finite),
    rule("ground.regions.*.polygon", MinItems(3)),
    rule("ground.regions.*.height_m", Finite),
    rule("walls.*.polyline", MinItems(2)),
    rule("walls.*.height_m", Positive),
    rule("walls.*.thickness_m", Positive),
    rule("objects.*.height_m", Positive),
    rule("objects.*.radius_m", Positive),
    rule("doors.*.height_m", Positive),
    rule("doors.*.trigger_radius_m", Positive),
    rule("doors.*.open_time_s", Positive),
    rule("doors.*.hold_open_s", NonNegative),
    rule("crowd.flows.*.from", MinItems(2)),
    rule("crowd.flows.*.to", MinItems(2)),
    rule("crowd.flows.*.rate_per_min", NonNegative),
    rule("crowd.wanderers.*.area", MinItems(2)),
    rule("walls", MaxItems(WORLD_OBJECTS_MAX)),
    rule("objects", MaxItems(WORLD_OBJECTS_MAX)),
    rule("doors", MaxItems(WORLD_OBJECTS_MAX)),
    rule("ground.regions", MaxItems(WORLD_OBJECTS_MAX)),
    rule("walls.*.polyline", MaxItems(WORLD_OBJECTS_MAX)),
    rule("ground.regions.*.polygon", MaxItems(WORLD_OBJECTS_MAX)),
    rule("objects.*.polygon", MaxItems(WORLD_OBJECTS_MAX)),
    rule("walls.*.height_m", AtMost(100.0)),
    rule("walls.*.thickness_m", AtMost(100.0)),
    rule("objects.*.height_m", AtMost(100.0)),
    rule("objects.*.radius_m", AtMost(100.0)),
    rule("doors.*.height_m", AtMost(100.0)),
    rule("doors.*.trigger_radius_m", AtMost(100.0)),
    rule("doors.*.open_time_s", AtMost(600.0)),
    rule("doors.*.hold_open_s", AtMost(3600.0)),
    rule("crowd.flows", MaxItems(CROWD_GROUPS_MAX)),
    rule("crowd.wanderers", MaxItems(CROWD_GROUPS_MAX)),
    rule("crowd.flows.*.rate_per_min", AtMost(FLOW_RATE_MAX_PER_MIN)),
    rule("crowd.flows.*.speed_mps.*", Within(0.0, WALK_SPEED_MAX_MPS)),
    rule("crowd.wanderers.*.count", AtMost(WANDERERS_MAX)),
    rule(
        "crowd.wanderers.*.speed_mps.*",
        Within(0.0, WALK_SPEED_MAX_MPS),
    ),
];

/// A value as a diagnostic shows it: plain below a million, else in
/// scientific form (`1e300`, not three hundred digits).
pub fn shown_number(v: f64) -> String {
    if v.is_finite() && v.abs() >= 1e6 {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// The rules of one kind of file.
pub fn rules_of(kind: ConfigKind) -> &'static [FieldRule] {
    match kind {
        ConfigKind::Hardware => HARDWARE,
        ConfigKind::Mission => MISSION,
        ConfigKind::Profile => PROFILE,
        ConfigKind::Robot => ROBOT,
        ConfigKind::Site => SITE,
        ConfigKind::World => WORLD,
    }
}

impl Bound {
    /// Whether a number breaks the bound, and how.
    pub fn check_number(self, v: f64) -> Option<Broken> {
        match self {
            Finite => (!v.is_finite()).then_some(Broken::NotFinite),
            Positive if !v.is_finite() => Some(Broken::NotFinite),
            Positive => (v <= 0.0).then_some(Broken::NotPositive),
            NonNegative => (!(v.is_finite() && v >= 0.0)).then_some(Broken::Negative),
            AtLeast(min) => (v < min).then_some(Broken::BelowMinimum),
            AtMost(max) => (v > max).then_some(Broken::AboveMaximum),
            Below(max) => (v.is_nan() || v >= max).then_some(Broken::NotBelow),
            Within(min, max) => (v < min || v > max).then_some(Broken::OutOfRange),
            MinItems(_) | MaxItems(_) => None,
            OneOf(set) => (!set.iter().any(|&s| f64::from(s) == v)).then_some(Broken::NotOneOf),
        }
    }

    /// The JSON Schema keywords that say the bound.
    fn keywords(self) -> Vec<(&'static str, f64)> {
        match self {
            Finite => Vec::new(),
            Positive => vec![("exclusiveMinimum", 0.0)],
            NonNegative => vec![("minimum", 0.0)],
            AtLeast(min) => vec![("minimum", min)],
            AtMost(max) => vec![("maximum", max)],
            Below(max) => vec![("exclusiveMaximum", max)],
            Within(min, max) => vec![("minimum", min), ("maximum", max)],
            MinItems(n) => vec![("minItems", n as f64)],
            MaxItems(n) => vec![("maxItems", n as f64)],
            // An `enum`, not a number: written by `apply_to_schema` itself.
            OneOf(_) => Vec::new(),
        }
    }
}

/// One step of a concrete path into a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Step {
    Key(String),
    Index(usize),
}

/// A rule broken at a concrete place.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    pub rule: FieldRule,
    pub at: Vec<Step>,
    pub broken: Broken,
    /// The number found (NaN for an array's length rule).
    pub value: f64,
}

impl Violation {
    /// `controller.q_diag.2`, the form the TOML locator takes.
    pub fn dotted(&self) -> String {
        let parts: Vec<String> = self
            .at
            .iter()
            .map(|s| match s {
                Step::Key(k) => k.clone(),
                Step::Index(i) => i.to_string(),
            })
            .collect();
        parts.join(".")
    }

    /// `walls[2].height_m`, the form of the simulator's field names.
    pub fn bracketed(&self) -> String {
        let mut out = String::new();
        for s in &self.at {
            match s {
                Step::Key(k) if out.is_empty() => out.push_str(k),
                Step::Key(k) => {
                    out.push('.');
                    out.push_str(k);
                }
                Step::Index(i) => out.push_str(&format!("[{i}]")),
            }
        }
        out
    }

    /// The last key of the path (`range_noise_m` for `lidar.range_noise_m`).
    pub fn leaf(&self) -> &str {
        self.at
            .iter()
            .rev()
            .find_map(|s| match s {
                Step::Key(k) => Some(k.as_str()),
                Step::Index(_) => None,
            })
            .unwrap_or_default()
    }

    /// The index of the last array element on the path, if any.
    pub fn last_index(&self) -> Option<usize> {
        self.at.iter().rev().find_map(|s| match s {
            Step::Index(i) => Some(*i),
            Step::Key(_) => None,
        })
    }
}

/// Every broken rule of `rules` in a file's values, in rule order then file
/// order. Once a place breaks one rule its later rules are not checked (a
/// negative force is "not positive", not also "out of range").
pub fn violations(rules: &[FieldRule], file: &toml::Value) -> Vec<Violation> {
    let mut out: Vec<Violation> = Vec::new();
    for &r in rules {
        let segments: Vec<&str> = r.path.split('.').collect();
        let mut found = Vec::new();
        collect(file, &segments, &mut Vec::new(), &mut found);
        for (at, value) in found {
            if out.iter().any(|v| v.at == at) {
                continue;
            }
            let hit = match (r.bound, value) {
                (MinItems(n), toml::Value::Array(items)) => {
                    (items.len() < n).then_some((Broken::TooFew { len: items.len() }, f64::NAN))
                }
                (MaxItems(n), toml::Value::Array(items)) => {
                    (items.len() > n).then_some((Broken::TooMany { len: items.len() }, f64::NAN))
                }
                (MinItems(_) | MaxItems(_), _) => None,
                (b, toml::Value::Float(x)) => b.check_number(*x).map(|k| (k, *x)),
                (b, toml::Value::Integer(i)) => {
                    let x = *i as f64;
                    b.check_number(x).map(|k| (k, x))
                }
                _ => None,
            };
            if let Some((broken, value)) = hit {
                out.push(Violation {
                    rule: r,
                    at,
                    broken,
                    value,
                });
            }
        }
    }
    out
}

fn collect<'a>(
    v: &'a toml::Value,
    segments: &[&str],
    at: &mut Vec<Step>,
    out: &mut Vec<(Vec<Step>, &'a toml::Value)>,
) {
    let Some((first, rest)) = segments.split_first() else {
        out.push((at.clone(), v));
        return;
    };
    match (*first, v) {
        ("*", toml::Value::Array(items)) => {
            for (i, item) in items.iter().enumerate() {
                at.push(Step::Index(i));
                collect(item, rest, at, out);
                at.pop();
            }
        }
        (key, toml::Value::Table(t)) => {
            if let Some(inner) = t.get(key) {
                at.push(Step::Key(key.to_owned()));
                collect(inner, rest, at, out);
                at.pop();
            }
        }
        _ => {}
    }
}

/// A typed file as TOML values, for [`violations`]; `None` if it does not
/// serialize (then its rules cannot be checked: callers report that).
pub fn as_toml<T: serde::Serialize>(typed: &T) -> Option<toml::Value> {
    toml::Value::try_from(typed).ok()
}

/// Writes each rule of `kind` into its generated JSON Schema; returns what
/// could not be written (a path the schema does not have, or two rules that
/// disagree on a shared definition). Bounds the schema already has from the
/// type (an integer's range) are tightened, never loosened.
pub fn apply_to_schema(kind: ConfigKind, schema: &mut Value) -> Vec<String> {
    let mut problems = Vec::new();
    // (pointer, keyword) → value a rule set, to catch disagreeing rules.
    let mut set: Vec<(String, &'static str, f64)> = Vec::new();
    let mut enums: Vec<(String, &'static [u32])> = Vec::new();
    for r in rules_of(kind) {
        let Some(pointer) = pointer_of(schema, r.path) else {
            problems.push(format!("{}: no such field in the schema", r.path));
            continue;
        };
        let Some(Value::Object(target)) = schema.pointer_mut(&pointer) else {
            problems.push(format!("{}: {pointer} is not a schema object", r.path));
            continue;
        };
        if let OneOf(allowed) = r.bound {
            if let Some((_, earlier)) = enums.iter().find(|(p, _)| *p == pointer)
                && *earlier != allowed
            {
                problems.push(format!(
                    "{}: enum {allowed:?} disagrees with {earlier:?} set at the shared {pointer}",
                    r.path
                ));
                continue;
            }
            enums.push((pointer.clone(), allowed));
            target.insert("enum".to_owned(), Value::from(allowed.to_vec()));
        }
        for (keyword, v) in r.bound.keywords() {
            if let Some((_, _, earlier)) =
                set.iter().find(|(p, k, _)| *p == pointer && *k == keyword)
                && *earlier != v
            {
                problems.push(format!(
                    "{}: {keyword} {v} disagrees with {earlier} set at the shared {pointer}",
                    r.path
                ));
                continue;
            }
            set.push((pointer.clone(), keyword, v));
            put_keyword(target, keyword, v);
        }
    }
    problems
}

fn put_keyword(target: &mut Map<String, Value>, keyword: &str, v: f64) {
    let integer =
        target.get("type").and_then(Value::as_str) == Some("integer") || keyword.ends_with("Items");
    let tighter = match target.get(keyword).and_then(Value::as_f64) {
        None => v,
        Some(old) if keyword.contains("inimum") || keyword == "minItems" => old.max(v),
        Some(old) => old.min(v),
    };
    let value = if integer && tighter.fract() == 0.0 && tighter.abs() < 1e15 {
        Value::from(tighter as i64)
    } else {
        Value::from(tighter)
    };
    target.insert(keyword.to_owned(), value);
}

/// The JSON pointer of the subschema a dotted rule path names.
fn pointer_of(schema: &Value, path: &str) -> Option<String> {
    let mut pointer = String::new();
    for segment in path.split('.') {
        pointer = resolve(schema, pointer)?;
        let here = schema.pointer(&pointer)?;
        if segment == "*" {
            here.get("items")?;
            pointer.push_str("/items");
        } else {
            here.get("properties")?.get(segment)?;
            pointer.push_str("/properties/");
            pointer.push_str(&segment.replace('~', "~0").replace('/', "~1"));
        }
    }
    Some(pointer)
}

/// Follows `$ref`s and a nullable `anyOf`/`oneOf` to the subschema with the
/// properties or items.
fn resolve(schema: &Value, mut pointer: String) -> Option<String> {
    for _ in 0..16 {
        let here = schema.pointer(&pointer)?;
        if here.get("properties").is_some() || here.get("items").is_some() {
            return Some(pointer);
        }
        if let Some(r) = here.get("$ref").and_then(Value::as_str) {
            pointer = r.strip_prefix('#')?.to_owned();
            continue;
        }
        let branches = ["anyOf", "oneOf", "allOf"]
            .into_iter()
            .find_map(|k| here.get(k).and_then(Value::as_array).map(|a| (k, a)));
        let (k, branches) = branches?;
        let i = branches
            .iter()
            .position(|b| b.get("type").and_then(Value::as_str) != Some("null"))?;
        pointer = format!("{pointer}/{k}/{i}");
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_rule_lands_in_its_schema() {
        for kind in ConfigKind::ALL {
            let mut schema = crate::config::schema::raw_schema(kind);
            let problems = apply_to_schema(kind, &mut schema);
            assert!(problems.is_empty(), "{kind:?}: {problems:?}");
        }
    }

    #[test]
    fn too_many_items_break_max_items_and_land_as_max_items() {
        let file: toml::Value = toml::from_str("stops = [1, 2, 3]\n").unwrap();
        let rules = [rule("stops", MaxItems(2))];
        let v = violations(&rules, &file);
        assert_eq!(v.len(), 1);
        assert_eq!(v[0].broken, Broken::TooMany { len: 3 });
        assert!(violations(&[rule("stops", MaxItems(3))], &file).is_empty());
        let mut schema = serde_json::json!({"type": "array"});
        let mut target = schema.as_object_mut().unwrap().clone();
        put_keyword(&mut target, "maxItems", 100.0);
        schema = Value::Object(target);
        assert_eq!(schema["maxItems"], serde_json::json!(100));
        assert_eq!(shown_number(1e300), "1e300");
        assert_eq!(shown_number(2.5), "2.5");
    }

    #[test]
    fn bounds_break_as_documented() {
        assert_eq!(Positive.check_number(0.0), Some(Broken::NotPositive));
        assert_eq!(Positive.check_number(f64::NAN), Some(Broken::NotFinite));
        assert_eq!(Positive.check_number(1e-9), None);
        assert_eq!(NonNegative.check_number(0.0), None);
        assert_eq!(NonNegative.check_number(-0.1), Some(Broken::Negative));
        assert_eq!(
            NonNegative.check_number(f64::INFINITY),
            Some(Broken::Negative)
        );
        assert_eq!(AtMost(1.5).check_number(1.5), None);
        assert_eq!(AtMost(1.5).check_number(f64::NAN), None);
        assert_eq!(AtMost(1.5).check_number(1.6), Some(Broken::AboveMaximum));
        assert_eq!(Below(0.0).check_number(0.0), Some(Broken::NotBelow));
        assert_eq!(Below(0.0).check_number(f64::NAN), Some(Broken::NotBelow));
        assert_eq!(Within(1.0, 2.0).check_number(3.0), Some(Broken::OutOfRange));
        assert_eq!(Within(1.0, 2.0).check_number(2.0), None);
    }

    #[test]
    fn violations_name_the_place_and_keep_the_first_broken_rule() {
        let file: toml::Value = toml::from_str(
            "force_ref_n = -2.0\nspeed_cap_mps = 2.0\n[[walls]]\nheight_m = 1.0\n[[walls]]\nheight_m = 0.0\n",
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let v = violations(PROFILE, &file);
        let found: Vec<(String, Broken)> = v.iter().map(|v| (v.dotted(), v.broken)).collect();
        assert_eq!(
            found,
            vec![
                ("force_ref_n".into(), Broken::NotPositive),
                ("speed_cap_mps".into(), Broken::AboveMaximum),
            ]
        );
        let w = violations(WORLD, &file);
        assert_eq!(w.len(), 1);
        assert_eq!(w[0].bracketed(), "walls[1].height_m");
        assert_eq!(w[0].dotted(), "walls.1.height_m");
        assert_eq!((w[0].leaf(), w[0].last_index()), ("height_m", Some(1)));
    }

    #[test]
    fn schema_keywords_tighten_type_bounds() {
        let mut schema = crate::config::schema::raw_schema(ConfigKind::Robot);
        assert!(apply_to_schema(ConfigKind::Robot, &mut schema).is_empty());
        let kind = &schema["$defs"]["Controller"]["properties"]["kind"];
        assert_eq!(
            (kind["minimum"].as_i64(), kind["maximum"].as_i64()),
            (Some(1), Some(2))
        );
        let k5 = &schema["$defs"]["Controller"]["properties"]["k5"];
        assert_eq!(k5["exclusiveMaximum"].as_f64(), Some(0.0));
    }

    #[test]
    fn one_of_is_a_set_and_an_enum() {
        assert_eq!(OneOf(BAUD_RATES).check_number(115200.0), None);
        assert_eq!(
            OneOf(BAUD_RATES).check_number(115201.0),
            Some(Broken::NotOneOf)
        );
        assert_eq!(
            OneOf(BAUD_RATES).check_number(f64::NAN),
            Some(Broken::NotOneOf)
        );
        let mut schema = crate::config::schema::raw_schema(ConfigKind::Hardware);
        assert!(apply_to_schema(ConfigKind::Hardware, &mut schema).is_empty());
        let defs = &schema["$defs"];
        let bitrate = &defs["VcuLink"]["properties"]["bitrate"]["enum"];
        assert_eq!(bitrate.as_array().map(Vec::len), Some(CAN_BITRATES.len()));
        assert_eq!(bitrate[6].as_i64(), Some(500_000));
        let baud = &defs["TetherLink"]["properties"]["baud"]["enum"];
        assert_eq!(baud[0].as_i64(), Some(4800));
        let port = &defs["LidarLink"]["properties"]["msop_port"];
        assert_eq!(
            (port["minimum"].as_i64(), port["maximum"].as_i64()),
            (Some(1), Some(65535))
        );
        let lidar_timeout = &defs["LidarLink"]["properties"]["timeout_s"];
        assert_eq!(lidar_timeout["minimum"].as_f64(), Some(0.15));
        assert_eq!(lidar_timeout["maximum"].as_f64(), Some(5.0));
    }
}
