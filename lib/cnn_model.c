/* The network model built from a TRVW container (lib/cnn_weights.c verifies the
 * container): the architecture's checks, packing the weights for the
 * kernels, the metadata and its getters (trav_cnn_meta_*), the kernel
 * choice, and freeing it.  Nothing here calls lib/cnn.c. */
#include "cnn_internal.h"
#include "cnn_weights_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define rd_u64 trav__rd_u64
#define rd_f64 trav__rd_f64
#define name_eq trav__name_eq
#define find_kv trav__trvw_find_kv
#define find_tensor trav__trvw_find_tensor
#define kv_number trav__trvw_kv_number
typedef trav__trvw_kv kv_view;
typedef trav__trvw_tensor tensor_view;
typedef trav__trvw image;

/* The tensors of the compiled architecture, in a fixed order. */
#define N_TENSORS 26
typedef struct {
    char name[32];
    uint32_t ndim;
    uint64_t dims[4];
} tensor_spec;

/* Conv kernel sizes and fc inputs of each architecture (index arch - 1). */
static const int arch_kernel[2][3] = {{3, 3, 3}, {3, 2, 2}};
static const int arch_features[2] = {TRAV_CNN_FEATURES, TRAV__V_FEATURES};

static void arch_tensors(tensor_spec spec[N_TENSORS], int arch, int F, int H)
{
    int k = 0;
    for (int l = 0; l < 3; l++) {
        const uint64_t ks = (uint64_t)arch_kernel[arch - 1][l];
        tensor_spec w = {"", 4, {TRAV__NF, l == 0 ? 1 : TRAV__NF, ks, ks}};
        snprintf(w.name, sizeof w.name, "conv%d.weight", l + 1);
        spec[k++] = w;
        tensor_spec b = {"", 1, {TRAV__NF, 0, 0, 0}};
        snprintf(b.name, sizeof b.name, "conv%d.bias", l + 1);
        spec[k++] = b;
    }
    spec[k++] = (tensor_spec){"fc.weight", 2, {(uint64_t)F, (uint64_t)arch_features[arch - 1], 0, 0}};
    spec[k++] = (tensor_spec){"fc.bias", 1, {(uint64_t)F, 0, 0, 0}};
    static const char heads[3] = {'L', 'E', 'A'};
    for (int h = 0; h < 3; h++) {
        const uint64_t in[3] = {(uint64_t)F + 1, (uint64_t)H, (uint64_t)H};
        const uint64_t outn[3] = {(uint64_t)H, (uint64_t)H, 1};
        static const char *const layer[3] = {"fc1", "fc2", "out"};
        for (int l = 0; l < 3; l++) {
            tensor_spec w = {"", 2, {outn[l], in[l], 0, 0}};
            snprintf(w.name, sizeof w.name, "%c.%s.weight", heads[h], layer[l]);
            spec[k++] = w;
            tensor_spec b = {"", 1, {outn[l], 0, 0, 0}};
            snprintf(b.name, sizeof b.name, "%c.%s.bias", heads[h], layer[l]);
            spec[k++] = b;
        }
    }
}

typedef struct {
    const char *key;
    int64_t value;
} arch_int;

/* The integer keys of each architecture (a file carries exactly these values). */
static const arch_int arch1_ints[] = {
    {"arch.input_rows", TRAV_CNN_IN_ROWS},   {"arch.input_cols", TRAV_CNN_IN_COLS},
    {"arch.conv_layers", TRAV_CNN_CONV_LAYERS}, {"arch.conv_filters", TRAV_CNN_CONV_FILTERS},
    {"arch.conv_kernel", TRAV_CNN_CONV_KERNEL}, {"arch.conv_padding", 1},
    {"arch.pool", 2},                          {"arch.fc", TRAV_CNN_FC},
    {"arch.head_fc", TRAV_CNN_HEAD_FC},        {"arch.head_layers", TRAV_CNN_HEAD_LAYERS},
    {NULL, 0},
};
static const arch_int arch2_ints[] = {
    {"arch.input_rows", TRAV_CNN_IN_ROWS},   {"arch.input_cols", TRAV_CNN_IN_COLS},
    {"arch.conv_layers", TRAV_CNN_CONV_LAYERS}, {"arch.conv_filters", TRAV_CNN_CONV_FILTERS},
    {"arch.conv_padding", 0},                  {"arch.conv1_zero_sum", 1},
    {"arch.pool", 2},                          {"arch.features", TRAV__V_FEATURES},
    {"arch.head_layers", TRAV_CNN_HEAD_LAYERS}, {NULL, 0},
};
/* trav-cnn-2's widths: "arch.fc" and "arch.head_fc" each a multiple of
 * TRAV_CNN_WIDTH_STEP up to TRAV_CNN_FC (the tensors' shapes follow). */
