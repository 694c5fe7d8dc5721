/* The forwarder on Bullet: bodies, joints, drives, spawn and the C API
 * (contacts: sim_contacts.cpp; solver: sim_solver.cpp; spawn placement:
 * sim_spawn.cpp; parameters: sim_params.c).
 *
 * Why the contacts are hand-made: Bullet's narrowphase against a fine
 * btHeightfieldTerrainShape tests every triangle under a shape (9.7 ms per
 * step for one frame-sized box on a 0.05 m grid).  Instead every body has an
 * empty collision shape whose broadphase mask is 0 (so Bullet never finds a
 * pair), and before each step we fill btPersistentManifolds ourselves from
 * the heightmap's bilinear surface; the island manager hands them to the
 * sequential-impulse solver exactly like narrowphase contacts.  That keeps
 * Bullet's stick/slip friction (velocity constraint clamped to mu N), its
 * implicit spring-damper contacts (BT_CONTACT_FLAG_CONTACT_STIFFNESS_DAMPING:
 * erp/cfm from k and c) and its joint solver, while contact detection costs a
 * few hundred bilinear look-ups per vehicle and step.  Warm starting is done
 * with our own per-slot impulse cache, since manifolds are rebuilt each step. */
#include "trav/sim.h"
#include "trav/patch.h"
#include "internal.h"
#include "sim_internal.h"
#include "sim_world.h"

#include <btBulletDynamicsCommon.h>
#include <LinearMath/btQuickprof.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <new>
#include <vector>

namespace {

const double PI = TRAV__PI;

void noop_enter(const char *) {}
void noop_leave() {}
std::once_flag g_prof_once;

/* Box inertia (diagonal) of extents e about its centre. */
btVector3 box_inertia(double m, const double e[3])
{
    return btVector3((btScalar)(m / 12.0 * (e[1] * e[1] + e[2] * e[2])),
                     (btScalar)(m / 12.0 * (e[0] * e[0] + e[2] * e[2])),
                     (btScalar)(m / 12.0 * (e[0] * e[0] + e[1] * e[1])));
}

} // namespace

/* The world without a broadphase: every body has mask 0 and
 * performDiscreteCollisionDetection() is empty (ContactlessWorld), so a
 * broadphase would only keep proxies nobody asks for.  Bullet's
 * btDbvtBroadphase allocates a proxy and tree nodes in createProxy() and
 * leaks them, or leaves its tree inconsistent, when one of those
 * allocations fails; this one allocates the proxy last and nothing else.
 * The pair cache is always empty (Bullet's btNullPairCache). */
namespace {
class NoBroadphase : public btBroadphaseInterface {
    btNullPairCache pairs_;

  public:
    btBroadphaseProxy *createProxy(const btVector3 &aabbMin, const btVector3 &aabbMax, int,
                                   void *userPtr, int group, int mask, btDispatcher *) override
    {
        return new btBroadphaseProxy(aabbMin, aabbMax, userPtr, group, mask);
    }
    void destroyProxy(btBroadphaseProxy *proxy, btDispatcher *) override { delete proxy; }
    void setAabb(btBroadphaseProxy *proxy, const btVector3 &aabbMin, const btVector3 &aabbMax,
                 btDispatcher *) override
    {
        proxy->m_aabbMin = aabbMin;
        proxy->m_aabbMax = aabbMax;
    }
    void getAabb(btBroadphaseProxy *proxy, btVector3 &aabbMin, btVector3 &aabbMax) const override
    {
        aabbMin = proxy->m_aabbMin;
        aabbMax = proxy->m_aabbMax;
    }
    void rayTest(const btVector3 &, const btVector3 &, btBroadphaseRayCallback &, const btVector3 &,
                 const btVector3 &) override
    {
    }
    void aabbTest(const btVector3 &, const btVector3 &, btBroadphaseAabbCallback &) override {}
    void calculateOverlappingPairs(btDispatcher *) override {}
    btOverlappingPairCache *getOverlappingPairCache() override { return &pairs_; }
    const btOverlappingPairCache *getOverlappingPairCache() const override { return &pairs_; }
    void getBroadphaseAabb(btVector3 &aabbMin, btVector3 &aabbMax) const override
    {
        aabbMin.setValue(-BT_LARGE_FLOAT, -BT_LARGE_FLOAT, -BT_LARGE_FLOAT);
        aabbMax.setValue(BT_LARGE_FLOAT, BT_LARGE_FLOAT, BT_LARGE_FLOAT);
    }
    void printStats() override {}
};
} // namespace

/* Ownership first, then the world (sim_world.h, trav_sim): an object is in
 * its owner's list before the world knows it, and an add that throws is
 * undone at once (the removals allocate nothing), so the world never holds
 * an object that unwinding frees. */
static btRigidBody *own_body(trav_sim *s, btRigidBody *b)
{
    std::unique_ptr<btRigidBody> p(b);
    s->bodies.push_back(b);
    return p.release();
}

template <class C> static C *own_joint(trav_sim *s, C *c)
{
    std::unique_ptr<C> p(c);
    s->joints.push_back(c);
    return p.release();
}

static void add_body(trav_sim *s, btRigidBody *b, int group, int mask)
{
    try {
        s->world->addRigidBody(b, group, mask);
    } catch (...) {
        s->world->removeRigidBody(b);
        throw;
    }
}

