/* Colour maps and colour scales (value range, log scale, nodata, ticks). */
#include "image_internal.h"
#include "internal.h"

#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

/* Control points (position in [0, 1], r, g, b in [0, 1]); colours between
 * them are interpolated linearly in sRGB. */
typedef struct {
    float t, r, g, b;
} stop;

/* viridis (matplotlib's, by van der Walt and Smith, CC0): every 8th of its
 * 256 entries, which keeps the linear interpolation within one 8-bit level. */
static const stop viridis[] = {
    {0 / 255.f, 0.267004f, 0.004874f, 0.329415f},   {8 / 255.f, 0.277018f, 0.050344f, 0.375715f},
    {16 / 255.f, 0.282327f, 0.094955f, 0.417331f},  {24 / 255.f, 0.282884f, 0.135920f, 0.453427f},
    {32 / 255.f, 0.278826f, 0.175490f, 0.483397f},  {40 / 255.f, 0.270595f, 0.214069f, 0.507052f},
    {48 / 255.f, 0.258965f, 0.251537f, 0.524736f},  {56 / 255.f, 0.244972f, 0.287675f, 0.537260f},
    {64 / 255.f, 0.229739f, 0.322361f, 0.545706f},  {72 / 255.f, 0.214298f, 0.355619f, 0.551184f},
    {80 / 255.f, 0.199430f, 0.387607f, 0.554642f},  {88 / 255.f, 0.185556f, 0.418570f, 0.556753f},
    {96 / 255.f, 0.172719f, 0.448791f, 0.557885f},  {104 / 255.f, 0.160665f, 0.478540f, 0.558115f},
    {112 / 255.f, 0.149039f, 0.508051f, 0.557250f}, {120 / 255.f, 0.137770f, 0.537492f, 0.554906f},
    {128 / 255.f, 0.127568f, 0.566949f, 0.550556f}, {136 / 255.f, 0.120565f, 0.596422f, 0.543611f},
    {144 / 255.f, 0.120638f, 0.625828f, 0.533488f}, {152 / 255.f, 0.132268f, 0.655014f, 0.519661f},
    {160 / 255.f, 0.157851f, 0.683765f, 0.501686f}, {168 / 255.f, 0.196571f, 0.711827f, 0.479221f},
    {176 / 255.f, 0.246070f, 0.738910f, 0.452024f}, {184 / 255.f, 0.304148f, 0.764704f, 0.419943f},
    {192 / 255.f, 0.369214f, 0.788888f, 0.382914f}, {200 / 255.f, 0.440137f, 0.811138f, 0.340967f},
    {208 / 255.f, 0.515992f, 0.831158f, 0.294279f}, {216 / 255.f, 0.595839f, 0.848717f, 0.243329f},
    {224 / 255.f, 0.678489f, 0.863742f, 0.189503f}, {232 / 255.f, 0.762373f, 0.876424f, 0.137064f},
    {240 / 255.f, 0.845561f, 0.887322f, 0.099702f}, {248 / 255.f, 0.926106f, 0.897330f, 0.104071f},
    {255 / 255.f, 0.993248f, 0.906157f, 0.143936f},
};

/* magma (same source), every 16th entry, listed dark to light; the cost
 * map runs it backwards (pale = cheap, dark = expensive). */
static const stop magma[] = {
    {0 / 255.f, 0.001462f, 0.000466f, 0.013866f},   {16 / 255.f, 0.039608f, 0.031090f, 0.133515f},
    {32 / 255.f, 0.113094f, 0.065492f, 0.276784f},  {48 / 255.f, 0.211718f, 0.061992f, 0.418647f},
    {64 / 255.f, 0.316654f, 0.071690f, 0.485380f},  {80 / 255.f, 0.414709f, 0.110431f, 0.504662f},
    {96 / 255.f, 0.512831f, 0.148179f, 0.507648f},  {112 / 255.f, 0.613617f, 0.181811f, 0.498536f},
    {128 / 255.f, 0.716387f, 0.214982f, 0.475290f}, {144 / 255.f, 0.816914f, 0.255895f, 0.436461f},
    {160 / 255.f, 0.904281f, 0.319610f, 0.388137f}, {176 / 255.f, 0.960949f, 0.418323f, 0.359630f},
    {192 / 255.f, 0.986700f, 0.535582f, 0.382210f}, {208 / 255.f, 0.996096f, 0.653659f, 0.446213f},
    {224 / 255.f, 0.996898f, 0.769591f, 0.534892f}, {240 / 255.f, 0.992440f, 0.884330f, 0.640099f},
    {255 / 255.f, 0.987053f, 0.991438f, 0.749504f},
};

