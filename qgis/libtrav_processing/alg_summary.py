"""Maps summary: the maps -> one-band GIS layers with their styles (trav maps summary)."""

import os

from qgis.core import (QgsProcessingOutputRasterLayer, QgsProcessingParameterFolderDestination,
                       QgsProcessingParameterNumber, QgsProcessingParameterRasterLayer,
                       QgsProcessingParameterString, QgsProcessingException)

from . import trav_runner
from .algbase import TravAlgorithm

# trav maps summary's layers (docs/maps.md): output name, layer, title
LAYERS = [("L_WORST", "l_worst", "L worst heading"),
          ("L_MEAN", "l_mean", "L mean over headings"),
          ("COST", "cost", "Cost per metre"),
          ("CLASS", "class", "Trafficability class"),
          ("ENERGY", "energy", "Energy (kJ/m)"),
          ("ACCEL", "accel", "Acceleration (m/s2)")]


class SummaryAlgorithm(TravAlgorithm):
    INPUT, SPEED, GOOD, IMPASSABLE = "INPUT", "SPEED", "GOOD", "IMPASSABLE"
    OUTPUT_FOLDER, PREFIX = "OUTPUT_FOLDER", "PREFIX"

    def name(self):
        return "mapssummary"

    def displayName(self):  # noqa: N802
        return "Maps summary (GIS layers a forester reads at a glance)"

    def shortHelpString(self):  # noqa: N802
        return ("Runs trav maps summary on the maps of Sweep: six one-band GeoTIFFs PREFIX_<layer>.tif in "
                "the output folder, each loaded with the QGIS style trav writes beside it: l_worst (L in the "
                "worst heading, 0 stuck .. 1 full speed), l_mean (L, mean over the headings), cost (the "
                "paper's cost per metre), class (1 good, 2 difficult, 3 impassable), energy (kJ/m), "
                "accel (m/s2).\n\nSpeed: which speed's maps (empty: the first in the file). Good / "
                "impassable: the class thresholds on L (good: L at or above it in every heading; "
                "impassable: L below it in every heading).")

    def initAlgorithm(self, config=None):  # noqa: N802
        self.addParameter(QgsProcessingParameterRasterLayer(self.INPUT, "Traversability maps (from Sweep)"))
        self.addParameter(QgsProcessingParameterNumber(self.SPEED, "Speed (m/s; empty: the first in the maps)",
                                                       QgsProcessingParameterNumber.Double, None,
                                                       optional=True, minValue=0.0))
        self.addParameter(QgsProcessingParameterNumber(self.GOOD, "Class 'good': L at least",
                                                       QgsProcessingParameterNumber.Double, 0.8,
                                                       minValue=0.0, maxValue=1.0))
        self.addParameter(QgsProcessingParameterNumber(self.IMPASSABLE, "Class 'impassable': L below",
                                                       QgsProcessingParameterNumber.Double, 0.3,
                                                       minValue=0.0, maxValue=1.0))
        self.addParameter(QgsProcessingParameterString(self.PREFIX, "File name prefix", "summary"))
        self.addParameter(QgsProcessingParameterFolderDestination(self.OUTPUT_FOLDER, "Output folder"))
        for out, _, title in LAYERS:
            self.addOutput(QgsProcessingOutputRasterLayer(out, title))

    def processAlgorithm(self, parameters, context, feedback):  # noqa: N802
        maps, _ = self.raster_path(parameters, self.INPUT, context)
        folder = self.parameterAsFileOutput(parameters, self.OUTPUT_FOLDER, context)
        name = self.parameterAsString(parameters, self.PREFIX, context).strip() or "summary"
        if os.sep in name or name in (".", ".."):
            raise QgsProcessingException("File name prefix: a name, not a path ({!r})".format(name))
        os.makedirs(folder, exist_ok=True)
        prefix = os.path.join(folder, name)
        args = ["maps", "summary", maps, "-o", prefix,
                "--good", repr(self.parameterAsDouble(parameters, self.GOOD, context)),
                "--impassable", repr(self.parameterAsDouble(parameters, self.IMPASSABLE, context))]
        if self.optional_value(parameters, self.SPEED) is not None:
            args += ["--speed", repr(self.parameterAsDouble(parameters, self.SPEED, context))]
        trav_runner.run_trav(args, feedback, "trav maps summary")
        results = {self.OUTPUT_FOLDER: folder}
        for out, layer, title in LAYERS:
            tif = "{}_{}.tif".format(prefix, layer)
            if not os.path.isfile(tif):
                raise QgsProcessingException("trav maps summary wrote no {}".format(tif))
            results[out] = tif
            # the style trav writes beside each layer
            self.load_on_completion(context, tif, "{}_{}".format(name, layer), out, raster=True,
                                    qml="{}_{}.qml".format(prefix, layer))
        return results
