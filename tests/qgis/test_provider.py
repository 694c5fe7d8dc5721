#!/usr/bin/python3
"""Headless test of the QGIS Processing provider (qgis/libtrav_processing, issue 23).

Runs with Debian's PyQGIS (python3-qgis, the system /usr/bin/python3; `make
test-qgis`), QT_QPA_PLATFORM=offscreen: starts QgsApplication and Processing,
registers the provider the way the plugin does, and runs every algorithm on
tests/data/real/hawaii_w05.tif with the small golden network: outputs exist,
open as layers with the right CRS and band count, load into the project with
their styles (as the Processing dialog does), trav's own message reaches the
QgsProcessingException of a bad input, and a cancelled sweep stops within
seconds and leaves no output.  Prints one line per check and exits non-zero on
a failure.
"""

import glob
import os
import shutil
import sys
import tempfile
import threading
import time

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TMP = tempfile.mkdtemp(prefix="trav-qgis-")
# a settings folder of our own: nothing read from or written to the user's QGIS profile
os.environ["XDG_CONFIG_HOME"] = os.path.join(TMP, "config")
os.environ.setdefault("XDG_RUNTIME_DIR", TMP)
os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")
os.environ.pop("TRAV_EXECUTABLE", None)
# the trav under test (make test-qgis passes its build's, e.g. build-core/trav in CI); the
# lookup of the repository's bin/trav is checked where that exists
UNDER_TEST = os.environ.pop("TRAV_UNDER_TEST", "") or os.path.join(REPO, "bin", "trav")
sys.path[:0] = [os.path.join(REPO, "qgis"), "/usr/share/qgis/python/plugins"]

from qgis.core import (Qgis, QgsApplication, QgsCoordinateReferenceSystem,  # noqa: E402
                       QgsCoordinateTransform, QgsPointXY, QgsProcessingContext,
                       QgsProcessingException, QgsProcessingFeedback, QgsProject,
                       QgsRasterLayer, QgsSettings, QgsVectorLayer, QgsWkbTypes)

app = QgsApplication([], False)
app.setPrefixPath("/usr", True)
app.initQgis()

import processing  # noqa: E402
from processing.core.Processing import Processing  # noqa: E402
from osgeo import gdal  # noqa: E402

Processing.initialize()
gdal.SetConfigOption("GDAL_PAM_ENABLED", "NO")  # no .aux.xml statistics beside the rasters it opens
from libtrav_processing import classFactory  # noqa: E402
from libtrav_processing import trav_runner  # noqa: E402

plugin = classFactory(None)
plugin.initProcessing()

# a copy: QGIS writes its statistics beside a raster it opens (.aux.xml)
DEM = os.path.join(TMP, "hawaii_w05.tif")
shutil.copy(os.path.join(REPO, "tests/data/real/hawaii_w05.tif"), DEM)
W = os.path.join(REPO, "tests/data/cnn/golden.trvw")
UTM5N = QgsCoordinateReferenceSystem("EPSG:32605")
failed = []
n_ok = 0


def check(what, cond, detail=""):
    global n_ok
    if cond:
        n_ok += 1
        print("ok   " + what)
    else:
        failed.append(what)
        print("FAIL " + what + (": " + str(detail) if detail else ""))
    sys.stdout.flush()


class Feedback(QgsProcessingFeedback):
    """Records what an algorithm reports."""

    def __init__(self):
        super().__init__()
        self.progress, self.info, self.errors, self.commands = [], [], [], []
        self.progressChanged.connect(self.progress.append)

    def pushInfo(self, s):  # noqa: N802
        self.info.append(s)

    def pushCommandInfo(self, s):  # noqa: N802
        self.commands.append(s)

    def reportError(self, s, fatalError=False):  # noqa: N802, N803
        self.errors.append(s)


def context():
    c = QgsProcessingContext()
    c.setProject(QgsProject.instance())
    return c


