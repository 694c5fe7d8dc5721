/* Tyre and chassis contacts of the forwarder, computed from the heightmap's
 * bilinear surface and written into Bullet manifolds before every step
 * (docs/vehicle.md, Contacts): tyres as ray fans per slice, one contact per
 * penetrated arc; the frames' undersides as flat plates; bumper and bogie
 * spheres against the local plane. */
#include "sim_world.h"
#include "sim_v4.h"

#include <cmath>
#include <cstdint>

/* Conservative terrain maxima: block (bi, bj) holds the highest node of the
 * cells [MB bi, MB bi + MB) x [MB bj, MB bj + MB) (their corner nodes
 * included), so any bilinear height inside those cells is <= it; +inf where a
 * node is not finite.  The contact code uses them to skip rays and spheres
 * that cannot reach the ground: the skipped tests are exactly those that
 * would have found a gap, so contacts are unchanged. */
static const int64_t MB = 8;

void sim_build_maxmap(trav_sim *s)
{
    const trav_grid &g = s->hm->g;
    const int64_t nx = g.nx, ncx = g.nx - 1, ncy = g.ny - 1; /* nodes, cells */
    s->bnx = (ncx + MB - 1) / MB;
    s->bny = (ncy + MB - 1) / MB;
    s->bmax.assign((size_t)(s->bnx * s->bny), INFINITY);
    std::vector<float> col((size_t)nx), nfc((size_t)nx);
    for (int64_t bj = 0; bj < s->bny; bj++) {
        /* node rows of cell rows [MB bj, MB bj + MB): column maxima, and a
         * column sum of v * 0 that turns NaN at a NaN or infinite node */
        int64_t j0 = bj * MB, j1 = j0 + MB < ncy ? j0 + MB : ncy;
        const float *z = s->hm->z;
        for (int64_t i = 0; i < nx; i++) {
            col[(size_t)i] = z[j0 * nx + i];
            nfc[(size_t)i] = 0;
        }
        for (int64_t j = j0; j <= j1; j++) {
            const float *row = z + j * nx;
            float *c = col.data(), *f = nfc.data();
            int64_t i = 0;
            const v4 zero = v4_zero();
            for (; i + 4 <= nx; i += 4) {
                v4 v = v4_load(row + i);
                v4_store(f + i, v4_add(v4_load(f + i), v4_mul(v, zero)));
                v4_store(c + i, v4_max(v, v4_load(c + i)));
            }
            for (; i < nx; i++) {
                float v = row[i];
                f[i] += v * 0.0f;
                c[i] = v > c[i] ? v : c[i];
            }
        }
        for (int64_t bi = 0; bi < s->bnx; bi++) {
            int64_t i0 = bi * MB, i1 = i0 + MB < ncx ? i0 + MB : ncx;
            float m = col[(size_t)i0];
            bool finite = true;
            for (int64_t i = i0; i <= i1; i++) {
                m = col[(size_t)i] > m ? col[(size_t)i] : m;
                finite = finite && nfc[(size_t)i] == 0;
            }
            s->bmax[(size_t)(bj * s->bnx + bi)] = finite ? m : INFINITY; /* +inf: never skip */
        }
    }
}

/* Upper bound of the local height over the local box [x0, x1] x [y0, y1];
 * +inf when the box is not entirely on the terrain (then nothing is skipped
 * and the exact tests report the boundary). */
static double local_max(const trav_sim *s, double x0, double x1, double y0, double y1)
{
    const trav_grid &g = s->hm->g;
    double inv = 1.0 / g.cell_m;
    double u0 = (x0 + s->ox - g.x0_m) * inv, u1 = (x1 + s->ox - g.x0_m) * inv;
    double v0 = (g.y0_m - (y1 + s->oy)) * inv, v1 = (g.y0_m - (y0 + s->oy)) * inv;
    if (!(u0 >= 0 && v0 >= 0 && u1 <= (double)(g.nx - 1) && v1 <= (double)(g.ny - 1)))
        return INFINITY;
    int64_t c0 = (int64_t)u0, c1 = (int64_t)u1, r0 = (int64_t)v0, r1 = (int64_t)v1;
    if (c1 > g.nx - 2) c1 = g.nx - 2;
    if (r1 > g.ny - 2) r1 = g.ny - 2;
    float m = -INFINITY;
    for (int64_t bj = r0 / MB; bj <= r1 / MB; bj++)
        for (int64_t bi = c0 / MB; bi <= c1 / MB; bi++) {
            float b = s->bmax[(size_t)(bj * s->bnx + bi)];
            if (b > m) m = b;
        }
    return (double)m - s->oz + 1e-6; /* margin over the bilinear rounding */
}