/* Traversability: ColorBrewer RdYlGn (11 classes), red = 0 = poor,
 * green = 1 = good. */
#define HX(v) {0, ((v) >> 16) / 255.f, (((v) >> 8) & 255) / 255.f, ((v) & 255) / 255.f}
static const stop rdylgn[] = {
    HX(0xa50026), HX(0xd73027), HX(0xf46d43), HX(0xfdae61), HX(0xfee08b), HX(0xffffbf),
    HX(0xd9ef8b), HX(0xa6d96a), HX(0x66bd63), HX(0x1a9850), HX(0x006837),
};
/* Differences: ColorBrewer RdBu reversed, blue = 0 (negative), near-white
 * centre, red = 1 (positive). */
static const stop rdbu[] = {
    HX(0x053061), HX(0x2166ac), HX(0x4393c3), HX(0x92c5de), HX(0xd1e5f0), HX(0xf7f7f7),
    HX(0xfddbc7), HX(0xf4a582), HX(0xd6604d), HX(0xb2182b), HX(0x67001f),
};
#undef HX

#define NSTOPS(a) ((int)(sizeof(a) / sizeof(a[0])))

/* Interpolate; uniform tables (t fields all 0) are spaced evenly. */
static trav_render_rgba interp(const stop *s, int n, int uniform, double t)
{
    int k;
    double f;
    if (uniform) {
        double u = t * (n - 1);
        k = (int)floor(u);
        if (k >= n - 1)
            k = n - 2;
        f = u - k;
    } else {
        k = 0;
        while (k < n - 2 && t > s[k + 1].t)
            k++;
        f = (t - s[k].t) / (s[k + 1].t - s[k].t);
    }
    f = f < 0 ? 0 : f > 1 ? 1 : f;
    trav_render_rgba c;
    c.r = (uint8_t)lrint(255.0 * (s[k].r + f * (s[k + 1].r - s[k].r)));
    c.g = (uint8_t)lrint(255.0 * (s[k].g + f * (s[k + 1].g - s[k].g)));
    c.b = (uint8_t)lrint(255.0 * (s[k].b + f * (s[k + 1].b - s[k].b)));
    c.a = 255;
    return c;
}

trav_render_rgba trav_render_colormap_lookup(trav_render_cmap cmap, double t)
{
    trav_render_rgba none = {0, 0, 0, 0};
    if (isnan(t))
        return none;
    t = t < 0 ? 0 : t > 1 ? 1 : t;
    switch (cmap) {
    case TRAV_RENDER_CMAP_VIRIDIS: return interp(viridis, NSTOPS(viridis), 0, t);
    case TRAV_RENDER_CMAP_TRAV: return interp(rdylgn, NSTOPS(rdylgn), 1, t);
    case TRAV_RENDER_CMAP_TRAV_R: return interp(rdylgn, NSTOPS(rdylgn), 1, 1.0 - t);
    case TRAV_RENDER_CMAP_COST: return interp(magma, NSTOPS(magma), 0, 1.0 - t);
    case TRAV_RENDER_CMAP_GRAY: {
        uint8_t v = (uint8_t)lrint(255.0 * t);
        trav_render_rgba c = {v, v, v, 255};
        return c;
    }
    case TRAV_RENDER_CMAP_DIVERGING: return interp(rdbu, NSTOPS(rdbu), 1, t);
    }
    return none;
}

static const char *const cmap_names[TRAV_RENDER_CMAP_COUNT] = {"viridis", "trav", "trav_r",
                                                         "cost",    "gray", "diverging"};

const char *trav_render_colormap_name(trav_render_cmap cmap)
{
    if ((int)cmap < 0 || (int)cmap >= TRAV_RENDER_CMAP_COUNT)
        return NULL;
    return cmap_names[cmap];
}