def run(alg, params, load=False):
    """processing.run with a fresh feedback; with load, the results are loaded
    into the project as the Processing dialog does (styles included).
    Returns (results, feedback, exception)."""
    fb, ctx = Feedback(), context()
    try:
        if load:  # as the dialog: destinations marked for loading, loaded with their styles at the end
            res = processing.runAndLoadResults(alg, params, feedback=fb, context=ctx)
        else:
            res = processing.run(alg, params, feedback=fb, context=ctx)
    except QgsProcessingException as e:
        return None, fb, e
    return res, fb, None


def project_layer(path):
    for lay in QgsProject.instance().mapLayers().values():
        if os.path.realpath(lay.source().split("|")[0]) == os.path.realpath(path):
            return lay
    return None


def png_magic(path):
    with open(path, "rb") as f:
        return f.read(8) == b"\x89PNG\r\n\x1a\n"


def leftovers(d):
    return sorted(os.path.basename(p) for p in glob.glob(os.path.join(d, "*.tmp.*")))


try:
    print("QGIS", Qgis.QGIS_VERSION)
    # -- the provider
    reg = QgsApplication.processingRegistry()
    prov = reg.providerById("libtrav")
    check("provider registered", prov is not None)
    ids = sorted(a.id() for a in prov.algorithms()) if prov else []
    check("four algorithms", ids == ["libtrav:mapssummary", "libtrav:planroute", "libtrav:render", "libtrav:sweep"],
          ids)
    # -- finding trav
    if os.access(os.path.join(REPO, "bin", "trav"), os.X_OK):
        check("trav found as the repository's bin/trav",
              trav_runner.trav_executable() == os.path.join(REPO, "bin", "trav"), trav_runner.trav_executable())
    else:
        print("skip the lookup of bin/trav: this checkout has none (testing", UNDER_TEST + ")")
    os.environ["TRAV_EXECUTABLE"] = os.path.join(TMP, "no-such-trav")
    _, _, e = run("libtrav:sweep", {"INPUT": DEM, "WEIGHTS": W, "SPACING": 2, "OUTPUT": os.path.join(TMP, "x.tif")})
    check("a $TRAV_EXECUTABLE that is no program is an error naming it",
          e is not None and "$TRAV_EXECUTABLE" in str(e) and "no-such-trav" in str(e), e)
    os.environ["TRAV_EXECUTABLE"] = UNDER_TEST
    QgsSettings().setValue(trav_runner.SETTING_KEY, os.path.join(TMP, "other-trav"))
    _, _, e = run("libtrav:sweep", {"INPUT": DEM, "WEIGHTS": W, "SPACING": 2, "OUTPUT": os.path.join(TMP, "x.tif")})
    check("the setting wins over $TRAV_EXECUTABLE", e is not None and "other-trav" in str(e), e)
    QgsSettings().remove(trav_runner.SETTING_KEY)
    os.environ["TRAV_EXECUTABLE"] = UNDER_TEST

    # -- Sweep
    maps = os.path.join(TMP, "maps.tif")
    res, fb, e = run("libtrav:sweep", {"INPUT": DEM, "WEIGHTS": W, "SPACING": 2, "SPEEDS": "1.3",
                                       "HEADINGS": 8, "OUTPUT": maps}, load=True)
    check("sweep runs", e is None and res["OUTPUT"] == maps, e)
    lay = QgsRasterLayer(maps, "maps")
    check("sweep: the maps open as a raster layer", lay.isValid())
    check("sweep: on the DEM's CRS (EPSG:32605)", lay.crs() == UTM5N, lay.crs().authid())
    check("sweep: 24 bands (L, E, A x 8 headings)", lay.bandCount() == 24, lay.bandCount())
    ds = gdal.Open(maps)
    check("sweep: band 1 is 'L h=0deg v=1.30'", ds.GetRasterBand(1).GetDescription() == "L h=0deg v=1.30",
          ds.GetRasterBand(1).GetDescription())
    ds = None
    check("sweep: progress forwarded (reaches 100 %)", fb.progress and max(fb.progress) == 100, fb.progress)
    check("sweep: the command line is reported", fb.commands and "sweep --terrain" in fb.commands[0], fb.commands)
    pl = project_layer(maps)
    check("sweep: loaded with the L style", pl is not None and pl.renderer().type() == "singlebandpseudocolor"
          and pl.renderer().band() == 1, pl and pl.renderer().type())
    check("sweep: no temporaries left", not leftovers(TMP), leftovers(TMP))
    # speeds and headings reach trav
    maps2 = os.path.join(TMP, "maps2.tif")
    res, fb, e = run("libtrav:sweep", {"INPUT": DEM, "WEIGHTS": W, "SPACING": 4, "SPEEDS": "0.8, 1.3",
                                       "HEADINGS": 4, "OUTPUT": maps2})
    ds = gdal.Open(maps2) if e is None else None
    check("sweep: 2 speeds x 4 headings -> 24 bands, 'A h=270deg v=1.30' last",
          ds is not None and ds.RasterCount == 24 and ds.GetRasterBand(24).GetDescription() == "A h=270deg v=1.30",
          e or (ds and ds.RasterCount))
    ds = None
    _, _, e = run("libtrav:sweep", {"INPUT": DEM, "WEIGHTS": W, "SPEEDS": "fast", "OUTPUT": maps2})
    check("sweep: bad speeds refused", e is not None and "fast" in str(e), e)

    # -- bad input: trav's message in the exception, no output
    bad_w = os.path.join(TMP, "bad.trvw")
    with open(W, "rb") as f, open(bad_w, "wb") as g:
        g.write(f.read(1000))
    bad_out = os.path.join(TMP, "bad.tif")
    res, fb, e = run("libtrav:sweep", {"INPUT": DEM, "WEIGHTS": bad_w, "SPACING": 2, "OUTPUT": bad_out})
    check("bad weights: QgsProcessingException with trav's message",
          isinstance(e, QgsProcessingException) and "trav sweep failed (exit status 1)" in str(e)
          and "trav: error: " + bad_w + ": truncated: 1000 bytes" in str(e), e)
    check("bad weights: no output", not os.path.exists(bad_out) and not leftovers(TMP), leftovers(TMP))

    # -- Maps summary
    out_dir = os.path.join(TMP, "summary")
    res, fb, e = run("libtrav:mapssummary", {"INPUT": maps, "PREFIX": "site", "OUTPUT_FOLDER": out_dir}, load=True)
    check("summary runs", e is None, e)
    names = ["l_worst", "l_mean", "cost", "class", "energy", "accel"]
    for n in names:
        tif = os.path.join(out_dir, "site_%s.tif" % n)
        lay = QgsRasterLayer(tif, n)
        check("summary %s: one-band layer on EPSG:32605" % n,
              lay.isValid() and lay.bandCount() == 1 and lay.crs() == UTM5N)
        check("summary %s: in the results" % n, res and res.get(n.upper()) == tif, res and res.get(n.upper()))
        pl = project_layer(tif)
        want = "paletted" if n == "class" else "singlebandpseudocolor"
        check("summary %s: loaded with trav's style (%s)" % (n, want),
              pl is not None and pl.renderer().type() == want, pl and pl.renderer().type())
    pl = project_layer(os.path.join(out_dir, "site_class.tif"))
    labels = [c.label for c in pl.renderer().classes()] if pl else []
    check("summary class: the style's labels", any("good" in s.lower() for s in labels), labels)

    # -- Plan route: start in WGS 84 (converted to the maps' CRS), goal in the maps' CRS
    tr = QgsCoordinateTransform(UTM5N, QgsCoordinateReferenceSystem("EPSG:4326"), QgsProject.instance())
    s_ll = tr.transform(QgsPointXY(202312, 2184602))
    route, pts, gpx = (os.path.join(TMP, n) for n in ("route.geojson", "route.gpkg", "route.gpx"))
    params = {"MAPS": maps, "START": "%.9f,%.9f [EPSG:4326]" % (s_ll.x(), s_ll.y()),
              "GOAL": "202348,2184638 [EPSG:32605]", "VEHICLE": os.path.join(REPO, "vehicles/forwarder.ini"),
              "DEM": DEM, "OUTPUT": route, "POINTS": pts, "GPX": gpx}
    res, fb, e = run("libtrav:planroute", params, load=True)
    check("plan runs", e is None, e)
    rl = QgsVectorLayer(route, "route", "ogr")
    check("plan: the route is a line layer on EPSG:32605",
          rl.isValid() and rl.geometryType() == QgsWkbTypes.LineGeometry and rl.crs() == UTM5N,
          rl.isValid() and rl.crs().authid())
    feats = list(rl.getFeatures()) if rl.isValid() else []
    line = feats[0].geometry().asPolyline() if feats else []
    check("plan: starts at the start converted from WGS 84 (within a spacing)",
          line and line[0].distance(QgsPointXY(202312, 2184602)) < 2.0, line[:1])
    check("plan: ends at the goal", line and line[-1].distance(QgsPointXY(202348, 2184638)) < 2.0, line[-1:])
    props = feats[0] if feats else None
    check("plan: the vehicle file's turning radius (heading-aware, 6.73 m)",
          props is not None and props["planner"] == "heading-aware" and abs(props["turn_radius_m"] - 6.728) < 0.01,
          props and props.attributes()[:3])
    pt = QgsVectorLayer(pts + "|layername=route_points", "points", "ogr")
    check("plan: the GeoPackage point layer, one point per vertex, with heights",
          pt.isValid() and pt.geometryType() == QgsWkbTypes.PointGeometry and pt.featureCount() == len(line)
          and pt.crs() == UTM5N and all(1300 < f["z_m"] < 1320 for f in pt.getFeatures()),
          pt.isValid() and pt.featureCount())
    gl = QgsVectorLayer(gpx + "|layername=track_points", "gpx", "ogr")
    check("plan: the GPX track (WGS 84)", gl.isValid() and gl.featureCount() == len(line)
          and gl.crs().authid() == "EPSG:4326", gl.isValid() and gl.featureCount())
    pl, pp = project_layer(route), project_layer(pts)
    check("plan: route and points loaded with their styles",
          pl is not None and pp is not None and pp.renderer().type() == "graduatedSymbol",
          (pl, pp and pp.renderer().type()))
    # planner options reach trav
    res, fb, e = run("libtrav:planroute", {"MAPS": maps, "START": "202312,2184602 [EPSG:32605]",
                                           "GOAL": "202348,2184638 [EPSG:32605]", "COST": 1, "TURN_RADIUS": 4.0,
                                           "ASTAR": True, "OUTPUT": os.path.join(TMP, "r2.geojson")})
    check("plan: cost, turning radius, minimum L, A* passed",
          e is None and fb.commands and all(s in fb.commands[0] for s in
                                            ("--cost locomotion", "--turn-radius 4.0", "--astar")),
          e or fb.commands)
    # the golden test network predicts L = 0 on the way: no route keeps above 0.5
    res, fb, e = run("libtrav:planroute", {"MAPS": maps, "START": "202312,2184602 [EPSG:32605]",
                                           "GOAL": "202348,2184638 [EPSG:32605]", "MIN_L": 0.5,
                                           "OUTPUT": os.path.join(TMP, "r5.geojson")})
    check("plan: a refusal under --min-l (exit 3) with trav's reason",
          e is not None and "exit status 3" in str(e) and "refused: no route" in str(e)
          and "--min-l 0.5" in fb.commands[0], e)
    res, fb, e = run("libtrav:planroute", {"MAPS": maps, "START": "202312,2184602 [EPSG:32605]",
                                           "GOAL": "202348,2184638 [EPSG:32605]", "RISK": 2,
                                           "OUTPUT": os.path.join(TMP, "r3.geojson")})
    check("plan: --risk on maps without std bands: trav's reason in the exception",
          e is not None and "trav: error:" in str(e) and "--uncertainty" in str(e), e)
    bad_route = os.path.join(TMP, "r4.geojson")
    res, fb, e = run("libtrav:planroute", {"MAPS": maps, "START": "100,100 [EPSG:32605]",
                                           "GOAL": "202348,2184638 [EPSG:32605]", "OUTPUT": bad_route})
    check("plan: a start outside the maps: trav's message (the maps' extent)",
          e is not None and "is outside the maps" in str(e) and "trav plan failed" in str(e), e)
    check("plan: no route written then", not os.path.exists(bad_route))

    # -- Render
    png = os.path.join(TMP, "map.png")
    res, fb, e = run("libtrav:render", {"MODE": 0, "RASTER": os.path.join(out_dir, "site_class.tif"),
                                        "DEM": DEM, "PATH": route, "TITLE": "Route", "OUTPUT": png})
    check("render map: a PNG", e is None and png_magic(png), e)
    png3 = os.path.join(TMP, "view.png")
    res, fb, e = run("libtrav:render", {"MODE": 1, "RASTER": maps, "BAND": 1, "DEM": DEM, "PATH": route,
                                        "WIDTH": 320, "HEIGHT": 240, "OUTPUT": png3})
    if e is not None and "OSMesa" in str(e):
        print("skip render 3d: trav built without OSMesa")
    else:
        check("render 3d: a PNG", e is None and png_magic(png3), e)
    _, _, e = run("libtrav:render", {"MODE": 1, "RASTER": maps, "OUTPUT": png3 + "x.png"})
    check("render 3d without a DEM refused", e is not None and "DEM" in str(e), e)

    # -- the dialog's default outputs: temporary files of the formats trav writes
    res, _, e = run("libtrav:sweep", {"INPUT": DEM, "WEIGHTS": W, "SPACING": 2, "OUTPUT": "TEMPORARY_OUTPUT"})
    tmaps = res and res["OUTPUT"]
    check("temporary outputs: sweep -> a .tif", e is None and tmaps.endswith(".tif") and os.path.isfile(tmaps), e)
    res, _, e = run("libtrav:mapssummary", {"INPUT": tmaps, "OUTPUT_FOLDER": "TEMPORARY_OUTPUT"})
    check("temporary outputs: summary -> summary_*.tif in a folder",
          e is None and os.path.isfile(res["CLASS"]) and res["CLASS"].endswith("summary_class.tif"), e)
    res, _, e = run("libtrav:planroute", {"MAPS": tmaps, "START": "202312,2184602 [EPSG:32605]",
                                          "GOAL": "202348,2184638 [EPSG:32605]", "OUTPUT": "TEMPORARY_OUTPUT"})
    check("temporary outputs: plan -> a .geojson",
          e is None and res["OUTPUT"].endswith(".geojson") and os.path.isfile(res["OUTPUT"]), e or res)
    res, _, e = run("libtrav:render", {"RASTER": tmaps, "OUTPUT": "TEMPORARY_OUTPUT"})
    check("temporary outputs: render -> a .png", e is None and png_magic(res["OUTPUT"]), e or res)

    # -- Cancel: a sweep of about 15 s stopped after 2 s
    slow = os.path.join(TMP, "slow.tif")
    fb, ctx = Feedback(), context()
    timer = threading.Timer(2.0, fb.cancel)
    t0 = time.time()
    timer.start()
    try:
        processing.run("libtrav:sweep", {"INPUT": DEM, "WEIGHTS": W, "SPACING": 0.25, "OUTPUT": slow},
                       feedback=fb, context=ctx)
        e = None
    except QgsProcessingException as x:
        e = x
    dt = time.time() - t0
    timer.cancel()
    check("cancel: the run raises 'Cancelled'", e is not None and "Cancelled" in str(e), e)
    check("cancel: trav stopped promptly (%.1f s)" % dt, dt < 8, dt)
    check("cancel: no output, no temporaries", not os.path.exists(slow) and not leftovers(TMP), leftovers(TMP))
finally:
    QgsProject.instance().clear()
    plugin.unload()
    shutil.rmtree(TMP, ignore_errors=True)

print("test_provider: %d checks ok, %d failed%s" % (n_ok, len(failed), "" if not failed else ": " + "; ".join(failed)))
sys.stdout.flush()
# QgsApplication.exitQgis() with PyQGIS objects still referenced crashes
# PyQGIS 3.22 at exit (a segfault after the last line, with Processing
# initialised, also without this plugin: a layer variable is enough); every
# output is checked and the temporaries removed by now, so leave at once
os._exit(1 if failed else 0)