/* ---------------------------------------------------------------------------- */
/* contacts */

static btManifoldPoint *push_point(trav_sim *s, BodyContacts &bc, int slot, int wheel,
                                   const btVector3 &pA, const btVector3 &n, double depth,
                                   double mu, double k, double c)
{
    if (bc.used >= (int)bc.mf.size() * 4) return nullptr; /* cannot happen: sized for the max */
    btPersistentManifold *m = bc.mf[(size_t)(bc.used / 4)];
    bc.used++;
    btVector3 pB = pA + n * (btScalar)depth;
    const btTransform &ta = bc.body->getWorldTransform();
    btManifoldPoint pt(ta.invXform(pA), pB, n, (btScalar)-depth);
    pt.m_positionWorldOnA = pA;
    pt.m_positionWorldOnB = pB;
    pt.m_combinedFriction = (btScalar)mu;
    pt.m_combinedRestitution = 0;
    pt.m_contactPointFlags = BT_CONTACT_FLAG_CONTACT_STIFFNESS_DAMPING;
    pt.m_combinedContactStiffness1 = (btScalar)k;
    pt.m_combinedContactDamping1 = (btScalar)c;
    Slot &sl = s->slots[(size_t)slot];
    if (sl.active) {
        btVector3 d1, d2;
        btPlaneSpace1(n, d1, d2);
        btVector3 f = sl.d1 * sl.lat1 + sl.d2 * sl.lat2;
        pt.m_appliedImpulse = sl.imp;
        pt.m_appliedImpulseLateral1 = f.dot(d1);
        pt.m_appliedImpulseLateral2 = f.dot(d2);
    }
    int idx = m->addManifoldPoint(pt);
    Added a = {m, idx, slot, wheel};
    s->added.push_back(a);
    return &m->getContactPoint(idx);
}

/* Distance t in [0, r] along the ray (ux, uy, uz) from (cx, cy, cz) where it
 * meets the surface, given the gaps g0 = g(0) and g1 = g(r) < 0 (regula
 * falsi, 4 iterations; 0 when the start is already below the surface). */
static double ray_hit(const trav_sim *s, double cx, double cy, double cz, double ux, double uy,
                      double uz, double g0, double g1, double r)
{
    if (g0 <= 0) return 0;
    double ta = 0, tb = r, ga = g0, gb = g1;
    for (int it = 0; it < 4; it++) {
        double tm = ta + (tb - ta) * ga / (ga - gb);
        double hm;
        if (!height_at(s, cx + tm * ux, cy + tm * uy, &hm)) break;
        double gm = cz + tm * uz - hm;
        if (gm > 0) {
            ta = tm;
            ga = gm;
        } else {
            tb = tm;
            gb = gm;
        }
    }
    return ta + (tb - ta) * ga / (ga - gb);
}

/* The contact direction of a penetrated arc.  The arc's depth-weighted mean
 * ray m is only as good as the fan's spacing: on a plane the penetrated rays
 * are symmetric about the normal only when the slope is a multiple of half
 * the ray step (5 deg for 25 rays over 240 deg), and elsewhere m is tilted by
 * up to a few degrees, so the normal force gets a component along the slope
 * (climb work per metre 0.976-1.017 x m g sin(theta) between the round
 * angles).  The exact direction of a disk's closest point to a plane is the
 * plane's normal projected into the disk's plane, so the terrain normal at
 * the arc's surface point (central differences of the bilinear surface over
 * +-NORMAL_E) replaces m where the two agree within 5 deg, blended linearly
 * back to m at 10 deg: on planes (and on any surface smooth over the contact
 * patch) the contact is exact at every slope, and at edges and steps, where
 * the local normal says little about the arc, m is kept. */