static const char *const arch2_widths[2] = {"arch.fc", "arch.head_fc"};

/* String keys: (key, value) pairs, NULL-terminated. */
static const char *const arch1_strs[] = {"arch.heads", "L,E,A", NULL};
static const char *const arch2_strs[] = {"arch.heads", "L,E,A", "arch.conv_kernels", "3,2,2",
                                         NULL};

static const char *const speed_keys[4] = {"speed.mean_mps", "speed.std_mps", "speed.min_mps",
                                          "speed.max_mps"};


/* The architecture this library runs, checked against a verified container:
 * keys, heads, speed normalisation, exactly the tensors with their shapes. */
static trav_status check_arch(const image *im, int *arch_out, int widths[2], trav_error *err)
{
    const char *nm = im->name;
    /* Architecture. */
    kv_view kv;
    if (!find_kv(im, "arch", &kv) || kv.type != TRAV__KV_STR)
        return trav_error_set(err, TRAV_E_FORMAT, "%s: no 'arch' string key", nm);
    int arch = 0;
    if (name_eq((const char *)kv.val, kv.n, TRAV_CNN_ARCH))
        arch = TRAV__ARCH_1;
    else if (name_eq((const char *)kv.val, kv.n, TRAV_CNN_ARCH_DENSE))
        arch = TRAV__ARCH_DENSE;
    else
        return trav_error_set(err, TRAV_E_SHAPE,
                              "%s: architecture '%.*s', this library runs '%s' and '%s'", nm,
                              (int)(kv.n > 64 ? 64 : kv.n), (const char *)kv.val, TRAV_CNN_ARCH,
                              TRAV_CNN_ARCH_DENSE);
    *arch_out = arch;
    const arch_int *ints = arch == TRAV__ARCH_1 ? arch1_ints : arch2_ints;
    for (size_t i = 0; ints[i].key; i++) {
        if (!find_kv(im, ints[i].key, &kv) || kv.type != TRAV__KV_I64)
            return trav_error_set(err, TRAV_E_FORMAT, "%s: no integer key '%s'", nm,
                                  ints[i].key);
        int64_t v = (int64_t)rd_u64(kv.val);
        if (v != ints[i].value)
            return trav_error_set(err, TRAV_E_SHAPE,
                                  "%s: %s = %lld, this library's network has %lld", nm,
                                  ints[i].key, (long long)v, (long long)ints[i].value);
    }
    widths[0] = TRAV_CNN_FC;
    widths[1] = TRAV_CNN_HEAD_FC;
    for (int i = 0; arch == TRAV__ARCH_DENSE && i < 2; i++) {
        if (!find_kv(im, arch2_widths[i], &kv) || kv.type != TRAV__KV_I64)
            return trav_error_set(err, TRAV_E_FORMAT, "%s: no integer key '%s'", nm,
                                  arch2_widths[i]);
        int64_t v = (int64_t)rd_u64(kv.val);
        if (v < TRAV_CNN_WIDTH_STEP || v > TRAV_CNN_FC || v % TRAV_CNN_WIDTH_STEP)
            return trav_error_set(err, TRAV_E_SHAPE,
                                  "%s: %s = %lld, this library runs multiples of %d up to %d",
                                  nm, arch2_widths[i], (long long)v, TRAV_CNN_WIDTH_STEP,
                                  TRAV_CNN_FC);
        widths[i] = (int)v;
    }
    const char *const *strs = arch == TRAV__ARCH_1 ? arch1_strs : arch2_strs;
    for (size_t i = 0; strs[i]; i += 2) {
        if (!find_kv(im, strs[i], &kv) || kv.type != TRAV__KV_STR)
            return trav_error_set(err, TRAV_E_FORMAT, "%s: no string key '%s'", nm, strs[i]);
        if (!name_eq((const char *)kv.val, kv.n, strs[i + 1]))
            return trav_error_set(err, TRAV_E_SHAPE, "%s: %s '%.*s', expected '%s'", nm, strs[i],
                                  (int)(kv.n > 64 ? 64 : kv.n), (const char *)kv.val,
                                  strs[i + 1]);
    }

    /* Speed normalisation. */
    double sp[4];
    for (int i = 0; i < 4; i++) {
        if (!find_kv(im, speed_keys[i], &kv) || !kv_number(&kv, &sp[i]))
            return trav_error_set(err, TRAV_E_FORMAT, "%s: no numeric key '%s'", nm,
                                  speed_keys[i]);
        if (!isfinite(sp[i]))
            return trav_error_set(err, TRAV_E_INVALID, "%s: %s is not finite", nm,
                                  speed_keys[i]);
    }
    if (!(sp[1] > 0))
        return trav_error_set(err, TRAV_E_INVALID, "%s: speed.std_mps = %g must be > 0", nm,
                              sp[1]);
    if (!(sp[2] <= sp[3]))
        return trav_error_set(err, TRAV_E_INVALID,
                              "%s: trained speed range [%g, %g] is empty", nm, sp[2], sp[3]);

    /* Tensors: exactly the architecture's, with its shapes, finite. */
    tensor_spec spec[N_TENSORS];
    arch_tensors(spec, arch, widths[0], widths[1]);
    for (int i = 0; i < N_TENSORS; i++) {
        tensor_view t;
        if (!find_tensor(im, spec[i].name, &t))
            return trav_error_set(err, TRAV_E_FORMAT, "%s: missing tensor %s", nm,
                                  spec[i].name);
        int same = t.ndim == spec[i].ndim;
        for (uint32_t d = 0; same && d < t.ndim; d++)
            same = t.dims[d] == spec[i].dims[d];
        if (!same) {
            char got[96] = "", want[96] = "";
            for (uint32_t d = 0; d < t.ndim; d++)
                snprintf(got + strlen(got), sizeof got - strlen(got), "%s%llu", d ? "x" : "",
                         (unsigned long long)t.dims[d]);
            for (uint32_t d = 0; d < spec[i].ndim; d++)
                snprintf(want + strlen(want), sizeof want - strlen(want), "%s%llu",
                         d ? "x" : "", (unsigned long long)spec[i].dims[d]);
            return trav_error_set(err, TRAV_E_SHAPE,
                                  "%s: tensor %s has shape %s, this network needs %s", nm,
                                  spec[i].name, got, want);
        }
    }
    if (im->n_tensors != N_TENSORS) {
        /* Find the first tensor that is not part of the architecture. */
        for (uint32_t i = 0; i < im->n_tensors; i++) {
            tensor_view t;
            trav__trvw_tensor_at(im, i, &t);
            int known = 0;
            for (int k = 0; k < N_TENSORS && !known; k++)
                known = name_eq(t.name, t.name_len, spec[k].name);
            if (!known)
                return trav_error_set(err, TRAV_E_SHAPE,
                                      "%s: unexpected tensor %.*s (another architecture?)", nm,
                                      (int)t.name_len, t.name);
        }
    }
    return TRAV_OK;
}

