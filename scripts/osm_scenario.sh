#!/usr/bin/env bash
# Bring your own map: a scenario folder from an OpenStreetMap file (issue 27 item 5).
#
#   scripts/osm_scenario.sh MAP.osm OUT_DIR --bs X,Y,Z,AZ_DEG | --bs-lonlat LON,LAT,Z,AZ_DEG
#                           [--route EDGE,...]
#                           [--speed-kmh V] [--max-range-m R] [--default-height-m H]
#                           [--no-los-check]
#
# Writes OUT_DIR/ (new, or an empty directory) with
#   map.net.xml      netconvert's road network (cars' edges, junctions with their internal lanes)
#   map.poly.xml     polyconvert's polygons, every OSM tag kept (--all-attributes); cosim's
#                    loader takes the buildings' heights, storeys and materials from them
#   default.ini      the scenario: the BS from --bs, the ego's route inside the BS's sector, its
#                    start (ego.start_s_m) and run.duration_s so that the drive stays in it
#   map.sumocfg      sumo-gui -c OUT_DIR/map.sumocfg shows the map and the buildings
#   netconvert.log, polyconvert.log   the tools' messages
# then: cosim run --config OUT_DIR/default.ini --out RUN_DIR
#
# --bs X,Y,Z,AZ_DEG  the BS array's centre in the net's frame (metres, as sumo-gui shows it:
#                    netconvert projects the map to UTM and moves its corner to 0,0; the script
#                    prints the lanes' extent), its height Z in [0.1, 500] m and its boresight
#                    AZ_DEG in [-180, 180] (counter-clockwise from +x, i.e. from east).
# --bs-lonlat LON,LAT,Z,AZ_DEG  the same with the position in WGS84 degrees (as in the OSM
#                    file), projected into the net's frame by polyconvert as the buildings are.
# --route EDGE,...   the ego's route (edge ids of map.net.xml); default: the longest drive whose
#                    lane stays in the BS's sector (+-70 deg of the boresight, elevation -30 to
#                    -2 deg at the 1.6 m roof arrays, within --max-range-m of the BS) with no
#                    building footprint in between.
# --speed-kmh V      the ego's desired speed (default 40 km/h, or the lanes' lower limit).
# --max-range-m R    the drive's farthest distance from the BS, in [10, 1000] m (default 100:
#                    farther, a single BS's WLS loses its fix on most steps).
# --default-height-m H  a building without height, building:height or building:levels is H m
#                    high (default 10; written as scenario.building_default_height_m).
# --no-los-check     choose the route on the sector alone (buildings may stand in between).
#
# Offline: SUMO's tools run without SUMO_HOME and with --xml-validation never (Debian's sumo
# ships no schemas nor type maps; netconvert and polyconvert use their built-in OSM types).
# Nothing half-written: the folder is built beside OUT_DIR (.NAME.partial-PID) and renamed at
# the end; on any error it is removed, the message names the file or argument, exit status 2
# for bad input and 1 for a failed tool.
set -euo pipefail

prog=osm_scenario
die() { echo "$prog: $1" >&2; exit "${2:-2}"; }
usage() {
  sed -n '4,7p' "$0" | sed 's/^# *//' >&2
  exit 2
}

script_dir=$(cd "$(dirname "$0")" && pwd)
python=${PYTHON:-$( [ -x /usr/bin/python3 ] && echo /usr/bin/python3 || echo python3)}

map="" out="" bs="" bs_lonlat="" route="" speed="" max_range="100" default_height="10" no_los=""
positional=()
while [ $# -gt 0 ]; do
  case "$1" in
    --bs) [ $# -ge 2 ] || die "--bs needs X,Y,Z,AZ_DEG"; bs=$2; shift 2 ;;
    --bs=*) bs=${1#--bs=}; shift ;;
    --bs-lonlat) [ $# -ge 2 ] || die "--bs-lonlat needs LON,LAT,Z,AZ_DEG"; bs_lonlat=$2; shift 2 ;;
    --route) [ $# -ge 2 ] || die "--route needs EDGE,..."; route=$2; shift 2 ;;
    --route=*) route=${1#--route=}; shift ;;
    --speed-kmh) [ $# -ge 2 ] || die "--speed-kmh needs a number in [1, 200]"; speed=$2; shift 2 ;;
    --max-range-m)
      [ $# -ge 2 ] || die "--max-range-m needs a number in [10, 1000]"
      max_range=$2; shift 2 ;;
    --default-height-m)
      [ $# -ge 2 ] || die "--default-height-m needs a number in (0, 1000]"
      default_height=$2; shift 2 ;;
    --no-los-check) no_los=1; shift ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) die "unknown option '$1' (allowed: --bs, --bs-lonlat, --route, --speed-kmh, --max-range-m, --default-height-m, --no-los-check)" ;;
    *) positional+=("$1"); shift ;;
  esac