trav_status trav_render_colormap_parse(const char *name, trav_render_cmap *out, trav_error *err)
{
    if (!name || !out)
        return trav_error_set(err, TRAV_E_INVALID, "colour map: NULL argument");
    for (int k = 0; k < TRAV_RENDER_CMAP_COUNT; k++)
        if (!strcasecmp(name, cmap_names[k])) {
            *out = (trav_render_cmap)k;
            return TRAV_OK;
        }
    if (!strcasecmp(name, "grey")) {
        *out = TRAV_RENDER_CMAP_GRAY;
        return TRAV_OK;
    }
    return trav_error_set(err, TRAV_E_INVALID,
                          "unknown colour map '%s' (viridis, trav, trav_r, cost, gray, diverging)",
                          name);
}

trav_render_colorscale trav_render_colorscale_default(void)
{
    trav_render_colorscale cs;
    cs.cmap = TRAV_RENDER_CMAP_VIRIDIS;
    cs.vmin = NAN;
    cs.vmax = NAN;
    cs.log_scale = 0;
    cs.nodata.r = cs.nodata.g = cs.nodata.b = 200;
    cs.nodata.a = 255;
    return cs;
}

trav_status trav__colorscale_resolve_multi(trav_render_colorscale *cs, const float *const *vals,
                                          const size_t *ns, int k_arrays, trav_error *err)
{
    if (!cs)
        return trav_error_set(err, TRAV_E_INVALID, "colour scale: NULL");
    if ((int)cs->cmap < 0 || (int)cs->cmap >= TRAV_RENDER_CMAP_COUNT)
        return trav_error_set(err, TRAV_E_INVALID, "colour scale: unknown colour map %d",
                              (int)cs->cmap);
    if (isinf(cs->vmin) || isinf(cs->vmax))
        return trav_error_set(err, TRAV_E_INVALID, "colour scale: infinite range limit");
    int given = !isnan(cs->vmin) && !isnan(cs->vmax) && cs->vmin < cs->vmax;
    if (given) {
        if (cs->log_scale && !(cs->vmin > 0))
            return trav_error_set(err, TRAV_E_INVALID,
                                  "colour scale: a log scale needs a positive range, got "
                                  "[%g, %g]",
                                  cs->vmin, cs->vmax);
        return TRAV_OK;
    }
    /* One given limit is kept when it is consistent with the data. */
    double lo = INFINITY, hi = -INFINITY;
    for (int a = 0; a < k_arrays; a++) {
        const float *values = vals[a];
        if (!values)
            continue;
        for (size_t k = 0; k < ns[a]; k++) {
            double v = values[k];
            if (!isfinite(v) || (cs->log_scale && !(v > 0)))
                continue;
            if (v < lo)
                lo = v;
            if (v > hi)
                hi = v;
        }
    }
    if (!(lo <= hi)) {
        lo = cs->log_scale ? 0.1 : 0.0;
        hi = 1.0;
    }
    if (!isnan(cs->vmin) && cs->vmin < hi && (!cs->log_scale || cs->vmin > 0))
        lo = cs->vmin;
    if (!isnan(cs->vmax) && cs->vmax > lo)
        hi = cs->vmax;
    if (cs->cmap == TRAV_RENDER_CMAP_DIVERGING && !cs->log_scale && isnan(cs->vmin) &&
        isnan(cs->vmax)) {
        double m = fmax(fabs(lo), fabs(hi));
        lo = -m;
        hi = m;
    }
    if (!(lo < hi)) {
        if (cs->log_scale) {
            lo = lo / 2;
            hi = hi * 2;
        } else if (lo == 0 && hi == 0) {
            lo = -0.5;
            hi = 0.5;
        } else {
            /* relative for huge values, where v - 0.5 == v */
            double h = fmax(0.5, 1e-6 * fabs(lo));
            lo -= h;
            hi += h;
            if (!(lo < hi && isfinite(hi - lo))) {
                lo = -0.5 * DBL_MAX;
                hi = 0.5 * DBL_MAX;
            }
        }
    }
    cs->vmin = lo;
    cs->vmax = hi;
    return TRAV_OK;
}

trav_status trav_render_colorscale_resolve(trav_render_colorscale *cs, const float *values,
                                           size_t n, trav_error *err)
{
    return trav__colorscale_resolve_multi(cs, &values, &n, 1, err);
}