static void add_joint(trav_sim *s, btTypedConstraint *c)
{
    try {
        s->world->addConstraint(c, true);
    } catch (...) {
        s->world->removeConstraint(c);
        throw;
    }
}

static btRigidBody *make_body(trav_sim *s, double mass, const btVector3 &inertia)
{
    btRigidBody::btRigidBodyConstructionInfo ci((btScalar)mass, nullptr, s->shape.get(), inertia);
    ci.m_linearDamping = 0;
    ci.m_angularDamping = 0;
    ci.m_friction = 0;
    ci.m_restitution = 0;
    btRigidBody *b = own_body(s, new btRigidBody(ci));
    b->setActivationState(DISABLE_DEACTIVATION);
    /* group 1, mask 0: never a broadphase pair */
    add_body(s, b, 1, 0);
    return b;
}

/* Manifolds for up to max_points contacts of a body (4 points each). */
static int n_manifolds(int max_points) { return (max_points + 3) / 4; }

static void add_manifolds(trav_sim *s, BodyContacts &bc, btRigidBody *b, int max_points)
{
    bc.body = b;
    bc.used = 0;
    int n = n_manifolds(max_points);
    for (int k = 0; k < n; k++) {
        btPersistentManifold *m = s->disp->getNewManifold(b, s->ground);
        bc.mf.push_back(m);
    }
}

/* Vehicle-frame layout. Wheel order: front frame FL-front, FL-rear, FR-front,
 * FR-rear, then the rear frame the same. Bogies: FL, FR, RL, RR. */
static void layout(trav_sim *s)
{
    const trav_vehicle &v = s->v;
    double hw = v.track_m / 2;
    double bx[4] = {v.front_bogie_x_m, v.front_bogie_x_m, v.rear_bogie_x_m, v.rear_bogie_x_m};
    double by[4] = {hw, -hw, hw, -hw};
    for (int b = 0; b < 4; b++) {
        s->bogie_pos_v[b] = btVector3((btScalar)bx[b], (btScalar)by[b], (btScalar)v.bogie_pivot_z_m);
        for (int k = 0; k < 2; k++) {
            double dx = k == 0 ? v.bogie_spacing_m / 2 : -v.bogie_spacing_m / 2;
            s->wheel_pos_v[b * 2 + k] =
                btVector3((btScalar)(bx[b] + dx), (btScalar)by[b], (btScalar)v.wheel_radius_m);
        }
    }
    s->front_com_v = btVector3((btScalar)v.front_com_m[0], (btScalar)v.front_com_m[1],
                               (btScalar)v.front_com_m[2]);
    double m = v.rear_mass_kg + v.load_mass_kg;
    double c[3];
    for (int k = 0; k < 3; k++)
        c[k] = (v.rear_mass_kg * v.rear_com_m[k] + v.load_mass_kg * v.load_com_m[k]) / m;
    s->rear_com_v = btVector3((btScalar)c[0], (btScalar)c[1], (btScalar)c[2]);
    s->accel_local = btVector3((btScalar)(v.rear_com_m[0] + v.accel_offset_m[0] - c[0]),
                               (btScalar)(v.rear_com_m[1] + v.accel_offset_m[1] - c[1]),
                               (btScalar)(v.rear_com_m[2] + v.accel_offset_m[2] - c[2]));
}

