#!/usr/bin/env bash
# The core library links no OSMesa, no GL (nor Mesa's LLVM): not in the
# shared library's NEEDED entries, not in what the loader brings in with it
# (ldd), not as undefined symbols of either archive member, and not in the
# installed libtrav.pc.  Those belong to libtrav-render only, and a positive
# control checks that the same probes do see OSMesa there when it has the 3D
# renders, so this test cannot pass by probing nothing.
set -uo pipefail
cd "$(dirname "$0")/../.."
. tests/cli/lib.sh
BUILD=${BUILD:-build}
GL_RE='osmesa|libgl[.x]|libglapi|libllvm|libegl|libgbm'
GL_SYM_RE='^ *U (OSMesa|gl[A-Z]|glu[A-Z])'

core_so=$BUILD/libtrav.so core_a=$BUILD/libtrav.a
render_so=$BUILD/libtrav-render.so render_a=$BUILD/libtrav-render.a
for f in "$core_so" "$core_a" "$render_so" "$render_a"; do
    [ -e "$f" ] || die "$f missing (make lib)"
done

n=$(readelf -d "$core_so" | grep NEEDED | grep -ciE "$GL_RE")
[ "$n" = 0 ] && ok "readelf -d libtrav.so: no OSMesa/GL in NEEDED" \
    || { bad "libtrav.so NEEDs OSMesa/GL:"; readelf -d "$core_so" | grep NEEDED; }
n=$(ldd "$core_so" | grep -ciE "$GL_RE")
[ "$n" = 0 ] && ok "ldd libtrav.so: OSMesa/GL/LLVM not loaded with the core" \
    || { bad "ldd libtrav.so brings in OSMesa/GL:"; ldd "$core_so" | grep -iE "$GL_RE"; }
n=$(nm -u "$core_so" | grep -cE "$GL_SYM_RE")
[ "$n" = 0 ] && ok "nm -u libtrav.so: no OSMesa/GL symbols" || bad "libtrav.so uses OSMesa/GL symbols"
n=$(nm -u "$core_a" 2>/dev/null | grep -cE "$GL_SYM_RE")
[ "$n" = 0 ] && ok "nm -u libtrav.a: no OSMesa/GL symbols" || bad "libtrav.a uses OSMesa/GL symbols"
# no picture code in the core either (it moved, it is not duplicated), and a
# name says its library: the core exports trav_* but never trav_render_*,
# libtrav-render exports trav_render_* only (docs/architecture.md, naming)
n=$(nm -D --defined-only "$core_so" | grep -cE ' trav_render_')
[ "$n" = 0 ] && ok "libtrav.so exports no trav_render_ names" || bad "libtrav.so exports $n trav_render_ names"
others=$(nm -D --defined-only "$render_so" | awk '{print $NF}' | grep -vE '^(trav_render_|\.gomp_critical_)')
[ -z "$others" ] && ok "libtrav-render.so exports trav_render_ names only" \
    || bad "libtrav-render.so exports names without trav_render_: $(echo $others)"
# the core's feature query never claims OSMesa
if [ -x "${PY:-.venv/bin/python}" ]; then
    osm=$("${PY:-.venv/bin/python}" -c 'import ctypes,sys; l=ctypes.CDLL(sys.argv[1]); print(l.trav_has_feature(b"osmesa"))' "$core_so")
    [ "$osm" = 0 ] && ok "trav_has_feature(\"osmesa\") = 0 in the core" || bad "core claims osmesa ($osm)"
fi

# positive control: libtrav-render with the OSMesa renders does link it
if ar t "$render_a" | grep -cx 'render3d.o' >/dev/null; then
    n=$(readelf -d "$render_so" | grep NEEDED | grep -ciE "$GL_RE")
    [ "$n" -gt 0 ] && ok "control: the probes see OSMesa in libtrav-render.so" \
        || bad "control: libtrav-render.so has the 3D renders but no OSMesa NEEDED"
    n=$(nm -u "$render_a" | grep -cE "$GL_SYM_RE")
    [ "$n" -gt 0 ] && ok "control: the probes see OSMesa symbols in libtrav-render.a" \
        || bad "control: no OSMesa symbols found in libtrav-render.a"
