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
readelf -d "$tmp/prefix/lib/libtrav.so" | grep -q 'SONAME.*libtrav.so.0'
# static link works too
# shellcheck disable=SC2046
cc -o "$tmp/user_static" "$tmp/user.c" $(pkg-config --cflags libtrav) "$tmp/prefix/lib/libtrav.a" $(pkg-config --libs-only-l --static libtrav | sed "s/-ltrav//")
"$tmp/user_static" >/dev/null
"$tmp/prefix/bin/trav" version | grep -q "0.1.0"
echo "install test passed"