static void build(trav_sim *s)
{
    std::call_once(g_prof_once, [] {
        /* Bullet's profiler is global and costs ~10% per step: off. */
        btSetCustomEnterProfileZoneFunc(noop_enter);
        btSetCustomLeaveProfileZoneFunc(noop_leave);
    });
    /* the contact manifolds' pool holds exactly the vehicle's, the collision
     * algorithms' one element (no collision detection ever creates one):
     * Bullet's default 4096 + 4096 were ~5 MB, zeroed, per world */
    const trav_vehicle &v = s->v;
    const int per_wheel = v.tyre_slices * 3;
    sim_plate_init(&s->front_plate, v.front_belly_m, v.belly_spacing_m);
    sim_plate_init(&s->rear_plate, v.rear_belly_m, v.belly_spacing_m);
    const int nfp = (int)s->front_plate.pts.size(), nrp = (int)s->rear_plate.pts.size();
    const int n_mf = 8 * n_manifolds(per_wheel) + n_manifolds(v.n_front_spheres + nfp) +
                     n_manifolds(v.n_rear_spheres + nrp) + 4 * n_manifolds(v.n_bogie_spheres);
    btDefaultCollisionConstructionInfo cci;
    cci.m_defaultMaxPersistentManifoldPoolSize = n_mf > 0 ? n_mf : 1;
    cci.m_defaultMaxCollisionAlgorithmPoolSize = 1;
    s->cfg.reset(bt_new<btDefaultCollisionConfiguration>(cci));
    s->disp.reset(bt_new<btCollisionDispatcher>(s->cfg.get()));
    s->bp.reset(new NoBroadphase());
    s->solver.reset(sim_solver_new());
#ifdef TRAV_SIM_BULLET_SOLVER
    /* verification build (-DTRAV_SIM_BULLET_SOLVER): Bullet's own
     * iterations bit for bit (50 by default): the reference the packed
     * solver is checked against */
    s->solver->set_warm_joints(false);
    s->solver->set_interleave(false);
    s->solver->set_exact(true);
#else
    s->solver->set_warm_joints(true);
    s->solver->set_interleave(true);
    s->solver->set_exact(false);
#endif
    s->world.reset(
        bt_new<ContactlessWorld>(s->disp.get(), s->bp.get(), s->solver.get(), s->cfg.get()));
    s->world->setGravity(btVector3(0, 0, (btScalar)-s->p.gravity_mps2));
    s->world->setForceUpdateAllAabbs(false);
    btContactSolverInfo &si = s->world->getSolverInfo();
    si.m_numIterations = s->p.solver_iterations;
    si.m_splitImpulse = 0; /* compliant contacts need the position error in the velocity rhs */
    si.m_solverMode = SOLVER_USE_WARMSTARTING | SOLVER_SIMD | SOLVER_USE_2_FRICTION_DIRECTIONS |
                      SOLVER_DISABLE_VELOCITY_DEPENDENT_FRICTION_DIRECTION;
    si.m_warmstartingFactor = 1.0f;
    si.m_minimumSolverBatchSize = 1;
    si.m_erp = 0.2f;
    si.m_erp2 = 0.2f;
    s->shape.reset(new btEmptyShape());
    s->sub_dt = s->p.dt_s / s->p.substeps;

    /* static ground: only the solver's fixed body for our manifolds */
    btRigidBody::btRigidBodyConstructionInfo gci(0, nullptr, s->shape.get());
    s->ground = new btRigidBody(gci);
    add_body(s, s->ground, 1, 0);

    layout(s);
    s->front = make_body(s, v.front_mass_kg, box_inertia(v.front_mass_kg, v.front_box_m));
    {
        /* rear frame + load: parallel-axis inertia about the joint COM
         * (products of inertia neglected) */
        double m1 = v.rear_mass_kg, m2 = v.load_mass_kg, m = m1 + m2;
        btVector3 i1 = box_inertia(m1, v.rear_box_m);
        btVector3 I = i1;
        if (m2 > 0) {
            btVector3 i2 = box_inertia(m2, v.load_box_m);
            double d1[3], d2[3];
            for (int k = 0; k < 3; k++) {
                d1[k] = v.rear_com_m[k] - s->rear_com_v[k];
                d2[k] = v.load_com_m[k] - s->rear_com_v[k];
            }
            for (int a = 0; a < 3; a++) {
                int b = (a + 1) % 3, c = (a + 2) % 3;
                I[a] = (btScalar)(i1[a] + i2[a] + m1 * (d1[b] * d1[b] + d1[c] * d1[c]) +
                                  m2 * (d2[b] * d2[b] + d2[c] * d2[c]));
            }
        }
        (void)m;
        s->rear = make_body(s, m1 + m2, I);
    }
    for (int b = 0; b < 4; b++)
        s->bogie[b] = make_body(s, v.bogie_mass_kg, box_inertia(v.bogie_mass_kg, v.bogie_box_m));
    {
        double r = v.wheel_radius_m, w = v.tyre_width_m, m = v.wheel_mass_kg;
        double it = m * (3 * r * r + w * w) / 12.0;
        btVector3 I((btScalar)it, (btScalar)v.wheel_spin_inertia_kgm2, (btScalar)it);
        for (int k = 0; k < 8; k++) s->wheel[k] = make_body(s, m, I);
    }

    /* joints (frames in body coordinates are built from vehicle-frame points;
     * all bodies share the vehicle frame's orientation at rest) */
    btVector3 waist_v(0, 0, (btScalar)v.waist_z_m);
    {
        btTransform fa, fb;
        fa.setIdentity();
        fb.setIdentity();
        fa.setOrigin(waist_v - s->rear_com_v);
        fb.setOrigin(waist_v - s->front_com_v);
        s->waist = own_joint(s, new btGeneric6DofSpring2Constraint(*s->rear, *s->front, fa, fb, RO_XYZ));
        for (int k = 0; k < 3; k++) s->waist->setLimit(k, 0, 0);
        double rl = v.waist_roll_limit_rad;
        s->waist->setLimit(3, (btScalar)-rl, (btScalar)rl);
        s->waist->setLimit(4, 0, 0);
        s->waist->setLimit(5, 0, 0);
        add_joint(s, s->waist);
    }
    btVector3 yaxis(0, 1, 0);
    for (int b = 0; b < 4; b++) {
        btRigidBody *frame = b < 2 ? s->front : s->rear;
        btVector3 fcom = b < 2 ? s->front_com_v : s->rear_com_v;
        btHingeConstraint *h = own_joint(
            s, new btHingeConstraint(*frame, *s->bogie[b], s->bogie_pos_v[b] - fcom,
                                     btVector3(0, 0, 0), yaxis, yaxis, false));
        double lim = v.bogie_pitch_limit_rad;
        h->setLimit((btScalar)-lim, (btScalar)lim, 0.9f, 0.3f, 1.0f);
        add_joint(s, h);
        s->bogie_hinge[b] = h;
        for (int k = 0; k < 2; k++) {
            int w = b * 2 + k;
            btHingeConstraint *hw = own_joint(
                s, new btHingeConstraint(*s->bogie[b], *s->wheel[w],
                                         s->wheel_pos_v[w] - s->bogie_pos_v[b], btVector3(0, 0, 0),
                                         yaxis, yaxis, false));
            hw->enableAngularMotor(true, 0, (btScalar)(v.motor_torque_max_nm * s->sub_dt));
            s->wheel_fb[w] = btJointFeedback();
            hw->setJointFeedback(&s->wheel_fb[w]);
            add_joint(s, hw);
            s->wheel_hinge[w] = hw;
        }
    }

    /* contact manifolds (n_mf in all) and slots */
    s->n_slots_wheel = per_wheel;
    s->front_plate.slot0 = 8 * per_wheel + v.n_front_spheres + v.n_rear_spheres;
    s->rear_plate.slot0 = s->front_plate.slot0 + nfp;
    for (int w = 0; w < 8; w++) add_manifolds(s, s->wheel_bc[w], s->wheel[w], per_wheel);
    add_manifolds(s, s->front_bc, s->front, v.n_front_spheres + nfp);
    add_manifolds(s, s->rear_bc, s->rear, v.n_rear_spheres + nrp);
    for (int b = 0; b < 4; b++) add_manifolds(s, s->bogie_bc[b], s->bogie[b], v.n_bogie_spheres);
    int n_slots = 8 * per_wheel + v.n_front_spheres + v.n_rear_spheres + nfp + nrp +
                  4 * v.n_bogie_spheres;
    s->slots.assign((size_t)n_slots, Slot());
    for (auto &sl : s->slots) sl.active = 0;
    s->added.reserve((size_t)n_slots);
    /* solver rows: 7 per joint at most, a normal and 2 friction rows per slot */
    s->solver->reserve(7 * (int)s->joints.size() + 8 + 3 * n_slots, (int)s->bodies.size() + 2);
    sim_build_maxmap(s);
    {
        const int R = v.tyre_rays;
        const double arc = v.tyre_arc_rad;
        s->ray_cos.resize((size_t)R);
        s->ray_sin.resize((size_t)R);
        s->ray_sec.resize((size_t)R);
        s->ray_dir.resize((size_t)R);
        s->ray_depth.resize((size_t)R);
        for (int j = 0; j < R; j++) {
            double th = -arc + 2.0 * arc * j / (R - 1);
            s->ray_cos[(size_t)j] = (btScalar)cos(th);
            s->ray_sin[(size_t)j] = (btScalar)sin(th);
            s->ray_sec[(size_t)j] = th < -arc / 3 ? 0 : (th > arc / 3 ? 2 : 1);
        }
    }
}

