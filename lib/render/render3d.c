/* OSMesa off-screen 3D terrain renders (see trav/render3d.h). */
#include "trav/render3d.h"
#include "internal.h"

#include <GL/osmesa.h>
#include <GL/gl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEG (3.14159265358979323846 / 180.0)
#define SUPERSAMPLE 2

/* Bilinear value of a pixel-centre grid at (x, y); NaN outside or on nodata. */
static float grid_value(const float *v, const trav_grid *g, double x, double y)
{
    double u = (x - g->x0_m) / g->cell_m, w = (g->y0_m - y) / g->cell_m;
    if (g->nx == 1) u = 0;
    if (g->ny == 1) w = 0;
    if (!(u >= -0.5 && w >= -0.5 && u <= g->nx - 0.5 && w <= g->ny - 0.5))
        return NAN;
    u = u < 0 ? 0 : (u > g->nx - 1 ? g->nx - 1 : u);
    w = w < 0 ? 0 : (w > g->ny - 1 ? g->ny - 1 : w);
    int64_t i = (int64_t)u, j = (int64_t)w;
    if (i > g->nx - 2) i = g->nx > 1 ? g->nx - 2 : 0;
    if (j > g->ny - 2) j = g->ny > 1 ? g->ny - 2 : 0;
    double fu = g->nx > 1 ? u - i : 0, fw = g->ny > 1 ? w - j : 0;
    int64_t i1 = g->nx > 1 ? i + 1 : i, j1 = g->ny > 1 ? j + 1 : j;
    double a = v[j * g->nx + i], b = v[j * g->nx + i1];
    double c = v[j1 * g->nx + i], d = v[j1 * g->nx + i1];
    /* nodata next to the point: show nodata rather than a blend */
    if (!isfinite(a) || !isfinite(b) || !isfinite(c) || !isfinite(d)) {
        int64_t ni = (int64_t)floor(u + 0.5), nj = (int64_t)floor(w + 0.5);
        return v[nj * g->nx + ni];
    }
    double top = a + fu * (b - a), bot = c + fu * (d - c);
    return (float)(top + fw * (bot - top));
}

static void look_at(double ex, double ey, double ez, double cx, double cy, double cz, double m[16])
{
    double f[3] = {cx - ex, cy - ey, cz - ez};
    double fl = sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    for (int k = 0; k < 3; k++) f[k] /= fl;
    double up[3] = {0, 0, 1};
    double s[3] = {f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2], f[0] * up[1] - f[1] * up[0]};
    double sl = sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
    for (int k = 0; k < 3; k++) s[k] /= sl;
    double u[3] = {s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2], s[0] * f[1] - s[1] * f[0]};
    double r[16] = {s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0,
                    -(s[0] * ex + s[1] * ey + s[2] * ez), -(u[0] * ex + u[1] * ey + u[2] * ez),
                    f[0] * ex + f[1] * ey + f[2] * ez, 1};
    memcpy(m, r, sizeof r);
}

static trav_status check_params(const trav_render_3d_params *p, trav_error *err)
{
    if (p->width_px < 16 || p->height_px < 16 || p->width_px > 8192 || p->height_px > 8192)
        return trav_error_set(err, TRAV_E_INVALID, "picture size %d x %d must be within 16..8192",
                              p->width_px, p->height_px);
    if (!isfinite(p->azimuth_deg) || !isfinite(p->elevation_deg) || p->elevation_deg <= 0 ||
        p->elevation_deg > 90)
        return trav_error_set(err, TRAV_E_INVALID,
                              "camera azimuth %g / elevation %g deg: elevation must be in (0, 90]",
                              p->azimuth_deg, p->elevation_deg);
    if (!isfinite(p->z_scale) || p->z_scale <= 0 || p->z_scale > 100)
        return trav_error_set(err, TRAV_E_INVALID, "vertical exaggeration %g must be in (0, 100]",
                              p->z_scale);
    if (p->max_side_vertices < 2 || p->max_side_vertices > 4096)
        return trav_error_set(err, TRAV_E_INVALID, "mesh size %d must be within 2..4096",
                              p->max_side_vertices);
    if (!isfinite(p->path_width_px) || p->path_width_px <= 0 || p->path_width_px > 1000 ||
        !isfinite(p->path_lift_m) || fabs(p->path_lift_m) > 1e4)
        return trav_error_set(err, TRAV_E_INVALID,
                              "path width %g px must be in (0, 1000], lift %g m in [-1e4, 1e4]",
                              p->path_width_px, p->path_lift_m);
    return TRAV_OK;
}

