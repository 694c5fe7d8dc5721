"""Plan route: maps + start and goal -> a route (trav plan)."""

from qgis.core import (QgsProcessing, QgsProcessingException, QgsProcessingParameterBoolean,
                       QgsProcessingParameterDefinition, QgsProcessingParameterEnum,
                       QgsProcessingParameterFile, QgsProcessingParameterFileDestination,
                       QgsProcessingParameterNumber, QgsProcessingParameterPoint,
                       QgsProcessingParameterRasterLayer, QgsProcessingParameterString,
                       QgsProcessingParameterVectorDestination)

from . import trav_runner
from .algbase import TravAlgorithm

COSTS = ["paper", "locomotion", "weighted"]
SPEED_CHANGES = ["step", "free", "fixed"]


class PlanAlgorithm(TravAlgorithm):
    MAPS, START, GOAL, COST = "MAPS", "START", "GOAL", "COST"
    W_TIME, W_ENERGY, W_WEAR = "W_TIME", "W_ENERGY", "W_WEAR"
    SPEED, SPEED_CHANGE, RISK, MIN_L = "SPEED", "SPEED_CHANGE", "RISK", "MIN_L"
    ASTAR, TURN_RADIUS, VEHICLE, COMPARE, DEM = "ASTAR", "TURN_RADIUS", "VEHICLE", "COMPARE", "DEM"
    OUTPUT, POINTS, GPX = "OUTPUT", "POINTS", "GPX"

    def name(self):
        return "planroute"

    def displayName(self):  # noqa: N802
        return "Plan route (on traversability maps)"

    def shortHelpString(self):  # noqa: N802
        return ("Runs trav plan: the optimal route between a start and a goal on the maps of Sweep (L, E, A "
                "for 8 headings). The points may be given in any CRS (clicked on the canvas); they are "
                "transformed to the maps' CRS and snapped to the nearest sweep point with data.\n\n"
                "Cost: paper (E/L + A: energy with a steep penalty where locomotion is poor, plus wear), "
                "locomotion (travel time), weighted (w_time/L + w_energy E + w_wear A). "
                "Speed: empty = the first speed of the maps, a number = that speed's maps, auto = the "
                "planner picks the speed of every move (Speed change: step, free or fixed). "
                "Risk K: plan on the bounds L - K sL, E + K sE, A + K sA (maps swept with Uncertainty). "
                "Minimum L: poses below it are no-go; when no route keeps above it trav refuses (with the "
                "reason). Turning radius or Vehicle file (vehicles/forwarder.ini: 6.7 m): the heading-aware "
                "planner. Outputs: the route as a GeoJSON line layer (its statistics as attributes), "
                "optionally the route's vertices as a GeoPackage point layer (heights with DEM) and a GPX "
                "track (WGS 84) for field devices.")

    def initAlgorithm(self, config=None):  # noqa: N802
        adv = QgsProcessingParameterDefinition.FlagAdvanced
        self.addParameter(QgsProcessingParameterRasterLayer(self.MAPS, "Traversability maps (from Sweep)"))
        self.addParameter(QgsProcessingParameterPoint(self.START, "Start"))
        self.addParameter(QgsProcessingParameterPoint(self.GOAL, "Goal"))
        self.addParameter(QgsProcessingParameterEnum(self.COST, "Cost", COSTS, defaultValue=0))
        for name, label in ((self.W_TIME, "Weighted cost: w_time"), (self.W_ENERGY, "Weighted cost: w_energy"),
                            (self.W_WEAR, "Weighted cost: w_wear")):
            p = QgsProcessingParameterNumber(name, label, QgsProcessingParameterNumber.Double, 1.0, minValue=0.0)
            p.setFlags(p.flags() | adv)
            self.addParameter(p)
        self.addParameter(QgsProcessingParameterString(self.SPEED, "Speed (m/s, or auto; empty: the first)",
                                                       "", optional=True))
        p = QgsProcessingParameterEnum(self.SPEED_CHANGE, "Speed change (with speed auto)", SPEED_CHANGES,
                                       defaultValue=0)
        p.setFlags(p.flags() | adv)
        self.addParameter(p)
        self.addParameter(QgsProcessingParameterNumber(self.RISK, "Risk K (needs maps with uncertainty)",
                                                       QgsProcessingParameterNumber.Double, None,
                                                       optional=True, minValue=0.0, maxValue=100.0))
        self.addParameter(QgsProcessingParameterNumber(self.MIN_L, "Minimum L (no-go below)",
                                                       QgsProcessingParameterNumber.Double, None,
                                                       optional=True, minValue=0.0, maxValue=1.0))
        self.addParameter(QgsProcessingParameterNumber(self.TURN_RADIUS, "Turning radius (m)",
                                                       QgsProcessingParameterNumber.Double, None,
                                                       optional=True, minValue=0.0))
        self.addParameter(QgsProcessingParameterFile(self.VEHICLE, "Vehicle file (.ini; its turning radius)",
                                                     extension="ini", optional=True))
        p = QgsProcessingParameterBoolean(self.ASTAR, "A* search (same cost, fewer expansions)", False)
        p.setFlags(p.flags() | adv)
        self.addParameter(p)
        p = QgsProcessingParameterBoolean(self.COMPARE, "Also the locomotion-only route (--compare)", False)
        p.setFlags(p.flags() | adv)
        self.addParameter(p)
        self.addParameter(QgsProcessingParameterRasterLayer(self.DEM, "DEM (heights of the points and GPX)",
                                                            optional=True))
        self.addParameter(QgsProcessingParameterVectorDestination(self.OUTPUT, "Route",
                                                                  QgsProcessing.TypeVectorLine))
        self.addParameter(QgsProcessingParameterFileDestination(self.POINTS, "Route points (GeoPackage)",
                                                                "GeoPackage (*.gpkg)", optional=True,
                                                                createByDefault=False))
        self.addParameter(QgsProcessingParameterFileDestination(self.GPX, "GPX track", "GPX (*.gpx)",
                                                                optional=True, createByDefault=False))

    def processAlgorithm(self, parameters, context, feedback):  # noqa: N802
        maps, layer = self.raster_path(parameters, self.MAPS, context)
        crs = layer.crs()
        # in the maps' CRS, whatever CRS the points were given in
        start = self.parameterAsPoint(parameters, self.START, context, crs)
        goal = self.parameterAsPoint(parameters, self.GOAL, context, crs)
        out = self.parameterAsOutputLayer(parameters, self.OUTPUT, context)
        if not out.lower().endswith((".geojson", ".json")):
            raise QgsProcessingException("Route: trav plan writes GeoJSON (.geojson), not {}".format(out))
        cost = COSTS[self.parameterAsEnum(parameters, self.COST, context)]
        args = ["plan", "--maps", maps,
                "--from", "{:.3f},{:.3f}".format(start.x(), start.y()),
                "--to", "{:.3f},{:.3f}".format(goal.x(), goal.y()),
                "--cost", cost]
        if cost == "weighted":
            args += ["--w-time", repr(self.parameterAsDouble(parameters, self.W_TIME, context)),
                     "--w-energy", repr(self.parameterAsDouble(parameters, self.W_ENERGY, context)),
                     "--w-wear", repr(self.parameterAsDouble(parameters, self.W_WEAR, context))]
        speed = (self.parameterAsString(parameters, self.SPEED, context) or "").strip()
        if speed:
            args += ["--speed", speed]
            if speed == "auto":
                args += ["--speed-change",
                         SPEED_CHANGES[self.parameterAsEnum(parameters, self.SPEED_CHANGE, context)]]
        for name, flag in ((self.RISK, "--risk"), (self.MIN_L, "--min-l"), (self.TURN_RADIUS, "--turn-radius")):
            if self.optional_value(parameters, name) is not None:
                args += [flag, repr(self.parameterAsDouble(parameters, name, context))]
        vehicle = self.parameterAsFile(parameters, self.VEHICLE, context)
        if vehicle:
            args += ["--vehicle", vehicle]
        if self.parameterAsBoolean(parameters, self.ASTAR, context):
            args.append("--astar")
        if self.parameterAsBoolean(parameters, self.COMPARE, context):
            args.append("--compare")
        points = self.parameterAsFileOutput(parameters, self.POINTS, context)
        gpx = self.parameterAsFileOutput(parameters, self.GPX, context)
        if points:
            args += ["--points", points]
        if gpx:
            args += ["--gpx", gpx]
        if self.optional_value(parameters, self.DEM) is not None:
            dem, _ = self.raster_path(parameters, self.DEM, context)
            args += ["--dem", dem]
        args += ["-o", out]
        trav_runner.run_trav(args, feedback, "trav plan")
        self.set_style_on_completion(context, out, self.style("route.qml"))
        results = {self.OUTPUT: out}
        if points:
            results[self.POINTS] = points
            self.load_on_completion(context, points, "route points", self.POINTS, raster=False,
                                    qml=self.style("route_points.qml"))
        if gpx:
            results[self.GPX] = gpx
        return results