else
    echo "skip control: libtrav-render built without OSMesa (WITH_OSMESA=0)"
fi
n=$(readelf -d "$render_so" | grep NEEDED | grep -c 'libtrav\.so\.0')
[ "$n" = 1 ] && ok "libtrav-render.so links the core libtrav.so.0" || bad "libtrav-render.so does not NEED libtrav.so.0"

# the programs (issue 26): trav loads no OSMesa/GL/LLVM and has no picture code; only
# trav-render, which `trav render` runs, does (the control, when built with the 3D renders)
TR=$(dirname "$T")/trav-render
[ -x "$TR" ] || die "$TR missing (make tools)"
n=$(ldd "$T" | grep -ciE "$GL_RE")
[ "$n" = 0 ] && ok "ldd trav: OSMesa/GL/LLVM not loaded by trav" \
    || { bad "ldd trav brings in OSMesa/GL:"; ldd "$T" | grep -iE "$GL_RE"; }
n=$(nm "$T" 2>/dev/null | grep -cE ' [Tt] (trav_render_|render_map|render_panel)')
[ "$n" = 0 ] && ok "trav holds no picture code" || bad "trav holds $n picture functions"
n=$(nm "$TR" 2>/dev/null | grep -cE ' [Tt] trav_render_image_create$')
[ "$n" = 1 ] && ok "control: trav-render holds the pictures" || bad "control: no picture code in trav-render"
if feature osmesa; then
    n=$(ldd "$TR" | grep -ciE "$GL_RE")
    [ "$n" -gt 0 ] && ok "control: ldd trav-render sees OSMesa" || bad "control: trav-render loads no OSMesa"
fi
expect "trav render runs trav-render" 0 "" "$T" render map --help
cp "$T" "$tmp/lone-trav"
expect "trav render without trav-render beside it: a clear error" 1 "trav render. draws with the program trav-render" \
    "$tmp/lone-trav" render map --help

# the installed pkg-config files: libtrav.pc names no OSMesa/GL at all
make -s NODEPS=1 install PREFIX="$tmp/prefix" >/dev/null || die "make install"
pc=$tmp/prefix/lib/pkgconfig/libtrav.pc
n=$(grep -E '^(Requires|Requires\.private|Libs|Libs\.private):' "$pc" | grep -ciE 'osmesa|[^a-z]gl[^a-z]|-lgl')
[ "$n" = 0 ] && ok "libtrav.pc: no OSMesa/GL in Requires/Libs" || { bad "libtrav.pc names OSMesa/GL:"; cat "$pc"; }
export PKG_CONFIG_PATH=$tmp/prefix/lib/pkgconfig
libs=$(pkg-config --static --libs libtrav) || die "pkg-config libtrav"
n=$(echo "$libs" | tr ' ' '\n' | grep -ciE 'osmesa|^-lgl|llvm')
[ "$n" = 0 ] && ok "pkg-config --static --libs libtrav: $libs" || bad "libtrav's static link line has OSMesa/GL: $libs"
n=$(echo "$libs" | tr ' ' '\n' | grep -cx -- '-ltrav-render')
[ "$n" = 0 ] && ok "libtrav.pc does not pull in libtrav-render" || bad "libtrav.pc pulls in libtrav-render"
rlibs=$(pkg-config --libs libtrav-render) || die "pkg-config libtrav-render"
n=$(echo "$rlibs" | tr ' ' '\n' | grep -cxE -- '-ltrav-render|-ltrav')
[ "$n" = 2 ] && ok "pkg-config --libs libtrav-render: $rlibs" || bad "libtrav-render.pc: $rlibs"
expect "the installed trav runs the installed trav-render" 0 "" "$tmp/prefix/bin/trav" render map --help
make -s NODEPS=1 uninstall PREFIX="$tmp/prefix" >/dev/null
n=$(find "$tmp/prefix" -type f | wc -l)
[ "$n" = 0 ] && ok "make uninstall removes both libraries" \
    || { bad "left after uninstall:"; find "$tmp/prefix" -type f; }

if [ $fail = 0 ]; then echo "test_core_deps: all passed"; fi
exit $fail
