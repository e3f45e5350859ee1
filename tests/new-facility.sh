#!/usr/bin/env bash
# Replays the README's "Open a new facility" on a floor no one drew: a floor
# from our generator (a SLAM-style map_server PGM + YAML, its POIs and the
# corridor waypoints a technician would drive), set up only through `budde`'s
# commands in a scratch project, then validated and dry-run as a three-stop
# mission with both profiles.
#
#   tests/new-facility.sh [SEED] [RUN_SEED]
#
# Needs a built `budde` (default target/release/budde; or BUDDE=path) and
# python3 (only to read the generator's JSON lists). Every set-up step must
# succeed. The dry runs must end as runs do: arrived (exit 0) or stopped
# safely (exit 3); with EXPECT_ARRIVAL=1 only arrival passes. (The robot does
# not yet pass every generated doorway, so CI replays the set-up strictly and
# the dry runs as runs.)
set -euo pipefail
seed="${1:-4242}"
run_seed="${2:-901}"
here="$(cd "$(dirname "$0")/.." && pwd)"
budde="${BUDDE:-$here/target/release/budde}"
[ -x "$budde" ] || { echo "build budde first: cargo build --release -p budde-tui" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/project/missions" "$work/project/maps"
cp -r "$here/missions/robots" "$here/missions/profiles" "$here/schemas" "$work/project/missions/"
mv "$work/project/missions/schemas" "$work/project/schemas"
cd "$work/project"

echo "== a SLAM map of a floor no one drew (generator seed $seed)"
"$budde" sim floor --seed "$seed" --out "$work/slam" --name clinic

echo "== 1. the site from the map"
"$budde" site new maps/clinic --map "$work/slam/clinic.yaml"
# Doors and crowds are not in a SLAM map: add them to the world for the simulator.
cat "$work/slam/world-extras.toml" >> maps/clinic/world.toml

echo "== 2. POIs"
python3 - "$work/slam/pois.json" > "$work/pois.txt" <<'EOF'
import json, sys
for p in json.load(open(sys.argv[1])):
    print(p["name"], f'{p["x_m"]},{p["y_m"]},{p["yaw_deg"]}')
EOF
while read -r name at; do
  "$budde" site poi maps/clinic add "$name" --at "$at"
done < "$work/pois.txt"
"$budde" site poi maps/clinic list

echo "== 3. routes, driven by the pilot through the corridor waypoints"
mapfile -t pois < <(cut -d' ' -f1 "$work/pois.txt")
start="${pois[0]}"; first="${pois[1]}"; second="${pois[2]}"
via() {
  python3 - "$work/slam/route_hints.json" "$1" "$2" <<'EOF'
import json, sys
hints, a, b = json.load(open(sys.argv[1])), sys.argv[2], sys.argv[3]
h = next(h for h in hints if h["from"] == a and h["to"] == b)
print(";".join(f"{x},{y}" for x, y in h["waypoints"][1:-1]))
EOF
}
"$budde" record --site maps/clinic --from "$start" --to "$first" --via "$(via "$start" "$first")"
"$budde" record --site maps/clinic --from "$first" --to "$second" --via "$(via "$first" "$second")"

echo "== 4. a mission, validated"
mkdir -p missions/sites/clinic
cat > missions/sites/clinic/tour.toml <<EOF
#:schema ../../../schemas/mission.schema.json
name = "tour"
site = "../../../maps/clinic/site.toml"
robot = "../../robots/yape.toml"
profile = "../../profiles/blind.toml"
start = "$start"

[[stops]]
poi = "$first"
cues = [{ when = "on_arrival", text = "This is $first." }]

[[stops]]
poi = "$second"
cues = [
  { when = "on_start", text = "Now to $second." },
  { when = "on_arrival", text = "This is $second." },
]
EOF
"$budde" validate maps/clinic missions

echo "== 5. dry runs, both profiles (run seed $run_seed)"
status=0
for profile in blind low-vision; do
  set +e
  "$budde" run missions/sites/clinic/tour.toml --profile "missions/profiles/$profile.toml" --seed "$run_seed" --json > "$work/$profile.json"
  rc=$?
  set -e
  python3 - "$work/$profile.json" "$profile" "$rc" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
print(f'{sys.argv[2]}: exit {sys.argv[3]}, {s["outcome"]} - {s["reason"]}')
EOF
  if [ "${EXPECT_ARRIVAL:-0}" = 1 ]; then
    [ "$rc" -eq 0 ] || status=1
  else
    [ "$rc" -eq 0 ] || [ "$rc" -eq 3 ] || status=1
  fi
done
exit "$status"
