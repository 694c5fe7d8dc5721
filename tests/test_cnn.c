/* Tests of the network module: golden-vector parity with PyTorch, kernel and
 * batch/thread invariance (bit for bit), TRVW loader failure paths, NaN and
 * out-of-range inputs. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "cnn_dense.h"
#include "cnn_internal.h"
#include "trav/cnn.h"
#include "trav/patch.h"

#define DIR "tests/data/cnn/"
#define GOLDEN DIR "golden.trvw"

typedef struct {
    unsigned char *file;
    size_t file_len;
    float *patches, *speeds, *out;
    int n;
    trav_cnn *cnn;
} fixture;

static void *slurp(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    void *b = malloc(n > 0 ? (size_t)n : 1);
    if (fread(b, 1, (size_t)n, f) != (size_t)n) {
        free(b);
        b = NULL;
    }
    fclose(f);
    *len = (size_t)n;
    return b;
}

/* The fixture of one golden model, by its stem ("golden", or "golden_dense"
 * for trav-cnn-2); the patches and speeds are shared. */
static int setup_stem(void **state, const char *stem)
{
    char wpath[128], opath[128];
    snprintf(wpath, sizeof wpath, DIR "%s.trvw", stem);
    snprintf(opath, sizeof opath, DIR "%s_out.bin", stem);
    fixture *fx = calloc(1, sizeof *fx);
    size_t lp, ls, lo;
    fx->file = slurp(wpath, &fx->file_len);
    fx->patches = slurp(DIR "golden_patches.bin", &lp);
    fx->speeds = slurp(DIR "golden_speeds.bin", &ls);
    fx->out = slurp(opath, &lo);
    if (!fx->file || !fx->patches || !fx->speeds || !fx->out) {
        fprintf(stderr, "golden files of %s missing (run from the repository root)\n", stem);
        return -1;
    }
    fx->n = (int)(ls / sizeof(float));
    if (lp != (size_t)fx->n * TRAV_PATCH_SIZE * sizeof(float) || lo != (size_t)fx->n * 12)
        return -1;
    trav_error err;
    if (trav_cnn_load(wpath, &fx->cnn, &err) != TRAV_OK) {
        fprintf(stderr, "%s\n", err.msg);
        return -1;
    }
    *state = fx;
    return 0;
}

static int setup(void **state) { return setup_stem(state, "golden"); }
static int setup_dense(void **state) { return setup_stem(state, "golden_dense"); }
/* trav-cnn-2 narrowed to fc 40, heads 24 (tests/data/cnn/make_golden.py --narrow). */
static int setup_narrow(void **state) { return setup_stem(state, "golden_narrow"); }

static int teardown(void **state)
{
    fixture *fx = *state;
    trav_cnn_destroy(fx->cnn);
    free(fx->file);
    free(fx->patches);
    free(fx->speeds);
    free(fx->out);
    free(fx);
    return 0;
}

static const char *const kernels[] = {"c", "avx2", "avx512"};

static void test_golden(void **state)
{
    fixture *fx = *state;
    trav_error err;
    float *out = malloc((size_t)fx->n * 3 * sizeof(float));
    float *ref = malloc((size_t)fx->n * 3 * sizeof(float));
    int have_ref = 0;
    for (int k = 0; k < 3; k++) {
        if (trav__cnn_set_kernel(fx->cnn, kernels[k]) != TRAV_OK)
            continue; /* not on this CPU */
        trav_cnn_ws *ws;
        assert_int_equal(trav_cnn_ws_create(fx->cnn, &ws, &err), TRAV_OK);
        trav_cnn_stats st;
        assert_int_equal(
            trav_cnn_run(fx->cnn, ws, fx->patches, fx->speeds, (size_t)fx->n, out, &st, &err),
            TRAV_OK);
        assert_int_equal(st.n_items, fx->n);
        assert_int_equal(st.n_speed_outside, 4); /* 0.0, 2.7, 2.85, 3.0 m/s */
        double maxerr = 0;
        for (int i = 0; i < fx->n * 3; i++) {
            double e = fabs((double)out[i] - (double)fx->out[i]);
            if (e > maxerr)
                maxerr = e;
        }
        if (maxerr > 1e-5)
            fail_msg("kernel %s: max |C - PyTorch| = %g", kernels[k], maxerr);
        /* Every kernel computes the same bits. */
        if (have_ref)
            assert_memory_equal(out, ref, (size_t)fx->n * 3 * sizeof(float));
        else
            memcpy(ref, out, (size_t)fx->n * 3 * sizeof(float));
        have_ref = 1;
        trav_cnn_ws_destroy(ws);
    }
    assert_true(have_ref);
    trav__cnn_set_kernel(fx->cnn, trav_cnn_kernel_name());
    free(out);
    free(ref);
}