/* Whatever exists, also half-built (a std::bad_alloc in build): the
 * manifolds are released, the bodies and joints leave the world (removing one it never got, or got half
 * of, is harmless), are freed, then the unique_ptrs free the world's
 * machinery in reverse order of declaration. */
trav_sim::~trav_sim()
{
    /* the manifolds back to the pool (one Bullet had to allocate beyond it
     * would leak otherwise) */
    if (disp)
        while (disp->getNumManifolds() > 0)
            disp->releaseManifold(disp->getManifoldByIndexInternal(disp->getNumManifolds() - 1));
    if (world) {
        if (anchor) world->removeConstraint(anchor);
        for (auto *j : joints) world->removeConstraint(j);
        for (auto *b : bodies) world->removeRigidBody(b);
        if (ground) world->removeRigidBody(ground);
    }
    delete anchor;
    for (auto *j : joints) delete j;
    for (auto *b : bodies) delete b;
    delete ground;
}

/* ---------------------------------------------------------------------------- */

/* Wheel drives as hydrostatic motors: each wheel's spin relative to its
 * bogie follows a reference angle that advances at w = v / r (the pump's
 * flow), so a braked wheel (v = 0) holds its angle instead of creeping, and a
 * driven one makes up the rotation it lost to solver drift.  Bullet's motor
 * row is a velocity constraint; its target is w plus a share of the angle
 * error per step, e = reference - actual, kept within +-MOTOR_ERR_MAX rad
 * (anti-windup: when the torque limit is reached the reference does not run
 * away, so a stuck wheel does not overspeed by more than MOTOR_GAIN *
 * MOTOR_ERR_MAX / dt once it frees). */
static const double MOTOR_GAIN = 0.1;     /* share of the error removed per step */
static const double MOTOR_ERR_MAX = 0.01; /* rad: 7 mm at the tread */

/* The waist's yaw (the steering angle: the front frame's yaw relative to the
 * rear's) and roll, from the relative rotation rear -> front. */
static void waist_angles(const trav_sim *s, double *yaw, double *roll)
{
    btMatrix3x3 Rrel = s->rear->getWorldTransform().getBasis().transpose() *
                       s->front->getWorldTransform().getBasis();
    btScalar ry, rp, rr;
    Rrel.getEulerZYX(ry, rp, rr);
    *yaw = ry;
    *roll = rr;
}

