#!/usr/bin/env python3
"""The ego's route of a scenario made from an OpenStreetMap file (scripts/osm_scenario.sh).

Reads the net netconvert made and the polygons polyconvert made, chooses the ego's route (or
checks the one given with --route), and writes the scenario's default.ini and a .sumocfg for
sumo-gui:

  osm_route.py --net map.net.xml --poly map.poly.xml --bs X,Y,Z,AZ_DEG --out-dir DIR
               [--route EDGE,...] [--speed-kmh V] [--no-los-check] [--map MAP.osm]

The route is the longest drive whose lane stays in the BS's sector: the azimuth from the BS
within sector_az_max_deg of the boresight, the elevation to the roof arrays (1.6 m) in
[sector_el_min_deg, sector_el_max_deg] (which bounds the range both ways), and, unless
--no-los-check, no building footprint between the BS and the lane (a 2-D test: a footprint in
between blocks whatever its height; heights and materials are the loader's to read,
channel/raytrace/BuildingTags.h). The lane over a route is joined as cosim joins it
(cosim/sumo/NetFile.h, readRouteLane): lane ego.lane of the first edge, then at each junction
the first connection the net lists from the current lane to the next edge, through its
internal lanes.

Errors go to stderr naming the file or argument and what is allowed; exit status 2.
Standard library only.
"""

import argparse
import math
import os
import sys
import textwrap
import xml.etree.ElementTree as ET

# The sector and the array height: cosim's defaults ([bs] sector_*, ego_arrays.height_m), written
# into the ini so that the check and the run use the same numbers.
SECTOR_AZ_MAX_DEG = 70.0
SECTOR_EL_MIN_DEG = -30.0
SECTOR_EL_MAX_DEG = -2.0
ARRAY_HEIGHT_M = 1.6
EGO_LENGTH_M = 5.0  # cosim's ego.length_m default
SAMPLE_STEP_M = 1.0  # coverage is tested every metre of a lane
START_MARGIN_M = 1.0  # the start at least half the ego plus this from the route's beginning
END_MARGIN_M = 10.0  # the drive ends this far before the route's end (SUMO removes the ego there)
# The drive stays this close to the BS (--max-range-m): beyond ~100 m a single BS's WLS loses its
# fix on most steps (tests/scripts/data/osm_town.osm, the whole drive: a fix on 69-96 % of the
# steps at 20-100 m, 23-55 % at 100-180 m, where F-MOMP often finds no path).
DEFAULT_MAX_RANGE_M = 100.0
MIN_DRIVE_M = 20.0  # a shorter drive in the sector is no route
DEFAULT_SPEED_KMH = 40.0  # as the crossroads scenario; lowered to the lanes' limit
SEARCH_BUDGET = 200000  # routes tried at most (a large map's many paths through the sector)


class InputError(Exception):
    pass


def parse_shape(text, where):
    points = []
    for token in text.split():
        parts = token.split(",")
        try:
            points.append((float(parts[0]), float(parts[1])))
        except (ValueError, IndexError):
            raise InputError(f"{where}: shape point '{token}' is not 'x,y'")
    if len(points) < 2:
        raise InputError(f"{where}: shape has fewer than 2 points")
    return points


def passenger_allowed(lane):
    allow = lane.get("allow")
    if allow is not None:
        classes = allow.split()
        return "passenger" in classes or "all" in classes
    disallow = lane.get("disallow")
    if disallow is not None:
        classes = disallow.split()
        return "passenger" not in classes and "all" not in classes
    return True


