#!/usr/bin/env bash
# `make install PREFIX=...` then build two tiny user programs against the
# installed tree with pkg-config, one against the core alone (libtrav) and
# one against the pictures library (libtrav-render), run them, and run the
# installed trav.
set -uo pipefail
. tests/cli/lib.sh   # (before set -e: it runs the tree's trav for its features)
set -e
make -s NODEPS=1 install PREFIX="$tmp/prefix" >/dev/null
export PKG_CONFIG_PATH="$tmp/prefix/lib/pkgconfig"
cat > "$tmp/user.c" <<'C'
#include <stdio.h>
#include <trav.h>
int main(void)
{
    trav_grid g = {101, 101, 0.1, 0.0, 10.0};
    trav_hmap *hm;
    trav_error err;
    if (trav_hmap_create(&g, NULL, &hm, &err) != TRAV_OK) { puts(err.msg); return 1; }
    float patch[TRAV_PATCH_SIZE];
    trav_pose p = {5.0, 5.0, 0.0};
    /* 10 x 10 m terrain: a 10 m patch at the centre just fits lengthwise */
    trav_status st = trav_patch_sample(hm, &p, patch);
    double L;
    trav_measure_L(1.3, 1.3, 1.0 / 3.0, &L);
    printf("libtrav %s patch=%s L=%.3f\n", trav_version(), trav_strerror(st), L);
    trav_hmap_destroy(hm);
    return st == TRAV_OK && L == 1.0 ? 0 : 1;
}
C
# shellcheck disable=SC2046
cc -o "$tmp/user" "$tmp/user.c" $(pkg-config --cflags --libs libtrav)
out=$(LD_LIBRARY_PATH="$tmp/prefix/lib" "$tmp/user")
echo "$out"
ver=$(sed -n 's/^#define TRAV_VERSION_STRING "\(.*\)"/\1/p' include/trav/common.h)
minor=$(sed -n 's/^#define TRAV_VERSION_MINOR //p' include/trav/common.h)
[[ "$out" == "libtrav $ver patch=success L=1.000" ]]
# the soname carries the minor version while on 0.x (the ABI rule, docs/architecture.md) ...
readelf -d "$tmp/prefix/lib/libtrav.so" | has "SONAME.*\[libtrav\.so\.0\.$minor\]" \
    || die "soname: $(readelf -d "$tmp/prefix/lib/libtrav.so" | grep SONAME)"
readelf -d "$tmp/user" | has "NEEDED.*\[libtrav\.so\.0\.$minor\]"
# ... so a program built against the previous minor does not load this one (a stand-in for the old
# library: an empty libtrav with the old soname, linked against, then taken away)
mkdir -p "$tmp/old"
echo 'int trav_old_marker(void) { return 0; }' > "$tmp/old/old.c"
cc -shared -fPIC -Wl,-soname,libtrav.so.0.$((minor - 1)) -o "$tmp/old/libtrav.so" "$tmp/old/old.c"
echo 'int trav_old_marker(void); int main(void) { return trav_old_marker(); }' > "$tmp/old/prog.c"
cc -o "$tmp/old/prog" "$tmp/old/prog.c" -L"$tmp/old" -ltrav
if LD_LIBRARY_PATH="$tmp/prefix/lib" "$tmp/old/prog" 2>"$tmp/old/err"; then
    die "a program of the previous minor loaded libtrav $ver"; fi
grep -q "libtrav.so.0.$((minor - 1))" "$tmp/old/err" || die "loader message: $(cat "$tmp/old/err")"
# static link works too
# shellcheck disable=SC2046
cc -o "$tmp/user_static" "$tmp/user.c" $(pkg-config --cflags libtrav) "$tmp/prefix/lib/libtrav.a" $(pkg-config --libs-only-l --static libtrav | sed "s/-ltrav//")
"$tmp/user_static" >/dev/null
# the core alone: no pictures library and no OSMesa in what the program needs
n=$(readelf -d "$tmp/user" | grep NEEDED | grep -ciE 'trav-render|osmesa|libgl' || true)
[ "$n" = 0 ] || { echo "FAIL a core-only program links pictures/OSMesa"; readelf -d "$tmp/user"; exit 1; }

