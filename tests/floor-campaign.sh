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
# table, what docs/floor-campaign.md holds), and prints the figures. Exit 0 when every
# floor set up and every run arrived at every stop with no collision, 1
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

missions=()
: > "$out/setup-failures.txt"
for seed in $(seq "$first" "$last"); do
  name="floor-$seed"
  if floor_site "$budde" "$seed" "$name" "$work" > "$work/$name.log" 2>&1; then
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
python3 - "$out" "$first" "$last" <<'EOF'
import collections, json, sys
out, first, last = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
b = json.load(open(f"{out}/batch.json"))
runs = b["runs"]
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
print(json.dumps({k: v for k, v in summary.items() if k != "failed_runs"}, indent=2))
ok = not fails and len(arrived) == len(runs) and summary["collisions"] == 0 \
    and summary["user_collisions"] == 0 and not wrong_cues
sys.exit(0 if ok else 1)
EOF
