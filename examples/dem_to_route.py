"""dem_to_route.py: a GeoTIFF DEM -> traversability maps -> an optimal route
-> the GIS files, with the libtrav Python package (numpy in, numpy out).
Run by `make test` (tests/cli/test_examples.sh).

    PYTHONPATH=python python examples/dem_to_route.py DEM.tif WEIGHTS.trvw X0,Y0 X1,Y1 OUTDIR

Prints what dem_to_route.c prints (the same route, point for point), and
writes OUTDIR/maps.tif (the maps, as trav sweep writes them) and
OUTDIR/route.geojson (the route, with the properties trav plan writes)."""
import json
import os
import sys

import numpy as np

import libtrav


def main(argv):
    if len(argv) != 6:
        print(__doc__, file=sys.stderr)
        return 2
    dem, weights, a, b, out = argv[1:]
    start, goal = (tuple(float(v) for v in s.split(",")) for s in (a, b))
    hm = libtrav.HeightMap.from_rasterio(dem)           # the DEM checks trav runs, then band 1
    with libtrav.Network(weights) as net:
        maps = libtrav.sweep(hm, net, speeds=1.3, headings=8, spacing=1.0)
    ny, nx = maps.shape
    print(f"maps: {ny} x {nx} points x 8 headings in {maps.stats['seconds']:.2f} s")
    L = maps.L[0]                                       # (8 headings, ny, nx) at 1.3 m/s
    inside = np.isfinite(L).all(axis=0)                 # points with a patch in every heading
    good = (L >= 0.8).all(axis=0) & inside
    print(f"ground with L >= 0.8 in every heading: {100 * good.sum() / inside.sum():.0f} % "
          f"of {inside.sum()} points")
    path = libtrav.plan(maps, start, goal, cost="paper")
    s = path.stats
    print(f"route: {len(path.xy)} points, {s['length_m']:.1f} m, energy {s['energy_J'] / 1e3:.0f} kJ, "
          f"time {s['time_s']:.0f} s, min L {s['min_L']:.2f}")
    for x, y in path.xy:
        print(f"{x:.2f},{y:.2f}")
    os.makedirs(out, exist_ok=True)
    maps.to_rasterio(os.path.join(out, "maps.tif"))
    route = os.path.join(out, "route.geojson")
    fc = {"type": "FeatureCollection", "features": [path.to_geojson()]}
    if maps.crs:
        fc["crs"] = {"type": "name", "properties": {"name": maps.crs}}
    with open(route + ".tmp", "w") as f:                # written whole, then renamed
        json.dump(fc, f)
    os.replace(route + ".tmp", route)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