double trav_render_colorscale_norm(const trav_render_colorscale *cs, double v)
{
    if (isnan(v))
        return NAN;
    double t;
    if (cs->log_scale) {
        if (!(v > 0))
            return NAN;
        t = (log(v) - log(cs->vmin)) / (log(cs->vmax) - log(cs->vmin));
    } else {
        t = (v - cs->vmin) / (cs->vmax - cs->vmin);
    }
    return t < 0 ? 0 : t > 1 ? 1 : t;
}

trav_render_rgba trav_render_colorscale_color(const trav_render_colorscale *cs, double v)
{
    double t = trav_render_colorscale_norm(cs, v);
    if (isnan(t))
        return cs->nodata;
    return trav_render_colormap_lookup(cs->cmap, t);
}

/* ------------------------------------------------------------------------
 * Ticks
 * ------------------------------------------------------------------------ */

static double nice_step(double raw)
{
    double mag = pow(10.0, floor(log10(raw)));
    double f = raw / mag;
    double s = f <= 1.0 + 1e-9 ? 1 : f <= 2.0 + 1e-9 ? 2 : f <= 5.0 + 1e-9 ? 5 : 10;
    return s * mag;
}

static int linear_ticks(double lo, double hi, int n_target, double *ticks, int cap)
{
    if (n_target < 2)
        n_target = 2;
    double step = nice_step((hi - lo) / (n_target - 1));
    double eps = step * 1e-6;
    int n = 0;
    for (double k = ceil((lo - eps) / step); n < cap; k += 1.0) {
        double v = k * step;
        if (v > hi + eps)
            break;
        if (fabs(v) < eps)
            v = 0.0;
        ticks[n++] = v;
    }
    return n;
}

int trav_render_colorscale_ticks(const trav_render_colorscale *cs, int n_target, double *ticks,
                                 int cap)
{
    if (!cs || !ticks || cap < 1 || !(cs->vmin < cs->vmax))
        return 0;
    if (n_target < 2)
        n_target = 2;
    if (!cs->log_scale)
        return linear_ticks(cs->vmin, cs->vmax, n_target, ticks, cap);
    double l0 = log10(cs->vmin), l1 = log10(cs->vmax);
    double eps = 1e-9;
    int d0 = (int)ceil(l0 - eps), d1 = (int)floor(l1 + eps);
    int ndec = d1 - d0 + 1;
    int n = 0;
    if (ndec >= 3 || (ndec >= 2 && n_target <= 3)) {
        int every = (ndec + n_target - 1) / n_target;
        if (every < 1)
            every = 1;
        for (int d = d0; d <= d1 && n < cap; d += every)
            ticks[n++] = pow(10.0, d);
        return n;
    }
    /* Few decades: 1, 2, 5 per decade. */
    static const double mult[3] = {1, 2, 5};
    for (int d = (int)floor(l0) ; d <= d1 + 1 && n < cap; d++)
        for (int m = 0; m < 3 && n < cap; m++) {
            double v = mult[m] * pow(10.0, d);
            if (v >= cs->vmin * (1 - eps) && v <= cs->vmax * (1 + eps))
                ticks[n++] = v;
        }
    if (n >= 2)
        return n;
    return linear_ticks(cs->vmin, cs->vmax, n_target, ticks, cap);
}

void trav_render_format_tick(double v, double step, char *buf, size_t cap)
{
    if (!buf || cap == 0)
        return;
    double a = fabs(v);
    if (a <= fabs(step) * 1e-6) {
        snprintf(buf, cap, "0");
        return;
    }
    if (a >= 1e5 || a < 1e-4) {
        snprintf(buf, cap, "%.3g", v);
        return;
    }
    step = fabs(step);
    int dec = 0;
    if (step > 0 && step < 1) {
        dec = (int)ceil(-log10(step) - 1e-9);
        /* e.g. step 0.25: one more digit than 0.2 would need */
        double scaled = step * pow(10.0, dec);
        if (fabs(scaled - floor(scaled + 0.5)) > 1e-6)
            dec++;
    }
    if (dec > 8)
        dec = 8;
    snprintf(buf, cap, "%.*f", dec, v);
    if (!strncmp(buf, "-0", 2) && strspn(buf + 1, "0.") == strlen(buf + 1))
        memmove(buf, buf + 1, strlen(buf));
}
