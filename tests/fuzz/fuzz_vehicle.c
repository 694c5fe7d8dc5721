/* Fuzz the vehicle .ini parser (trav_vehicle_parse, include/trav/vehicle.h)
 * and its canonical writer: a text that parses and checks is written with
 * trav_vehicle_to_ini, parsed again, and must give the same vehicle (the
 * same trav_vehicle_crc32 and the same canonical text); abort otherwise. */
#include "fuzz.h"

#include <trav/vehicle.h>

static char *canonical(const trav_vehicle *v, size_t *len)
{
    size_t n = 0;
    FUZZ_CHECK(trav_vehicle_to_ini(v, NULL, 0, &n) == TRAV_E_BUFSIZE, "size query");
    char *buf = malloc(n + 1);
    if (!buf) abort();
    size_t n2 = 0;
    FUZZ_CHECK(trav_vehicle_to_ini(v, buf, n + 1, &n2) == TRAV_OK && n2 == n && strlen(buf) == n,
               "to_ini into %zu bytes", n + 1);
    /* one byte short is refused, never cut */
    if (n > 0) {
        char *small = malloc(n);
        if (!small) abort();
        FUZZ_CHECK(trav_vehicle_to_ini(v, small, n, NULL) == TRAV_E_BUFSIZE, "short buffer");
        free(small);
    }
    *len = n;
    return buf;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > 65536) return 0;
    char *text = fuzz_text(data, size);
    trav_vehicle v;
    trav_error err;
    if (trav_vehicle_parse(text, "fuzz.ini", &v, &err) == TRAV_OK &&
        trav_vehicle_check(&v, &err) == TRAV_OK) {
        double r;
        (void)trav_vehicle_mass(&v);
        (void)trav_vehicle_turn_radius(&v, &r);
        size_t n1, n2;
        char *t1 = canonical(&v, &n1);
        trav_vehicle w;
        trav_status st = trav_vehicle_parse(t1, "canonical.ini", &w, &err);
        FUZZ_CHECK(st == TRAV_OK, "the canonical text does not parse: %s\n%s", err.msg, t1);
        FUZZ_CHECK(trav_vehicle_check(&w, &err) == TRAV_OK, "the canonical text does not check: %s",
                   err.msg);
        char *t2 = canonical(&w, &n2);
        FUZZ_CHECK(trav_vehicle_crc32(&v) == trav_vehicle_crc32(&w),
                   "round trip changed the vehicle: crc %08x -> %08x", trav_vehicle_crc32(&v),
                   trav_vehicle_crc32(&w));
        FUZZ_CHECK(n1 == n2 && !memcmp(t1, t2, n1), "round trip changed the canonical text");
        free(t1);
        free(t2);
    }
    free(text);
    return 0;
}
