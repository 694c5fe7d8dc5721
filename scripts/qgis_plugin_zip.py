#!/usr/bin/env python3
"""Zip the QGIS plugin folder for Plugin Manager > Install from ZIP.

usage: qgis_plugin_zip.py qgis/libtrav_processing build/libtrav_processing.zip

The archive holds the folder itself (libtrav_processing/...), as QGIS wants,
without __pycache__ or editor leftovers; written to a temporary name and
renamed, so a failed run leaves no partial zip."""

import os
import sys
import zipfile

src, dst = sys.argv[1], sys.argv[2]
base = os.path.basename(os.path.normpath(src))
tmp = dst + ".tmp.%d" % os.getpid()
n = 0
try:
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        for root, dirs, files in os.walk(src):
            dirs[:] = sorted(d for d in dirs if d != "__pycache__" and not d.startswith("."))
            for f in sorted(files):
                if f.endswith((".pyc", "~")) or f.startswith("."):
                    continue
                p = os.path.join(root, f)
                z.write(p, os.path.join(base, os.path.relpath(p, src)))
                n += 1
    os.replace(tmp, dst)
except BaseException:
    if os.path.exists(tmp):
        os.remove(tmp)
    raise
print("qgis-plugin: %s (%d files)" % (dst, n))
