#!/usr/bin/python3
"""Top view of one ray-traced step of canyon-cosim.

Inputs (as written by cosim/records/TracePlot.cpp, or by hand):
  --buildings  SUMO additional file of building polygons (<poly id shape> + height/material params)
  --vehicles   CSV: id,type,x,y,heading_deg,length,width,height
  --paths      CSV: array,order,delay_s,power_dbm,phase_deg,aod_az_deg,aod_el_deg,aoa_az_deg,
               aoa_el_deg,interactions   (interactions: [mechanism>]kind[:id[label]]@(x;y;z)|...,
               mechanism diffuse or diffraction; none = a specular reflection)
  --meta       JSON: {"bs": {x,y,z,boresight_deg}, "ego": {x,y,heading_deg,length,width},
               "arrays": [{name,x,y,z,boresight_deg}],
               "lanes": [{id,width,internal,points: [[x,y],...]}],
               "title": str}   (lanes and title optional)
  --out        PNG to write
Buildings are filled, the road and lanes drawn, vehicles as rotated rectangles, the BS and the
ego's arrays marked, and every path drawn as a polyline coloured by its power (colour bar);
LOS paths are highlighted, and the path kinds drawn in distinct styles (legend): specular
(solid, round markers), diffracted (dashed, triangles at the edge point), diffuse (dotted,
squares at the tile). Needs matplotlib (and its numpy) only.
"""
import argparse
import csv
import json
import math
import sys
import xml.etree.ElementTree as ET

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib import cm, colors  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

MATERIAL_COLOURS = {
    "concrete": "#bdb5a6",
    "glass": "#8cb4d2",
    "metal": "#7f7f7f",
    "brick": "#b5654d",
    "wood": "#a07845",
    "plasterboard": "#d8d0c0",
}


def read_buildings(path):
    out = []
    root = ET.parse(path).getroot()
    for poly in root.iter("poly"):
        pts = []
        for token in poly.get("shape", "").split():
            parts = token.split(",")
            pts.append((float(parts[0]), float(parts[1])))
        params = {p.get("key"): p.get("value") for p in poly.iter("param")}
        out.append({"id": poly.get("id", ""), "points": pts,
                    "height": float(params.get("height", "nan")),
                    "material": params.get("material", "concrete")})
    return out


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def parse_interactions(text):
    """[(x, y, z, mechanism)], mechanism 'reflection' (no prefix), 'diffraction' or 'diffuse'."""
    pts = []
    if not text:
        return pts
    for item in text.split("|"):
        at = item.rfind("@(")
        coords = item[at + 2:-1].split(";")
        head = item[:at]
        mechanism = head.split(">", 1)[0] if ">" in head else "reflection"
        pts.append((float(coords[0]), float(coords[1]), float(coords[2]), mechanism))
    return pts


def path_kind(points):
    """The kind a path is drawn as: diffuse if any tile, else diffraction, else specular."""
    mechanisms = {p[3] for p in points}
    if "diffuse" in mechanisms:
        return "diffuse"
    if "diffraction" in mechanisms:
        return "diffraction"
    return "specular"


KIND_STYLES = {  # linestyle, linewidth, alpha, marker, legend label
    "specular": ("-", 1.0, 0.85, "o", "specular reflection"),
    "diffraction": ("--", 1.2, 0.9, "^", "edge diffraction"),
    "diffuse": (":", 0.9, 0.7, "s", "diffuse scattering"),
}


def box_corners(x, y, heading_deg, length, width):
    h = math.radians(heading_deg)
    c, s = math.cos(h), math.sin(h)
    out = []
    for lx, ly in ((0.5, 0.5), (-0.5, 0.5), (-0.5, -0.5), (0.5, -0.5)):
        px, py = lx * length, ly * width
        out.append((x + c * px - s * py, y + s * px + c * py))
    return out