/* The arguments' checks; resolves p->scale on the values.  TRAV_OK or the
 * error. */
static trav_status check_inputs(const float *values, const trav_grid *values_grid,
                                trav_render_3d_params *p, const trav_render_3d_path *paths,
                                size_t n_paths, trav_error *err)
{
    trav_status st = check_params(p, err);
    if (st != TRAV_OK)
        return st;
    if (values && (!values_grid || values_grid->nx < 1 || values_grid->ny < 1 ||
                   values_grid->nx > TRAV_GRID_MAX_DIM || values_grid->ny > TRAV_GRID_MAX_DIM ||
                   values_grid->nx * values_grid->ny > TRAV_GRID_MAX_CELLS ||
                   !(values_grid->cell_m > 0) || !isfinite(values_grid->cell_m) ||
                   !isfinite(values_grid->x0_m) || !isfinite(values_grid->y0_m)))
        return trav_error_set(err, TRAV_E_INVALID, "values given without a valid grid");
    for (size_t k = 0; k < n_paths; k++)
        if (paths[k].n && !paths[k].xy)
            return trav_error_set(err, TRAV_E_INVALID, "path %zu has no points", k);
    if (values) {
        size_t nv = (size_t)values_grid->nx * (size_t)values_grid->ny;
        if ((st = trav_render_colorscale_resolve(&p->scale, values, nv, err)) != TRAV_OK)
            return st;
    }
    return TRAV_OK;
}

/* The terrain's extent and heights; the scene is centred on (xc, yc, zc). */
typedef struct {
    float zmin, zmax;
    double xmin, xmax, ymin, ymax;
    double xc, yc, zc;
} scene_frame;

static scene_frame frame_of(const trav_hmap *terrain)
{
    scene_frame f;
    trav_hmap_minmax(terrain, &f.zmin, &f.zmax);
    trav_hmap_extent(terrain, &f.xmin, &f.xmax, &f.ymin, &f.ymax);
    f.xc = 0.5 * (f.xmin + f.xmax);
    f.yc = 0.5 * (f.ymin + f.ymax);
    f.zc = 0.5 * (f.zmin + f.zmax);
    return f;
}

/* The terrain as a triangle mesh of mx x my vertices, every step-th node. */
typedef struct {
    int64_t step, mx, my;
    float *vtx, *nrm;  /* 3 per vertex */
    uint8_t *col;      /* RGBA per vertex */
    GLuint *idx;       /* q indices, 3 per triangle */
    size_t q;
} terrain_mesh;

/* Every vertex: its position, its normal and its colour (by values, else by
 * height). */
