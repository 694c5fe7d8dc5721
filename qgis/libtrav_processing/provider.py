"""The libtrav Processing provider: its algorithms, output formats and setting."""

import os

from qgis.core import QgsProcessingProvider
from qgis.PyQt.QtGui import QIcon

from . import trav_runner
from .alg_plan import PlanAlgorithm
from .alg_render import RenderAlgorithm
from .alg_summary import SummaryAlgorithm
from .alg_sweep import SweepAlgorithm

try:  # the Processing plugin's settings dialog (absent in a bare PyQGIS process)
    from processing.core.ProcessingConfig import ProcessingConfig, Setting
except ImportError:  # pragma: no cover
    ProcessingConfig = Setting = None


class LibtravProvider(QgsProcessingProvider):
    def id(self):
        return "libtrav"

    def name(self):
        return "libtrav"

    def longName(self):  # noqa: N802
        return "libtrav: forestry-vehicle traversability"

    def icon(self):
        return QIcon(os.path.join(trav_runner.PLUGIN_DIR, "icon.svg"))

    def load(self):
        # Settings > Options > Processing > Providers > libtrav > trav executable;
        # ProcessingConfig stores it as Processing/Configuration/TRAV_EXECUTABLE,
        # which trav_runner reads directly
        if ProcessingConfig is not None:
            ProcessingConfig.settingIcons[self.name()] = self.icon()
            ProcessingConfig.addSetting(Setting(
                self.name(), "TRAV_EXECUTABLE",
                "trav executable (empty: $TRAV_EXECUTABLE, the repository's bin/trav, trav on PATH)",
                "", valuetype=Setting.FILE))
            ProcessingConfig.readSettings()
        self.refreshAlgorithms()
        return True

    def unload(self):
        if ProcessingConfig is not None:
            ProcessingConfig.removeSetting("TRAV_EXECUTABLE")

    def loadAlgorithms(self):  # noqa: N802
        for alg in (SweepAlgorithm(), SummaryAlgorithm(), PlanAlgorithm(), RenderAlgorithm()):
            self.addAlgorithm(alg)

    # trav writes GeoTIFF maps and GeoJSON routes: the output widgets offer
    # those, and temporary outputs get these extensions
    def supportedOutputRasterLayerExtensions(self):  # noqa: N802
        return ["tif"]

    def defaultRasterFileExtension(self):  # noqa: N802
        return "tif"

    def supportedOutputVectorLayerExtensions(self):  # noqa: N802
        return ["geojson"]

    def defaultVectorFileExtension(self, hasGeometry=True):  # noqa: N802, N803
        return "geojson"