static void copy_f32(float *dst, const unsigned char *src, uint64_t n)
{
    memcpy(dst, src, (size_t)n * 4); /* little-endian host (cnn_internal.h) */
}

static size_t fc_floats(int K, int J)
{
    size_t Jp = (size_t)((J + TRAV__FC_R - 1) / TRAV__FC_R) * TRAV__FC_R;
    return Jp * (size_t)K + Jp;
}

/* Pack W[J][K] (row-major, as PyTorch stores nn.Linear.weight) for the kernel. */
static float *fc_pack(trav__fc *fc, float *mem, const unsigned char *w, const unsigned char *b,
                      int K, int J)
{
    fc->K = K;
    fc->J = J;
    fc->Jp = (J + TRAV__FC_R - 1) / TRAV__FC_R * TRAV__FC_R;
    fc->wp = mem;
    mem += (size_t)fc->Jp * K;
    fc->b = mem;
    mem += fc->Jp;
    for (int jb = 0; jb < fc->Jp / TRAV__FC_R; jb++)
        for (int k = 0; k < K; k++)
            for (int r = 0; r < TRAV__FC_R; r++) {
                int j = jb * TRAV__FC_R + r;
                float v = 0.0f;
                if (j < J)
                    memcpy(&v, w + ((size_t)j * K + k) * 4, 4);
                fc->wp[((size_t)jb * K + k) * TRAV__FC_R + r] = v;
            }
    for (int j = 0; j < fc->Jp; j++) {
        float v = 0.0f;
        if (j < J)
            memcpy(&v, b + (size_t)j * 4, 4);
        fc->b[j] = v;
    }
    return mem;
}