static void mesh_vertices(const trav_hmap *terrain, const float *values,
                          const trav_grid *values_grid, const trav_render_3d_params *pp,
                          const scene_frame *f, terrain_mesh *m)
{
    const trav_render_3d_params p = *pp;
    const trav_grid *g = trav_hmap_grid(terrain);
    const float *z = trav_hmap_data(terrain);
    const int64_t step = m->step, mx = m->mx, my = m->my;
    const float zmin = f->zmin, zmax = f->zmax;
    float *vtx = m->vtx, *nrm = m->nrm;
    uint8_t *col = m->col;
    for (int64_t b = 0; b < my; b++) {
        int64_t j = b * step < g->ny - 1 ? b * step : g->ny - 1;
        for (int64_t a = 0; a < mx; a++) {
            int64_t i = a * step < g->nx - 1 ? a * step : g->nx - 1;
            size_t v = (size_t)(b * mx + a);
            double x = g->x0_m + i * g->cell_m, y = g->y0_m - j * g->cell_m;
            double h = z[j * g->nx + i];
            vtx[3 * v] = (float)(x - f->xc);
            vtx[3 * v + 1] = (float)(y - f->yc);
            vtx[3 * v + 2] = (float)((h - f->zc) * p.z_scale);
            /* normal from central differences at the mesh resolution */
            int64_t i0 = i - step < 0 ? 0 : i - step, i1 = i + step > g->nx - 1 ? g->nx - 1 : i + step;
            int64_t j0 = j - step < 0 ? 0 : j - step, j1 = j + step > g->ny - 1 ? g->ny - 1 : j + step;
            double gx = (z[j * g->nx + i1] - z[j * g->nx + i0]) / ((i1 - i0) * g->cell_m);
            double gy = -(z[j1 * g->nx + i] - z[j0 * g->nx + i]) / ((j1 - j0) * g->cell_m);
            double nx = -gx * p.z_scale, ny = -gy * p.z_scale, nl = sqrt(nx * nx + ny * ny + 1);
            nrm[3 * v] = (float)(nx / nl);
            nrm[3 * v + 1] = (float)(ny / nl);
            nrm[3 * v + 2] = (float)(1 / nl);
            trav_render_rgba c;
            if (values) {
                c = trav_render_colorscale_color(&p.scale, grid_value(values, values_grid, x, y));
            } else {
                double t = zmax > zmin ? (h - zmin) / (zmax - zmin) : 0.5;
                c.r = (uint8_t)(p.height_low.r + t * (p.height_high.r - p.height_low.r));
                c.g = (uint8_t)(p.height_low.g + t * (p.height_high.g - p.height_low.g));
                c.b = (uint8_t)(p.height_low.b + t * (p.height_high.b - p.height_low.b));
            }
            col[4 * v] = c.r;
            col[4 * v + 1] = c.g;
            col[4 * v + 2] = c.b;
            col[4 * v + 3] = 255;
        }
    }
}

/* Two triangles per mesh cell. */
static void mesh_indices(terrain_mesh *m)
{
    const int64_t mx = m->mx, my = m->my;
    GLuint *idx = m->idx;
    size_t q = 0;
    for (int64_t b = 0; b + 1 < my; b++)
        for (int64_t a = 0; a + 1 < mx; a++) {
            GLuint v00 = (GLuint)(b * mx + a), v10 = v00 + 1, v01 = (GLuint)(v00 + mx), v11 = v01 + 1;
            idx[q++] = v00; idx[q++] = v01; idx[q++] = v10;
            idx[q++] = v10; idx[q++] = v01; idx[q++] = v11;
        }
    m->q = q;
}

static void mesh_free(terrain_mesh *m)
{
    free(m->vtx); free(m->nrm); free(m->col); free(m->idx);
}

/* Camera: fit the bounding sphere of the terrain into a 30 degree view, the
 * GL projection and model-view matrices set for a W x H frame.  Returns the
 * sphere's radius. */