/* A patch's result never depends on its batch, position or thread count. */
static void test_invariance(void **state)
{
    fixture *fx = *state;
    trav_error err;
    const int N = 203; /* 3 blocks + a partial group */
    float *P = malloc((size_t)N * TRAV_PATCH_SIZE * sizeof(float));
    float *V = malloc((size_t)N * sizeof(float));
    int *src = malloc((size_t)N * sizeof(int));
    for (int i = 0; i < N; i++) {
        src[i] = (i * 7 + 3) % fx->n;
        memcpy(P + (size_t)i * TRAV_PATCH_SIZE, fx->patches + (size_t)src[i] * TRAV_PATCH_SIZE,
               TRAV_PATCH_SIZE * sizeof(float));
        V[i] = fx->speeds[src[i]];
    }
    float *single = malloc((size_t)fx->n * 3 * sizeof(float));
    trav_cnn_ws *ws;
    assert_int_equal(trav_cnn_ws_create(fx->cnn, &ws, &err), TRAV_OK);
    for (int i = 0; i < fx->n; i++) /* batch of 1 */
        assert_int_equal(trav_cnn_run(fx->cnn, ws, fx->patches + (size_t)i * TRAV_PATCH_SIZE,
                                      fx->speeds + i, 1, single + 3 * i, NULL, &err),
                         TRAV_OK);
    float *o1 = malloc((size_t)N * 3 * sizeof(float));
    float *o2 = malloc((size_t)N * 3 * sizeof(float));
    assert_int_equal(trav_cnn_run(fx->cnn, ws, P, V, (size_t)N, o1, NULL, &err), TRAV_OK);
    for (int i = 0; i < N; i++)
        assert_memory_equal(o1 + 3 * i, single + 3 * src[i], 3 * sizeof(float));
    for (int t = 1; t <= 3; t++) {
        memset(o2, 0, (size_t)N * 3 * sizeof(float));
        assert_int_equal(trav_cnn_predict(fx->cnn, P, V, (size_t)N, o2, t, NULL, &err),
                         TRAV_OK);
        assert_memory_equal(o1, o2, (size_t)N * 3 * sizeof(float));
    }
    assert_int_equal(trav_cnn_run(fx->cnn, ws, P, V, 0, o2, NULL, &err), TRAV_OK);
    trav_cnn_ws_destroy(ws);
    free(P);
    free(V);
    free(src);
    free(single);
    free(o1);
    free(o2);
}

/* trav-cnn-2 ignores a patch's height offset (zero-sum first kernels): the
 * dense sweep relies on it. */
static void test_offset_invariance(void **state)
{
    fixture *fx = *state;
    trav_error err;
    trav_cnn_info info;
    trav_cnn_get_info(fx->cnn, &info);
    assert_string_equal(info.arch, TRAV_CNN_ARCH_DENSE);
    const size_t n = (size_t)fx->n;
    float *P = malloc(n * TRAV_PATCH_SIZE * sizeof(float));
    float *o1 = malloc(n * 3 * sizeof(float)), *o2 = malloc(n * 3 * sizeof(float));
    for (size_t i = 0; i < n * TRAV_PATCH_SIZE; i++)
        P[i] = fx->patches[i] + 37.0f;
    assert_int_equal(trav_cnn_predict(fx->cnn, fx->patches, fx->speeds, n, o1, 1, NULL, &err),
                     TRAV_OK);
    assert_int_equal(trav_cnn_predict(fx->cnn, P, fx->speeds, n, o2, 1, NULL, &err), TRAV_OK);
    double maxerr = 0;
    for (size_t i = 0; i < n * 3; i++)
        maxerr = fmax(maxerr, fabs((double)o1[i] - (double)o2[i]));
    if (maxerr > 1e-4)
        fail_msg("a 37 m offset changes the outputs by %g", maxerr);
    free(P);
    free(o1);
    free(o2);
}

