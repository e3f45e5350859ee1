#!/usr/bin/env bash
# The campaign on seeds no test uses: every bundled mission, both profiles,
# the nominal and the dense crowd (tests/scenarios/dense-crowd.toml), seeds
# FIRST..LAST (10000..10499 by default: 500 seeds, 6000 runs, most of a day
# on two cores). Each crowd is one `budde batch --jsonl`, kept in OUT_DIR as
# it streams, so a campaign stopped half way keeps what it ran; then
# docs/results.md is written from the records: nothing in it is typed.
#
#   tests/campaign.sh [FIRST LAST]
#   OUT_DIR=dir     keep the JSON Lines there (default: a temporary folder)
#   REPORT_ONLY=1   write docs/results.md again from OUT_DIR's records
#
# Exit 0 when the report is written, 1 when a run ended without a summary,
# 2 on bad usage. Needs a built `budde` (target/release/budde or BUDDE=path)
# and python3.
set -uo pipefail
first="${1:-10000}"
last="${2:-10499}"
usage="usage: tests/campaign.sh [FIRST LAST]"
for n in "$first" "$last"; do
  [[ "$n" =~ ^[0-9]+$ ]] || { echo "error: seeds are whole numbers, got \`$n\`" >&2; echo "$usage" >&2; exit 2; }
done
[ "$first" -le "$last" ] || { echo "error: FIRST ($first) is after LAST ($last)" >&2; echo "$usage" >&2; exit 2; }
here="$(cd "$(dirname "$0")/.." && pwd)"
budde="${BUDDE:-$here/target/release/budde}"
cd "$here" || exit 2
if [ -n "${OUT_DIR:-}" ]; then
  out="$OUT_DIR"; mkdir -p "$out"
else
  out="$(mktemp -d)"; trap 'rm -rf "$out"' EXIT
fi
if [ "${REPORT_ONLY:-0}" != 1 ]; then
  [ -x "$budde" ] || { echo "build budde first: cargo build --release -p budde-tui" >&2; exit 2; }
  for crowd in nominal dense; do
    scenario=()
    [ "$crowd" = dense ] && scenario=(--scenario tests/scenarios/dense-crowd.toml)
    echo "== $crowd crowd, seeds $first..$last" >&2
    "$budde" batch --missions missions/sites/niguarda/*.toml \
      --profiles missions/profiles/blind.toml missions/profiles/low-vision.toml \
      --seeds "$first..$last" "${scenario[@]}" --jsonl > "$out/$crowd.jsonl"
    # Exit 3 means some run did not arrive: that is a figure, not a failure.
    rc=$?; [ "$rc" -eq 0 ] || [ "$rc" -eq 3 ] || { echo "error: budde batch exited $rc" >&2; exit 1; }
  done
fi
for crowd in nominal dense; do
  [ -s "$out/$crowd.jsonl" ] || { echo "error: $out/$crowd.jsonl is missing; run without REPORT_ONLY first" >&2; exit 1; }
done
python3 - "$out" "$first" "$last" <<'PY'
import collections, json, sys
out, first, last = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
FORCE, CLEAR = 9.81, 0.2
md = [
    "# Results on seeds no test uses",
    "",
    "Written by `tests/campaign.sh %d %d`: every bundled mission with both "
    "profiles, seeds %d–%d, the nominal and the dense crowd. Do not edit by "
    "hand. A run arrives when it reaches every stop. Force is the true handle "
    "force while guiding (the normal state), its worst sample per run; "
    "clearance is the footprint's to walls and passers-by while the robot "
    "moves, its worst per run." % (first, last, first, last),
    "",
]
errors = 0
for crowd in ["nominal", "dense"]:
    recs = [json.loads(l) for l in open(f"{out}/{crowd}.jsonl") if l.strip()]
    runs = [r for r in recs if r["kind"] == "run"]
    errs = [r for r in recs if r["kind"] == "error"]
    errors += len(errs)
    agg = [r for r in recs if r["kind"] == "aggregate"]
    md += ["## %s crowd" % crowd.capitalize(), ""]
    md += ["| mission | profile | runs | arrived | collisions (robot, user) | force max: worst, p99 of runs | runs above %.2f N | clearance: worst, p1 of runs | runs below %.1f m |" % (FORCE, CLEAR),
           "|---|---|---|---|---|---|---|---|---|"]
    groups = collections.defaultdict(list)
    for r in runs:
        groups[(r["mission"], r["profile"])].append(r)
    def rank(xs, q):
        xs = sorted(xs)
        import math
        return xs[max(1, min(len(xs), math.ceil(q * len(xs)))) - 1]
    for (m, p), rs in sorted(groups.items()):
        f = [r["handle_force_n"]["max"] for r in rs]
        c = [r["min_clearance_m"] for r in rs]
        arrived = sum(r["outcome"] == "arrived" for r in rs)
        md.append("| %s | %s | %d | %d (%.1f %%) | %d, %d | %.1f N, %.1f N | %d | %.2f m, %.2f m | %d |" % (
            m, p, len(rs), arrived, 100.0 * arrived / len(rs),
            sum(r["collisions"] for r in rs), sum(r["user_collisions"] for r in rs),
            max(f), rank(f, 0.99), sum(x > FORCE for x in f),
            min(c), rank(c, 0.01), sum(x < CLEAR for x in c)))
    causes = collections.Counter()
    for r in recs:
        if r["kind"] == "error":
            causes["error: " + r["reason"]] += 1
    if agg:
        for cause, n in agg[-1]["not_arrived_by_cause"].items():
            causes[cause] += n
        a = agg[-1]
        md += ["", "%d runs, %d arrived (%.1f %%); %.0f s simulated in %.0f s of wall time (%.1f× real time, two jobs)." % (
            a["runs"], a["arrived"], a["arrival_pct"], a["sim_time_s"], a["wall_time_s"], a["real_time_factor"])]
    else:
        md += ["", "The batch did not finish: %d runs recorded, no aggregate." % len(recs)]
    if causes:
        md += ["", "Runs that did not arrive, by cause:", ""]
        md += ["- %d × %s" % (n, c) for c, n in causes.most_common()]
    md.append("")
open("docs/results.md", "w").write("\n".join(md))
print("wrote docs/results.md")
sys.exit(1 if errors else 0)
PY