class Net:
    def __init__(self, path, source):
        self.path = path
        self.source = source  # the OSM file, for messages (the net is staged under a temp name)
        try:
            root = ET.parse(path).getroot()
        except (OSError, ET.ParseError) as e:
            raise InputError(f"{path}: cannot read the net ({e})")
        self.lanes = {}  # lane id -> dict(edge, index, internal, shape, speed, passenger)
        self.normal_edges = {}  # edge id -> [lane ids by index]
        self.internal_edges = set()
        self.edge_to = {}  # normal edge id -> the junction it ends at
        self.labels = {}  # normal edge id -> "street name, OSM way id" for the ini's comments
        for e in root.iter("edge"):
            eid = e.get("id", "")
            function = e.get("function", "normal")
            internal = function != "normal"
            if internal:
                self.internal_edges.add(eid)
            lanes = []
            for l in e.iter("lane"):
                lid = l.get("id")
                if lid is None or l.get("shape") is None:
                    continue
                self.lanes[lid] = {
                    "edge": eid,
                    "index": int(l.get("index", "-1")),
                    "internal": internal,
                    "shape": parse_shape(l.get("shape"), f"{path}: lane '{lid}'"),
                    "speed": float(l.get("speed", "0")),
                    "passenger": passenger_allowed(l),
                }
                lanes.append(lid)
            if not internal:
                self.edge_to[eid] = e.get("to", "")
                lanes.sort(key=lambda lid: self.lanes[lid]["index"])
                self.normal_edges[eid] = lanes
                orig = [p.get("value") for p in e.iter("param") if p.get("key") == "origId"]
                label = [e.get("name")] if e.get("name") else []
                if orig:
                    label.append(f"OSM way {orig[0]}")
                self.labels[eid] = ", ".join(label) or "no name"
        self.connections = {}  # (from edge, from lane) -> [(to, to lane, via)] in file order
        for c in root.iter("connection"):
            key = (c.get("from", ""), int(c.get("fromLane", "-1")))
            self.connections.setdefault(key, []).append(
                (c.get("to", ""), int(c.get("toLane", "-1")), c.get("via", "")))
        self.bounds = bounds_of(p for l in self.lanes.values() for p in l["shape"])

    def drivable(self, edge):
        return edge in self.normal_edges and any(
            self.lanes[l]["passenger"] for l in self.normal_edges[edge])

    def follow(self, from_lane_id, to_edge):
        """Lane ids from lane `from_lane_id` onto edge `to_edge`: the internal lanes and the lane
        of `to_edge` (readRouteLane's rule), or None when no connection leads there."""
        lane = self.lanes[from_lane_id]
        frm, frm_lane = lane["edge"], lane["index"]
        out = []
        for _ in range(17):
            found = None
            for to, to_lane, via in self.connections.get((frm, frm_lane), []):
                if to == to_edge:
                    found = (to, to_lane, via)
                    break
            if found is None:
                return None
            to, to_lane, via = found
            if not via:
                nxt = f"{to}_{to_lane}"
                if nxt not in self.lanes:
                    return None
                out.append(nxt)
                return out
            if via not in self.lanes:
                return None
            out.append(via)
            frm, frm_lane = self.lanes[via]["edge"], self.lanes[via]["index"]
        return None

    def successors(self, lane_id):
        lane = self.lanes[lane_id]
        seen = []
        for to, _, _ in self.connections.get((lane["edge"], lane["index"]), []):
            if to not in seen and to in self.normal_edges:
                seen.append(to)
        return seen


def cross_routes(net, route):
    """traffic.cross_routes for the ego's route: from every other road entering a junction the
    route passes, one route onto each road its lanes lead to ("E S"), so that traffic from the
    side roads crosses or joins the ego's path there, under the net's traffic lights. Edge ids
    with characters the ini or the key's syntax takes (# ; , space) are left out."""
    junctions = {net.edge_to[e] for e in route[:-1]}

    def plain(edge):
        return not any(c in edge for c in "#;, \t")

    routes = []
    for e, lanes in net.normal_edges.items():
        if e in route or net.edge_to.get(e) not in junctions or not plain(e):
            continue
        onto = []
        for lid in lanes:
            if not net.lanes[lid]["passenger"]:
                continue
            for s in net.successors(lid):
                if s not in onto and net.drivable(s) and plain(s):
                    onto.append(s)
        routes += [f"{e} {s}" for s in onto]
    return routes


def bounds_of(points):
    xs, ys = [], []
    for x, y in points:
        xs.append(x)
        ys.append(y)
    if not xs:
        return None
    return (min(xs), min(ys), max(xs), max(ys))