/* The dense trunk over a grid gives, at every window offset, the per-patch
 * trunk's features bit for bit (then the same fc layer). */
static void test_dense_trunk(void **state)
{
    fixture *fx = *state;
    trav_error err;
    const int GA = 64 + 21, GB = 32 + 13;
    const size_t S = trav__cnn_dense_stride(GB);
    for (int kk = 0; kk < 3; kk++) {
        if (trav__cnn_set_kernel(fx->cnn, kernels[kk]) != TRAV_OK)
            continue;
        float *buf = calloc(trav__cnn_dense_floats(GA, GB), sizeof(float));
        float *win = malloc((size_t)TRAV_CNN_BLOCK * TRAV_PATCH_SIZE * sizeof(float));
        unsigned s = 12345u;
        for (int a = 0; a < GA; a++)
            for (int b = 0; b < GB; b++) {
                s = s * 1664525u + 1013904223u;
                buf[(size_t)a * S + b] = 0.3f * sinf(0.21f * (float)a) * cosf(0.17f * (float)b) +
                                         (float)(s >> 8) * (1.0f / 16777216.0f) * 0.1f;
            }
        trav__cnn_dense_trunk(fx->cnn, buf, GA, GB, NULL);
        trav_cnn_ws *wd, *wp;
        assert_int_equal(trav_cnn_ws_create(fx->cnn, &wd, &err), TRAV_OK);
        assert_int_equal(trav_cnn_ws_create(fx->cnn, &wp, &err), TRAV_OK);
        /* 37 offsets, every phase of the 8-cell pooled stride among them. */
        int nb = 0, ms[TRAV_CNN_BLOCK], ns[TRAV_CNN_BLOCK];
        for (int m = 0; m <= GA - 64 && nb < TRAV_CNN_BLOCK; m += 3)
            for (int n = 0; n <= GB - 32 && nb < 37; n += 5) {
                ms[nb] = m, ns[nb] = n;
                for (int r = 0; r < 64; r++)
                    memcpy(win + (size_t)nb * TRAV_PATCH_SIZE + r * 32,
                           buf + (size_t)(m + r) * S + n, 32 * sizeof(float));
                nb++;
            }
        for (int i = 0; i < nb; i++)
            trav__cnn_dense_gather(buf, GA, GB, ms[i], ns[i], wd, i);
        trav__cnn_dense_clear_lanes(wd, nb);
        trav__cnn_block_fc(fx->cnn, wd, nb);
        trav__cnn_block_trunk(fx->cnn, wp, win, nb);
        const int ng = (nb + TRAV__LANES - 1) / TRAV__LANES;
        const int F = fx->cnn->fc_width;
        for (int g = 0; g < ng; g++)
            for (int j = 0; j < F; j++)
                for (int l = 0; l < TRAV__LANES && g * TRAV__LANES + l < nb; l++) {
                    size_t q = ((size_t)g * (F + 1) + j) * TRAV__LANES + l;
                    if (memcmp(&wd->h[q], &wp->h[q], sizeof(float)))
                        fail_msg("kernel %s, window (%d, %d), fc output %d: dense %.9g, "
                                 "per patch %.9g", kernels[kk], ms[g * 16 + l], ns[g * 16 + l],
                                 j, wd->h[q], wp->h[q]);
                }
        trav_cnn_ws_destroy(wd);
        trav_cnn_ws_destroy(wp);
        free(buf);
        free(win);
    }
    trav__cnn_set_kernel(fx->cnn, trav_cnn_kernel_name());
}

