#!/usr/bin/env bash
# Replays the README's "Open a new facility" on a floor no one drew: a floor
# from our generator, set up only through `budde`'s commands in a scratch
# project (tests/lib/floor-site.sh), validated and dry-run as a three-stop
# mission with both profiles.
#
#   tests/new-facility.sh [SEED] [RUN_SEED]
#
# Needs a built `budde` (default target/release/budde; or BUDDE=path) and
# python3 (to read the generator's JSON lists). Every set-up step must
# succeed; every dry run must arrive at every stop (exit 0), or with
# ALLOW_STOP=1 end safely stopped (exit 3).
set -euo pipefail
seed="${1:-4242}"
run_seed="${2:-901}"
here="$(cd "$(dirname "$0")/.." && pwd)"
budde="${BUDDE:-$here/target/release/budde}"
[ -x "$budde" ] || { echo "build budde first: cargo build --release -p budde-tui" >&2; exit 2; }
# shellcheck source=lib/floor-site.sh
source "$here/tests/lib/floor-site.sh"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
new_project "$here" "$work/project"
cd "$work/project"

echo "== floor $seed: site, POIs, three routes, a mission, validated"
floor_site "$budde" "$seed" clinic "$work"
"$budde" site poi maps/clinic list

echo "== dry runs, both profiles (run seed $run_seed)"
status=0
for profile in blind low-vision; do
  set +e
  "$budde" run missions/sites/clinic/tour.toml --profile "missions/profiles/$profile.toml" --seed "$run_seed" --json > "$work/$profile.json"
  rc=$?
  set -e
  python3 - "$work/$profile.json" "$profile" "$rc" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
print(f'{sys.argv[2]}: exit {sys.argv[3]}, {s["outcome"]} - {s["reason"]}; reached {s["reached"]}')
EOF
  if [ "${ALLOW_STOP:-0}" = 1 ]; then
    [ "$rc" -eq 0 ] || [ "$rc" -eq 3 ] || status=1
  else
    [ "$rc" -eq 0 ] || status=1
  fi
done
exit "$status"