/* The drive speed of each wheel.  Straight (the waist locked: collection,
 * truth) every wheel follows w = v / r, the paper's "target speed applied to
 * all wheels".  Steered, a forwarder's differentials let the outer wheels
 * run faster than the inner ones; a common speed would make them fight
 * (on flat ground a turn of 8 m radius then costs as much work per metre as
 * an 8 deg climb).  So while steering, each wheel's reference advances at
 * the speed its hub has when the vehicle turns without slip at the present
 * waist angle g: the instantaneous centre lies on both frames' bogie-pivot
 * lines, at 1 / k_f from the front pivots (k_f = sin g / (a cos g + b),
 * a, b the pivots ahead of and behind the joint) and 1 / k_r from the rear
 * ones (k_r = sin g / (b cos g + a)); a hub at (x, y) of its frame, x from
 * that frame's pivot line, runs at sqrt((k x)^2 + (1 - k y)^2) times the
 * pivot point's speed, and the joint (the vehicle's speed) at
 * sqrt((k a)^2 + 1), resp. sqrt((k b)^2 + 1), times it.  What is left is the
 * tandem bogies' scrub, which a real forwarder has too (docs/vehicle.md,
 * Drives). */
static void wheel_speeds(trav_sim *s)
{
    double w = s->target_v / s->v.wheel_radius_m;
    if (!s->steering || !s->wheel_split) {
        for (int k = 0; k < 8; k++) s->wheel_w[k] = w;
        return;
    }
    double g, roll;
    waist_angles(s, &g, &roll);
    double a = s->v.front_bogie_x_m, b = -s->v.rear_bogie_x_m;
    double kf = sin(g) / (a * cos(g) + b), kr = sin(g) / (b * cos(g) + a);
    double jf = sqrt(kf * a * kf * a + 1), jr = sqrt(kr * b * kr * b + 1);
    for (int k = 0; k < 8; k++) {
        int front = k < 4;
        double x = s->wheel_pos_v[k].x() - (front ? a : -b), y = s->wheel_pos_v[k].y();
        double kk = front ? kf : kr;
        double hub = sqrt(kk * x * kk * x + (1 - kk * y) * (1 - kk * y));
        s->wheel_w[k] = w * hub / (front ? jf : jr);
    }
}

static void set_motor_targets(trav_sim *s)
{
    /* The hinge motor row drives (wA - wB) . axis to the target; the wheel is
     * body B, so a forward spin w about +y needs target -w. */
    wheel_speeds(s);
    btScalar imp = (btScalar)(s->v.motor_torque_max_nm * s->sub_dt);
    for (int k = 0; k < 8; k++) {
        double cmd = s->wheel_w[k] + MOTOR_GAIN * s->motor_err[k] / s->sub_dt;
        s->wheel_hinge[k]->enableAngularMotor(true, (btScalar)-cmd, imp);
    }
}

static void substep(trav_sim *s)
{
    set_motor_targets(s);
    sim_build_contacts(s);
    s->world->stepSimulation((btScalar)s->sub_dt, 0, (btScalar)s->sub_dt);
    sim_read_contacts(s);
    /* motor power: torque on the wheel about its axle x spin relative to the bogie */
    double P = 0;
    for (int k = 0; k < 8; k++) {
        btVector3 ax = s->wheel[k]->getWorldTransform().getBasis().getColumn(1);
        double wr = (s->wheel[k]->getAngularVelocity() - s->bogie[k / 2]->getAngularVelocity()).dot(ax);
        double M = s->wheel_fb[k].m_appliedTorqueBodyB.dot(ax);
        s->wheel_omega[k] = wr;
        s->wheel_torque[k] = M;
        double e = s->motor_err[k] + (s->wheel_w[k] - wr) * s->sub_dt;
        s->motor_err[k] = e > MOTOR_ERR_MAX ? MOTOR_ERR_MAX : (e < -MOTOR_ERR_MAX ? -MOTOR_ERR_MAX : e);
        P += wr * M;
    }
    s->power = P;
    s->work += P * s->sub_dt;
    /* accelerometer: finite difference of the point's velocity */
    const btTransform &T = s->rear->getWorldTransform();
    btVector3 rel = T.getBasis() * s->accel_local;
    btVector3 vp = s->rear->getVelocityInLocalPoint(rel);
    if (s->acc_valid)
        s->accel = (vp - s->acc_prev_vel).length() / s->sub_dt;
    else
        s->accel = 0;
    s->acc_prev_vel = vp;
    s->acc_valid = 1;
    s->t += s->sub_dt;
}

static bool state_finite(const trav_sim *s)
{
    for (auto *b : s->bodies) {
        const btVector3 &p = b->getWorldTransform().getOrigin();
        const btVector3 &v = b->getLinearVelocity();
        const btVector3 &w = b->getAngularVelocity();
        if (!std::isfinite(p.x() + p.y() + p.z() + v.x() + v.y() + v.z() + w.x() + w.y() + w.z()))
            return false;
    }
    return true;
}

static double body_yaw(const btRigidBody *b)
{
    btVector3 x = b->getWorldTransform().getBasis().getColumn(0);
    return atan2((double)x.y(), (double)x.x());
}

static double wrap(double a)
{
    while (a > PI) a -= 2 * PI;
    while (a < -PI) a += 2 * PI;
    return a;
}

static void remove_anchor(trav_sim *s)
{
    if (s->anchor) {
        s->world->removeConstraint(s->anchor);
        delete s->anchor;
        s->anchor = nullptr;
    }
}

