//! NMEA 0183 GGA and RMC parser (docs/design.md §4.7, GNSS layer). Written here rather than
//! taking the `nmea` crate: we need two sentence types, strict rejection of
//! malformed input and no extra dependency tree (`nmea` pulls `nom`, `chrono`,
//! `heapless`, `arrayvec`). The checksum is mandatory: a GNSS receiver on a serial
//! line always sends it, and a sentence without one cannot be trusted.

use thiserror::Error;

/// Longest sentence accepted. The standard says 82 characters including CR LF;
/// some receivers exceed it with extra precision, so allow a margin.
pub const MAX_SENTENCE_LEN: usize = 120;

#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum NmeaError {
    #[error("empty sentence")]
    Empty,
    #[error("sentence longer than {MAX_SENTENCE_LEN} characters")]
    TooLong,
    #[error("sentence does not start with '$'")]
    MissingStart,
    #[error("non-ASCII or control character in sentence")]
    InvalidCharacter,
    #[error("missing '*hh' checksum")]
    MissingChecksum,
    #[error("checksum field {0:?} is not two hex digits")]
    MalformedChecksum(String),
    #[error("checksum mismatch: computed {computed:02X}, sentence says {given:02X}")]
    ChecksumMismatch { computed: u8, given: u8 },
    #[error("unsupported sentence type {0:?}")]
    Unsupported(String),
    #[error("{sentence}: expected at least {expected} fields, got {got}")]
    Truncated {
        sentence: &'static str,
        expected: usize,
        got: usize,
    },
    #[error("{sentence}: field {field} has invalid value {value:?}")]
    InvalidField {
        sentence: &'static str,
        field: &'static str,
        value: String,
    },
}

/// GGA fix quality indicator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FixQuality {
    Invalid,
    Gps,
    Dgps,
    Pps,
    RtkFixed,
    RtkFloat,
    DeadReckoning,
    Manual,
    Simulation,
}

impl FixQuality {
    fn from_digit(d: u32) -> Option<Self> {
        Some(match d {
            0 => Self::Invalid,
            1 => Self::Gps,
            2 => Self::Dgps,
            3 => Self::Pps,
            4 => Self::RtkFixed,
            5 => Self::RtkFloat,
            6 => Self::DeadReckoning,
            7 => Self::Manual,
            8 => Self::Simulation,
            _ => return None,
        })
    }

    /// Whether the position comes from satellites (not estimated, manual or simulated).
    pub fn is_satellite_fix(self) -> bool {
        matches!(
            self,
            Self::Gps | Self::Dgps | Self::Pps | Self::RtkFixed | Self::RtkFloat
        )
    }
}

/// A GGA sentence: time, position, fix quality.
#[derive(Debug, Clone, PartialEq)]
pub struct Gga {
    /// Seconds since midnight UTC.
    pub utc_s: f64,
    /// Latitude/longitude in degrees (north/east positive); `None` without a fix.
    pub lat_deg: Option<f64>,
    pub lon_deg: Option<f64>,
    pub quality: FixQuality,
    pub satellites: u32,
    pub hdop: Option<f64>,
    pub altitude_m: Option<f64>,
}

