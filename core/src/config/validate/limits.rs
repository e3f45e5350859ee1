//! Checks of numbers inside one file, and of a profile against the robot that
//! will guide with it (docs/design.md §4.14 limits).

use crate::config::diagnostic::Diagnostic;
use crate::config::rules::{self, Bound, Broken, Violation};
use crate::config::{ConfigKind, Profile, Robot, Source};

pub use crate::config::rules::{GUIDING_SPEED_CAP_MPS, HANDLE_FORCE_MAX_N, HANDLE_FORCE_MIN_N};

/// Checks the single-field rules of `kind` (declared in `config::rules`, the
/// same table the JSON Schemas are written from) on a parsed file.
pub(crate) fn check_rules<T: serde::Serialize>(
    src: &Source,
    kind: ConfigKind,
    typed: &T,
    out: &mut Vec<Diagnostic>,
) {
    let Some(file) = rules::as_toml(typed) else {
        out.push(Diagnostic::error(
            &src.path,
            "config::unchecked",
            "the file's values could not be checked against their bounds",
        ));
        return;
    };
    for v in rules::violations(rules::rules_of(kind), &file) {
        out.push(rule_diagnostic(src, &v));
    }
}

/// How `validate` words a broken rule: the domain's own code and message
/// where a field has one, else the bound's usual wording.
fn rule_diagnostic(src: &Source, v: &Violation) -> Diagnostic {
    let key = v.dotted();
    let value = crate::config::rules::shown_number(v.value);
    let (min, max) = match v.rule.bound {
        Bound::Within(min, max) => (min, max),
        Bound::AtLeast(min) => (min, f64::INFINITY),
        Bound::AtMost(max) | Bound::Below(max) => (f64::NEG_INFINITY, max),
        _ => (0.0, f64::INFINITY),
    };
    match (v.rule.path, v.broken) {
        ("speed_cap_mps", Broken::AboveMaximum) => src
            .error_at(
                &key,
                "profile::speed-above-cap",
                format!("speed cap {value} m/s is above the guiding cap of {max} m/s"),
            )
            .with_help(format!("use at most {max}")),
        ("force_ref_n", Broken::OutOfRange) => src
            .error_at(
                &key,
                "profile::force-out-of-range",
                format!("reference handle force {value} N is outside {min}–{max} N"),
            )
            .with_help("the paper keeps the handle force under 1 kgf (9.81 N); 5 N is the default"),
        ("lidar.range_noise_m" | "route_margin_m", Broken::Negative) => src.error_at(
            &key,
            "value::negative",
            format!("`{}` must be zero or more", v.leaf()),
        ),
        ("lidar.lasers" | "lidar.columns", Broken::BelowMinimum) => src.error_at(
            &key,
            "robot::lidar-shape",
            format!("a LiDAR needs at least {min} lasers and {min} columns"),
        ),
        ("controller.kind", Broken::OutOfRange) => src
            .error_at(
                &key,
                "robot::controller-kind",
                format!("controller {value} does not exist"),
            )
            .with_help("use 1 (no integrator) or 2 (with the anti-windup integrator)"),
        ("controller.q_diag.*", Broken::Negative) => src.error_at(
            &key,
            "robot::weights",
            format!(
                "Q must be positive semidefinite: q_diag[{}] = {value}",
                v.last_index().unwrap_or_default()
            ),
        ),
        ("controller.k5", Broken::NotBelow) => src
            .error_at(&key, "robot::k5-sign", format!("k5 must be negative, found {value}"))
            .with_help("k5 has the sign of k2 (docs/design.md §4.3): a positive k5 makes the integrator destabilising"),
        ("stops", Broken::TooFew { .. }) => src
            .error_at(&key, "mission::empty-stops", "a mission needs at least one stop")
            .with_help("add a `[[stops]]` table with `poi = \"…\"`"),
        (_, Broken::NotFinite) if v.rule.bound == Bound::Positive => src
            .error_at(
                &key,
                "value::not-finite",
                format!("`{key}` must be a finite number, found {value}"),
            )
            .with_help("write a plain decimal number, e.g. 1.5"),
        (_, Broken::NotFinite) => src.error_at(
            &key,
            "value::not-finite",
            format!("`{key}` must be a finite number, found {value}"),
        ),
        (_, Broken::NotPositive) => src
            .error_at(
                &key,
                "value::not-positive",
                format!("`{key}` must be greater than zero, found {value}"),
            )
            .with_help("distances, times and gains of this kind are positive"),
        (_, Broken::Negative) => src.error_at(
            &key,
            "value::negative",
            format!("`{key}` must be zero or more, found {value}"),
        ),
        (_, Broken::BelowMinimum) => src.error_at(
            &key,
            "value::below-minimum",
            format!("`{key}` must be at least {min}, found {value}"),
        ),
        (_, Broken::AboveMaximum) => src.error_at(
            &key,
            "value::above-maximum",
            format!("`{key}` must be at most {max}, found {value}"),
        ),
        (_, Broken::NotBelow) => src.error_at(
            &key,
            "value::not-below",
            format!("`{key}` must be below {max}, found {value}"),
        ),
        (_, Broken::OutOfRange) => src.error_at(
            &key,
            "value::out-of-range",
            format!("`{key}` must be within {min}–{max}, found {value}"),
        ),
        (_, Broken::NotOneOf) => src.error_at(
            &key,
            "value::not-one-of",
            format!("`{key}` must be one of {:?}, found {value}", allowed(v)),
        ),
        (_, Broken::TooFew { len }) => src.error_at(
            &key,
            "value::too-few",
            format!("`{key}` needs at least {} entries, has {len}", min_items(v)),
        ),
        (_, Broken::TooMany { len }) => src
            .error_at(
                &key,
                "value::too-many",
                format!("`{key}` takes at most {} entries, has {len}", max_items(v)),
            )
            .with_help("the limit and its reason are in docs/limits.md"),
    }
}