def offset_line(points, d):
    """The polyline `points` moved sideways by d (left of the direction of travel > 0), with
    the normals averaged at the vertices; None for fewer than two distinct points."""
    p = np.asarray(points, dtype=float)
    if len(p) < 2:
        return None
    t = np.diff(p, axis=0)
    n = np.linalg.norm(t, axis=1)
    if not np.all(n > 0):
        keep = np.concatenate([[True], n > 0])
        p = p[keep]
        if len(p) < 2:
            return None
        t = np.diff(p, axis=0)
        n = np.linalg.norm(t, axis=1)
    t = t / n[:, None]
    normal_seg = np.stack([-t[:, 1], t[:, 0]], axis=1)
    normal = np.vstack([normal_seg[:1], normal_seg[:-1] + normal_seg[1:], normal_seg[-1:]])
    normal /= np.linalg.norm(normal, axis=1)[:, None]
    return p + d * normal


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--buildings", required=True)
    ap.add_argument("--vehicles", required=True)
    ap.add_argument("--paths", required=True)
    ap.add_argument("--meta", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--full", action="store_true",
                    help="show the whole scene (default: zoom to the paths, BS and arrays)")
    ap.add_argument("--margin", type=float, default=15.0, help="zoom margin, m")
    ap.add_argument("--xlim", type=float, nargs=2, default=None)
    ap.add_argument("--ylim", type=float, nargs=2, default=None)
    ap.add_argument("--dpi", type=int, default=150)
    args = ap.parse_args(argv)

    buildings = read_buildings(args.buildings)
    vehicles = read_csv(args.vehicles)
    paths = read_csv(args.paths)
    with open(args.meta) as f:
        meta = json.load(f)

    fig, ax = plt.subplots(figsize=(12, 9))
    ax.set_aspect("equal")

    # Road and lanes: each lane a band of its width along its centreline (any shape: curves,
    # junctions), the edges' lanes with their borders, the junctions' internal lanes plain.
    for lane in meta.get("lanes", []):
        left = offset_line(lane["points"], 0.5 * lane["width"])
        right = offset_line(lane["points"], -0.5 * lane["width"])
        if left is None or right is None:
            continue
        ax.add_patch(Polygon(np.vstack([left, right[::-1]]), closed=True, facecolor="#e6e6e6",
                             edgecolor="none", zorder=0))
        if not lane.get("internal"):
            for border in (left, right):
                ax.plot(border[:, 0], border[:, 1], color="white", linestyle=(0, (6, 6)),
                        linewidth=1.0, zorder=1)

    # Buildings.
    for b in buildings:
        colour = MATERIAL_COLOURS.get(b["material"], "#c8c8c8")
        ax.add_patch(Polygon(b["points"], closed=True, facecolor=colour, edgecolor="#555555",
                             linewidth=0.8, zorder=2))
        cx = sum(p[0] for p in b["points"]) / len(b["points"])
        cy = sum(p[1] for p in b["points"]) / len(b["points"])
        ax.text(cx, cy, "%s\n%g m" % (b["id"], b["height"]), ha="center", va="center",
                fontsize=7, color="#333333", zorder=3, clip_on=True)

    # Vehicles.
    for v in vehicles:
        corners = box_corners(float(v["x"]), float(v["y"]), float(v["heading_deg"]),
                              float(v["length"]), float(v["width"]))
        truck = v["type"].startswith("truck")
        ax.add_patch(Polygon(corners, closed=True, facecolor="#f0a040" if truck else "#6a8fd0",
                             edgecolor="#333333", linewidth=0.5, zorder=4))
    ego = meta["ego"]
    ax.add_patch(Polygon(box_corners(ego["x"], ego["y"], ego["heading_deg"], ego["length"],
                                     ego["width"]), closed=True, facecolor="#e04040",
                         edgecolor="black", linewidth=0.8, zorder=5, label="ego"))

    # Paths, weakest first so the strong ones are on top.
    bs = meta["bs"]
    arrays = meta["arrays"]
    rows = sorted(paths, key=lambda r: float(r["power_dbm"]))
    powers = [float(r["power_dbm"]) for r in rows if math.isfinite(float(r["power_dbm"]))]
    norm = colors.Normalize(vmin=min(powers) if powers else -150.0,
                            vmax=max(powers) if powers else -50.0)
    cmap = plt.get_cmap("viridis")
    los_drawn = False
    kinds_drawn = set()
    extent_x = [bs["x"]] + [a["x"] for a in arrays]
    extent_y = [bs["y"]] + [a["y"] for a in arrays]
    for r in rows:
        a = arrays[int(r["array"])]
        inter = parse_interactions(r["interactions"])
        kind = path_kind(inter)
        pts = [(bs["x"], bs["y"])] + [(p[0], p[1]) for p in inter]
        pts.append((a["x"], a["y"]))
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        extent_x += xs
        extent_y += ys
        power = float(r["power_dbm"])
        colour = cmap(norm(power)) if math.isfinite(power) else "#999999"
        if int(r["order"]) == 0:
            ax.plot(xs, ys, color="red", linewidth=3.2, zorder=6,
                    label=None if los_drawn else "LOS")
            ax.plot(xs, ys, color=colour, linewidth=1.6, zorder=7)
            los_drawn = True
        else:
            style, width, alpha, marker, _ = KIND_STYLES[kind]
            ax.plot(xs, ys, color=colour, linestyle=style, linewidth=width, alpha=alpha, zorder=6)
            ax.scatter(xs[1:-1], ys[1:-1], s=10 if marker != "o" else 6, marker=marker,
                       color=colour, zorder=7)
            kinds_drawn.add(kind)
    # Legend entries of the kinds present (grey: the colour is the power).
    for kind in ("specular", "diffraction", "diffuse"):
        if kind in kinds_drawn:
            style, width, _, marker, label = KIND_STYLES[kind]
            ax.plot([], [], color="#555555", linestyle=style, linewidth=width + 0.4,
                    marker=marker, markersize=4, label=label)

    # BS and arrays, with their boresights.
    ax.scatter([bs["x"]], [bs["y"]], marker="*", s=220, color="black", zorder=8, label="BS")
    b = math.radians(bs.get("boresight_deg", 90.0))
    ax.annotate("", xy=(bs["x"] + 6 * math.cos(b), bs["y"] + 6 * math.sin(b)),
                xytext=(bs["x"], bs["y"]), arrowprops=dict(arrowstyle="->", color="black"),
                zorder=8)
    for a in arrays:
        ax.scatter([a["x"]], [a["y"]], marker="s", s=18, color="yellow", edgecolor="black",
                   zorder=9)
        d = math.radians(a["boresight_deg"])
        ax.plot([a["x"], a["x"] + 1.5 * math.cos(d)], [a["y"], a["y"] + 1.5 * math.sin(d)],
                color="black", linewidth=0.8, zorder=9)

    sm = cm.ScalarMappable(norm=norm, cmap=cmap)
    sm.set_array([])
    fig.colorbar(sm, ax=ax, fraction=0.035, pad=0.02, label="path power (dBm)")
    if args.xlim:
        ax.set_xlim(*args.xlim)
    if args.ylim:
        ax.set_ylim(*args.ylim)
    if not args.xlim and not args.ylim:
        if args.full:
            ax.autoscale_view()
        else:
            ax.set_xlim(min(extent_x) - args.margin, max(extent_x) + args.margin)
            ax.set_ylim(min(extent_y) - args.margin, max(extent_y) + args.margin)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(meta.get("title") or "traced paths: %d" % len(paths))
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(args.out, dpi=args.dpi)
    return 0


if __name__ == "__main__":
    sys.exit(main())