/// An RMC sentence: time, validity, position, speed over ground, course.
#[derive(Debug, Clone, PartialEq)]
pub struct Rmc {
    pub utc_s: f64,
    /// Status 'A' (valid) vs 'V' (warning).
    pub is_valid: bool,
    pub lat_deg: Option<f64>,
    pub lon_deg: Option<f64>,
    pub speed_mps: Option<f64>,
    pub course_deg: Option<f64>,
    /// (day, month, two-digit year).
    pub date_dmy: Option<(u32, u32, u32)>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum NmeaSentence {
    Gga(Gga),
    Rmc(Rmc),
}

/// XOR of the bytes between '$' and '*'.
pub fn checksum(body: &str) -> u8 {
    body.bytes().fold(0u8, |acc, b| acc ^ b)
}

/// Parses one GGA or RMC sentence (any talker: GP, GN, GL, GA, GB…).
pub fn parse(sentence: &str) -> Result<NmeaSentence, NmeaError> {
    let s = sentence.trim_end_matches(['\r', '\n']);
    if s.is_empty() {
        return Err(NmeaError::Empty);
    }
    if s.len() > MAX_SENTENCE_LEN {
        return Err(NmeaError::TooLong);
    }
    if !s.bytes().all(|b| (0x20..0x7f).contains(&b)) {
        return Err(NmeaError::InvalidCharacter);
    }
    let rest = s.strip_prefix('$').ok_or(NmeaError::MissingStart)?;
    let (body, given) = rest.rsplit_once('*').ok_or(NmeaError::MissingChecksum)?;
    if given.len() != 2 || !given.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err(NmeaError::MalformedChecksum(given.to_string()));
    }
    let given = u8::from_str_radix(given, 16)
        .map_err(|_| NmeaError::MalformedChecksum(given.to_string()))?;
    let computed = checksum(body);
    if computed != given {
        return Err(NmeaError::ChecksumMismatch { computed, given });
    }
    let fields: Vec<&str> = body.split(',').collect();
    let tag = fields[0]; // split always yields at least one item
    if tag.len() != 5 || !tag.bytes().all(|b| b.is_ascii_uppercase()) {
        return Err(NmeaError::Unsupported(tag.to_string()));
    }
    match &tag[2..] {
        "GGA" => parse_gga(&fields).map(NmeaSentence::Gga),
        "RMC" => parse_rmc(&fields).map(NmeaSentence::Rmc),
        _ => Err(NmeaError::Unsupported(tag.to_string())),
    }
}

fn invalid(sentence: &'static str, field: &'static str, value: &str) -> NmeaError {
    NmeaError::InvalidField {
        sentence,
        field,
        value: value.to_string(),
    }
}

/// A plain decimal number: digits with at most one '.', optional leading '-'.
fn number(sentence: &'static str, field: &'static str, v: &str) -> Result<Option<f64>, NmeaError> {
    if v.is_empty() {
        return Ok(None);
    }
    let digits = v.strip_prefix('-').unwrap_or(v);
    let ok = !digits.is_empty()
        && digits.bytes().all(|b| b.is_ascii_digit() || b == b'.')
        && digits.bytes().filter(|&b| b == b'.').count() <= 1
        && digits.bytes().any(|b| b.is_ascii_digit());
    if !ok {
        return Err(invalid(sentence, field, v));
    }
    v.parse::<f64>()
        .map(Some)
        .map_err(|_| invalid(sentence, field, v))
}

/// hhmmss.ss → seconds since midnight.
fn utc(sentence: &'static str, v: &str) -> Result<f64, NmeaError> {
    let t = number(sentence, "time", v)?.ok_or_else(|| invalid(sentence, "time", v))?;
    if v.len() < 6 || v.starts_with('-') {
        return Err(invalid(sentence, "time", v));
    }
    let (h, m, sec) = (
        (t / 10000.0).floor(),
        ((t / 100.0) % 100.0).floor(),
        t % 100.0,
    );
    if h >= 24.0 || m >= 60.0 || sec >= 61.0 {
        return Err(invalid(sentence, "time", v));
    }
    Ok(h * 3600.0 + m * 60.0 + sec)
}

/// (d)ddmm.mmmm + hemisphere → signed degrees.
fn angle(
    sentence: &'static str,
    field: &'static str,
    v: &str,
    hemi: &str,
    max_deg: f64,
    pos: &str,
    neg: &str,
) -> Result<Option<f64>, NmeaError> {
    if v.is_empty() && hemi.is_empty() {
        return Ok(None);
    }
    let x = number(sentence, field, v)?.ok_or_else(|| invalid(sentence, field, v))?;
    if x < 0.0 {
        return Err(invalid(sentence, field, v));
    }
    let deg = (x / 100.0).floor();
    let min = x - deg * 100.0;
    let value = deg + min / 60.0;
    if min >= 60.0 || value > max_deg {
        return Err(invalid(sentence, field, v));
    }
    match hemi {
        h if h == pos => Ok(Some(value)),
        h if h == neg => Ok(Some(-value)),
        _ => Err(invalid(sentence, "hemisphere", hemi)),
    }
}

