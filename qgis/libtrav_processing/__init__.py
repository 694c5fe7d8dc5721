"""libtrav Processing provider: the trav command-line tool as QGIS Processing algorithms."""


def classFactory(iface):  # noqa: N802 (QGIS's name)
    from .plugin import LibtravProcessingPlugin
    return LibtravProcessingPlugin(iface)
