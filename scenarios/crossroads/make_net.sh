#!/usr/bin/env bash
# Builds crossroads.net.xml from its sources with SUMO's netconvert (Debian package sumo):
#   scenarios/crossroads/make_net.sh
# The junction's internal lanes get 20 points (smooth turns for the driver model); no U-turns;
# the coordinates stay those of the .nod/.edg files (the junction at the origin); the signal
# program is crossroads.tll.xml (the ego's approach green first).
# The buildings (crossroads.poly.xml), the BS and the ego's route (default.ini) and the traffic
# for sumo-gui (crossroads.rou.xml, crossroads.sumocfg) are written by hand beside it.
set -euo pipefail
cd "$(dirname "$0")"
netconvert --xml-validation never --no-turnarounds true --junctions.internal-link-detail 20 \
  --tls.default-type static --offset.disable-normalization true \
  -n crossroads.nod.xml -e crossroads.edg.xml -x crossroads.con.xml \
  --tllogic-files crossroads.tll.xml -o crossroads.net.xml