static void test_info(void **state)
{
    fixture *fx = *state;
    trav_cnn_info in;
    trav_cnn_get_info(fx->cnn, &in);
    assert_int_equal(in.format_version, 1);
    assert_string_equal(in.arch, TRAV_CNN_ARCH);
    assert_true(fabs(in.speed_mean_mps - 1.38) < 1e-12);
    assert_true(fabs(in.speed_min_mps - 0.07) < 1e-12);
    assert_true(fabs(in.speed_max_mps - 2.69) < 1e-12);
    assert_true(fabs(in.val_mae[2] - 0.6) < 1e-12);
    assert_true(fabs(in.val_loss - 0.5) < 1e-12);
    assert_string_equal(in.git_commit, "none");
    assert_int_equal(in.n_params, 480387);
    assert_int_equal(in.fc_width, 256);
    assert_int_equal(in.head_fc_width, 256);
    const char *s;
    double d;
    assert_int_equal(trav_cnn_meta_str(fx->cnn, "arch.heads", &s), TRAV_OK);
    assert_string_equal(s, "L,E,A");
    assert_int_equal(trav_cnn_meta_f64(fx->cnn, "arch.fc", &d), TRAV_OK);
    assert_true(d == 256.0);
    assert_int_equal(trav_cnn_meta_f64(fx->cnn, "arch.heads", &d), TRAV_E_SHAPE);
    assert_int_equal(trav_cnn_meta_str(fx->cnn, "no.such.key", &s), TRAV_E_NOTFOUND);
    assert_true(trav_cnn_meta_count(fx->cnn) > 15);
    assert_non_null(trav_cnn_meta_key(fx->cnn, 0));
    assert_null(trav_cnn_meta_key(fx->cnn, 100000));
    assert_true(fabs(trav_cnn_speed_norm(fx->cnn, in.speed_mean_mps)) < 1e-12);
}

/* ---- loader failure paths on modified copies of the golden image ---- */

static uint32_t rd32(const unsigned char *p) { return p[0] | p[1] << 8 | p[2] << 16 | (uint32_t)p[3] << 24; }
static void wr32(unsigned char *p, uint32_t v)
{
    p[0] = v & 255, p[1] = (v >> 8) & 255, p[2] = (v >> 16) & 255, p[3] = v >> 24;
}
static uint64_t rd64(const unsigned char *p) { return rd32(p) | (uint64_t)rd32(p + 4) << 32; }

static void fix_header_crc(unsigned char *b)
{
    uint32_t hb = rd32(b + 8);
    wr32(b + hb - 4, (uint32_t)crc32(0, b, hb - 4));
}

/* Position of a length-prefixed name in the header. */
static unsigned char *find_name(unsigned char *b, const char *name)
{
    uint32_t hb = rd32(b + 8);
    size_t n = strlen(name);
    for (size_t i = 40; i + 4 + n <= hb; i++)
        if (rd32(b + i) == n && !memcmp(b + i + 4, name, n))
            return b + i + 4 + n; /* just after the name */
    return NULL;
}

static trav_status load_mod(const fixture *fx, void (*mod)(unsigned char *, size_t *), char *msg)
{
    size_t len = fx->file_len;
    unsigned char *b = malloc(len + 64);
    memcpy(b, fx->file, len);
    mod(b, &len);
    trav_cnn *c = (trav_cnn *)(uintptr_t)1;
    trav_error err;
    trav_error_clear(&err);
    trav_status st = trav_cnn_load_memory(b, len, &c, &err);
    if (st == TRAV_OK)
        trav_cnn_destroy(c);
    else
        assert_null(c);
    if (msg)
        strcpy(msg, err.msg);
    free(b);
    return st;
}