def read_footprints(path):
    """Building footprints of polyconvert's output, for the line-of-sight test only: every
    <poly> the loader takes as a building (no type, or a type starting with 'building')."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as e:
        raise InputError(f"{path}: cannot read the polygons ({e})")
    out = []
    for p in root.iter("poly"):
        if not p.get("type", "building").startswith("building"):
            continue
        shape = parse_shape(p.get("shape", ""), f"{path}: polygon '{p.get('id')}'")
        if shape[0] == shape[-1]:
            shape = shape[:-1]
        if len(shape) >= 3:
            out.append((p.get("id"), shape))
    return out


def segments_cross(p, q, a, b):
    def orient(o, u, v):
        return (u[0] - o[0]) * (v[1] - o[1]) - (u[1] - o[1]) * (v[0] - o[0])

    d1, d2 = orient(a, b, p), orient(a, b, q)
    d3, d4 = orient(p, q, a), orient(p, q, b)
    return ((d1 > 0) != (d2 > 0)) and ((d3 > 0) != (d4 > 0)) and d1 != 0 and d2 != 0 \
        and d3 != 0 and d4 != 0


def inside(pt, ring):
    x, y = pt
    result = False
    j = len(ring) - 1
    for i in range(len(ring)):
        (xi, yi), (xj, yj) = ring[i], ring[j]
        if (yi > y) != (yj > y) and x < (xj - xi) * (y - yi) / (yj - yi) + xi:
            result = not result
        j = i
    return result


class Coverage:
    def __init__(self, bs, footprints, los_check, max_range_m):
        self.x, self.y, self.z, az_deg = bs
        self.max_range_m = max_range_m
        self.boresight = math.radians(az_deg)
        self.footprints = footprints if los_check else []
        # Footprints with their bounding boxes, for a quick reject; only those that come within
        # the range of the BS can stand between it and a covered point.
        self.boxes = []
        for _, ring in self.footprints:
            x0, y0, x1, y1 = bounds_of(ring)
            dx = max(x0 - self.x, 0.0, self.x - x1)
            dy = max(y0 - self.y, 0.0, self.y - y1)
            if math.hypot(dx, dy) <= max_range_m:
                self.boxes.append(((x0, y0, x1, y1), ring))

    def why_not(self, pt):
        """None when the point is in the sector with line of sight, else the reason."""
        dx, dy = pt[0] - self.x, pt[1] - self.y
        dist = math.hypot(dx, dy)
        if dist < 1e-6:
            return "at the BS"
        off = math.degrees(math.remainder(math.atan2(dy, dx) - self.boresight, 2 * math.pi))
        if abs(off) > SECTOR_AZ_MAX_DEG:
            return "azimuth"
        if dist > self.max_range_m:
            return "range"
        el = math.degrees(math.atan2(ARRAY_HEIGHT_M - self.z, dist))
        if el < SECTOR_EL_MIN_DEG or el > SECTOR_EL_MAX_DEG:
            return "elevation"
        bs = (self.x, self.y)
        lo_x, hi_x = min(bs[0], pt[0]), max(bs[0], pt[0])
        lo_y, hi_y = min(bs[1], pt[1]), max(bs[1], pt[1])
        for (bx0, by0, bx1, by1), ring in self.boxes:
            if bx1 < lo_x or bx0 > hi_x or by1 < lo_y or by0 > hi_y:
                continue
            if inside(pt, ring):
                return "building"
            for i in range(len(ring)):
                if segments_cross(bs, pt, ring[i - 1], ring[i]):
                    return "building"
        return None

    def lane_runs(self, shape):
        """Covered intervals [s0, s1] along a lane shape (its own arc length), sampled every
        SAMPLE_STEP_M, and the lane's length."""
        samples = []
        s = 0.0
        for (ax, ay), (bx, by) in zip(shape, shape[1:]):
            seg = math.hypot(bx - ax, by - ay)
            n = max(1, int(math.ceil(seg / SAMPLE_STEP_M)))
            for k in range(n):
                t = k / n
                samples.append((s + t * seg, (ax + t * (bx - ax), ay + t * (by - ay))))
            s += seg
        samples.append((s, shape[-1]))
        runs = []
        start = None
        prev_s = 0.0
        for si, pt in samples:
            ok = self.why_not(pt) is None
            if ok and start is None:
                start = si
            if not ok and start is not None:
                runs.append((start, prev_s))
                start = None
            prev_s = si
        if start is not None:
            runs.append((start, s))
        return runs, s