static double set_camera(const trav_render_3d_params *p, const scene_frame *f, int W, int H)
{
    double hx = 0.5 * (f->xmax - f->xmin), hy = 0.5 * (f->ymax - f->ymin),
           hz = 0.5 * (f->zmax - f->zmin) * p->z_scale;
    double radius = sqrt(hx * hx + hy * hy + hz * hz);
    double fov = 30.0 * DEG, aspect = (double)W / H;
    double dist = radius / sin(0.5 * fov) * 1.02;
    double az = p->azimuth_deg * DEG, el = p->elevation_deg * DEG;
    double ex, ey, ez, mv[16];
    /* The sphere fit leaves a flat terrain small: project the bounding box's
     * corners and move the camera until they fill ~92% of the view. */
    for (int it = 0; it < 3; it++) {
        ex = dist * cos(el) * sin(az);
        ey = dist * cos(el) * cos(az);
        ez = dist * sin(el);
        look_at(ex, ey, ez, 0, 0, 0, mv);
        double worst = 0;
        for (int c = 0; c < 8; c++) {
            double X = (c & 1) ? hx : -hx, Y = (c & 2) ? hy : -hy, Z = (c & 4) ? hz : -hz;
            double cx = mv[0] * X + mv[4] * Y + mv[8] * Z + mv[12];
            double cy = mv[1] * X + mv[5] * Y + mv[9] * Z + mv[13];
            double cz = -(mv[2] * X + mv[6] * Y + mv[10] * Z + mv[14]);
            if (cz <= 1e-9) { worst = 2; break; }
            double t = tan(0.5 * fov);
            double nx = fabs(cx / (cz * t * (aspect >= 1 ? aspect : 1)));
            double ny = fabs(cy / (cz * t / (aspect >= 1 ? 1 : aspect)));
            worst = fmax(worst, fmax(nx, ny));
        }
        if (worst >= 2) { dist *= 1.5; continue; }
        dist *= worst / 0.92;
    }
    ex = dist * cos(el) * sin(az);
    ey = dist * cos(el) * cos(az);
    ez = dist * sin(el);
    double znear = dist - radius * 1.5 > dist * 0.01 ? dist - radius * 1.5 : dist * 0.01;
    double zfar = dist + radius * 1.5;
    double top = znear * tan(0.5 * fov);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    if (aspect >= 1)
        glFrustum(-top * aspect, top * aspect, -top, top, znear, zfar);
    else
        glFrustum(-top, top, -top / aspect, top / aspect, znear, zfar);
    look_at(ex, ey, ez, 0, 0, 0, mv);
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixd(mv);
    return radius;
}

/* A sun from the north-west, 45 degrees up; ambient and diffuse only. */
static void set_lights(void)
{
    GLfloat sun[4] = {(GLfloat)(-cos(45 * DEG) * sin(45 * DEG)), (GLfloat)(cos(45 * DEG) * cos(45 * DEG)),
                      (GLfloat)sin(45 * DEG), 0.f};
    GLfloat amb[4] = {0.38f, 0.38f, 0.38f, 1.f}, dif[4] = {0.72f, 0.72f, 0.72f, 1.f};
    GLfloat black[4] = {0, 0, 0, 1};
    glLightfv(GL_LIGHT0, GL_POSITION, sun);
    glLightfv(GL_LIGHT0, GL_AMBIENT, amb);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, dif);
    glLightfv(GL_LIGHT0, GL_SPECULAR, black);
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, black);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glEnable(GL_NORMALIZE);
    glEnable(GL_COLOR_MATERIAL);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    glShadeModel(GL_SMOOTH);
}

static void draw_mesh(const terrain_mesh *m)
{
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_NORMAL_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, m->vtx);
    glNormalPointer(GL_FLOAT, 0, m->nrm);
    glColorPointer(4, GL_UNSIGNED_BYTE, 0, m->col);
    /* Push the surface back in depth so draped paths are never hidden in it. */
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(2.0f, 8.0f);
    glDrawElements(GL_TRIANGLES, (GLsizei)m->q, GL_UNSIGNED_INT, m->idx);
    glDisable(GL_POLYGON_OFFSET_FILL);
    glDisableClientState(GL_COLOR_ARRAY);
    glDisableClientState(GL_NORMAL_ARRAY);
    glDisableClientState(GL_VERTEX_ARRAY);
}