static void m_magic(unsigned char *b, size_t *n) { (void)n; b[0] = 'X'; }
static void m_version(unsigned char *b, size_t *n) { (void)n; wr32(b + 4, 2); }
static void m_trunc_head(unsigned char *b, size_t *n) { (void)b; *n = 100; }
static void m_trunc_tail(unsigned char *b, size_t *n) { (void)b; *n -= 1; }
static void m_trunc_half(unsigned char *b, size_t *n) { (void)b; *n /= 2; }
static void m_empty(unsigned char *b, size_t *n) { (void)b; *n = 0; }
static void m_trailing(unsigned char *b, size_t *n) { b[*n] = 0; *n += 1; }
static void m_flip_header(unsigned char *b, size_t *n) { (void)n; b[60] ^= 0x10; }
static void m_flip_tensor(unsigned char *b, size_t *n)
{
    (void)n;
    b[rd64(b + 20) + 1000000] ^= 0x01; /* inside a head weight */
}
static void m_flip_padding(unsigned char *b, size_t *n)
{
    (void)n;
    /* conv1.weight is 90 floats = 360 bytes, padded to 384: byte 370 is padding. */
    b[rd64(b + 20) + 370] ^= 0x01;
}
static void m_arch(unsigned char *b, size_t *n)
{
    (void)n;
    unsigned char *p = find_name(b, "arch");
    memcpy(p + 8, "trav-cnn-9", 10); /* type, length, then the string */
    fix_header_crc(b);
}
static void m_filters(unsigned char *b, size_t *n)
{
    (void)n;
    unsigned char *p = find_name(b, "arch.conv_filters");
    wr32(p + 4, 12);
    fix_header_crc(b);
}
static void m_speed_std(unsigned char *b, size_t *n)
{
    (void)n;
    unsigned char *p = find_name(b, "speed.std_mps");
    memset(p + 4, 0, 8); /* 0.0 */
    fix_header_crc(b);
}
static void m_nan_tensor(unsigned char *b, size_t *n)
{
    (void)n;
    unsigned char *data = b + rd64(b + 20);
    wr32(data + 8, 0x7fc00000u); /* conv1.weight[2] = NaN */
    unsigned char *e = find_name(b, "conv1.weight");
    /* dtype, ndim, 4 dims, offset, crc */
    wr32(e + 8 + 32 + 8, (uint32_t)crc32(0, data, 360));
    wr32(b + 36, (uint32_t)crc32(0, data, (uInt)rd64(b + 28)));
    fix_header_crc(b);
}
static void m_bad_dims(unsigned char *b, size_t *n)
{
    (void)n;
    unsigned char *e = find_name(b, "fc.weight");
    wr32(e + 8, 0xffffffu); /* dims[0] absurd */
    wr32(e + 12, 0xffffu);
    fix_header_crc(b);
}
static void m_nkv(unsigned char *b, size_t *n)
{
    (void)n;
    wr32(b + 12, rd32(b + 12) + 1); /* one more key than there is */
    fix_header_crc(b);
}

