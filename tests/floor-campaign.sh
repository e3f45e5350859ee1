#!/usr/bin/env bash
# The generated-floor campaign: floors FIRST..LAST of our generator, each set
# up only through `budde`'s commands (tests/lib/floor-site.sh: site new, POIs,
# three routes recorded by the pilot, a three-stop mission, validated), then
# one `budde batch` over every mission with both profiles.
#
#   tests/floor-campaign.sh FIRST LAST [RUN_SEED] [OUT_DIR]
#
# Writes OUT_DIR/batch.json (every run's summary and the aggregate),
# OUT_DIR/campaign.json (set-up failures, runs, arrivals, failures by cause,
# the worst force and clearance) and OUT_DIR/campaign.md (the same as a
# table), and prints the figures. With WRITE_DOCS=1 it also writes
# docs/floor-campaign.md and the status sentence between the README's
# `floor-campaign` markers. SETUP_JOBS floors (2) are set up at a time.
# REPORT_ONLY=1 writes the report again from OUT_DIR's batch.json and
# setup-failures.txt without setting up or running anything.
# Exit 0 when every floor set up, no run collided or spoke a wrong cue, and
# at least MIN_ARRIVAL_PCT (100) of the runs arrived at every stop; 1
# otherwise. Needs a built `budde` (target/release/budde or BUDDE=path) and python3.
set -uo pipefail
first="${1:?first floor seed}"
last="${2:?last floor seed}"
run_seed="${3:-901}"
for n in "$first" "$last" "$run_seed"; do
  [[ "$n" =~ ^[0-9]+$ ]] || { echo "error: seeds are whole numbers, got \`$n\`" >&2; echo "usage: tests/floor-campaign.sh FIRST LAST [RUN_SEED] [OUT_DIR]" >&2; exit 2; }
done
[ "$first" -le "$last" ] || { echo "error: FIRST ($first) is after LAST ($last)" >&2; exit 2; }
here="$(cd "$(dirname "$0")/.." && pwd)"
out="${4:-$here/target/floor-campaign}"
budde="${BUDDE:-$here/target/release/budde}"
[ -x "$budde" ] || { echo "build budde first: cargo build --release -p budde-tui" >&2; exit 2; }
# shellcheck source=lib/floor-site.sh
source "$here/tests/lib/floor-site.sh"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
new_project "$here" "$work/project"
cd "$work/project" || exit 2

if [ "${REPORT_ONLY:-0}" = 1 ]; then
  for f in batch.json setup-failures.txt; do
    [ -f "$out/$f" ] || { echo "error: REPORT_ONLY=1 needs $out/$f from an earlier campaign" >&2; exit 1; }
  done
else
missions=()
: > "$out/setup-failures.txt"
# Two floors are set up at a time (each set-up is one process at a time).
jobs="${SETUP_JOBS:-2}"
for seed in $(seq "$first" "$last"); do
  name="floor-$seed"
  ( floor_site "$budde" "$seed" "$name" "$work" > "$work/$name.log" 2>&1
    echo $? > "$work/$name.rc" ) &
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n; done
done
wait
for seed in $(seq "$first" "$last"); do
  name="floor-$seed"
  if [ "$(cat "$work/$name.rc" 2>/dev/null)" = 0 ]; then
    missions+=("missions/sites/$name/tour.toml")
  else
    echo "$seed $(tail -n 1 "$work/$name.log")" >> "$out/setup-failures.txt"
    echo "floor $seed: set-up failed (log below)" >&2
    tail -n 20 "$work/$name.log" >&2
  fi
done
echo "set up $(( ${#missions[@]} )) of $(( last - first + 1 )) floors"
[ "${#missions[@]}" -gt 0 ] || exit 1
"$budde" batch --missions "${missions[@]}" \
  --profiles missions/profiles/blind.toml missions/profiles/low-vision.toml \
  --seeds "$run_seed" --json > "$out/batch.json"
fi
python3 - "$out" "$first" "$last" "$here/tests/floor-campaign.sh" <<'EOF'
import collections, json, os, re, sys
out, first, last = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
b = json.load(open(f"{out}/batch.json"))
runs = b["runs"]
errors = [r for r in runs if r.get("kind") == "error"]
if errors:
    for r in errors:
        print("error: %s, %s, seed %d: %s" % (r["mission"], r["profile"], r["seed"], r["reason"]), file=sys.stderr)
    sys.exit("error: %d runs ended without a summary; no figures written" % len(errors))
fails = [l.split(" ", 1) for l in open(f"{out}/setup-failures.txt").read().splitlines()]
arrived = [r for r in runs if r["outcome"] == "arrived"]
causes = collections.Counter(
    f'{r["outcome"]}: {r["reason"]}' for r in runs if r["outcome"] != "arrived")
def cues_right(r):
    """Each reached stop's own arrival cue, in the order of the stops."""
    texts = [c["text"] for c in r["cues"]]
    at = [next((i for i, t in enumerate(texts) if f"This is {s}." in t), None)
          for s in r["reached"]]
    return None not in at and at == sorted(at)