fn allowed(v: &Violation) -> &'static [u32] {
    match v.rule.bound {
        Bound::OneOf(set) => set,
        _ => &[],
    }
}

fn max_items(v: &Violation) -> usize {
    match v.rule.bound {
        Bound::MaxItems(n) => n,
        _ => 0,
    }
}

fn min_items(v: &Violation) -> usize {
    match v.rule.bound {
        Bound::MinItems(n) => n,
        _ => 0,
    }
}

/// Checks a profile on its own: the rules of `config::rules::PROFILE`, then
/// the warnings about values that are allowed but unusual.
pub fn check_profile(src: &Source, p: &Profile, out: &mut Vec<Diagnostic>) {
    check_rules(src, ConfigKind::Profile, p, out);
    if !is_language_tag(&p.language) {
        out.push(
            src.error_at(
                "language",
                "profile::language",
                if p.language.is_empty() {
                    "`language` is empty".to_string()
                } else {
                    format!("`{}` is not a language tag", p.language.escape_debug())
                },
            )
            .with_help("a BCP 47 tag: a 2–3 letter language, then optional subtags, e.g. \"en\", \"it\", \"en-GB\""),
        );
    }
    let curved = p.force_ref_n + p.curve_force_change_n;
    if p.force_ref_n.is_finite()
        && p.curve_force_change_n.is_finite()
        && curved < HANDLE_FORCE_MIN_N
    {
        out.push(src.warning_at(
            "curve_force_change_n",
            "profile::curve-force-low",
            format!("in curves the reference drops to {curved:.2} N, too light to feel"),
        ));
    }
    if p.speed_cap_mps.is_finite() && p.speed_cap_mps > 0.0 && p.speed_cap_mps < 0.3 {
        out.push(src.warning_at(
            "speed_cap_mps",
            "profile::speed-very-low",
            format!(
                "speed cap {} m/s is below the 0.3 m/s at which LOW SPEED hands over to CRUISE",
                p.speed_cap_mps
            ),
        ));
    }
    if p.d0_m.is_finite() && p.d0_m > 0.0 && p.d0_m < 0.8 {
        out.push(src.warning_at(
            "d0_m",
            "profile::d0-very-short",
            format!(
                "d0 = {} m leaves little room between the user and the robot",
                p.d0_m
            ),
        ));
    }
    if p.low_speed_start_s > 30.0 {
        out.push(src.warning_at(
            "low_speed_start_s",
            "profile::low-speed-long",
            format!(
                "{} s of LOW SPEED after each start is unusually long",
                p.low_speed_start_s
            ),
        ));
    }
}

/// Checks a profile against the robot's limits, tether reach and load cell.
pub fn check_profile_against_robot(
    src: &Source,
    p: &Profile,
    robot: &Robot,
    out: &mut Vec<Diagnostic>,
) {
    if p.speed_cap_mps > robot.limits.speed_max_mps {
        out.push(
            src.error_at(
                "speed_cap_mps",
                "profile::speed-above-robot",
                format!(
                    "speed cap {} m/s is above robot `{}`'s limit of {} m/s",
                    p.speed_cap_mps, robot.name, robot.limits.speed_max_mps
                ),
            )
            .with_help(format!("use at most {}", robot.limits.speed_max_mps)),
        );
    }
    let reach_m = robot.tether.rest_length_m + robot.tether.travel_m;
    if p.d0_m > reach_m {
        out.push(
            src.error_at(
                "d0_m",
                "profile::d0-beyond-tether",
                format!(
                    "d0 = {} m is beyond the tether's reach of {reach_m} m (rest length + winch travel)",
                    p.d0_m
                ),
            )
            .with_help(format!("use at most {reach_m}")),
        );
    }
    let body_m = robot.footprint.length_m / 2.0 + 0.3;
    if p.d0_m.is_finite() && p.d0_m < body_m {
        out.push(src.error_at(
            "d0_m",
            "profile::d0-inside-robot",
            format!(
                "d0 = {} m would put the user within {body_m} m of the axle",
                p.d0_m
            ),
        ));
    }
    if p.force_ref_n > robot.tether.load_cell_max_n {
        out.push(src.error_at(
            "force_ref_n",
            "profile::force-beyond-load-cell",
            format!(
                "reference force {} N is beyond the load cell's {} N",
                p.force_ref_n, robot.tether.load_cell_max_n
            ),
        ));
    }
}

/// A BCP 47 tag's shape: a 2–3 letter primary language, then subtags of 1–8
/// letters or digits joined by `-` (the registry itself is not checked).
fn is_language_tag(tag: &str) -> bool {
    let mut parts = tag.split('-');
    let primary = parts.next().unwrap_or_default();
    (2..=3).contains(&primary.len())
        && primary.chars().all(|c| c.is_ascii_alphabetic())
        && parts.all(|s| (1..=8).contains(&s.len()) && s.chars().all(|c| c.is_ascii_alphanumeric()))
}

#[cfg(test)]
mod language_tests {
    use super::is_language_tag;

    #[test]
    fn language_tags_by_shape() {
        for good in ["en", "it", "en-GB", "zh-Hant-TW", "ast"] {
            assert!(is_language_tag(good), "{good}");
        }
        for bad in [
            "",
            "e",
            "english",
            "en-",
            "en GB",
            "-en",
            "en-toolongsubtag",
            "é",
        ] {
            assert!(!is_language_tag(bad), "{bad}");
        }
    }
}