static char *dup_n(const void *s, size_t n)
{
    char *d = trav__malloc(n + 1);
    if (d) {
        memcpy(d, s, n);
        d[n] = '\0';
    }
    return d;
}

/* ---- the kernel choice ---- */

static const trav__cnn_kernels *kernels_by_name(const char *name)
{
    if (!strcmp(name, "c"))
        return &trav__cnn_kern_c;
#ifdef TRAV__CNN_X86
    __builtin_cpu_init();
    if (!strcmp(name, "avx2") && __builtin_cpu_supports("avx2") &&
        __builtin_cpu_supports("fma"))
        return &trav__cnn_kern_avx2;
    if (!strcmp(name, "avx512") && __builtin_cpu_supports("avx512f"))
        return &trav__cnn_kern_avx512;
#endif
    return NULL;
}

/* The fastest variant this CPU runs; TRAV_CNN_KERNEL=avx512|avx2|c selects
 * another (for benchmarks and debugging; ignored when unsupported). */
const trav__cnn_kernels *trav__cnn_best_kernels(void)
{
    const char *env = getenv("TRAV_CNN_KERNEL");
    if (env && *env) {
        const trav__cnn_kernels *k = kernels_by_name(env);
        if (k)
            return k;
    }
    const trav__cnn_kernels *k;
    if ((k = kernels_by_name("avx512")) || (k = kernels_by_name("avx2")))
        return k;
    return &trav__cnn_kern_c;
}

const char *trav_cnn_kernel_name(void) { return trav__cnn_best_kernels()->name; }

trav_status trav__cnn_set_kernel(trav_cnn *cnn, const char *name)
{
    const trav__cnn_kernels *k = cnn && name ? kernels_by_name(name) : NULL;
    if (!k)
        return TRAV_E_UNSUPPORTED;
    cnn->kern = k;
    return TRAV_OK;
}

/* ---- the metadata (the model's copy of the file's key-value pairs) ---- */

static const trav__kv *kv_find(const trav_cnn *cnn, const char *key)
{
    if (!cnn || !key)
        return NULL;
    for (size_t i = 0; i < cnn->n_kv; i++)
        if (!strcmp(cnn->kv[i].key, key))
            return &cnn->kv[i];
    return NULL;
}

trav_status trav_cnn_meta_str(const trav_cnn *cnn, const char *key, const char **out)
{
    const trav__kv *k = kv_find(cnn, key);
    if (!k || !out)
        return TRAV_E_NOTFOUND;
    if (k->type != TRAV__KV_STR)
        return TRAV_E_SHAPE;
    *out = k->s;
    return TRAV_OK;
}

trav_status trav_cnn_meta_f64(const trav_cnn *cnn, const char *key, double *out)
{
    const trav__kv *k = kv_find(cnn, key);
    if (!k || !out)
        return TRAV_E_NOTFOUND;
    if (k->type != TRAV__KV_F64 && k->type != TRAV__KV_I64)
        return TRAV_E_SHAPE;
    *out = k->f;
    return TRAV_OK;
}