class Path:
    """A route being built: its lane pieces with their arc lengths along the joined lane, and
    the covered runs along it (readRouteLane's joining: a gap between pieces adds its length)."""

    def __init__(self):
        self.edges = []
        self.pieces = []  # (lane id, internal, s_begin, s_end)
        self.length = 0.0
        self.last_point = None
        self.open_run = None  # start s of the covered run reaching the current end
        self.closed_runs = []


def extend(path, net, cover, lane_ids, new_edge):
    p = Path()
    p.edges = path.edges + [new_edge] if new_edge is not None else list(path.edges)
    p.pieces = list(path.pieces)
    p.length = path.length
    p.last_point = path.last_point
    p.open_run = path.open_run
    p.closed_runs = []  # only the runs closed by this extension; older ones were evaluated
    for lid in lane_ids:
        lane = net.lanes[lid]
        first = lane["shape"][0]
        if p.last_point is not None:
            gap = math.hypot(first[0] - p.last_point[0], first[1] - p.last_point[1])
            if gap >= 1e-3:
                p.length += gap
        s0 = p.length
        runs, length = cover.runs[lid]
        for a, b in runs:
            if a <= 1e-9 and p.open_run is not None:
                start = p.open_run  # the run goes on across the joint
            else:
                if p.open_run is not None:
                    p.closed_runs.append((p.open_run, s0))
                start = s0 + a
            p.open_run = None
            if b >= length - 1e-9:
                p.open_run = start
            else:
                p.closed_runs.append((start, s0 + b))
        if not runs and p.open_run is not None:
            p.closed_runs.append((p.open_run, s0))
            p.open_run = None
        p.length = s0 + length
        p.last_point = lane["shape"][-1]
        p.pieces.append((lid, lane["internal"], s0, p.length))
    return p


def window(path, run):
    """The drive inside covered run `run` of `path`: (start s, end s), the start on a route
    edge (SUMO inserts the ego there) with its body on the lane, the end before the route's
    end; None when shorter than MIN_DRIVE_M."""
    a, b = run
    a = max(a, 0.5 * EGO_LENGTH_M + START_MARGIN_M)
    for lid, internal, s0, s1 in path.pieces:
        if internal and s0 <= a < s1:
            a = s1 + START_MARGIN_M
    b = min(b, path.length - END_MARGIN_M)
    if b - a < MIN_DRIVE_M:
        return None
    return (a, b)


def evaluate(path, best):
    runs = list(path.closed_runs)
    if path.open_run is not None:
        runs.append((path.open_run, path.length))
    for run in runs:
        w = window(path, run)
        if w is None:
            continue
        key = (-(w[1] - w[0]), len(path.edges), path.edges)
        if best[0] is None or key < best[0][0]:
            best[0] = (key, path, w)


def search(net, cover):
    best = [None]
    budget = [SEARCH_BUDGET]
    starts = []
    for edge in sorted(net.normal_edges):
        for lid in net.normal_edges[edge]:
            if net.lanes[lid]["passenger"] and cover.runs[lid][0]:
                starts.append((edge, lid))

    def dfs(path, last_lane):
        budget[0] -= 1
        evaluate(path, best)
        if path.open_run is None or budget[0] <= 0 or len(path.edges) >= 64:
            return
        for to in net.successors(last_lane):
            if to in path.edges or not net.drivable(to):
                continue
            lane_ids = net.follow(last_lane, to)
            if lane_ids is None or not net.lanes[lane_ids[-1]]["passenger"]:
                continue
            dfs(extend(path, net, cover, lane_ids, to), lane_ids[-1])

    for edge, lid in starts:
        dfs(extend(Path(), net, cover, [lid], edge), lid)
    return best[0], budget[0] <= 0