static const double NORMAL_E = 0.05; /* m */

static btVector3 arc_normal(const trav_sim *s, const btVector3 &cs, const btVector3 &axle,
                            const btVector3 &m, double reach)
{
    btVector3 p = cs + m * (btScalar)reach; /* near the surface along m */
    double hx0, hx1, hy0, hy1;
    const double px = p.x(), py = p.y(), e = NORMAL_E;
    if (!height_at(s, px - e, py, &hx0) || !height_at(s, px + e, py, &hx1) ||
        !height_at(s, px, py - e, &hy0) || !height_at(s, px, py + e, &hy1))
        return m;
    /* into-the-ground direction: minus the surface normal, in the wheel plane */
    btVector3 q((btScalar)((hx1 - hx0) / (2 * e)), (btScalar)((hy1 - hy0) / (2 * e)), -1);
    q -= axle * axle.dot(q);
    if (q.length2() < 1e-8f) return m;
    q.normalize();
    const double c = (double)q.dot(m);
    static const double C5 = 0.99619469809174555, C10 = 0.98480775301220802; /* cos 5, 10 deg */
    if (c >= C5) return q;
    if (c <= C10) return m;
    const double wq = (c - C10) / (C5 - C10);
    btVector3 b = q * (btScalar)wq + m * (btScalar)(1 - wq);
    return b.length2() > 1e-12f ? b.normalized() : m;
}