wrong_cues = [r for r in runs if not cues_right(r)]
worst_force = max((r["handle_force_n"]["max"] for r in runs), default=0.0)
worst_p95 = max((r["handle_force_n"]["p95"] for r in runs), default=0.0)
summary = {
    "floors": last - first + 1,
    "floors_set_up": last - first + 1 - len(fails),
    "setup_failures": [{"seed": int(s), "last_line": m} for s, m in fails],
    "runs": len(runs),
    "arrived": len(arrived),
    "arrived_pct": 100.0 * len(arrived) / max(len(runs), 1),
    "collisions": sum(r["collisions"] for r in runs),
    "user_collisions": sum(r["user_collisions"] for r in runs),
    "handle_force_p95_max_n": worst_p95,
    "handle_force_max_n": worst_force,
    "min_clearance_m": min((r["min_clearance_m"] for r in runs), default=None),
    "sim_time_s": b["aggregate"]["sim_time_s"],
    "wall_time_s": b["aggregate"]["wall_time_s"],
    "wrong_cue_runs": len(wrong_cues),
    "failures_by_cause": dict(causes.most_common()),
    "failed_runs": [
        {"mission": r["mission"], "profile": r["profile"], "outcome": r["outcome"],
         "reason": r["reason"], "reached": r["reached"]}
        for r in runs if r["outcome"] != "arrived"],
}
json.dump(summary, open(f"{out}/campaign.json", "w"), indent=2)
by_profile = collections.defaultdict(list)
for r in runs:
    by_profile[r["profile"]].append(r)
md = [
    "# Generated floors: the campaign's figures",
    "",
    "Written by `tests/floor-campaign.sh %d %d` (floors %d–%d of our generator, "
    "each set up through `budde`'s commands alone, then one `budde batch` "
    "of a three-stop mission, both profiles, run seed %s). Do not edit by hand."
    % (first, last, first, last, b["runs"][0]["seed"] if runs else "-"),
    "",
    "| profile | runs | arrived at every stop | collisions (robot, user) | handle force max (worst run) | handle force p95 (worst run) | clearance while moving (worst run) |",
    "|---|---|---|---|---|---|---|",
]
for prof, rs in sorted(by_profile.items()):
    md.append("| %s | %d | %d (%.1f %%) | %d, %d | %.2f N | %.2f N | %.3f m |" % (
        prof, len(rs), sum(r["outcome"] == "arrived" for r in rs),
        100.0 * sum(r["outcome"] == "arrived" for r in rs) / len(rs),
        sum(r["collisions"] for r in rs), sum(r["user_collisions"] for r in rs),
        max(r["handle_force_n"]["max"] for r in rs),
        max(r["handle_force_n"]["p95"] for r in rs),
        min(r["min_clearance_m"] for r in rs)))
md += ["", "Floors set up: %d of %d. Runs with a wrong cue at a stop: %d." % (
    summary["floors_set_up"], summary["floors"], len(wrong_cues)), ""]
if causes:
    md += ["Runs that did not arrive, by cause:", ""]
    md += ["- %d × %s" % (n, c) for c, n in causes.most_common()]
    md.append("")
md.append("%.0f s simulated in %.0f s of wall time." % (
    summary["sim_time_s"], summary["wall_time_s"]))
open(f"{out}/campaign.md", "w").write("\n".join(md) + "\n")
if os.environ.get("WRITE_DOCS") == "1":
    # The repository's copies: docs/floor-campaign.md and the README's status.
    here = os.path.dirname(os.path.dirname(os.path.abspath(sys.argv[4])))
    open(f"{here}/docs/floor-campaign.md", "w").write("\n".join(md) + "\n")
    by = ", ".join("%s %d of %d" % (p, sum(r["outcome"] == "arrived" for r in rs), len(rs))
                   for p, rs in sorted(by_profile.items()))
    sentence = (
        "**Status** (`docs/floor-campaign.md`, written by the campaign): on "
        "floors %d–%d of the generator, %d of %d floors set up with the "
        "commands alone; %d of %d runs (%.1f %%) arrive at every stop (%s); "
        "collisions: %d of the robot, %d of the user; worst handle-force p95 "
        "%.1f N, worst single reading %.1f N; worst clearance while moving "
        "%.3f m."
        % (first, last, summary["floors_set_up"], summary["floors"],
           len(arrived), len(runs), summary["arrived_pct"], by,
           summary["collisions"], summary["user_collisions"], worst_p95,
           worst_force, summary["min_clearance_m"] or 0.0))
    readme = open(f"{here}/README.md").read()
    new, n = re.subn(r"(<!-- floor-campaign:begin -->\n).*?(\n<!-- floor-campaign:end -->)",
                     lambda m: m.group(1) + sentence + m.group(2), readme, flags=re.S)
    if n == 1:
        open(f"{here}/README.md", "w").write(new)
print(json.dumps({k: v for k, v in summary.items() if k != "failed_runs"}, indent=2))
# The bar: every floor set up, no collision, no wrong cue, and at least
# MIN_ARRIVAL_PCT of the runs (100 unless told) arriving at every stop.
min_pct = float(os.environ.get("MIN_ARRIVAL_PCT", "100"))
ok = not fails and summary["arrived_pct"] >= min_pct and summary["collisions"] == 0 \
    and summary["user_collisions"] == 0 and not wrong_cues
sys.exit(0 if ok else 1)
EOF
