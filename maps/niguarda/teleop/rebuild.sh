#!/usr/bin/env bash
# Rebuilds maps/niguarda/routes.geojson by recording every teleop script of
# this folder with `budde record --script` (the simulated robot, the
# localizer's poses) into a copy of the site whose graph has only the nodes
# (nodes.geojson: ids, names). Run from the project root:
#   maps/niguarda/teleop/rebuild.sh
# To regenerate the scripts from a drawn graph first, see
# recorder/examples/teleop_scripts.rs.
set -euo pipefail
here="maps/niguarda/teleop"
[ -f "$here/nodes.geojson" ] || { echo "run from the project root" >&2; exit 2; }
cargo build --release -q -p budde-tui
budde="${CARGO_TARGET_DIR:-target}/release/budde"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/maps"
cp -r maps/niguarda "$work/maps/niguarda"
rm -f "$work/maps/niguarda/routes.geojson".*
cp "$here/nodes.geojson" "$work/maps/niguarda/routes.geojson"
for script in "$here"/edge-*.toml; do
  echo "== $script"
  "$budde" record --script "$script" --routes "$work/maps/niguarda/routes.geojson" \
    --robot missions/robots/yape.toml --profile missions/profiles/blind.toml --seed 1
done
cp "$work/maps/niguarda/routes.geojson" maps/niguarda/routes.geojson
echo "wrote maps/niguarda/routes.geojson"
