"""Render: a map PNG or a 3-D render (trav render map | 3d)."""

from qgis.core import (QgsProcessing, QgsProcessingException, QgsProcessingParameterBand,
                       QgsProcessingParameterDefinition, QgsProcessingParameterEnum,
                       QgsProcessingParameterFileDestination, QgsProcessingParameterNumber,
                       QgsProcessingParameterRasterLayer, QgsProcessingParameterString,
                       QgsProcessingParameterVectorLayer)

from . import trav_runner
from .algbase import TravAlgorithm

MODES = ["map", "3d"]
CMAPS = ["auto (from the band name)", "trav", "trav_r", "viridis", "cost", "gray", "diverging"]


class RenderAlgorithm(TravAlgorithm):
    MODE, RASTER, BAND, DEM, PATH = "MODE", "RASTER", "BAND", "DEM", "PATH"
    TITLE, CMAP, VIEW_AZIMUTH, VIEW_ELEVATION, Z_SCALE = "TITLE", "CMAP", "VIEW_AZIMUTH", "VIEW_ELEVATION", "Z_SCALE"
    WIDTH, HEIGHT, OUTPUT = "WIDTH", "HEIGHT", "OUTPUT"

    def name(self):
        return "render"

    def displayName(self):  # noqa: N802
        return "Render (map picture or 3-D view)"

    def shortHelpString(self):  # noqa: N802
        return ("Runs trav render: a PNG picture for a report.\n\n"
                "map: one band of a raster (the maps of Sweep, a summary layer) with a title, a colour "
                "bar, a scale bar and a north arrow, shaded with the relief of the DEM if given, the route "
                "drawn on it if given.\n"
                "3d: an off-screen 3-D render of the DEM (required), coloured by a band of the raster if "
                "given (else by height), with the route draped on it; view azimuth (where the viewer "
                "stands, compass degrees), elevation, vertical exaggeration and size. Needs a trav built "
                "with OSMesa.\n\n"
                "Route: a GeoJSON line layer (the output of Plan route).")

    def initAlgorithm(self, config=None):  # noqa: N802
        adv = QgsProcessingParameterDefinition.FlagAdvanced
        self.addParameter(QgsProcessingParameterEnum(self.MODE, "Picture", ["map", "3-D render"], defaultValue=0))
        self.addParameter(QgsProcessingParameterRasterLayer(self.RASTER, "Raster (maps or summary layer)",
                                                            optional=True))
        self.addParameter(QgsProcessingParameterBand(self.BAND, "Band", None, self.RASTER, optional=True))
        self.addParameter(QgsProcessingParameterRasterLayer(self.DEM, "DEM (hillshade; the terrain of a 3-D render)",
                                                            optional=True))
        self.addParameter(QgsProcessingParameterVectorLayer(self.PATH, "Route (GeoJSON line layer)",
                                                            [QgsProcessing.TypeVectorLine], optional=True))
        self.addParameter(QgsProcessingParameterString(self.TITLE, "Title", "", optional=True))
        p = QgsProcessingParameterEnum(self.CMAP, "Colour map (map)", CMAPS, defaultValue=0)
        p.setFlags(p.flags() | adv)
        self.addParameter(p)
        for name, label, default, lo, hi in (
                (self.VIEW_AZIMUTH, "3-D: view azimuth (deg)", 200.0, 0.0, 360.0),
                (self.VIEW_ELEVATION, "3-D: view elevation (deg)", 35.0, 0.0, 90.0),
                (self.Z_SCALE, "3-D: vertical exaggeration", 1.0, 0.01, 100.0)):
            p = QgsProcessingParameterNumber(name, label, QgsProcessingParameterNumber.Double, default,
                                             minValue=lo, maxValue=hi)
            p.setFlags(p.flags() | adv)
            self.addParameter(p)
        for name, label, default in ((self.WIDTH, "3-D: width (pixels)", 1200),
                                     (self.HEIGHT, "3-D: height (pixels)", 900)):
            p = QgsProcessingParameterNumber(name, label, QgsProcessingParameterNumber.Integer, default,
                                             minValue=16, maxValue=8192)
            p.setFlags(p.flags() | adv)
            self.addParameter(p)
        self.addParameter(QgsProcessingParameterFileDestination(self.OUTPUT, "Picture", "PNG image (*.png)"))

    def _route_path(self, parameters, context):
        if self.optional_value(parameters, self.PATH) is None:
            return None
        layer = self.parameterAsVectorLayer(parameters, self.PATH, context)
        path = layer.source().split("|")[0] if layer is not None else ""
        if layer is None or layer.providerType() != "ogr" or not path.lower().endswith((".geojson", ".json")):
            raise QgsProcessingException("Route: trav render draws GeoJSON files (the output of Plan route); "
                                         "{} is not one".format(path or "the layer"))
        return path

    def processAlgorithm(self, parameters, context, feedback):  # noqa: N802
        mode = MODES[self.parameterAsEnum(parameters, self.MODE, context)]
        out = self.parameterAsFileOutput(parameters, self.OUTPUT, context)
        raster = None
        if self.optional_value(parameters, self.RASTER) is not None:
            raster, _ = self.raster_path(parameters, self.RASTER, context)
        dem = None
        if self.optional_value(parameters, self.DEM) is not None:
            dem, _ = self.raster_path(parameters, self.DEM, context)
        band = None
        if self.optional_value(parameters, self.BAND) is not None:
            band = self.parameterAsInt(parameters, self.BAND, context) or None
        route = self._route_path(parameters, context)
        title = (self.parameterAsString(parameters, self.TITLE, context) or "").strip()
        if mode == "map":
            if raster is None:
                raise QgsProcessingException("Render map: choose the raster to draw")
            args = ["render", "map", raster]
            if band:
                args += ["--band", str(band)]
            if dem:
                args += ["--hillshade", dem]
            cmap = self.parameterAsEnum(parameters, self.CMAP, context)
            if cmap > 0:
                args += ["--cmap", CMAPS[cmap]]
        else:
            if dem is None:
                raise QgsProcessingException("Render 3-D: choose the DEM (the terrain to render)")
            args = ["render", "3d", dem]
            if raster:
                args += ["--values", raster]
                if band:
                    args += ["--band", str(band)]
            args += ["--view-azimuth", repr(self.parameterAsDouble(parameters, self.VIEW_AZIMUTH, context)),
                     "--view-elevation", repr(self.parameterAsDouble(parameters, self.VIEW_ELEVATION, context)),
                     "--z-scale", repr(self.parameterAsDouble(parameters, self.Z_SCALE, context)),
                     "--width", str(self.parameterAsInt(parameters, self.WIDTH, context)),
                     "--height", str(self.parameterAsInt(parameters, self.HEIGHT, context))]
        if route:
            args += ["--path", route]
        if title:
            args += ["--title", title]
        args += ["-o", out]
        trav_runner.run_trav(args, feedback, "trav render " + mode)
        return {self.OUTPUT: out}