done
[ ${#positional[@]} -eq 2 ] || { echo "$prog: expected MAP.osm and OUT_DIR (got ${#positional[@]} arguments)" >&2; usage; }
map=${positional[0]} out=${positional[1]}
[ -z "$bs" ] || [ -z "$bs_lonlat" ] || die "--bs and --bs-lonlat: give one of them"
[ -n "$bs" ] || [ -n "$bs_lonlat" ] ||
  die "--bs X,Y,Z,AZ_DEG is required (the BS's position in the net's metres, height, boresight), or --bs-lonlat LON,LAT,Z,AZ_DEG"

# Arguments first, before any tool runs.
num='[-+]?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?'
if [ -n "$bs_lonlat" ]; then
  [[ "$bs_lonlat" =~ ^$num,$num,$num,$num$ ]] &&
    awk -v s="$bs_lonlat" 'BEGIN { split(s, v, ","); exit !(v[1] >= -180 && v[1] <= 180 && v[2] >= -85 && v[2] <= 85) }' ||
    die "--bs-lonlat '$bs_lonlat': expected LON,LAT,Z,AZ_DEG, four numbers: LON in [-180, 180] and LAT in [-85, 85] degrees (WGS84), Z in [0.1, 500] m, AZ_DEG in [-180, 180] (CCW from +x)"
fi
[ -n "$bs_lonlat" ] || [[ "$bs" =~ ^$num,$num,$num,$num$ ]] ||
  die "--bs '$bs': expected X,Y,Z,AZ_DEG, four numbers: X, Y in the net's metres, Z in [0.1, 500] m, AZ_DEG in [-180, 180] (CCW from +x)"
if [ -n "$speed" ]; then
  [[ "$speed" =~ ^$num$ ]] && awk -v v="$speed" 'BEGIN { exit !(v >= 1 && v <= 200) }' ||
    die "--speed-kmh '$speed': allowed [1, 200] km/h"
fi
[[ "$max_range" =~ ^$num$ ]] && awk -v v="$max_range" 'BEGIN { exit !(v >= 10 && v <= 1000) }' ||
  die "--max-range-m '$max_range': allowed [10, 1000] m"
[[ "$default_height" =~ ^$num$ ]] && awk -v v="$default_height" 'BEGIN { exit !(v > 0 && v <= 1000) }' ||
  die "--default-height-m '$default_height': allowed (0, 1000] m"
[ -e "$map" ] || die "$map: no such file (the OpenStreetMap file, MAP.osm)"
[ -f "$map" ] && [ -r "$map" ] || die "$map: not a readable file (the OpenStreetMap file, MAP.osm)"
[ -s "$map" ] || die "$map: empty file (the OpenStreetMap file, MAP.osm)"
out=${out%/}
[ -n "$out" ] || die "OUT_DIR: empty name"
if [ -e "$out" ] || [ -L "$out" ]; then
  [ -d "$out" ] || die "$out: exists and is not a directory; OUT_DIR must be new or an empty directory"
  [ -z "$(ls -A "$out")" ] || die "$out: exists and is not empty; OUT_DIR must be new or an empty directory (nothing was written)"
fi
parent=$(dirname "$out")
[ -d "$parent" ] || die "$out: its directory $parent does not exist"
for tool in netconvert polyconvert "$python"; do
  command -v "$tool" >/dev/null || die "$tool: not found (Debian: apt-get install sumo python3)" 1
done

map_abs=$(cd "$(dirname "$map")" && pwd)/$(basename "$map")
stage="$parent/.$(basename "$out").partial-$$"
rm -rf "$stage"
mkdir "$stage"
cleanup() { rm -rf "$stage"; }
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# The road network: the roads cars may use, junctions with smooth internal lanes (20 points, as
# scenarios/crossroads), no U-turns; OSM's traffic signals, roundabouts and ramps as netconvert
# reads them. Every OSM tag of a road is kept as an edge param (--osm.all-attributes). The edges
# get integer ids (--numerical-ids; the OSM way's id is kept as the param origId): netconvert
# names the pieces of a split way "WAY#N", and '#' starts a comment in cosim's ini files.
if ! env -u SUMO_HOME netconvert --xml-validation never --osm-files "$map_abs" \
  --osm.all-attributes true --keep-edges.by-vclass passenger --remove-edges.isolated true \
  --no-turnarounds true --junctions.internal-link-detail 20 --geometry.remove true \
  --roundabouts.guess true --ramps.guess true --junctions.join true \
  --tls.guess-signals true --tls.discard-simple true --tls.join true --tls.default-type static \
  --numerical-ids true --output.original-names true \
  --output.street-names true -o "$stage/map.net.xml" >"$stage/netconvert.log" 2>&1; then
  sed 's/^/  /' "$stage/netconvert.log" | tail -n 20 >&2
  die "$map: netconvert failed (its messages above); is it an OpenStreetMap XML file?" 1
fi
# The polygons in the net's frame (the net's projection and offset), every OSM tag kept.
if ! env -u SUMO_HOME polyconvert --xml-validation never --osm-files "$map_abs" \
  --net-file "$stage/map.net.xml" --all-attributes true \
  -o "$stage/map.poly.xml" >"$stage/polyconvert.log" 2>&1; then
  sed 's/^/  /' "$stage/polyconvert.log" | tail -n 20 >&2
  die "$map: polyconvert failed (its messages above)" 1
fi
[ -s "$stage/map.poly.xml" ] || die "$map: polyconvert wrote no polygon file" 1

# The BS given in degrees: polyconvert projects it as a point of interest, as it projects the
# buildings (the net's projection and offset).
if [ -n "$bs_lonlat" ]; then
  IFS=, read -r lon lat bs_z bs_az <<<"$bs_lonlat"
  printf '<osm version="0.6"><node id="1" lat="%s" lon="%s"><tag k="man_made" v="mast"/></node></osm>\n' \
    "$lat" "$lon" >"$stage/bs.osm"
  if ! env -u SUMO_HOME polyconvert --xml-validation never --osm-files "$stage/bs.osm" \
    --net-file "$stage/map.net.xml" -o "$stage/bs.poi.xml" >"$stage/bs.log" 2>&1; then
    sed 's/^/  /' "$stage/bs.log" | tail -n 20 >&2
    die "--bs-lonlat $bs_lonlat: polyconvert could not project it (its messages above)" 1
  fi
  xy=$(sed -n 's/.*<poi [^>]* x="\([^"]*\)" y="\([^"]*\)".*/\1,\2/p' "$stage/bs.poi.xml" | head -n 1)
  [ -n "$xy" ] || die "--bs-lonlat $bs_lonlat: polyconvert wrote no point for it" 1
  bs="$xy,$bs_z,$bs_az"
  rm -f "$stage/bs.osm" "$stage/bs.poi.xml" "$stage/bs.log"
  echo "$prog: --bs-lonlat $bs_lonlat is --bs $bs in the net's frame"
fi
args=(--net "$stage/map.net.xml" --poly "$stage/map.poly.xml" --bs "$bs" --out-dir "$stage"
      --map "$map_abs" --default-height-m "$default_height" --max-range-m "$max_range")
[ -n "$route" ] && args+=(--route "$route")
[ -n "$bs_lonlat" ] && args+=(--bs-lonlat "$bs_lonlat")
[ -n "$speed" ] && args+=(--speed-kmh "$speed")
[ -n "$no_los" ] && args+=(--no-los-check)
"$python" "$script_dir/osm_route.py" "${args[@]}" || exit $?

# Commit: rename the staged folder onto the name (an empty directory there is replaced; one that
# was filled meanwhile is not).
if [ -d "$out" ]; then
  mv -T "$stage" "$out" 2>/dev/null || die "$out: was filled while the scenario was made; nothing replaced" 1
else
  mv -T "$stage" "$out" || die "$out: cannot create it" 1
fi
trap - EXIT
echo "$prog: wrote $out (cosim run --config $out/default.ini --out RUN_DIR)"