static void set_steer_mode(trav_sim *s, int on)
{
    if (on == s->steering) return;
    s->steering = on;
    if (on) {
        double yl = s->v.waist_yaw_limit_rad;
        s->waist->setLimit(5, (btScalar)-yl, (btScalar)yl);
        s->waist->enableMotor(5, true);
        s->waist->setServo(5, true);
        s->waist->setTargetVelocity(5, (btScalar)s->v.steer_rate_max_rad_s);
        s->waist->setMaxMotorForce(5, (btScalar)s->v.steer_torque_max_nm);
        s->waist->setServoTarget(5, 0);
    } else {
        s->waist->enableMotor(5, false);
        s->waist->setLimit(5, 0, 0);
    }
}

/* ---------------------------------------------------------------------------- */
/* C API */

/* The entries that run Bullet's step (or could leave it half-done): an
 * exception marks the sim broken (Bullet's solver keeps per-step state,
 * e.g. the bodies' companion ids, that a step cut short leaves stale), and
 * a broken sim refuses them; trav_sim_destroy frees it as any other. */
static trav_status sim_broken(trav_error *err)
{
    return (trav_status)trav_error_set(err, TRAV_E_NOMEM, "sim: unusable after an earlier "
                                                          "allocation failure (destroy it)");
}
#define SIM_TRY_BEGIN(s)                                                                        \
    if ((s)->broken) return sim_broken(err);                                                    \
    TRY_BEGIN
#define SIM_TRY_END(s) TRY_END_DO((s)->broken = 1)


extern "C" {

trav_status trav_sim_create(const trav_hmap *hm, const trav_vehicle *v, const trav_sim_params *p,
                            trav_sim **out, trav_error *err)
{
    if (!out) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "sim: NULL out");
    *out = nullptr;
    if (!hm || !v) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "sim: NULL argument");
    trav_status st;
    if ((st = trav_vehicle_check(v, err)) != TRAV_OK) return st;
    trav_sim_params pp = p ? *p : trav_sim_params_default();
    if ((st = trav_sim_params_check(&pp, err)) != TRAV_OK) return st;
    double xmin, xmax, ymin, ymax;
    trav_hmap_extent(hm, &xmin, &xmax, &ymin, &ymax);
    double need = v->length_m > v->track_m + v->tyre_width_m ? v->length_m
                                                              : v->track_m + v->tyre_width_m;
    if (xmax - xmin < need || ymax - ymin < need)
        return (trav_status)trav_error_set(
            err, TRAV_E_INVALID, "sim: the terrain (%.2f x %.2f m) is smaller than the vehicle "
                                 "(%.2f m)", xmax - xmin, ymax - ymin, need);
    TRY_BEGIN
    sim_bullet_alloc_install();
    /* a throw anywhere below: ~trav_sim frees what was built */
    std::unique_ptr<trav_sim> s(new trav_sim());
    s->hm = hm;
    s->v = *v;
    s->p = pp;
    build(s.get());
    set_motor_targets(s.get());
    *out = s.release();
    return TRAV_OK;
    TRY_END
}

void trav_sim_destroy(trav_sim *s)
{
    delete s; /* allocates nothing, throws nothing */
}

trav_status trav_sim_spawn(trav_sim *s, const trav_pose *pose, trav_error *err)
{
    if (!s || !pose) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "sim: NULL argument");
    if (!std::isfinite(pose->x_m) || !std::isfinite(pose->y_m) || !std::isfinite(pose->heading_rad))
        return (trav_status)trav_error_set(err, TRAV_E_NONFINITE, "sim: non-finite spawn pose");
    SIM_TRY_BEGIN(s)
    double z;
    if (trav_hmap_height(s->hm, pose->x_m, pose->y_m, &z) != TRAV_OK)
        return (trav_status)trav_error_set(err, TRAV_E_RANGE,
                                           "sim: spawn pose (%.2f, %.2f) is off the terrain",
                                           pose->x_m, pose->y_m);
    double old[3] = {s->ox, s->oy, s->oz};
    s->ox = pose->x_m;
    s->oy = pose->y_m;
    s->oz = z;
    double z0;
    btMatrix3x3 R = sim_terrain_basis(s, pose->heading_rad);
    if (!sim_clearance_z0(s, R, &z0)) {
        s->ox = old[0];
        s->oy = old[1];
        s->oz = old[2];
        return (trav_status)trav_error_set(
            err, TRAV_E_RANGE, "sim: the vehicle at (%.2f, %.2f, %.1f deg) does not fit on the "
                               "terrain", pose->x_m, pose->y_m, pose->heading_rad * 180 / PI);
    }
    remove_anchor(s);
    set_steer_mode(s, 0);
    s->heading0 = pose->heading_rad;
    sim_place(s, z0 + s->p.drop_clearance_m, R);
    s->solver->forget();
    s->target_v = 0;
    set_motor_targets(s);
    for (auto &sl : s->slots) sl.active = 0;
    s->t = 0;
    s->work = 0;
    s->power = 0;
    s->accel = 0;
    s->acc_valid = 0;
    s->n_contacts = 0;
    s->off_terrain = 0;
    for (int k = 0; k < 8; k++)
        s->wheel_omega[k] = s->wheel_torque[k] = s->wheel_load[k] = s->motor_err[k] = 0;
    s->chassis_load = 0;
    return TRAV_OK;
    SIM_TRY_END(s)
}