def given_route(net, cover, route):
    for e in route:
        if e in net.internal_edges:
            raise InputError(f"--route: edge '{e}' is a junction's internal edge; "
                             "list the normal edges only")
        if e not in net.normal_edges:
            raise InputError(f"--route: no edge '{e}' in the net made from {net.source} (its "
                             f"{len(net.normal_edges)} edges: {edge_list(net)}; sumo-gui -c "
                             "OUT_DIR/map.sumocfg of a scenario made without --route shows them)")
        if not net.drivable(e):
            raise InputError(f"--route: edge '{e}' has no lane a car may use")
    if len(set(route)) != len(route):
        raise InputError("--route: an edge appears twice; give each edge once")
    best = [None]
    why = None
    for lid in net.normal_edges[route[0]]:
        if not net.lanes[lid]["passenger"]:
            continue
        path = extend(Path(), net, cover, [lid], route[0])
        last = lid
        for prev, to in zip(route, route[1:]):
            lane_ids = net.follow(last, to)
            if lane_ids is None:
                why = why or (f"--route: no connection from lane {net.lanes[last]['index']} of "
                              f"edge '{prev}' to edge '{to}' (the edges that follow "
                              f"'{prev}': {', '.join(net.successors(last)) or 'none'})")
                path = None
                break
            path = extend(path, net, cover, lane_ids, to)
            last = lane_ids[-1]
        if path is None:
            continue
        # Every run of the route, not only the ones that closed in the last extension.
        for run in all_runs(net, cover, path):
            w = window(path, run)
            if w is not None and (best[0] is None or w[1] - w[0] > best[0][2][1] - best[0][2][0]):
                best[0] = (None, path, w)
    if best[0] is None:
        if why:
            raise InputError(why)
        raise InputError(f"--route {','.join(route)}: no {MIN_DRIVE_M:.0f} m of its lanes is in "
                         f"the BS's sector ({sector_text(cover)}); choose a route in front of "
                         "the BS or move the BS (--bs)")
    return best[0]


def all_runs(net, cover, path):
    runs = []
    start = None
    for lid, _, s0, s1 in path.pieces:
        lane_runs, length = cover.runs[lid]
        for a, b in lane_runs:
            if not (a <= 1e-9 and start is not None):
                if start is not None:
                    runs.append((start, s0))
                start = s0 + a
            if b < length - 1e-9:
                runs.append((start, s0 + b))
                start = None
        if not lane_runs and start is not None:
            runs.append((start, s0))
            start = None
    if start is not None:
        runs.append((start, path.length))
    return runs


def sector_text(cover):
    return (f"azimuth within {SECTOR_AZ_MAX_DEG:g} deg of the boresight, elevation in "
            f"[{SECTOR_EL_MIN_DEG:g}, {SECTOR_EL_MAX_DEG:g}] deg at the {ARRAY_HEIGHT_M:g} m "
            f"roof arrays, within {cover.max_range_m:g} m of the BS"
            + (", no building footprint in between" if cover.footprints else ""))


def edge_list(net, n=12):
    ids = sorted(net.normal_edges)
    return ", ".join(ids[:n]) + (", ..." if len(ids) > n else "")


def parse_bs(text):
    parts = text.split(",")
    msg = (f"--bs '{text}': expected X,Y,Z,AZ_DEG, four numbers: X, Y in the net's metres, "
           "Z in [0.1, 500] m, AZ_DEG in [-180, 180] (CCW from +x)")
    if len(parts) != 4:
        raise InputError(msg)
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        raise InputError(msg)
    if not all(math.isfinite(v) for v in vals):
        raise InputError(msg)
    if not 0.1 <= vals[2] <= 500:
        raise InputError(f"--bs: Z = {parts[2]} m: allowed [0.1, 500] m")
    if not -180 <= vals[3] <= 180:
        raise InputError(f"--bs: AZ_DEG = {parts[3]}: allowed [-180, 180] deg (CCW from +x)")
    return vals


def fmt(v):
    return f"{v:.2f}".rstrip("0").rstrip(".")


def comment(text):
    """`text` as ini comment lines of at most 100 characters."""
    return "\n".join("# " + line for line in textwrap.wrap(text, 98, break_on_hyphens=False))


