#!/usr/bin/env bash
# `make install PREFIX=...` then build a tiny user program against the
# installed tree with pkg-config, run it, and run the installed trav.
set -euo pipefail
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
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
[[ "$out" == "libtrav 0.1.0 patch=success L=1.000" ]]
# the soname is versioned
readelf -d "$tmp/prefix/lib/libtrav.so" | grep -c 'SONAME.*libtrav.so.0' >/dev/null
# static link works too
# shellcheck disable=SC2046
cc -o "$tmp/user_static" "$tmp/user.c" $(pkg-config --cflags libtrav) "$tmp/prefix/lib/libtrav.a" $(pkg-config --libs-only-l --static libtrav | sed "s/-ltrav//")
"$tmp/user_static" >/dev/null
"$tmp/prefix/bin/trav" version | grep -c "0.1.0" >/dev/null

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
"$P/bin/trav" sweep --info | grep -c "^file  *$P/share/libtrav/weights/trav-default.trvw\$" >/dev/null
"$P/bin/trav" plan --maps maps.tif --from 6,6 --to 10,10 --vehicle forwarder -o p.geojson 2>err.txt \
    || { cat err.txt; exit 1; }
grep -q "turns with a radius of 6.7" err.txt
# relocatable: a copy of the tree elsewhere finds its own share directory
cp -a "$P" "$tmp/moved"
"$tmp/moved/bin/trav" sweep --info | grep -c "^file  *$tmp/moved/share/libtrav/weights/trav-default.trvw\$" >/dev/null
# nothing found: the error lists every place searched (unless this machine
# has libtrav installed in the compiled-in share directory)
rm -rf "$tmp/moved/share"
share=$("$tmp/moved/bin/trav" sweep --help | sed -n 's|.*BIN/../share/libtrav/weights/, \(.*\)/weights/$|\1|p')
if [ -n "$share" ] && [ ! -e "$share/weights/trav-default.trvw" ]; then
    if "$tmp/moved/bin/trav" sweep --terrain t.tif -q -o m2.tif 2>err.txt; then
        echo "FAIL: a trav without its share directory found weights"; exit 1; fi
    for w in "cannot find the network weights" "--weights: not given" "\$TRAV_WEIGHTS: not set" \
        "./weights/trav-default.trvw" "$tmp/moved/share/libtrav/weights/trav-default.trvw" \
        "$share/weights/trav-default.trvw"; do
        grep -qF -- "$w" err.txt || { echo "FAIL: search list lacks '$w':"; cat err.txt; exit 1; }
    done
    if "$tmp/moved/bin/trav" plan --maps maps.tif --from 6,6 --to 10,10 --vehicle forwarder \
        -o p2.geojson 2>err.txt; then echo "FAIL: vehicle found without share"; exit 1; fi
    grep -qF "cannot find the vehicle description 'forwarder'" err.txt
    grep -qF "$tmp/moved/share/libtrav/vehicles/forwarder.ini" err.txt
fi
# $TRAV_WEIGHTS wins over the search
TRAV_WEIGHTS=$tmp/none.trvw "$P/bin/trav" sweep --terrain t.tif -q -o m3.tif 2>err.txt && exit 1
grep -qF "$tmp/none.trvw" err.txt
cd - >/dev/null
make -s NODEPS=1 uninstall PREFIX="$P" >/dev/null
test ! -e "$P/share/libtrav" && test ! -e "$P/bin/trav"
echo "install test passed"