static void test_bad_files(void **state)
{
    fixture *fx = *state;
    char msg[TRAV_ERRMSG_MAX];
    struct {
        void (*mod)(unsigned char *, size_t *);
        trav_status want;
        const char *needle;
    } cases[] = {
        {m_magic, TRAV_E_FORMAT, "magic"},
        {m_version, TRAV_E_VERSION, "version 2"},
        {m_trunc_head, TRAV_E_FORMAT, "truncated"},
        {m_trunc_tail, TRAV_E_FORMAT, "truncated"},
        {m_trunc_half, TRAV_E_FORMAT, "truncated"},
        {m_empty, TRAV_E_FORMAT, "magic"},
        {m_trailing, TRAV_E_FORMAT, "trailing"},
        {m_flip_header, TRAV_E_CHECKSUM, "header"},
        {m_flip_tensor, TRAV_E_CHECKSUM, "tensor"},
        {m_flip_padding, TRAV_E_CHECKSUM, "payload"},
        {m_arch, TRAV_E_SHAPE, "trav-cnn-9"},
        {m_filters, TRAV_E_SHAPE, "arch.conv_filters"},
        {m_speed_std, TRAV_E_INVALID, "speed.std_mps"},
        {m_nan_tensor, TRAV_E_FORMAT, "conv1.weight"},
        {m_bad_dims, TRAV_E_FORMAT, "tensor entry"},
        {m_nkv, TRAV_E_FORMAT, ""},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        trav_status st = load_mod(fx, cases[i].mod, msg);
        if (st != cases[i].want || !strstr(msg, cases[i].needle))
            fail_msg("case %zu: got %s '%s', want %s containing '%s'", i, trav_status_name(st),
                     msg, trav_status_name(cases[i].want), cases[i].needle);
    }
    /* Every truncation length is refused cleanly (and never crashes). */
    for (size_t len = 0; len < fx->file_len; len += (len < 2000 ? 1 : 9973)) {
        trav_cnn *c;
        trav_error err;
        assert_int_equal(trav_cnn_load_memory(fx->file, len, &c, &err), TRAV_E_FORMAT);
    }
    /* Bit flips anywhere in the header are caught. */
    for (size_t i = 0; i < 2000; i += 7) {
        unsigned char *b = malloc(fx->file_len);
        memcpy(b, fx->file, fx->file_len);
        b[i] ^= 0x40;
        trav_cnn *c;
        trav_error err;
        assert_int_not_equal(trav_cnn_load_memory(b, fx->file_len, &c, &err), TRAV_OK);
        free(b);
    }
    trav_cnn *c;
    trav_error err;
    assert_int_equal(trav_cnn_load("/nonexistent/w.trvw", &c, &err), TRAV_E_IO);
    assert_non_null(strstr(err.msg, "/nonexistent/w.trvw"));
    assert_int_equal(trav_cnn_load("tests", &c, &err), TRAV_E_IO);
    assert_int_equal(trav_cnn_load(NULL, &c, &err), TRAV_E_INVALID);
    trav_cnn_destroy(NULL);
    trav_cnn_ws_destroy(NULL);
}

static void test_bad_inputs(void **state)
{
    fixture *fx = *state;
    trav_error err;
    int n = fx->n;
    float *P = malloc((size_t)n * TRAV_PATCH_SIZE * sizeof(float));
    float *V = malloc((size_t)n * sizeof(float));
    float *out = malloc((size_t)n * 3 * sizeof(float));
    memcpy(P, fx->patches, (size_t)n * TRAV_PATCH_SIZE * sizeof(float));
    memcpy(V, fx->speeds, (size_t)n * sizeof(float));
    P[5 * TRAV_PATCH_SIZE + 3 * 32 + 4] = NAN;
    V[9] = INFINITY;
    trav_cnn_ws *ws;
    assert_int_equal(trav_cnn_ws_create(fx->cnn, &ws, &err), TRAV_OK);
    trav_cnn_stats st;
    assert_int_equal(trav_cnn_run(fx->cnn, ws, P, V, (size_t)n, out, &st, &err),
                     TRAV_E_NONFINITE);
    assert_non_null(strstr(err.msg, "patch 5: height at row 3, col 4"));
    assert_int_equal(st.n_nonfinite, 2);
    float ref[1000];
    assert_int_equal(trav_cnn_run(fx->cnn, ws, fx->patches, fx->speeds, (size_t)n, ref, NULL, &err),
                     TRAV_OK);
    for (int i = 0; i < n; i++)
        for (int m = 0; m < 3; m++) {
            if (i == 5 || i == 9)
                assert_true(isnan(out[3 * i + m]));
            else
                assert_true(out[3 * i + m] == ref[3 * i + m]);
        }
    /* The parallel path reports the same first item. */
    assert_int_equal(trav_cnn_predict(fx->cnn, P, V, (size_t)n, out, 2, &st, &err),
                     TRAV_E_NONFINITE);
    assert_non_null(strstr(err.msg, "patch 5"));
    /* Speeds outside the trained range are evaluated and counted. */
    for (int i = 0; i < n; i++)
        V[i] = 10.0f;
    assert_int_equal(trav_cnn_run(fx->cnn, ws, fx->patches, V, (size_t)n, out, &st, &err),
                     TRAV_OK);
    assert_int_equal(st.n_speed_outside, n);
    assert_true(isfinite(out[0]));
    /* Workspace of another model; NULLs. */
    trav_cnn *other;
    assert_int_equal(trav_cnn_load_memory(fx->file, fx->file_len, &other, &err), TRAV_OK);
    assert_int_equal(trav_cnn_run(other, ws, P, V, 1, out, NULL, &err), TRAV_E_INVALID);
    assert_int_equal(trav_cnn_run(fx->cnn, ws, NULL, V, 1, out, NULL, &err), TRAV_E_INVALID);
    assert_int_equal(trav_cnn_run(NULL, ws, P, V, 1, out, NULL, &err), TRAV_E_INVALID);
    trav_cnn_ws *ws2;
    assert_int_equal(trav_cnn_ws_create(NULL, &ws2, &err), TRAV_E_INVALID);
    trav_cnn_destroy(other);
    trav_cnn_ws_destroy(ws);
    free(P);
    free(V);
    free(out);
}

