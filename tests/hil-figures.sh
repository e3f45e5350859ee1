#!/usr/bin/env bash
# The onboard runtime's figures: runs the real-time HIL tests (`budde hil`
# and `budde drive` as two processes, tui/tests/hil.rs) in release, one at a
# time, with BUDDE_HIL_FIGURES set so each keeps what it measured, and writes
# them between the `hil-figures` markers of docs/onboard.md, with the
# `drive_tick` criterion estimate when one is in target/criterion. Nothing in
# that section is typed by hand.
#
#   tests/hil-figures.sh            run the tests, then write the figures
#   REPORT_ONLY=1 tests/hil-figures.sh   write them from the last run's files
#
# Exit 0 when the tests passed and the figures were written. Needs cargo and
# python3; takes about five minutes of real time.
set -uo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
cd "$here" || exit 2
figs="$here/target/hil-figures"
if [ -z "${REPORT_ONLY:-}" ]; then
  rm -rf "$figs"
  BUDDE_HIL_FIGURES="$figs" cargo test --release -q -p budde-tui --test hil -- --ignored --test-threads 1 \
    || { echo "error: the HIL tests failed; no figures written" >&2; exit 1; }
fi
python3 - "$figs" docs/onboard.md target/criterion <<'EOF'
import json, os, re, sys
figs, doc, crit = sys.argv[1], sys.argv[2], sys.argv[3]
def load(name):
    p = os.path.join(figs, name + ".json")
    if not os.path.exists(p):
        sys.exit("error: %s is missing: run tests/hil-figures.sh without REPORT_ONLY" % p)
    return json.load(open(p))
nominal, kill, silent, garbage = (load(n) for n in ("nominal", "kill", "silent", "garbage"))
def pct(p):
    return "%.2f / %.2f / %.2f / %.2f ms" % (p["p50_ms"], p["p90_ms"], p["p99_ms"], p["max_ms"])
md = [
    "Written by `tests/hil-figures.sh` from the real-time HIL tests "
    "(`tui/tests/hil.rs`, release build, one test at a time, on a 2-core "
    "machine). Do not edit by hand.",
    "",
    "**Timing of the drive loop** (latency: deadline → commands written; "
    "jitter: deadline → tick start; p50 / p90 / p99 / max):",
    "",
    "| drive | ticks | late (skipped) | latency | start jitter | twin world step |",
    "|---|---|---|---|---|---|",
]
for name, f in (("nominal, seed %d" % nominal["seed"], nominal),
                ("silent devices, seed %d" % silent["seed"], silent),
                ("garbage on the wires, seed %d" % garbage["seed"], garbage)):
    d, t = f["drive"], f["twin"]
    md.append("| %s | %d | %d | %s | %s | %s |" % (
        name, d["ticks"], d["late_ticks"], pct(d["latency"]), pct(d["start_jitter"]),
        pct(t["step_time"]) if t.get("step_time") else "—"))
d, t = nominal["drive"], nominal["twin"]
md += [
    "",
    "**Guidance against the twin** (nominal, seed %d): %s, reached %s after %.1f m in %.1f s; "
    "collisions %d of the robot and %d of the user; handle force while held max %.1f N, "
    "p95 %.1f N; clearance while moving at least %.2f m; %d LiDAR rotations, %d bad "
    "datagrams, %d bad CAN frames, %d tether errors." % (
        nominal["seed"], d["outcome"], ", ".join(d["reached"]) or "no stop", t["distance_m"],
        d["duration_s"], t["robot_collisions"], t["user_collisions"], t["force_max_n"],
        t["force_p95_n"], t["min_clearance_moving_m"], d["lidar"]["rotations"],
        d["lidar"]["bad_packets"], d["vcu"]["bad_frames"], d["tether_errors"]),
    "",
    "**Stops for each fault** (measured on the twin's ground truth, from the "
    "moment the device went quiet; the watchdog bounds are the twin's hardware file's):",
    "",
    "| fault | robot moving then | zero speed commanded after | robot standing after |",
    "|---|---|---|---|",
]
for r in silent["twin"]["fault_reactions"]:
    md.append("| %s at %.0f s | %s | %s | %s |" % (
        r["kind"], r["start_s"], "yes" if r["moving_at_start"] else "no",
        "%.2f s" % r["stop_commanded_after_s"] if r["stop_commanded_after_s"] is not None else "never",
        "%.2f s" % r["standstill_after_s"] if r["standstill_after_s"] is not None else "never"))
vcu = [s for s in kill["twin"]["device_stops"] if s["device"] == "vcu"]
if vcu:
    s = vcu[0]
    md.append("| `kill -9` of `budde drive` (seed %d) | yes | the VCU braked on its own %.2f s after the last command (%s) | %s |" % (
        kill["seed"], s["t_s"] - s["last_command_t_s"], s["reason"],
        "%.2f s after the last command" % (s["standstill_t_s"] - s["last_command_t_s"])
        if s.get("standstill_t_s") is not None else "never"))
d, t = garbage["drive"], garbage["twin"]
md += [
    "",
    "**Garbage on the wires** (seed %d; faults %s): %s; %d of %d MSOP datagrams "
    "dropped, %d bad; %d tether frames decoded, %d errors; %d CAN frames decoded, "
    "%d bad, %d counter errors; %d NMEA sentences, %d lines dropped; watchdog trips: %s; "
    "collisions %d of the robot and %d of the user." % (
        garbage["seed"], ", ".join("`%s`" % f for f in garbage["faults"]), d["outcome"],
        d["lidar"]["dropped_packets"], d["lidar"]["packets"] + d["lidar"]["dropped_packets"],
        d["lidar"]["bad_packets"], d["tether_frames_ok"], d["tether_errors"],
        d["vcu"]["frames_ok"], d["vcu"]["bad_frames"], d["vcu"]["counter_errors"],
        d["gnss_sentences"] or 0, d["gnss_dropped_lines"] or 0,
        ", ".join("%s at %.1f s" % (x["device"], x["t_s"]) for x in d["trips"]) or "none",
        t["robot_collisions"], t["user_collisions"]),
]
est = os.path.join(crit, "drive_tick_with_decoding_niguarda_dense_crowd", "new", "estimates.json")
dec = os.path.join(crit, "drive_decoding_only", "new", "estimates.json")
if os.path.exists(est):
    e = json.load(open(est))["median"]["point_estimate"] / 1e6
    line = "**One drive tick with the drivers' decoding** (`cargo bench -p budde-onboard --bench drive_tick`, one core, demo site, dense crowd): median %.2f ms against the 5 ms target" % e
    if os.path.exists(dec):
        line += ", of which the decoding of the tick's bytes %.3f ms" % (json.load(open(dec))["median"]["point_estimate"] / 1e6)
    md += ["", line + "."]
text = open(doc).read()
begin, end = "<!-- hil-figures:begin -->", "<!-- hil-figures:end -->"
if begin not in text or end not in text:
    sys.exit("error: %s has no hil-figures markers" % doc)
head, rest = text.split(begin, 1)
_, tail = rest.split(end, 1)
open(doc, "w").write(head + begin + "\n" + "\n".join(md) + "\n" + end + tail)
print("wrote the figures into", doc)
EOF