size_t trav_cnn_meta_count(const trav_cnn *cnn) { return cnn ? cnn->n_kv : 0; }

const char *trav_cnn_meta_key(const trav_cnn *cnn, size_t i)
{
    return cnn && i < cnn->n_kv ? cnn->kv[i].key : NULL;
}

/* ---- building and freeing the model ---- */

void trav__cnn_free(trav_cnn *cnn)
{
    if (!cnn)
        return;
    for (size_t i = 0; i < cnn->n_kv; i++) {
        free(cnn->kv[i].key);
        free(cnn->kv[i].s);
        free(cnn->kv[i].fa);
    }
    free(cnn->kv);
    free(cnn->mem);
    free(cnn);
}

static const char *kv_str(const trav_cnn *cnn, const char *key)
{
    const char *s = "";
    trav_cnn_meta_str(cnn, key, &s);
    return s;
}

trav_status trav__cnn_parse(const unsigned char *buf, size_t len, const char *name,
                            trav_cnn **out, trav_error *err)
{
    if (!out)
        return trav_error_set(err, TRAV_E_INVALID, "NULL output pointer");
    *out = NULL;
    if (!buf && len)
        return trav_error_set(err, TRAV_E_INVALID, "NULL buffer");
    image im;
    int arch = 0, widths[2] = {0, 0};
    trav_status st = trav__trvw_open(&im, buf, len, name, err);
    if (st == TRAV_OK)
        st = check_arch(&im, &arch, widths, err);
    if (st != TRAV_OK)
        return st;

    /* Pass 2: allocate and fill. */
    trav_cnn *cnn = trav__calloc(1, sizeof *cnn);
    if (!cnn)
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory loading %s", name);
    cnn->arch = arch;
    cnn->n_features = arch_features[arch - 1];
    const int F = widths[0], H = widths[1];
    cnn->fc_width = F;
    cnn->head_width = H;
    size_t nfl = fc_floats(cnn->n_features, F) +
                 3 * (fc_floats(F + 1, H) + fc_floats(H, H) + fc_floats(H, 1));
    cnn->mem = trav__malloc(nfl * sizeof(float));
    cnn->kv = trav__calloc(im.n_kv ? im.n_kv : 1, sizeof *cnn->kv);
    if (!cnn->mem || !cnn->kv) {
        trav__cnn_free(cnn);
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory loading %s", name);
    }
    for (uint32_t i = 0; i < im.n_kv; i++) {
        kv_view v;
        trav__trvw_kv_at(&im, i, &v);
        trav__kv *k = &cnn->kv[i];
        cnn->n_kv = i + 1;
        k->type = (int)v.type;
        k->key = dup_n(v.key, v.key_len);
        int ok = k->key != NULL;
        if (v.type == TRAV__KV_I64) {
            k->i = (int64_t)rd_u64(v.val);
            k->f = (double)k->i;
        } else if (v.type == TRAV__KV_F64) {
            k->f = rd_f64(v.val);
        } else if (v.type == TRAV__KV_STR) {
            k->s = dup_n(v.val, v.n);
            ok = ok && k->s;
        } else {
            k->n = v.n;
            k->fa = trav__malloc((v.n ? v.n : 1) * sizeof(double));
            ok = ok && k->fa;
            for (size_t e = 0; ok && e < v.n; e++)
                k->fa[e] = rd_f64(v.val + 8 * e);
        }
        if (!ok) {
            trav__cnn_free(cnn);
            return trav_error_set(err, TRAV_E_NOMEM, "out of memory loading %s", name);
        }
    }

    const unsigned char *data = buf + im.data_offset;
    tensor_view t, tb;
    for (int l = 0; l < 3; l++) {
        char wn[32], bn[32];
        snprintf(wn, sizeof wn, "conv%d.weight", l + 1);
        snprintf(bn, sizeof bn, "conv%d.bias", l + 1);
        find_tensor(&im, wn, &t);
        find_tensor(&im, bn, &tb);
        copy_f32(cnn->conv_w[l], data + t.offset, t.count);
        copy_f32(cnn->conv_b[l], data + tb.offset, tb.count);
    }
    float *m = cnn->mem;
    find_tensor(&im, "fc.weight", &t);
    find_tensor(&im, "fc.bias", &tb);
    m = fc_pack(&cnn->fc, m, data + t.offset, data + tb.offset, cnn->n_features, F);
    static const char heads[3] = {'L', 'E', 'A'};
    static const char *const layer[3] = {"fc1", "fc2", "out"};
    const int K[3] = {F + 1, H, H};
    const int J[3] = {H, H, 1};
    for (int h = 0; h < 3; h++)
        for (int l = 0; l < 3; l++) {
            char wn[32], bn[32];
            snprintf(wn, sizeof wn, "%c.%s.weight", heads[h], layer[l]);
            snprintf(bn, sizeof bn, "%c.%s.bias", heads[h], layer[l]);
            find_tensor(&im, wn, &t);
            find_tensor(&im, bn, &tb);
            m = fc_pack(&cnn->head[h][l], m, data + t.offset, data + tb.offset, K[l], J[l]);
        }
    cnn->n_params = 0;
    {
        tensor_spec spec[N_TENSORS];
        arch_tensors(spec, arch, F, H);
        for (int i = 0; i < N_TENSORS; i++) {
            find_tensor(&im, spec[i].name, &t);
            cnn->n_params += (size_t)t.count;
        }
    }
    if (arch == TRAV__ARCH_DENSE) {
        /* The dense sweep feeds raw heights, the per-patch path heights minus
         * the pose's: they agree only if the first kernels ignore an offset. */
        for (int o = 0; o < TRAV__NF; o++) {
            double sum = 0.0, mag = 0.0;
            for (int q = 0; q < 9; q++) {
                sum += cnn->conv_w[0][o * 9 + q];
                mag += fabs(cnn->conv_w[0][o * 9 + q]);
            }
            if (!(fabs(sum) <= 1e-5 * mag + 1e-30)) {
                trav__cnn_free(cnn);
                return trav_error_set(err, TRAV_E_INVALID,
                                      "%s: conv1 kernel %d sums to %g; trav-cnn-2 needs "
                                      "zero-sum first kernels", name, o, sum);
            }
        }
    }

    trav_cnn_meta_f64(cnn, "speed.mean_mps", &cnn->speed_mean);
    trav_cnn_meta_f64(cnn, "speed.std_mps", &cnn->speed_std);
    trav_cnn_meta_f64(cnn, "speed.min_mps", &cnn->speed_min);
    trav_cnn_meta_f64(cnn, "speed.max_mps", &cnn->speed_max);

    trav_cnn_info *in = &cnn->info;
    in->format_version = TRAV_CNN_FORMAT_VERSION;
    in->arch = kv_str(cnn, "arch");
    in->speed_mean_mps = cnn->speed_mean;
    in->speed_std_mps = cnn->speed_std;
    in->speed_min_mps = cnn->speed_min;
    in->speed_max_mps = cnn->speed_max;
    in->val_loss = NAN;
    trav_cnn_meta_f64(cnn, "train.val_loss", &in->val_loss);
    for (int i = 0; i < 3; i++)
        in->val_mae[i] = NAN;
    for (size_t i = 0; i < cnn->n_kv; i++)
        if (!strcmp(cnn->kv[i].key, "train.val_mae") && cnn->kv[i].type == TRAV__KV_F64A)
            for (size_t e = 0; e < 3 && e < cnn->kv[i].n; e++)
                in->val_mae[e] = cnn->kv[i].fa[e];
    in->dataset = kv_str(cnn, "train.dataset");
    in->git_commit = kv_str(cnn, "train.git_commit");
    in->date = kv_str(cnn, "train.date");
    in->n_params = cnn->n_params;
    in->fc_width = F;
    in->head_fc_width = H;
    cnn->kern = trav__cnn_best_kernels();
    *out = cnn;
    return TRAV_OK;
}