/* A narrowed trav-cnn-2: its widths are read, and a width that is not a
 * multiple of 8, too wide, or not what the tensors have is refused. */
static void set_width(unsigned char *b, const char *key, int64_t v)
{
    unsigned char *p = find_name(b, key);
    assert_non_null(p);
    assert_int_equal(rd32(p), 1); /* i64 */
    for (int i = 0; i < 8; i++)
        p[4 + i] = (unsigned char)((uint64_t)v >> (8 * i));
    fix_header_crc(b);
}
static void fc_44(unsigned char *b, size_t *n) { (void)n; set_width(b, "arch.fc", 44); }
static void fc_264(unsigned char *b, size_t *n) { (void)n; set_width(b, "arch.fc", 264); }
static void fc_48(unsigned char *b, size_t *n) { (void)n; set_width(b, "arch.fc", 48); }
static void head_0(unsigned char *b, size_t *n) { (void)n; set_width(b, "arch.head_fc", 0); }

static void test_widths(void **state)
{
    fixture *fx = *state;
    trav_cnn_info in;
    trav_cnn_get_info(fx->cnn, &in);
    assert_string_equal(in.arch, TRAV_CNN_ARCH_DENSE);
    assert_int_equal(in.fc_width, 40);
    assert_int_equal(in.head_fc_width, 24);
    /* conv 10*9+10 + 10*10*4+10 + same, fc 210*40+40, heads 3 x (41*24+24 + 24*24+24 + 24+1) */
    assert_int_equal(in.n_params, 100 + 410 + 410 + 8440 + 3 * (1008 + 600 + 25));
    char msg[512];
    assert_int_equal(load_mod(fx, fc_44, msg), TRAV_E_SHAPE);
    assert_non_null(strstr(msg, "arch.fc = 44"));
    assert_int_equal(load_mod(fx, fc_264, msg), TRAV_E_SHAPE);
    assert_int_equal(load_mod(fx, head_0, msg), TRAV_E_SHAPE);
    assert_non_null(strstr(msg, "arch.head_fc = 0"));
    assert_int_equal(load_mod(fx, fc_48, msg), TRAV_E_SHAPE);
    assert_non_null(strstr(msg, "tensor fc.weight has shape 40x210, this network needs 48x210"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_golden),   cmocka_unit_test(test_invariance),
        cmocka_unit_test_setup_teardown(test_golden, setup_dense, teardown),
        cmocka_unit_test_setup_teardown(test_invariance, setup_dense, teardown),
        cmocka_unit_test_setup_teardown(test_offset_invariance, setup_dense, teardown),
        cmocka_unit_test_setup_teardown(test_dense_trunk, setup_dense, teardown),
        cmocka_unit_test_setup_teardown(test_golden, setup_narrow, teardown),
        cmocka_unit_test_setup_teardown(test_invariance, setup_narrow, teardown),
        cmocka_unit_test_setup_teardown(test_dense_trunk, setup_narrow, teardown),
        cmocka_unit_test_setup_teardown(test_widths, setup_narrow, teardown),
        cmocka_unit_test(test_info),     cmocka_unit_test(test_bad_files),
        cmocka_unit_test(test_bad_inputs),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
