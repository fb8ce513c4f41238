#!/usr/bin/env python3
"""The climb_hidden_sand site (issue 19): a DTM and a prior material map, written as GeoTIFF with
gdal_translate (gdal-bin, a `make deps` package). The files beside this script are its output;
re-run it after changing a number here:

  python3 sim/scenarios/maps/make_climb_site.py sim/scenarios/maps

Geometry (map frame: x east, y north, metres from the south-west corner, 0.5 m cells):
  - level ground for y < RAMP_Y0, a climb of GRADE up to y = RAMP_Y1 (cosine-blended ends, so the
    foot and the crest are no steps), a plateau beyond; the goal is on the plateau;
  - a strip STRIP_X0..STRIP_X1 wide from STRIP_Y0 to STRIP_Y1, straight up the climb; the line
    start -> goal of the scenario (x = 17.5 m) runs up it 1.5 m inside its west edge. The prior map (what orbital imagery would say) calls the strip paved, a smooth
    lane, and the ground around it gravel. In the simulator (the scenario's patch) the strip is soft
    sand; the ground around it is the gravel the map says.
Why this site: in this simulator level sand costs motor energy but almost no time (a detour
cannot pay), while a sand climb costs both (README "When the map is wrong": measured slip 9 % at
grade 0.1 and 18 % at 0.2 on sand; 2026-12-23, polibot-sim-probe straight up this site at 0.4
m/s, y 38-82 m: sand 0.338 m/s and 23.2 A*s of duty x current per metre, gravel 0.364 m/s and
19.0). The strip is where the prior's best path runs (shortest, and no softer ground by the map),
and a firm way up is right beside it.
"""
import math
import os
import subprocess
import sys
import tempfile

RES = 0.5                    # m per cell
WIDTH, HEIGHT = 40.0, 170.0  # m (x, y)
RAMP_Y0, RAMP_Y1 = 30.0, 110.0
GRADE = 0.2                  # rise / run of the climb
BLEND = 5.0                  # m, cosine blend at the foot and the crest
STRIP_X0, STRIP_X1 = 16.0, 24.0
STRIP_Y0, STRIP_Y1 = 28.0, 116.0
PAVED, GRAVEL = 0, 1


def height(y):
    """Height [m] at northing y: integral of the slope profile (0 -> GRADE -> 0, blended)."""
    def slope(t):
        if t <= RAMP_Y0 - BLEND or t >= RAMP_Y1 + BLEND:
            return 0.0
        if t < RAMP_Y0 + BLEND:
            return GRADE * 0.5 * (1 - math.cos(math.pi * (t - RAMP_Y0 + BLEND) / (2 * BLEND)))
        if t > RAMP_Y1 - BLEND:
            return GRADE * 0.5 * (1 + math.cos(math.pi * (t - RAMP_Y1 + BLEND) / (2 * BLEND)))
        return GRADE
    n = max(1, int(y / 0.05))
    h = 0.0
    for i in range(n):  # midpoint rule, 5 cm steps
        h += slope((i + 0.5) * y / n) * y / n
    return h


def write_grid(path, rows, cols, value, fmt):
    with open(path, "w") as f:
        f.write(f"ncols {cols}\nnrows {rows}\nxllcorner 0\nyllcorner 0\ncellsize {RES}\n")
        for r in range(rows):  # AAIGrid: first row is the north edge
            y = (rows - 1 - r + 0.5) * RES
            f.write(" ".join(fmt.format(value((c + 0.5) * RES, y)) for c in range(cols)) + "\n")


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    cols, rows = int(WIDTH / RES), int(HEIGHT / RES)
    heights = {}

    def z(x, y):
        if y not in heights:
            heights[y] = height(y)
        return heights[y]

    def material(x, y):
        return PAVED if STRIP_X0 <= x < STRIP_X1 and STRIP_Y0 <= y < STRIP_Y1 else GRAVEL

    with tempfile.TemporaryDirectory() as tmp:
        for name, fn, fmt, ot in (("climb_dtm", z, "{:.4f}", "Float32"),
                                  ("climb_materials", material, "{:d}", "Byte")):
            asc = os.path.join(tmp, name + ".asc")
            write_grid(asc, rows, cols, fn, fmt)
            subprocess.run(["gdal_translate", "-q", "-of", "GTiff", "-ot", ot, "-co",
                            "COMPRESS=DEFLATE", asc, os.path.join(out, name + ".tif")], check=True)
    print(f"wrote {out}/climb_dtm.tif and climb_materials.tif: {cols} x {rows} cells of {RES} m, "
          f"climb {GRADE} from y {RAMP_Y0} to {RAMP_Y1} m (rise {height(HEIGHT):.2f} m)")


if __name__ == "__main__":
    main()