/* Paths, draped on the surface (sampled every cell), and end markers. */
static void draw_paths(const trav_hmap *terrain, const trav_render_3d_params *p,
                       const scene_frame *f, const trav_render_3d_path *paths, size_t n_paths)
{
    const trav_grid *g = trav_hmap_grid(terrain);
    const double xc = f->xc, yc = f->yc, zc = f->zc;
    glDisable(GL_LIGHTING);
    glEnable(GL_LINE_SMOOTH);
    glLineWidth((GLfloat)(p->path_width_px * SUPERSAMPLE));
    for (size_t k = 0; k < n_paths; k++) {
        const trav_render_3d_path *pa = &paths[k];
        glColor3ub(pa->color.r, pa->color.g, pa->color.b);
        glBegin(GL_LINE_STRIP);
        for (size_t s = 0; s + 1 < pa->n || (s == 0 && pa->n == 1); s++) {
            double x0 = pa->xy[2 * s], y0 = pa->xy[2 * s + 1];
            double x1 = pa->n > 1 ? pa->xy[2 * s + 2] : x0, y1 = pa->n > 1 ? pa->xy[2 * s + 3] : y0;
            double len = hypot(x1 - x0, y1 - y0);
            /* in double first: NaN/inf/huge lengths must not reach the int conversion */
            double fsub = ceil(len / g->cell_m);
            int nsub = !(fsub >= 1) ? 1 : fsub > 10000 ? 10000 : (int)fsub;
            for (int t = 0; t <= nsub; t++) {
                if (t == nsub && s + 2 < pa->n) break; /* next segment starts here */
                double x = x0 + (x1 - x0) * t / nsub, y = y0 + (y1 - y0) * t / nsub;
                double h;
                if (trav_hmap_height(terrain, x, y, &h) != TRAV_OK)
                    continue;
                glVertex3d(x - xc, y - yc, (h - zc) * p->z_scale + p->path_lift_m * (p->z_scale > 1 ? p->z_scale : 1));
            }
        }
        glEnd();
        glPointSize((GLfloat)(p->path_width_px * 3 * SUPERSAMPLE));
        glBegin(GL_POINTS);
        for (int e = 0; e < 2 && pa->n > 0; e++) {
            size_t s = e == 0 ? 0 : pa->n - 1;
            double h;
            if (trav_hmap_height(terrain, pa->xy[2 * s], pa->xy[2 * s + 1], &h) == TRAV_OK)
                glVertex3d(pa->xy[2 * s] - xc, pa->xy[2 * s + 1] - yc,
                           (h - zc) * p->z_scale + 2 * p->path_lift_m);
        }
        glEnd();
    }
}

/* Driving-direction arrow floating above the terrain's centre (radius: the
 * camera's bounding sphere). */
static void draw_arrow(const trav_render_3d_params *p, const scene_frame *f, double radius)
{
    double hx = 0.5 * (f->xmax - f->xmin), hy = 0.5 * (f->ymax - f->ymin);
    double L = 0.35 * (hx < hy ? hx : hy), w = 0.25 * L;
    double ca = cos(p->arrow_heading_rad), sa = sin(p->arrow_heading_rad);
    double za = (f->zmax - f->zc) * p->z_scale + 0.1 * radius;
    double pts[7][2] = {{-L, -w / 2}, {0.3 * L, -w / 2}, {0.3 * L, -w}, {L, 0},
                        {0.3 * L, w}, {0.3 * L, w / 2}, {-L, w / 2}};
    glColor3ub(20, 60, 200);
    glBegin(GL_TRIANGLES);
    static const int tri[5][3] = {{0, 1, 5}, {0, 5, 6}, {2, 3, 4}, {1, 2, 4}, {1, 4, 5}};
    for (int t = 0; t < 5; t++)
        for (int v = 0; v < 3; v++) {
            const double *pt = pts[tri[t][v]];
            glVertex3d(pt[0] * ca - pt[1] * sa, pt[0] * sa + pt[1] * ca, za);
        }
    glEnd();
}

/* Down-sample (box filter) the W x H frame fb into a new image of the
 * requested size, and flip: GL rows run bottom-up. */
