"""Test DEMs as GDAL VRTs over raw little-endian values (no gdal-bin or numpy
needed), for the CLI tests:

    import sys; sys.path.insert(0, "tests/cli"); from mkdem import dem
    dem(DIR + "/ok.vrt", 121, 121, 0.1, lambda i, j, b: 100.0 + 0.01 * i)

fn(i, j, b) gives the stored value of column i, row j (row 0 = north) of
band b; srs, nodata, scale, unit, colour interpretation and band descriptions
go into the VRT as GDAL reads them."""
import os
import struct

FMT = {"Float32": ("f", 4), "Float64": ("d", 8), "Int16": ("h", 2), "UInt16": ("H", 2),
       "Int32": ("i", 4), "Byte": ("B", 1)}


def dem(path, nx, ny, cell, fn, dtype="Float32", bands=1, srs="EPSG:32633", nodata=None,
        scale=None, unit=None, interp=None, x0=500000.0, ytop=6400000.0, descs=None):
    code, size = FMT[dtype]
    raw = path + ".raw"
    with open(raw, "wb") as f:
        for b in range(bands):
            for j in range(ny):
                f.write(struct.pack("<%d%s" % (nx, code), *[fn(i, j, b) for i in range(nx)]))
    with open(path, "w") as f:
        f.write('<VRTDataset rasterXSize="%d" rasterYSize="%d">\n' % (nx, ny))
        if srs:
            f.write("<SRS>%s</SRS>\n" % srs)
        f.write("<GeoTransform>%r, %r, 0, %r, 0, %r</GeoTransform>\n" % (x0, cell, ytop, -cell))
        for b in range(bands):
            f.write('<VRTRasterBand dataType="%s" band="%d" subClass="VRTRawRasterBand">'
                    % (dtype, b + 1))
            if descs:
                f.write("<Description>%s</Description>" % descs[b])
            if nodata is not None:
                f.write("<NoDataValue>%r</NoDataValue>" % nodata)
            if scale is not None:
                f.write("<Scale>%r</Scale>" % scale)
            if unit:
                f.write("<UnitType>%s</UnitType>" % unit)
            if interp:
                f.write("<ColorInterp>%s</ColorInterp>" % interp[b])
            f.write('<SourceFilename relativeToVRT="1">%s</SourceFilename>'
                    "<ImageOffset>%d</ImageOffset><PixelOffset>%d</PixelOffset>"
                    "<LineOffset>%d</LineOffset><ByteOrder>LSB</ByteOrder></VRTRasterBand>\n"
                    % (os.path.basename(raw), b * nx * ny * size, size, nx * size))
        f.write("</VRTDataset>\n")
