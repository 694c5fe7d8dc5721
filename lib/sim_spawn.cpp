/* Where a spawned forwarder goes (lib/sim.cpp's trav_sim_spawn): the
 * terrain's local plane under the wheels, the bodies placed on it, and the
 * lowest height at which nothing touches the terrain. */
#include "sim_world.h"

#include <cmath>

/* The vehicle frame's orientation for heading h on the terrain's local plane:
 * x along h projected on the plane, z the plane's normal.  The plane is the
 * least-squares fit of the heights under the wheels' footprint (a 5 x 3 grid
 * per bogie pair of wheels), so a vehicle spawned on a slope starts on it
 * instead of level above it.  Identity-yaw basis where the footprint leaves
 * the terrain (the caller then reports that the vehicle does not fit). */
btMatrix3x3 sim_terrain_basis(trav_sim *s, double h)
{
    double ch = cos(h), sh = sin(h);
    double S[3][3] = {{0}}, b[3] = {0};
    for (int w = 0; w < 8; w++)
        for (int a = -2; a <= 2; a++)
            for (int c = -1; c <= 1; c++) {
                double x = s->wheel_pos_v[w].x() + 0.3 * a, y = s->wheel_pos_v[w].y() + 0.3 * c;
                double X = ch * x - sh * y, Y = sh * x + ch * y, z;
                if (!height_at(s, X, Y, &z)) continue;
                double row[3] = {1, X, Y};
                for (int i = 0; i < 3; i++) {
                    for (int j = 0; j < 3; j++) S[i][j] += row[i] * row[j];
                    b[i] += row[i] * z;
                }
            }
    /* solve S [z0 gx gy] = b (Cramer; S is symmetric positive definite for a
     * footprint that spans an area) */
    auto det3 = [](double M[3][3]) {
        return M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
               M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
               M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0]);
    };
    double D = det3(S), g[2] = {0, 0};
    if (fabs(D) > 1e-9) {
        for (int k = 1; k <= 2; k++) {
            double M[3][3];
            for (int i = 0; i < 3; i++)
                for (int j = 0; j < 3; j++) M[i][j] = j == k ? b[i] : S[i][j];
            g[k - 1] = det3(M) / D;
        }
    }
    btVector3 n((btScalar)-g[0], (btScalar)-g[1], 1);
    n.normalize();
    btVector3 f0((btScalar)ch, (btScalar)sh, 0);
    btVector3 f = f0 - n * f0.dot(n);
    f.normalize();
    btVector3 l = n.cross(f);
    return btMatrix3x3(f.x(), l.x(), n.x(), f.y(), l.y(), n.y(), f.z(), l.z(), n.z());
}

/* Horizontal offset of the vehicle-frame origin (on the ground below the
 * waist) that keeps the articulation joint above the spawn point when the
 * frame is tilted by R. */
static btVector3 joint_shift(const trav_sim *s, const btMatrix3x3 &R)
{
    btVector3 j = R * btVector3(0, 0, (btScalar)s->v.waist_z_m);
    return btVector3(-j.x(), -j.y(), 0);
}

/* Bodies' transforms for the vehicle frame at (0, 0, z0) local with basis R,
 * at rest. */
void sim_place(trav_sim *s, double z0, const btMatrix3x3 &R)
{
    btVector3 sh = joint_shift(s, R);
    btTransform V(R, btVector3(sh.x(), sh.y(), (btScalar)z0));
    auto put = [&](btRigidBody *b, const btVector3 &pv) {
        btTransform t = V * btTransform(btQuaternion::getIdentity(), pv);
        b->setWorldTransform(t);
        b->setCenterOfMassTransform(t);
        b->setInterpolationWorldTransform(t);
        b->setLinearVelocity(btVector3(0, 0, 0));
        b->setAngularVelocity(btVector3(0, 0, 0));
        b->setInterpolationLinearVelocity(btVector3(0, 0, 0));
        b->setInterpolationAngularVelocity(btVector3(0, 0, 0));
        b->clearForces();
    };
    put(s->front, s->front_com_v);
    put(s->rear, s->rear_com_v);
    for (int b = 0; b < 4; b++) put(s->bogie[b], s->bogie_pos_v[b]);
    for (int w = 0; w < 8; w++) put(s->wheel[w], s->wheel_pos_v[w]);
}

/* Lowest vehicle-frame z0 at which nothing touches the terrain; false when
 * the footprint leaves the terrain. */
bool sim_clearance_z0(trav_sim *s, const btMatrix3x3 &R, double *z0)
{
    const trav_vehicle &v = s->v;
    /* vehicle-frame point (x, y, z) -> local map (X, Y) and its height above
     * the vehicle origin (the origin's z is what we solve for) */
    const btVector3 sh = joint_shift(s, R);
    auto tx = [&](double x, double y, double z, double *X, double *Y, double *Z) {
        btVector3 p = R * btVector3((btScalar)x, (btScalar)y, (btScalar)z) + sh;
        *X = p.x();
        *Y = p.y();
        *Z = p.z();
    };
    double need = -1e30;
    double r = v.wheel_radius_m;
    for (int w = 0; w < 8; w++) {
        for (int a = -4; a <= 4; a++)
            for (int b = -2; b <= 2; b++) {
                double dx = r * a / 4.0 * 0.999, dy = v.tyre_width_m / 2 * b / 2.0;
                double X, Y, Z, z;
                double lift = r - sqrt(r * r - dx * dx); /* rim height above the bottom */
                tx(s->wheel_pos_v[w].x() + dx, s->wheel_pos_v[w].y() + dy,
                   s->wheel_pos_v[w].z() - r + lift, &X, &Y, &Z);
                if (!height_at(s, X, Y, &z)) return false;
                double n = z - Z;
                if (n > need) need = n;
            }
    }
    auto spheres = [&](const trav_vehicle_sphere *sp, int n, bool bogie) -> bool {
        for (int i = 0; i < n; i++) {
            for (int side = 0; side < (bogie ? 4 : 1); side++) {
                double x = sp[i].x_m, y = sp[i].y_m, zc = sp[i].z_m;
                if (bogie) {
                    x += s->bogie_pos_v[side].x();
                    y = (side & 1 ? -y : y) + s->bogie_pos_v[side].y();
                    zc += s->bogie_pos_v[side].z();
                }
                double X, Y, Z, z;
                tx(x, y, zc - sp[i].r_m, &X, &Y, &Z);
                if (!height_at(s, X, Y, &z)) return false;
                double n2 = z - Z;
                if (n2 > need) need = n2;
            }
        }
        return true;
    };
    for (const Plate *pl : {&s->front_plate, &s->rear_plate})
        for (const btVector3 &p : pl->pts) {
            double X, Y, Z, z;
            tx(p.x(), p.y(), p.z(), &X, &Y, &Z);
            if (!height_at(s, X, Y, &z)) return false;
            if (z - Z > need) need = z - Z;
        }
    if (!spheres(v.front_spheres, v.n_front_spheres, false)) return false;
    if (!spheres(v.rear_spheres, v.n_rear_spheres, false)) return false;
    if (!spheres(v.bogie_spheres, v.n_bogie_spheres, true)) return false;
    *z0 = need;
    return true;
}