static trav_status downsample(const uint8_t *fb, int W, int H, const trav_render_3d_params *p,
                              trav_render_image **out, trav_error *err)
{
    trav_render_image *img;
    trav_status st;
    if ((st = trav_render_image_create(p->width_px, p->height_px, p->background, &img,
                                       err)) != TRAV_OK)
        return st;
    uint8_t *px = trav_render_image_pixels(img);
    for (int y = 0; y < p->height_px; y++)
        for (int x = 0; x < p->width_px; x++) {
            unsigned acc[4] = {0, 0, 0, 0};
            for (int dy = 0; dy < SUPERSAMPLE; dy++)
                for (int dx = 0; dx < SUPERSAMPLE; dx++) {
                    const uint8_t *s = fb + ((size_t)(H - 1 - (y * SUPERSAMPLE + dy)) * W +
                                             (size_t)(x * SUPERSAMPLE + dx)) * 4;
                    for (int c = 0; c < 4; c++) acc[c] += s[c];
                }
            uint8_t *d = px + ((size_t)y * p->width_px + x) * 4;
            for (int c = 0; c < 3; c++) d[c] = (uint8_t)(acc[c] / (SUPERSAMPLE * SUPERSAMPLE));
            d[3] = 255;
        }
    *out = img;
    return TRAV_OK;
}

trav_status trav_render_3d_draw(const trav_hmap *terrain, const float *values,
                                const trav_grid *values_grid, const trav_render_3d_params *pin,
                                const trav_render_3d_path *paths, size_t n_paths,
                                trav_render_image **out, trav_error *err)
{
    if (!terrain || !out)
        return trav_error_set(err, TRAV_E_INVALID, "NULL terrain or output");
    *out = NULL;
    trav_render_3d_params p = pin ? *pin : trav_render_3d_params_default();
    trav_status st = check_inputs(values, values_grid, &p, paths, n_paths, err);
    if (st != TRAV_OK)
        return st;

    const trav_grid *g = trav_hmap_grid(terrain);
    terrain_mesh m;
    int64_t side = g->nx > g->ny ? g->nx : g->ny;
    m.step = (side + p.max_side_vertices - 2) / (p.max_side_vertices - 1);
    if (m.step < 1) m.step = 1;
    m.mx = (g->nx - 1 + m.step - 1) / m.step + 1;
    m.my = (g->ny - 1 + m.step - 1) / m.step + 1;
    size_t nvert = (size_t)(m.mx * m.my);
    const scene_frame f = frame_of(terrain);

    m.vtx = malloc(nvert * 3 * sizeof(float));
    m.nrm = malloc(nvert * 3 * sizeof(float));
    m.col = malloc(nvert * 4);
    size_t ntri_idx = (size_t)((m.mx - 1) * (m.my - 1)) * 6;
    m.idx = malloc(ntri_idx * sizeof(GLuint));
    int W = p.width_px * SUPERSAMPLE, H = p.height_px * SUPERSAMPLE;
    uint8_t *fb = malloc((size_t)W * H * 4);
    if (!m.vtx || !m.nrm || !m.col || !m.idx || !fb) {
        mesh_free(&m); free(fb);
        return trav_error_set(err, TRAV_E_NOMEM, "out of memory for a %lld x %lld mesh",
                              (long long)m.mx, (long long)m.my);
    }
    mesh_vertices(terrain, values, values_grid, &p, &f, &m);
    mesh_indices(&m);

    OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    if (!ctx || !OSMesaMakeCurrent(ctx, fb, GL_UNSIGNED_BYTE, W, H)) {
        if (ctx) OSMesaDestroyContext(ctx);
        mesh_free(&m); free(fb);
        return trav_error_set(err, TRAV_E_INTERNAL, "OSMesa could not create a %d x %d context", W, H);
    }
    glViewport(0, 0, W, H);
    glClearColor(p.background.r / 255.f, p.background.g / 255.f, p.background.b / 255.f, 1.f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    double radius = set_camera(&p, &f, W, H);
    set_lights();
    draw_mesh(&m);
    draw_paths(terrain, &p, &f, paths, n_paths);
    if (isfinite(p.arrow_heading_rad))
        draw_arrow(&p, &f, radius);
    glFinish();
    GLenum glerr = glGetError();
    OSMesaDestroyContext(ctx);
    mesh_free(&m);
    if (glerr != GL_NO_ERROR) {
        free(fb);
        return trav_error_set(err, TRAV_E_INTERNAL, "OpenGL error 0x%x while rendering", glerr);
    }
    st = downsample(fb, W, H, &p, out, err);
    free(fb);
    return st;
}
