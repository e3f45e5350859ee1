#!/usr/bin/env bash
# The bundled demo's figures: one `budde batch` over the demo site's missions,
# both profiles, seeds FIRST..LAST (1..6 by default). Writes
# docs/demo-figures.md (a table per mission and profile) and the status
# sentence between the `demo-figures` markers in README.md, from what the
# runs measured: nothing in either is typed by hand.
#
#   tests/demo-figures.sh [FIRST LAST]
#
# Exit 0 when every run arrived with no collision, 1 otherwise. Needs a built
# `budde` (target/release/budde or BUDDE=path) and python3.
set -uo pipefail
first="${1:-1}"
last="${2:-6}"
for n in "$first" "$last"; do
  [[ "$n" =~ ^[0-9]+$ ]] || { echo "error: seeds are whole numbers, got \`$n\`" >&2; echo "usage: tests/demo-figures.sh [FIRST LAST]" >&2; exit 2; }
done
here="$(cd "$(dirname "$0")/.." && pwd)"
budde="${BUDDE:-$here/target/release/budde}"
[ -x "$budde" ] || { echo "build budde first: cargo build --release -p budde-tui" >&2; exit 2; }
cd "$here" || exit 2
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
"$budde" batch --missions missions/sites/niguarda/*.toml \
  --profiles missions/profiles/blind.toml missions/profiles/low-vision.toml \
  --seeds "$first..$last" --json > "$out/batch.json"
python3 - "$out/batch.json" "$first" "$last" <<'EOF'
import collections, json, re, sys
b = json.load(open(sys.argv[1]))
first, last = int(sys.argv[2]), int(sys.argv[3])
runs = b["runs"]
errors = [r for r in runs if r.get("kind") == "error"]
if errors:
    for r in errors:
        print("error: %s, %s, seed %d: %s" % (r["mission"], r["profile"], r["seed"], r["reason"]), file=sys.stderr)
    sys.exit("error: %d runs ended without a summary; no figures written" % len(errors))
groups = collections.defaultdict(list)
for r in runs:
    groups[(r["mission"], r["profile"])].append(r)
def rng(xs, fmt):
    return (fmt % min(xs)) if min(xs) == max(xs) else (fmt + "–" + fmt) % (min(xs), max(xs))
md = [
    "# The bundled demo: figures",
    "",
    "Written by `tests/demo-figures.sh %d %d`: one `budde batch` over the demo "
    "site's missions, both profiles, seeds %d–%d, nominal crowd. Do not edit "
    "by hand. Clearance is the footprint's to the world while the robot moves; "
    "force figures are while guiding (normal state); a safety figure is its "
    "worst case over the seeds." % (first, last, first, last),
    "",
    "| mission | profile | arrived | collisions (robot, user) | clearance, worst | clearance, per seed | handle force max, worst | handle force p95, per seed | mean distance | simulated |",
    "|---|---|---|---|---|---|---|---|---|---|",
]
for (m, p), rs in sorted(groups.items()):
    md.append("| %s | %s | %d of %d | %d, %d | %.2f m | %s m | %.1f N | %s N | %s m | %s s |" % (
        m, p, sum(r["outcome"] == "arrived" for r in rs), len(rs),
        sum(r["collisions"] for r in rs), sum(r["user_collisions"] for r in rs),
        min(r["min_clearance_m"] for r in rs),
        rng([r["min_clearance_m"] for r in rs], "%.2f"),
        max(r["handle_force_n"]["max"] for r in rs),
        rng([r["handle_force_n"]["p95"] for r in rs], "%.1f"),
        rng([r["mean_user_distance_m"] for r in rs], "%.2f"),
        rng([r["sim_time_s"] for r in rs], "%.0f")))
bad = [r for r in runs if r["outcome"] != "arrived"]
if bad:
    md += ["", "Runs that did not arrive:", ""]
    md += ["- %s, %s, seed %d: %s — %s" % (r["mission"], r["profile"], r["seed"], r["outcome"], r["reason"]) for r in bad]
agg = b["aggregate"]
md += ["", "%.0f s simulated in %.0f s of wall time (all runs, in parallel)." % (agg["sim_time_s"], agg["wall_time_s"])]
open("docs/demo-figures.md", "w").write("\n".join(md) + "\n")
arrived = sum(r["outcome"] == "arrived" for r in runs)
coll = sum(r["collisions"] + r["user_collisions"] for r in runs)
sentence = (
    "**Status** (`docs/demo-figures.md`, written by `tests/demo-figures.sh`): "
    "over seeds %d–%d of the nominal crowd, the demo's %d missions with both "
    "profiles, %d of %d runs arrive at every stop, with %d collisions of robot "
    "or user; worst minimum clearance while moving %.2f m, worst handle-force "
    "p95 while guiding %.1f N (worst single reading %.1f N)."
    % (first, last, len({m for m, _ in groups}), arrived, len(runs), coll,
       min(r["min_clearance_m"] for r in runs),
       max(r["handle_force_n"]["p95"] for r in runs),
       max(r["handle_force_n"]["max"] for r in runs)))
readme = open("README.md").read()
new, n = re.subn(r"(<!-- demo-figures:begin -->\n).*?(\n<!-- demo-figures:end -->)",
                 lambda m: m.group(1) + sentence + m.group(2), readme, flags=re.S)
if n != 1:
    sys.exit("README.md has no demo-figures markers")
open("README.md", "w").write(new)
print(sentence)
sys.exit(0 if arrived == len(runs) and coll == 0 else 1)
EOF