def write_ini(path_out, args, bs, net, cover, route, lane_index, start_s, drive_m, speed_kmh,
              duration_s):
    x, y, z, az = bs
    map_name = os.path.abspath(args.map) if args.map else "(not given)"
    given = [f"--bs-lonlat {args.bs_lonlat} (--bs {args.bs})" if args.bs_lonlat
             else f"--bs {args.bs}"]
    if args.route:
        given.append(f"--route {args.route}")
    if args.no_los_check:
        given.append("--no-los-check")
    given.append(f"--max-range-m {args.max_range_m:g}")
    choice = "given with --route" if args.route else "chosen: the longest"
    header = "\n".join([
        "# A scenario made from an OpenStreetMap file by scripts/osm_scenario.sh:",
        f"#   map: {map_name}",
        f"#   {' '.join(given)}",
        comment("map.net.xml (netconvert) and map.poly.xml (polyconvert --all-attributes: every "
                "OSM tag kept; cosim's loader reads the heights, storeys and materials, "
                "channel/raytrace/BuildingTags.h)."),
        comment(f"The ego drives {drive_m:.1f} m of its route inside the BS's sector ({choice}): "
                f"{sector_text(cover)}."),
        "# Run: cosim run --config default.ini --out DIR. Other keys as "
        "scenarios/crossroads/default.ini.",
        "# Every key not given here has cosim's default (cosim run --help-config).",
    ])
    route_comment = comment("; ".join(f"{e}: {net.labels.get(e, '')}" for e in route))
    cross = cross_routes(net, route)
    cross_comment = comment(
        "Traffic along the ego's route and, at the same density per lane, on "
        f"{len(cross)} routes from the other roads into the junctions the route passes, onto "
        "each road their lanes lead to (traffic.cross_routes; empty: none).")
    text = header + f"""

[scenario]
net_file = map.net.xml
buildings_file = map.poly.xml
edge_id = {route[0]}
{route_comment}
route = {','.join(route)}
# A footprint without height, building:height or building:levels is this high (warned).
building_default_height_m = {fmt(args.default_height_m)}

[run]
# {duration_s:g} s at {fmt(speed_kmh)} km/h: {speed_kmh / 3.6 * duration_s:.1f} m from the start, in the sector.
duration_s = {duration_s:g}
dt_s = 0.01
warmup_s = 1.0
seed = 1

[sumo]
backend = libsumo
binary = sumo

[traffic]
density_veh_per_km_per_lane = 50
truck_share = 0.2
lane_changes = false
{cross_comment}
cross_routes = {', '.join(cross)}

[ego]
lane = {lane_index}
# {start_s:.1f} m along the route's lane (where the sector begins).
start_s_m = {start_s:.1f}
speed_kmh = {fmt(speed_kmh)}

[driver]
lookahead_s = 0.5
gain_Ke = 2
lead_Te_s = 0.2
steer_rate_mean_radps = 1.3
steer_rate_sd_radps = 0.17

[bs]
x_m = {fmt(x)}
y_m = {fmt(y)}
z_m = {fmt(z)}
boresight_az_deg = {fmt(az)}
sector_az_max_deg = {SECTOR_AZ_MAX_DEG:g}
sector_el_min_deg = {SECTOR_EL_MIN_DEG:g}
sector_el_max_deg = {SECTOR_EL_MAX_DEG:g}

[ego_arrays]
height_m = {ARRAY_HEIGHT_M:g}

[raytrace]
diffuse = true
diffraction = true
diffuse_max_paths = 12
diffraction_max_paths = 12
ego_body = true
ego_pattern = 3gpp38901_on_body

[radio]
acquisition_timing = detected
acquisition_false_alarm_probability = 1e-3

[tracker]
enabled = true
# No nets: the shipped VO-ChAT and VP-ChAT were trained on the canyon's road and BS (as the
# crossroads scenario); the AoAs are compensated with the map's lane direction.
orientation = none
vochat_model =
vpchat_model =
ukf = true

[odometry]
enabled = true
speed_sd_mps = 0.1
gyroscope = true
gyro_sd_radps = 0.01
"""
    with open(path_out, "w") as f:
        f.write(text)


