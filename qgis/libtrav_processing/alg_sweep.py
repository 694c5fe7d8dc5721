"""Sweep: DEM -> traversability maps (trav sweep)."""

from qgis.core import (QgsProcessingException, QgsProcessingParameterBand,
                       QgsProcessingParameterBoolean, QgsProcessingParameterDefinition,
                       QgsProcessingParameterEnum, QgsProcessingParameterFile,
                       QgsProcessingParameterNumber, QgsProcessingParameterRasterDestination,
                       QgsProcessingParameterRasterLayer, QgsProcessingParameterString)

from . import trav_runner
from .algbase import TravAlgorithm

NODATA = ["refuse", "mask"]


class SweepAlgorithm(TravAlgorithm):
    INPUT, BAND, WEIGHTS, SPACING, SPEEDS, HEADINGS = "INPUT", "BAND", "WEIGHTS", "SPACING", "SPEEDS", "HEADINGS"
    UNCERTAINTY, NODATA, OUTPUT = "UNCERTAINTY", "NODATA", "OUTPUT"

    def name(self):
        return "sweep"

    def displayName(self):  # noqa: N802
        return "Sweep (traversability maps from a DEM)"

    def shortHelpString(self):  # noqa: N802
        return ("Runs trav sweep: the traversability network at every point of a grid over the DEM, "
                "for every heading and speed. Output: one multi-band float32 GeoTIFF on the DEM's CRS, "
                "bands 'L h=45deg v=1.30' (locomotion L, energy E, acceleration A in 0..1 per heading and "
                "speed; with Uncertainty also their standard deviations). It opens styled by its first band "
                "(L heading east, red = stuck, green = full speed).\n\n"
                "DEM: heights in metres in a projected CRS in metres. Weights: empty = trav's default "
                "(trav-default.trvw). Spacing: metres between points (pixel size of the maps). "
                "Speeds: m/s, comma-separated (one set of maps per speed). Headings: N directions "
                "k x 360/N deg (Plan route needs 8). No-data: refuse a DEM with holes, or mask the points "
                "whose 10 x 5 m patch touches one.")

    def initAlgorithm(self, config=None):  # noqa: N802
        self.addParameter(QgsProcessingParameterRasterLayer(self.INPUT, "DEM (heights in metres)"))
        self.addParameter(QgsProcessingParameterBand(self.BAND, "DEM band (a DEM with several bands)",
                                                     None, self.INPUT, optional=True))
        self.addParameter(QgsProcessingParameterFile(self.WEIGHTS, "Network weights (.trvw)",
                                                     extension="trvw",
                                                     defaultValue=trav_runner.default_weights() or None,
                                                     optional=True))
        self.addParameter(QgsProcessingParameterNumber(self.SPACING, "Point spacing (m)",
                                                       QgsProcessingParameterNumber.Double, 1.0,
                                                       minValue=0.01))
        self.addParameter(QgsProcessingParameterString(self.SPEEDS, "Target speeds (m/s, comma-separated)",
                                                       "1.3"))
        self.addParameter(QgsProcessingParameterNumber(self.HEADINGS, "Headings",
                                                       QgsProcessingParameterNumber.Integer, 8,
                                                       minValue=1, maxValue=360))
        self.addParameter(QgsProcessingParameterBoolean(self.UNCERTAINTY,
                                                        "Uncertainty (ensemble standard deviations)", False))
        p = QgsProcessingParameterEnum(self.NODATA, "DEM holes (no-data)", NODATA, defaultValue=0)
        p.setFlags(p.flags() | QgsProcessingParameterDefinition.FlagAdvanced)
        self.addParameter(p)
        self.addParameter(QgsProcessingParameterRasterDestination(self.OUTPUT, "Traversability maps"))

    def processAlgorithm(self, parameters, context, feedback):  # noqa: N802
        dem, _ = self.raster_path(parameters, self.INPUT, context)
        out = self.parameterAsOutputLayer(parameters, self.OUTPUT, context)
        speeds = self.parameterAsString(parameters, self.SPEEDS, context).replace(" ", "")
        try:
            if not speeds or any(float(v) <= 0 for v in speeds.split(",")):
                raise ValueError
        except ValueError:
            raise QgsProcessingException("Target speeds: positive numbers separated by commas, e.g. 1.3 "
                                         "or 0.5,1.3,2.0 (got {!r})".format(speeds))
        args = ["sweep", "--terrain", dem,
                "--spacing", repr(self.parameterAsDouble(parameters, self.SPACING, context)),
                "--speed", speeds,
                "--headings", str(self.parameterAsInt(parameters, self.HEADINGS, context)),
                "--nodata", NODATA[self.parameterAsEnum(parameters, self.NODATA, context)]]
        if self.optional_value(parameters, self.BAND) is not None:
            band = self.parameterAsInt(parameters, self.BAND, context)
            if band > 0:
                args += ["--band", str(band)]
        weights = self.parameterAsFile(parameters, self.WEIGHTS, context)
        if weights:
            args += ["--weights", weights]
        if self.parameterAsBoolean(parameters, self.UNCERTAINTY, context):
            args.append("--uncertainty")
        args += ["-o", out]
        trav_runner.run_trav(args, feedback, "trav sweep")
        self.set_style_on_completion(context, out, self.style("maps_L.qml"))
        return {self.OUTPUT: out}