fn need(sentence: &'static str, fields: &[&str], expected: usize) -> Result<(), NmeaError> {
    if fields.len() < expected {
        return Err(NmeaError::Truncated {
            sentence,
            expected,
            got: fields.len(),
        });
    }
    Ok(())
}

fn parse_gga(f: &[&str]) -> Result<Gga, NmeaError> {
    const S: &str = "GGA";
    // tag, time, lat, N, lon, E, quality, sats, hdop, alt, M, geoid, M, age, station
    need(S, f, 15)?;
    let utc_s = utc(S, f[1])?;
    let lat_deg = angle(S, "latitude", f[2], f[3], 90.0, "N", "S")?;
    let lon_deg = angle(S, "longitude", f[4], f[5], 180.0, "E", "W")?;
    let q = f[6]
        .parse::<u32>()
        .ok()
        .filter(|_| f[6].len() == 1)
        .and_then(FixQuality::from_digit);
    let quality = q.ok_or_else(|| invalid(S, "quality", f[6]))?;
    let satellites = if f[7].is_empty() {
        0
    } else {
        f[7].parse::<u32>()
            .map_err(|_| invalid(S, "satellites", f[7]))?
    };
    let hdop = number(S, "hdop", f[8])?;
    if hdop.is_some_and(|h| h <= 0.0) {
        return Err(invalid(S, "hdop", f[8]));
    }
    let altitude_m = number(S, "altitude", f[9])?;
    if quality.is_satellite_fix() && (lat_deg.is_none() || lon_deg.is_none()) {
        return Err(invalid(S, "latitude", "missing with a fix"));
    }
    Ok(Gga {
        utc_s,
        lat_deg,
        lon_deg,
        quality,
        satellites,
        hdop,
        altitude_m,
    })
}

fn parse_rmc(f: &[&str]) -> Result<Rmc, NmeaError> {
    const S: &str = "RMC";
    // tag, time, status, lat, N, lon, E, speed kn, course, date, magvar, E/W [, mode [, nav status]]
    need(S, f, 12)?;
    let utc_s = utc(S, f[1])?;
    let is_valid = match f[2] {
        "A" => true,
        "V" => false,
        other => return Err(invalid(S, "status", other)),
    };
    let lat_deg = angle(S, "latitude", f[3], f[4], 90.0, "N", "S")?;
    let lon_deg = angle(S, "longitude", f[5], f[6], 180.0, "E", "W")?;
    const MPS_PER_KNOT: f64 = 1852.0 / 3600.0;
    let speed_mps = number(S, "speed", f[7])?.map(|kn| kn * MPS_PER_KNOT);
    let course_deg = number(S, "course", f[8])?;
    let date_dmy = if f[9].is_empty() {
        None
    } else {
        let d = f[9];
        if d.len() != 6 || !d.bytes().all(|b| b.is_ascii_digit()) {
            return Err(invalid(S, "date", d));
        }
        let n = |i: usize| {
            d[i..i + 2]
                .parse::<u32>()
                .map_err(|_| invalid(S, "date", d))
        };
        let (day, month, year) = (n(0)?, n(2)?, n(4)?);
        if !(1..=31).contains(&day) || !(1..=12).contains(&month) {
            return Err(invalid(S, "date", d));
        }
        Some((day, month, year))
    };
    if is_valid && (lat_deg.is_none() || lon_deg.is_none()) {
        return Err(invalid(S, "latitude", "missing with status A"));
    }
    Ok(Rmc {
        utc_s,
        is_valid,
        lat_deg,
        lon_deg,
        speed_mps,
        course_deg,
        date_dmy,
    })
}