trav_status trav_sim_set_anchor(trav_sim *s, int on, trav_error *err)
{
    if (!s) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "sim: NULL");
    if (s->broken) return sim_broken(err);
    TRY_BEGIN
    remove_anchor(s);
    s->solver->forget();
    if (on) {
        /* single-body constructor: the body is B, A is the fixed world body;
         * frame A = world pose (rear frame's position, yaw only), frame B the
         * same frame expressed in the rear body's coordinates */
        btQuaternion q(btVector3(0, 0, 1), (btScalar)body_yaw(s->rear));
        btTransform fw(q, s->rear->getWorldTransform().getOrigin());
        btTransform fb = s->rear->getWorldTransform().inverse() * fw;
        s->anchor = new btGeneric6DofSpring2Constraint(*s->rear, fb, RO_XYZ);
        s->anchor->setFrames(fw, fb);
        s->anchor->setLimit(0, 0, 0);
        s->anchor->setLimit(1, 0, 0);
        s->anchor->setLimit(2, 1, -1); /* free vertical */
        s->anchor->setLimit(3, 1, -1); /* free roll */
        s->anchor->setLimit(4, 1, -1); /* free pitch */
        s->anchor->setLimit(5, 0, 0);  /* fixed yaw */
        try {
            add_joint(s, s->anchor);
        } catch (...) {
            /* undone: the sim stays usable, anchor off */
            delete s->anchor;
            s->anchor = nullptr;
            throw;
        }
    }
    return TRAV_OK;
    TRY_END
}

trav_status trav_sim_relax(trav_sim *s, int *settled, trav_error *err)
{
    if (!s) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "sim: NULL");
    SIM_TRY_BEGIN(s)
    int n_max = (int)ceil(s->p.relax_max_s / s->p.dt_s);
    int n_hold = (int)ceil(s->p.relax_hold_s / s->p.dt_s);
    int calm = 0, ok = 0;
    for (int i = 0; i < n_max; i++) {
        trav_status st = trav_sim_step(s, 1, err);
        if (st != TRAV_OK) return st;
        trav_sim_state x;
        trav_sim_get_state(s, &x);
        if (x.max_body_speed_mps < s->p.relax_speed_mps && x.n_contacts > 0)
            calm++;
        else
            calm = 0;
        if (calm >= n_hold && i >= 10) {
            ok = 1;
            break;
        }
    }
    s->work = 0;
    if (settled) *settled = ok;
    return TRAV_OK;
    SIM_TRY_END(s)
}

trav_status trav_sim_set_speed(trav_sim *s, double v_mps, trav_error *err)
{
    if (!s) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "trav_sim_set_speed: NULL simulation");
    if (!std::isfinite(v_mps) || fabs(v_mps) > 100)
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "target speed %g m/s: must be finite, |v| <= 100",
                              v_mps);
    TRY_BEGIN
    s->target_v = v_mps;
    set_motor_targets(s);
    return TRAV_OK;
    TRY_END
}

trav_status trav_sim_set_steer(trav_sim *s, double angle_rad, trav_error *err)
{
    if (!s) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "trav_sim_set_steer: NULL simulation");
    if (!std::isfinite(angle_rad))
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "waist angle %g rad: must be finite", angle_rad);
    TRY_BEGIN
    double yl = s->v.waist_yaw_limit_rad;
    if (angle_rad > yl) angle_rad = yl;
    if (angle_rad < -yl) angle_rad = -yl;
    set_steer_mode(s, 1);
    s->steer_target = angle_rad;
    /* the 6-dof joint measures the rear frame (A) relative to the front (B) */
    s->waist->setServoTarget(5, (btScalar)-angle_rad);
    return TRAV_OK;
    TRY_END
}

trav_status trav_sim_kick(trav_sim *s, double v_mps, trav_error *err)
{
    if (!s) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "trav_sim_kick: NULL simulation");
    if (!std::isfinite(v_mps) || fabs(v_mps) > 100)
        return (trav_status)trav_error_set(err, TRAV_E_INVALID, "release speed %g m/s: must be finite, |v| <= 100",
                              v_mps);
    TRY_BEGIN
    /* along the rear frame's forward axis, so on a slope the release is
     * along the ground (the 3-D d_tau measures it so) */
    btVector3 fwd = s->rear->getWorldTransform().getBasis().getColumn(0);
    btVector3 vel = fwd * (btScalar)v_mps;
    for (auto *b : s->bodies) {
        b->setLinearVelocity(vel);
        b->setAngularVelocity(btVector3(0, 0, 0));
    }
    double w = v_mps / s->v.wheel_radius_m;
    for (int k = 0; k < 8; k++) {
        btVector3 ax = s->wheel[k]->getWorldTransform().getBasis().getColumn(1);
        s->wheel[k]->setAngularVelocity(ax * (btScalar)w);
    }
    const btTransform &T = s->rear->getWorldTransform();
    s->acc_prev_vel = s->rear->getVelocityInLocalPoint(T.getBasis() * s->accel_local);
    s->acc_valid = 1;
    return TRAV_OK;
    TRY_END
}