static void wheel_contacts(trav_sim *s, int w)
{
    const trav_vehicle &v = s->v;
    BodyContacts &bc = s->wheel_bc[w];
    const btTransform &T = s->wheel[w]->getWorldTransform();
    btVector3 c = T.getOrigin();
    btVector3 a = T.getBasis().getColumn(1);
    btVector3 d = btVector3(0, 0, -1) + a * a.z();
    if (d.length2() < 1e-4f) d = -T.getBasis().getColumn(2);
    d.normalize();
    btVector3 f = a.cross(d);
    const double r = v.wheel_radius_m, hwid = v.tyre_width_m / 2;
    const int S = v.tyre_slices, R = v.tyre_rays;
    const double k = v.tyre_stiffness_n_per_m / S, cd = v.tyre_damping_ns_per_m / S;
    /* the ray directions in the wheel's plane, shared by all slices */
    btVector3 *U = s->ray_dir.data();
    for (int j = 0; j < R; j++) U[j] = d * s->ray_cos[(size_t)j] + f * s->ray_sin[(size_t)j];
    /* every point a ray tests lies within r + hwid of the centre */
    const double reach = r + hwid + 1e-3;
    const double zmax = local_max(s, c.x() - reach, c.x() + reach, c.y() - reach, c.y() + reach);
    uint64_t arc_used = 0; /* slots taken: bit 3 slice + sector (slices <= 16) */
    for (int sl = 0; sl < S; sl++) {
        double off = -hwid + 2.0 * hwid * sl / (S - 1);
        btVector3 cs = c + a * (btScalar)off;
        double cx = cs.x(), cy = cs.y(), cz = cs.z();
        double h0;
        if (!height_at(s, cx, cy, &h0)) {
            s->off_terrain = 1;
            continue;
        }
        double g0 = cz - h0;
        /* No early out on the vertical gap g0: on a slope theta the tyre
         * touches the plane while g0 = (r - depth) / cos(theta) > r (from
         * 20 deg at 4 cm deflection), so testing g0 > r dropped loaded tyres
         * for single steps and let the vehicle slide.  The rays' own test
         * against the block maxima (zmax) is the conservative one. */
        if (cz - r > zmax) continue;
        /* depth of every ray (0: no penetration) */
        double *D = s->ray_depth.data();
        for (int j = 0; j < R; j++) {
            D[j] = 0;
            const btVector3 &u = U[j];
            double ux = u.x(), uy = u.y(), uz = u.z();
            if (cz + r * uz > zmax) continue; /* the ray ends above any terrain here */
            double h1;
            if (!height_at(s, cx + r * ux, cy + r * uy, &h1)) {
                s->off_terrain = 1;
                continue;
            }
            double g1 = cz + r * uz - h1;
            if (g1 >= 0) continue;
            D[j] = r - ray_hit(s, cx, cy, cz, ux, uy, uz, g0, g1, r);
        }
        /* One contact per contiguous penetrated arc (a plane gives one arc
         * centred on its normal, a step two: the tread and the face).  The
         * normal is the arc's depth-weighted mean ray (radial, as for a
         * cylinder) and the depth is re-measured along it, so on a plane
         * the contact is the exact closest point whatever the slope. */
        int n_arc = 0;
        for (int j = 0; j < R && n_arc < 3;) {
            if (D[j] <= 0) {
                j++;
                continue;
            }
            btVector3 m(0, 0, 0);
            double dmax = 0;
            int j0 = j;
            for (; j < R && D[j] > 0; j++) {
                m += U[j] * (btScalar)D[j];
                if (D[j] > dmax) dmax = D[j];
            }
            if (m.length2() < 1e-12f) continue;
            btVector3 u = m.normalized();
            double depth = dmax;
            u = arc_normal(s, cs, a, u, r - dmax);
            double hm;
            if (height_at(s, cx + r * u.x(), cy + r * u.y(), &hm)) {
                double g1 = cz + r * u.z() - hm;
                if (g1 < 0) {
                    double dd = r - ray_hit(s, cx, cy, cz, u.x(), u.y(), u.z(), g0, g1, r);
                    if (dd > depth * 0.5) depth = dd;
                }
            }
            /* warm-start slot: the sector (rear, bottom, front) of the arc's
             * middle ray, or the next free one */
            int sec = s->ray_sec[(size_t)((j0 + j - 1) / 2)];
            int base = w * s->n_slots_wheel + sl * 3;
            for (int k = 0; k < 3 && (arc_used & ((uint64_t)1 << (sl * 3 + sec))); k++) sec = (sec + 1) % 3;
            arc_used |= (uint64_t)1 << (sl * 3 + sec);
            btVector3 pA = cs + u * (btScalar)r;
            push_point(s, bc, base + sec, w, pA, -u, depth, v.tyre_friction, k, cd);
            n_arc++;
        }
    }
}

static void sphere_contacts(trav_sim *s, BodyContacts &bc, const trav_vehicle_sphere *sp, int n,
                            const btVector3 &origin_v, int mirror, int slot0)
{
    const trav_vehicle &v = s->v;
    const btTransform &T = bc.body->getWorldTransform();
    for (int i = 0; i < n; i++) {
        btVector3 lp((btScalar)sp[i].x_m, (btScalar)(mirror ? -sp[i].y_m : sp[i].y_m),
                     (btScalar)sp[i].z_m);
        btVector3 c = T * (lp - origin_v);
        double r = sp[i].r_m;
        double h;
        if (c.z() - (r * 1.5 + 0.05) > local_max(s, c.x(), c.x(), c.y(), c.y()))
            continue; /* far above any terrain here */
        if (!height_at(s, c.x(), c.y(), &h)) {
            s->off_terrain = 1;
            continue;
        }
        double gap = c.z() - h;
        if (gap > r * 1.5 + 0.05) continue;
        /* local plane from central differences over the sphere's footprint */
        double e = r * 0.5 > 0.05 ? r * 0.5 : 0.05, hx0, hx1, hy0, hy1;
        if (!height_at(s, c.x() - e, c.y(), &hx0) || !height_at(s, c.x() + e, c.y(), &hx1) ||
            !height_at(s, c.x(), c.y() - e, &hy0) || !height_at(s, c.x(), c.y() + e, &hy1)) {
            s->off_terrain = 1;
            continue;
        }
        btVector3 nn((btScalar)(-(hx1 - hx0) / (2 * e)), (btScalar)(-(hy1 - hy0) / (2 * e)), 1);
        nn.normalize();
        double dist = gap * nn.z();
        double depth = r - dist;
        if (depth <= 0) continue;
        btVector3 pA = c - nn * (btScalar)r;
        push_point(s, bc, slot0 + i, -1, pA, nn, depth, v.chassis_friction,
                   v.chassis_stiffness_n_per_m, v.chassis_damping_ns_per_m);
    }
}