# A program against the pictures library (libtrav-render.pc pulls in the
# core): a heightmap from the core, its hillshade as a map with a colour bar
# written as PNG, and a 3-D render when this libtrav-render has OSMesa.
cat > "$tmp/pictures.c" <<'C'
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <trav_render.h>
int main(int argc, char **argv)
{
    trav_grid g = {41, 31, 0.5, 0.0, 15.0};
    trav_hmap *hm;
    trav_error err;
    if (trav_hmap_create(&g, NULL, &hm, &err) != TRAV_OK) { puts(err.msg); return 1; }
    float *z = trav_hmap_data_mut(hm);
    for (int64_t k = 0; k < g.nx * g.ny; k++) z[k] = (float)sin(0.3 * (double)(k % g.nx));
    float shade[41 * 31];
    trav_render_hillshade_params hp = trav_render_hillshade_params_default();
    trav_render_map_desc m = trav_render_map_desc_default();
    m.values = shade; m.grid = g;
    trav_render_colorscale cs = trav_render_colorscale_default();
    cs.cmap = TRAV_RENDER_CMAP_GRAY;
    trav_render_layout_params lp = trav_render_layout_params_default();
    lp.title = "hillshade";
    trav_render_image *img = NULL;
    if (trav_render_hillshade(hm, &hp, shade, 41 * 31, &err) ||
        trav_render_image_render_map(&m, &cs, &lp, &img, NULL, &err) ||
        trav_render_image_write_png(img, argv[1], &err)) { puts(err.msg); return 1; }
    printf("libtrav-render %s map %dx%d", trav_render_version(), trav_render_image_width(img),
           trav_render_image_height(img));
    trav_render_image_destroy(img);
    trav_render_3d_params rp = trav_render_3d_params_default();
    rp.width_px = 160; rp.height_px = 120;
    trav_status st = trav_render_3d_draw(hm, NULL, NULL, &rp, NULL, 0, &img, &err);
    int want = trav_render_has_feature("osmesa") ? TRAV_OK : TRAV_E_UNSUPPORTED;
    printf(" 3d=%s\n", st == TRAV_OK ? "drawn" : trav_status_name(st));
    if (st == TRAV_OK) st = trav_render_image_write_png(img, argv[2], &err);
    trav_render_image_destroy(img);
    trav_hmap_destroy(hm);
    return (int)st == want || (want == TRAV_OK && st == TRAV_OK) ? 0 : 1;
}
C
# shellcheck disable=SC2046
cc -o "$tmp/pictures" "$tmp/pictures.c" $(pkg-config --cflags --libs libtrav-render) -lm
out=$(LD_LIBRARY_PATH="$tmp/prefix/lib" "$tmp/pictures" "$tmp/map.png" "$tmp/3d.png")
echo "$out"
[[ "$out" == "libtrav-render $ver map "*" 3d="* ]]
[ "$(head -c 8 "$tmp/map.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ]
case "$out" in *"3d=drawn") test -s "$tmp/3d.png" ;; esac
n=$(readelf -d "$tmp/pictures" | grep NEEDED | grep -c "libtrav-render\.so\.0\.$minor")
[ "$n" = 1 ] || die "the pictures program does not NEED libtrav-render.so.0.$minor"
# static too
# shellcheck disable=SC2046
cc -o "$tmp/pictures_static" "$tmp/pictures.c" $(pkg-config --cflags libtrav-render) \
    "$tmp/prefix/lib/libtrav-render.a" "$tmp/prefix/lib/libtrav.a" \
    $(pkg-config --libs-only-l --static libtrav-render | sed -e "s/-ltrav-render//" -e "s/-ltrav//") -lm
"$tmp/pictures_static" "$tmp/map2.png" "$tmp/3d2.png" >/dev/null
cmp "$tmp/map.png" "$tmp/map2.png"
"$tmp/prefix/bin/trav" version | has "$ver"