trav_status trav_sim_step(trav_sim *s, int n, trav_error *err)
{
    if (!s || n < 0) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "sim: bad step");
    SIM_TRY_BEGIN(s)
    for (int i = 0; i < n; i++) {
        double P = 0, amax = 0;
        for (int k = 0; k < s->p.substeps; k++) {
            substep(s);
            P += s->power;
            if (s->accel > amax) amax = s->accel;
        }
        s->power = P / s->p.substeps;
        s->accel = amax;
        if (!state_finite(s))
            return (trav_status)trav_error_set(err, TRAV_E_NONFINITE,
                                               "sim: the state became non-finite at t = %.3f s",
                                               s->t);
    }
    return TRAV_OK;
    SIM_TRY_END(s)
}

void trav_sim_get_state(const trav_sim *s, trav_sim_state *o)
{
    memset(o, 0, sizeof *o);
    if (!s) return;
    o->t_s = s->t;
    btVector3 waist_v(0, 0, (btScalar)s->v.waist_z_m);
    const btTransform &T = s->rear->getWorldTransform();
    btVector3 rel = T.getBasis() * (waist_v - s->rear_com_v);
    btVector3 j = T.getOrigin() + rel;
    btVector3 jv = s->rear->getVelocityInLocalPoint(rel);
    double hf = body_yaw(s->front), hr = body_yaw(s->rear);
    o->front_heading_rad = hf;
    o->rear_heading_rad = hr;
    o->pose.x_m = j.x() + s->ox;
    o->pose.y_m = j.y() + s->oy;
    o->pose.heading_rad = wrap(hr + 0.5 * wrap(hf - hr));
    o->z_m = j.z() + s->oz;
    o->vel_mps[0] = jv.x();
    o->vel_mps[1] = jv.y();
    o->vel_mps[2] = jv.z();
    btScalar yaw, pitch, roll;
    T.getBasis().getEulerZYX(yaw, pitch, roll);
    o->roll_rad = roll;
    o->pitch_rad = pitch;
    double tf = acos(fmin(1.0, (double)s->front->getWorldTransform().getBasis().getColumn(2).z()));
    double tr = acos(fmin(1.0, (double)T.getBasis().getColumn(2).z()));
    o->tilt_rad = tf > tr ? tf : tr;
    waist_angles(s, &o->waist_yaw_rad, &o->waist_roll_rad);
    o->power_w = s->power;
    o->work_j = s->work;
    o->accel_mps2 = s->accel;
    double vmax = 0;
    for (auto *b : s->bodies) {
        double sp = b->getLinearVelocity().length();
        if (sp > vmax) vmax = sp;
    }
    o->max_body_speed_mps = vmax;
    /* the bodies that bear on the ground (trav/sim.h): a bogie whose two
     * wheels carry no load hangs free and is left out with its wheels */
    double vset = fmax((double)s->front->getLinearVelocity().length(),
                       (double)s->rear->getLinearVelocity().length());
    for (int b = 0; b < 4; b++) {
        if (!(s->wheel_load[2 * b] > 0) && !(s->wheel_load[2 * b + 1] > 0)) continue;
        vset = fmax(vset, (double)s->bogie[b]->getLinearVelocity().length());
        vset = fmax(vset, (double)s->wheel[2 * b]->getLinearVelocity().length());
        vset = fmax(vset, (double)s->wheel[2 * b + 1]->getLinearVelocity().length());
    }
    o->settle_speed_mps = vset;
    for (int k = 0; k < 8; k++) {
        o->wheel_omega_rad_s[k] = s->wheel_omega[k];
        o->wheel_torque_nm[k] = s->wheel_torque[k];
        o->wheel_load_n[k] = s->wheel_load[k];
    }
    o->chassis_load_n = s->chassis_load;
    o->n_contacts = s->n_contacts;
    o->off_terrain = s->off_terrain;
    o->overturned = o->tilt_rad > s->p.overturn_tilt_rad;
}

} /* extern "C" */

trav_status trav__sim_set_wheel_split(trav_sim *s, int on)
{
    if (!s) return TRAV_E_INVALID;
    s->wheel_split = on ? 1 : 0;
    return TRAV_OK;
}

trav_status trav__sim_select_solver(trav_sim *s, int mode)
{
    if (!s || mode < 0 || mode > 2) return TRAV_E_INVALID;
    try {
        if (!s->reference) s->reference.reset(new btSequentialImpulseConstraintSolver());
    } catch (...) {
        return TRAV_E_NOMEM;
    }
    s->solver->forget();
    s->solver->set_warm_joints(mode == 0);
    s->solver->set_interleave(mode == 0);
    s->solver->set_exact(mode != 0);
#ifdef TRAV_SIM_BULLET_SOLVER
    if (mode == 0) {
        s->solver->set_warm_joints(false);
        s->solver->set_interleave(false);
        s->solver->set_exact(true);
    }
#endif
    if (mode == 2)
        s->world->setConstraintSolver(s->reference.get());
    else
        s->world->setConstraintSolver(s->solver.get());
    return TRAV_OK;
}

/* internal accessors for sim_run.cpp */
const trav_sim_params *trav__sim_params(const trav_sim *s) { return &s->p; }
const trav_vehicle *trav__sim_vehicle(const trav_sim *s) { return &s->v; }