/* Sample points of a belly plate: three lines across (y = -w, 0, w) and
 * rows at most spacing_m apart from x0 to x1, both edges included. */
void sim_plate_init(Plate *pl, const double belly[4], double spacing_m)
{
    pl->pts.clear();
    pl->x0 = belly[0] < belly[1] ? belly[0] : belly[1];
    pl->x1 = belly[0] < belly[1] ? belly[1] : belly[0];
    pl->w = belly[2];
    pl->z = belly[3];
    if (!(pl->w > 0)) return;
    int rows = 1 + (int)ceil((pl->x1 - pl->x0) / spacing_m - 1e-9);
    if (rows < 2) rows = 2;
    for (int a = 0; a < rows; a++) {
        double x = pl->x0 + (pl->x1 - pl->x0) * a / (rows - 1);
        for (int b = -1; b <= 1; b++)
            pl->pts.push_back(btVector3((btScalar)x, (btScalar)(b * pl->w), (btScalar)pl->z));
    }
}

/* Distance from (px, py) to the edge of the rectangle [x0, x1] x [-w, w]
 * along the unit direction (ux, uy). */
static double plate_extent(const Plate &pl, double px, double py, double ux, double uy)
{
    double e = INFINITY;
    if (ux > 1e-9) e = fmin(e, (pl.x1 - px) / ux);
    if (ux < -1e-9) e = fmin(e, (pl.x0 - px) / ux);
    if (uy > 1e-9) e = fmin(e, (pl.w - py) / uy);
    if (uy < -1e-9) e = fmin(e, (-pl.w - py) / uy);
    return e > 0 ? e : 0;
}

/* A frame's underside is the flat bottom of a box, not a row of balls.
 * Where the terrain pushes into it at a sample point, the contact normal is
 * that of the two candidates that needs the smaller displacement to part
 * the bodies (the separating-axis rule of two convex shapes): the plate's
 * own normal n, or the terrain's normal m.  Along m the plate must clear the
 * terrain plane over all of its extent e beyond the point, uphill, so the
 * depth along m is (penetration + e tan(slope)) m_z: an edge or crest under
 * the plate (e large) presses along n, and the plate slides over it; a face
 * the plate's own edge runs into (e = 0) presses along m and stops it.
 * Balls would take m everywhere, and a row of them snags on every edge. */