def write_sumocfg(path_out):
    with open(path_out, "w") as f:
        f.write("""<?xml version="1.0" encoding="UTF-8"?>
<!-- View the map in sumo-gui: `sumo-gui -c map.sumocfg` (paths relative to this file). -->
<configuration>
    <input>
        <net-file value="map.net.xml"/>
        <additional-files value="map.poly.xml"/>
    </input>
    <report>
        <xml-validation value="never"/>
        <xml-validation.net value="never"/>
        <no-step-log value="true"/>
    </report>
</configuration>
""")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--net", required=True)
    ap.add_argument("--poly", required=True)
    ap.add_argument("--bs", required=True)
    ap.add_argument("--out-dir", required=True)
    ap.add_argument("--route", default="")
    ap.add_argument("--speed-kmh", type=float, default=None)
    ap.add_argument("--default-height-m", type=float, default=10.0)
    ap.add_argument("--no-los-check", action="store_true")
    ap.add_argument("--max-range-m", type=float, default=DEFAULT_MAX_RANGE_M)
    ap.add_argument("--map", default="")
    ap.add_argument("--bs-lonlat", default="")  # as given, for the ini's comment
    args = ap.parse_args()
    try:
        bs = parse_bs(args.bs)
        net = Net(args.net, args.map or args.net)
        if not any(net.drivable(e) for e in net.normal_edges):
            raise InputError(f"{args.map or args.net}: no road a car may drive on (netconvert "
                             "kept no edge that allows passenger cars)")
        footprints = read_footprints(args.poly)
        if not args.no_los_check:
            for fid, ring in footprints:
                if inside((bs[0], bs[1]), ring):
                    raise InputError(f"--bs {args.bs}: the BS stands inside building '{fid}' (its "
                                     f"OSM way) of {net.source}; place it outside every "
                                     "footprint (on a corner, beside a wall), or pass "
                                     "--no-los-check")
        cover = Coverage(bs, footprints, not args.no_los_check, args.max_range_m)
        cover.runs = {lid: cover.lane_runs(l["shape"]) for lid, l in net.lanes.items()}
        b = net.bounds
        frame = (f"the net's lanes span x [{b[0]:.1f}, {b[2]:.1f}] m, y [{b[1]:.1f}, {b[3]:.1f}] m"
                 if b else "the net has no lanes")
        if args.route:
            route = [e.strip() for e in args.route.split(",")]
            if any(not e for e in route):
                raise InputError(f"--route '{args.route}': expected EDGE,EDGE,... with no empty "
                                 "name")
            _, path, w = given_route(net, cover, route)
            truncated = False
        else:
            found, truncated = search(net, cover)
            if found is None:
                raise InputError(
                    f"--bs {args.bs}: no route in the BS's sector: no lane of the net made from "
                    f"{net.source} keeps {MIN_DRIVE_M:.0f} m in it ({sector_text(cover)}; "
                    f"{frame}); move or turn the BS, or give --route")
            _, path, w = found
        start_s, end_s = w
        drive_m = end_s - start_s
        limit_kmh = min(net.lanes[lid]["speed"] for lid, internal, s0, s1 in path.pieces
                        if not internal and s1 > start_s and s0 < end_s) * 3.6
        speed_kmh = args.speed_kmh if args.speed_kmh else min(DEFAULT_SPEED_KMH, limit_kmh)
        speed_kmh = math.floor(speed_kmh * 10) / 10
        if not 1 <= speed_kmh <= 200:
            raise InputError(f"--speed-kmh {speed_kmh:g}: allowed [1, 200] km/h")
        # The ego never drives faster than speed_kmh (cosim's target is min(desired, allowed)).
        duration_s = math.floor(drive_m / (speed_kmh / 3.6) * 10) / 10
        if duration_s < 1.0:
            raise InputError(f"the drive in the sector is {drive_m:.1f} m: under 1 s at "
                             f"{speed_kmh:g} km/h; lower --speed-kmh or choose another route")
        lane_index = net.lanes[path.pieces[0][0]]["index"]
        write_ini(os.path.join(args.out_dir, "default.ini"), args, bs, net, cover, path.edges,
                  lane_index, start_s, drive_m, speed_kmh, duration_s)
        write_sumocfg(os.path.join(args.out_dir, "map.sumocfg"))
        print(f"route: {','.join(path.edges)} (lane {lane_index}, {path.length:.1f} m); drive "
              f"{start_s:.1f}..{end_s:.1f} m in the sector ({drive_m:.1f} m), {duration_s:g} s at "
              f"{speed_kmh:g} km/h; {frame}"
              + ("; the search stopped at its budget of routes" if truncated else ""))
        return 0
    except InputError as e:
        print(f"osm_scenario: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