# The network and the vehicles are installed under PREFIX/share/libtrav and
# found from any directory (docs/inputs.md): an installed trav sweep runs
# without --weights, plan --vehicle takes a bare name.
P=$tmp/prefix
test -f "$P/share/libtrav/weights/trav-default.trvw"
test -f "$P/share/libtrav/vehicles/forwarder.ini"
mkdir -p "$tmp/elsewhere"
cd "$tmp/elsewhere"
unset TRAV_WEIGHTS
"$P/bin/trav" terrain synthetic hill --size 16 --cell 0.1 -o t.tif >/dev/null 2>&1
"$P/bin/trav" sweep --terrain t.tif --spacing 1 -q -o maps.tif 2>err.txt || { cat err.txt; exit 1; }
test -s maps.tif
"$P/bin/trav" sweep --info | has "^file  *$P/share/libtrav/weights/trav-default.trvw\$"
"$P/bin/trav" plan --maps maps.tif --from 6,6 --to 10,10 --vehicle forwarder -o p.geojson 2>err.txt \
    || { cat err.txt; exit 1; }
grep -q "turns with a radius of 6.7" err.txt
# the compiled-in share directory is PREFIX's (issue 23, defect 6: `make install PREFIX=P` after a
# plain build rebuilds trav with it)
compiled_share() { # the share directory compiled into trav $1 (its sweep --help, lines joined)
    "$1" sweep --help | tr -s ' \n' ' ' | sed -n 's|.*BIN/\.\./share/libtrav/ *weights/, \([^ ,]*\)/weights/.*|\1|p'
}
[ "$(compiled_share "$P/bin/trav")" = "$P/share/libtrav" ] \
    || die "the installed trav knows '$(compiled_share "$P/bin/trav")', not $P/share/libtrav"
# relocatable: a copy of the tree elsewhere finds its own share directory
cp -a "$P" "$tmp/moved"
# (the original's share directory, compiled into the copy, is moved aside for the search test below)
mv "$P/share" "$P/share.aside"
"$tmp/moved/bin/trav" sweep --info | has "^file  *$tmp/moved/share/libtrav/weights/trav-default.trvw\$"
# nothing found: the error lists every place searched
rm -rf "$tmp/moved/share"
share=$(compiled_share "$tmp/moved/bin/trav")
[ "$share" = "$P/share/libtrav" ] || die "compiled-in share directory '$share', wanted $P/share/libtrav"
if [ ! -e "$share/weights/trav-default.trvw" ]; then
    if "$tmp/moved/bin/trav" sweep --terrain t.tif -q -o m2.tif 2>err.txt; then
        die "a trav without its share directory found weights"; fi
    for w in "cannot find the network weights" "--weights: not given" "\$TRAV_WEIGHTS: not set" \
        "./weights/trav-default.trvw" "$tmp/moved/share/libtrav/weights/trav-default.trvw" \
        "$share/weights/trav-default.trvw"; do
        grep -qF -- "$w" err.txt || { echo "FAIL: search list lacks '$w':"; cat err.txt; exit 1; }
    done
    if "$tmp/moved/bin/trav" plan --maps maps.tif --from 6,6 --to 10,10 --vehicle forwarder \
        -o p2.geojson 2>err.txt; then die "vehicle found without share"; fi
    grep -qF "cannot find the vehicle description 'forwarder'" err.txt
    grep -qF "$tmp/moved/share/libtrav/vehicles/forwarder.ini" err.txt
fi
mv "$P/share.aside" "$P/share"
# $TRAV_WEIGHTS wins over the search
TRAV_WEIGHTS=$tmp/none.trvw "$P/bin/trav" sweep --terrain t.tif -q -o m3.tif 2>err.txt && exit 1
grep -qF "$tmp/none.trvw" err.txt
cd - >/dev/null
make -s NODEPS=1 uninstall PREFIX="$P" >/dev/null
test ! -e "$P/share/libtrav" && test ! -e "$P/bin/trav"
echo "install test passed"
