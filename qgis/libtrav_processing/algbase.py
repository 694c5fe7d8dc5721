"""What the libtrav algorithms share: instance creation, input paths, outputs
loaded on completion with a QGIS style."""

import os

from qgis.core import (QgsProcessingAlgorithm, QgsProcessingContext, QgsProcessingException,
                       QgsProcessingLayerPostProcessorInterface, QgsProcessingUtils)

from . import trav_runner


class StyleLoader(QgsProcessingLayerPostProcessorInterface):
    """Applies a .qml to a layer once Processing has loaded it into the project."""
    # Processing keeps only a pointer to a post-processor: Python must keep
    # the object alive until the layer is loaded
    _alive = []

    def __init__(self, qml):
        super().__init__()
        self.qml = qml

    def postProcessLayer(self, layer, context, feedback):  # noqa: N802
        _, ok = layer.loadNamedStyle(self.qml)
        if not ok:
            feedback.reportError("could not apply the style {}".format(self.qml))
        layer.triggerRepaint()

    @classmethod
    def create(cls, qml):
        p = cls(qml)
        cls._alive.append(p)
        return p


class TravAlgorithm(QgsProcessingAlgorithm):
    """Base of the libtrav algorithms (subclasses: name, displayName, params)."""

    def createInstance(self):  # noqa: N802
        return type(self)()

    def group(self):
        return ""

    def groupId(self):  # noqa: N802
        return ""

    def raster_path(self, parameters, name, context):
        """(path, layer) of a raster layer parameter: trav reads files with GDAL."""
        layer = self.parameterAsRasterLayer(parameters, name, context)
        if layer is None:
            raise QgsProcessingException("{}: no raster layer".format(name))
        if layer.providerType() != "gdal":
            raise QgsProcessingException(
                "{} is a {} layer; trav reads raster files (GDAL): save it as a GeoTIFF first"
                .format(layer.name(), layer.providerType()))
        path = layer.source().split("|")[0]
        if not os.path.isfile(path):
            raise QgsProcessingException("{}: {} is not a file trav can read".format(layer.name(), path))
        return path, layer

    def optional_value(self, parameters, name):
        """An optional parameter's value, None when unset."""
        v = parameters.get(name)
        if v is None or (isinstance(v, str) and not v.strip()):
            return None
        return v

    def load_on_completion(self, context, path, layer_name, output_name, raster=True, qml=None):
        """Have Processing load PATH into the project at the end (as the GUI does
        with destination parameters), with the style QML applied if given."""
        hint = QgsProcessingUtils.LayerHint.Raster if raster else QgsProcessingUtils.LayerHint.Vector
        details = QgsProcessingContext.LayerDetails(layer_name, context.project(), output_name, hint)
        if qml and os.path.isfile(qml):
            details.setPostProcessor(StyleLoader.create(qml))
        context.addLayerToLoadOnCompletion(path, details)

    def set_style_on_completion(self, context, path, qml):
        """The style of an output Processing already loads (a destination parameter)."""
        if context.willLoadLayerOnCompletion(path) and os.path.isfile(qml):
            context.layerToLoadOnCompletionDetails(path).setPostProcessor(StyleLoader.create(qml))

    @staticmethod
    def style(name):
        return os.path.join(trav_runner.STYLES_DIR, name)