static void plate_contacts(trav_sim *s, BodyContacts &bc, const Plate &pl, const btVector3 &origin_v)
{
    const trav_vehicle &v = s->v;
    const btTransform &T = bc.body->getWorldTransform();
    const btMatrix3x3 &B = T.getBasis();
    const btVector3 n = B.getColumn(2);
    const double ge = 0.1; /* m: central differences for the terrain normal */
    for (size_t i = 0; i < pl.pts.size(); i++) {
        const btVector3 &pv = pl.pts[i];
        btVector3 c = T * (pv - origin_v);
        if (c.z() > local_max(s, c.x(), c.x(), c.y(), c.y())) continue; /* above any terrain here */
        double h, hx0, hx1, hy0, hy1;
        if (!height_at(s, c.x(), c.y(), &h) || !height_at(s, c.x() - ge, c.y(), &hx0) ||
            !height_at(s, c.x() + ge, c.y(), &hx1) || !height_at(s, c.x(), c.y() - ge, &hy0) ||
            !height_at(s, c.x(), c.y() + ge, &hy1)) {
            s->off_terrain = 1;
            continue;
        }
        double pen = h - c.z(); /* vertical: the terrain above the plate point */
        if (pen <= 0) continue;
        double gx = (hx1 - hx0) / (2 * ge), gy = (hy1 - hy0) / (2 * ge), g = sqrt(gx * gx + gy * gy);
        btVector3 m((btScalar)-gx, (btScalar)-gy, 1);
        m.normalize();
        double depth_n = pen * n.z(), depth_m = pen * m.z();
        btVector3 nn = n;
        double depth = depth_n;
        if (g > 1e-6) {
            /* the uphill direction in the plate's axes */
            btVector3 u = B.transpose() * btVector3((btScalar)(gx / g), (btScalar)(gy / g), 0);
            double ul = sqrt((double)(u.x() * u.x() + u.y() * u.y()));
            double e = ul > 1e-9 ? plate_extent(pl, pv.x(), pv.y(), u.x() / ul, u.y() / ul) : 0;
            if ((pen + e * g) * m.z() < depth_n) {
                nn = m;
                depth = depth_m;
            }
        } else if (depth_m < depth_n) {
            nn = m;
            depth = depth_m;
        }
        if (depth <= 0) continue;
        push_point(s, bc, pl.slot0 + (int)i, -1, c, nn, depth, v.chassis_friction,
                   v.chassis_stiffness_n_per_m, v.chassis_damping_ns_per_m);
    }
}

static void reset_bc(BodyContacts &bc)
{
    for (auto *m : bc.mf) m->clearManifold();
    bc.used = 0;
}

void sim_build_contacts(trav_sim *s)
{
    s->added.clear();
    s->off_terrain = 0;
    for (int w = 0; w < 8; w++) reset_bc(s->wheel_bc[w]);
    reset_bc(s->front_bc);
    reset_bc(s->rear_bc);
    for (int b = 0; b < 4; b++) reset_bc(s->bogie_bc[b]);
    for (int w = 0; w < 8; w++) wheel_contacts(s, w);
    const trav_vehicle &v = s->v;
    int slot = 8 * s->n_slots_wheel;
    sphere_contacts(s, s->front_bc, v.front_spheres, v.n_front_spheres, s->front_com_v, 0, slot);
    slot += v.n_front_spheres;
    sphere_contacts(s, s->rear_bc, v.rear_spheres, v.n_rear_spheres, s->rear_com_v, 0, slot);
    slot += v.n_rear_spheres;
    plate_contacts(s, s->front_bc, s->front_plate, s->front_com_v);
    plate_contacts(s, s->rear_bc, s->rear_plate, s->rear_com_v);
    slot += (int)(s->front_plate.pts.size() + s->rear_plate.pts.size());
    for (int b = 0; b < 4; b++) {
        /* bogie spheres are given from the pivot of a left bogie */
        sphere_contacts(s, s->bogie_bc[b], v.bogie_spheres, v.n_bogie_spheres, btVector3(0, 0, 0),
                        (b & 1), slot);
        slot += v.n_bogie_spheres;
    }
    for (auto &sl : s->slots) sl.active = 0;
}

/* After the solve: loads, warm-start cache. */
void sim_read_contacts(trav_sim *s)
{
    double inv = 1.0 / s->sub_dt;
    for (int w = 0; w < 8; w++) s->wheel_load[w] = 0;
    s->chassis_load = 0;
    for (const Added &a : s->added) {
        btManifoldPoint &pt = a.m->getContactPoint(a.idx);
        Slot &sl = s->slots[(size_t)a.slot];
        sl.active = 1;
        sl.imp = pt.m_appliedImpulse;
        sl.lat1 = pt.m_appliedImpulseLateral1;
        sl.lat2 = pt.m_appliedImpulseLateral2;
        sl.d1 = pt.m_lateralFrictionDir1;
        sl.d2 = pt.m_lateralFrictionDir2;
        double fn = pt.m_appliedImpulse * inv;
        if (a.wheel >= 0)
            s->wheel_load[a.wheel] += fn;
        else
            s->chassis_load += fn;
    }
    s->n_contacts = (int)s->added.size();
}
