# Sourced by tests/new-facility.sh and tests/floor-campaign.sh: sets up one
# generated floor as a site, only through `budde`'s own commands, in the
# current project folder (which holds missions/robots, missions/profiles and
# schemas/).
#
#   floor_site BUDDE SEED NAME SCRATCH
#
# The generator writes a SLAM-style map_server PGM + YAML, its POIs and the
# corridor waypoints a technician would drive (SCRATCH/NAME-slam/). Then:
# `site new`, `site poi add` for each POI, `record --from --to --via` for the
# three legs start → A → B → C, and the mission missions/sites/NAME/tour.toml
# (three stops, a cue at each), validated with the site.

floor_site() {
  local budde="$1" seed="$2" name="$3" scratch="$4"
  local slam="$scratch/$name-slam"
  "$budde" sim floor --seed "$seed" --out "$slam" --name "$name"
  "$budde" site new "maps/$name" --map "$slam/$name.yaml"
  # Doors and crowds are not in a SLAM map: add them to the world for the simulator.
  cat "$slam/world-extras.toml" >> "maps/$name/world.toml"
  python3 - "$slam/pois.json" > "$slam/pois.txt" <<'EOF'
import json, sys
for p in json.load(open(sys.argv[1])):
    print(p["name"], f'{p["x_m"]},{p["y_m"]},{p["yaw_deg"]}')
EOF
  local poi_name at
  while read -r poi_name at; do
    "$budde" site poi "maps/$name" add "$poi_name" --at "$at"
  done < "$slam/pois.txt"
  local -a pois
  mapfile -t pois < <(cut -d' ' -f1 "$slam/pois.txt")
  [ "${#pois[@]}" -ge 4 ] || { echo "floor $seed: ${#pois[@]} POIs, a three-stop tour needs 4" >&2; return 1; }
  local i
  for i in 0 1 2; do
    local from="${pois[$i]}" to="${pois[$((i + 1))]}"
    local via
    via="$(python3 - "$slam/route_hints.json" "$from" "$to" <<'EOF'
import json, sys
hints, a, b = json.load(open(sys.argv[1])), sys.argv[2], sys.argv[3]
h = next(h for h in hints if h["from"] == a and h["to"] == b)
print(";".join(f"{x},{y}" for x, y in h["waypoints"][1:-1]))
EOF
)"
    "$budde" record --site "maps/$name" --from "$from" --to "$to" --via "$via"
  done
  mkdir -p "missions/sites/$name"
  cat > "missions/sites/$name/tour.toml" <<EOF
#:schema ../../../schemas/mission.schema.json
name = "tour-$name"
site = "../../../maps/$name/site.toml"
robot = "../../robots/yape.toml"
profile = "../../profiles/blind.toml"
start = "${pois[0]}"

[[stops]]
poi = "${pois[1]}"
cues = [{ when = "on_arrival", text = "This is ${pois[1]}." }]

[[stops]]
poi = "${pois[2]}"
cues = [
  { when = "on_start", text = "Now to ${pois[2]}." },
  { when = "on_arrival", text = "This is ${pois[2]}." },
]

[[stops]]
poi = "${pois[3]}"
cues = [
  { when = "on_start", text = "Now to ${pois[3]}." },
  { when = "on_arrival", text = "This is ${pois[3]}." },
]
EOF
  "$budde" validate "maps/$name" "missions/sites/$name"
}

# A scratch project beside nothing: the bundled robot, profiles and schemas.
new_project() {
  local here="$1" project="$2"
  mkdir -p "$project/missions" "$project/maps"
  cp -r "$here/missions/robots" "$here/missions/profiles" "$project/missions/"
  cp -r "$here/schemas" "$project/schemas"
}
