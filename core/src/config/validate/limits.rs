//! Checks of numbers inside one file, and of a profile against the robot that
//! will guide with it (SPEC §4.14 limits, issue 2 item 6).

use crate::config::diagnostic::Diagnostic;
use crate::config::{Profile, Robot, Source};

/// The guiding speed cap of the product (paper): no profile may exceed it.
pub const GUIDING_SPEED_CAP_MPS: f64 = 1.5;
/// The paper's bound on the handle force in normal guiding: 1 kgf.
pub const HANDLE_FORCE_MAX_N: f64 = 9.81;
/// The lowest reference force that still reads as a pull.
pub const HANDLE_FORCE_MIN_N: f64 = 1.0;

/// A number that must be finite and strictly positive.
pub(super) fn positive(src: &Source, key: &str, value: f64, out: &mut Vec<Diagnostic>) {
    if !value.is_finite() {
        out.push(
            src.error_at(
                key,
                "value::not-finite",
                format!("`{key}` must be a finite number, found {value}"),
            )
            .with_help("write a plain decimal number, e.g. 1.5"),
        );
    } else if value <= 0.0 {
        out.push(
            src.error_at(
                key,
                "value::not-positive",
                format!("`{key}` must be greater than zero, found {value}"),
            )
            .with_help("distances, times and gains of this kind are positive"),
        );
    }
}

/// A number that must be finite (any sign).
pub(super) fn finite(src: &Source, key: &str, value: f64, out: &mut Vec<Diagnostic>) {
    if !value.is_finite() {
        out.push(src.error_at(
            key,
            "value::not-finite",
            format!("`{key}` must be a finite number, found {value}"),
        ));
    }
}

/// Checks a profile on its own.
pub fn check_profile(src: &Source, p: &Profile, out: &mut Vec<Diagnostic>) {
    positive(src, "d0_m", p.d0_m, out);
    positive(src, "force_ref_n", p.force_ref_n, out);
    positive(src, "speed_cap_mps", p.speed_cap_mps, out);
    finite(src, "curve_force_change_n", p.curve_force_change_n, out);
    if p.low_speed_start_s.is_nan() || p.low_speed_start_s < 0.0 {
        out.push(src.error_at(
            "low_speed_start_s",
            "value::negative",
            format!(
                "`low_speed_start_s` must be zero or more, found {}",
                p.low_speed_start_s
            ),
        ));
    }
    if p.speed_cap_mps.is_finite() && p.speed_cap_mps > GUIDING_SPEED_CAP_MPS {
        out.push(
            src.error_at(
                "speed_cap_mps",
                "profile::speed-above-cap",
                format!(
                    "speed cap {} m/s is above the guiding cap of {GUIDING_SPEED_CAP_MPS} m/s",
                    p.speed_cap_mps
                ),
            )
            .with_help(format!("use at most {GUIDING_SPEED_CAP_MPS}")),
        );
    }
    if p.force_ref_n.is_finite()
        && p.force_ref_n > 0.0
        && !(HANDLE_FORCE_MIN_N..=HANDLE_FORCE_MAX_N).contains(&p.force_ref_n)
    {
        out.push(
            src.error_at(
                "force_ref_n",
                "profile::force-out-of-range",
                format!(
                    "reference handle force {} N is outside {HANDLE_FORCE_MIN_N}–{HANDLE_FORCE_MAX_N} N",
                    p.force_ref_n
                ),
            )
            .with_help("the paper keeps the handle force under 1 kgf (9.81 N); 5 N is the default"),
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
