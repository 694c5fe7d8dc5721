/* Internals of the Bullet forwarder shared by lib/sim.cpp (vehicle
 * assembly, drives, spawn, C API), lib/sim_contacts.cpp (tyre and chassis
 * contacts from the heightmap) and lib/sim_solver.cpp (the packed
 * sequential-impulse solver).  C++ only, not installed. */
#ifndef TRAV_SIM_WORLD_H
#define TRAV_SIM_WORLD_H

#include "trav/sim.h"
#include "hmap_internal.h"

#include <btBulletDynamicsCommon.h>

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

/* lib/sim_alloc.cpp: Bullet's allocations through the library's allocator,
 * throwing std::bad_alloc on failure; set once per process by
 * trav_sim_create (thread-safe). */
void sim_bullet_alloc_install();

/* While one lives on a thread, the Bullet blocks allocated on it are
 * recorded; destroyed uncommitted (a constructor threw), it frees those
 * still live.  For self-contained constructions only: bt_new. */
class SimBulletBuild {
  public:
    SimBulletBuild();
    ~SimBulletBuild();
    SimBulletBuild(const SimBulletBuild &) = delete;
    SimBulletBuild &operator=(const SimBulletBuild &) = delete;
    void commit() { n_ = 0; }
    void record(void *p);
    void forget(void *p);

  private:
    enum { MAX = 64 };
    void *blocks_[MAX];
    int n_ = 0;
    bool active_ = false;
};

/* new T(a...) for a Bullet object whose constructor may allocate more than
 * once (btDefaultCollisionConfiguration, btDiscreteDynamicsWorld): a
 * failure half-way frees what it had allocated instead of leaking it. */
template <class T, class... A> T *bt_new(A &&...a)
{
    SimBulletBuild build;
    T *p = new T(std::forward<A>(a)...);
    build.commit();
    return p;
}

/* Warm-start cache of one contact slot (wheel x slice x arc, or sphere). */
struct Slot {
    float imp, lat1, lat2;
    btVector3 d1, d2;
    int active;
};

/* A contact point added this step: where it lives, for read-back. */
struct Added {
    btPersistentManifold *m;
    int idx;
    int slot;
    int wheel; /* 0..7, or -1 for chassis */
};

/* The world without collision detection: every body has broadphase mask 0,
 * so Bullet's AABB update, pair search and pair dispatch find nothing; the
 * contacts are the manifolds build_contacts() fills before each step. */
class ContactlessWorld : public btDiscreteDynamicsWorld {
  public:
    using btDiscreteDynamicsWorld::btDiscreteDynamicsWorld;
    void performDiscreteCollisionDetection() override {}
};

/* A frame's flat underside (lib/sim_contacts.cpp, plate_contacts): the
 * rectangle [x0, x1] x [-w, w] at height z in the vehicle frame, sampled at
 * pts (vehicle frame), whose contacts take warm-start slots from slot0. */
struct Plate {
    double x0 = 0, x1 = 0, w = 0, z = 0;
    std::vector<btVector3> pts;
    int slot0 = 0;
};

struct BodyContacts {
    btRigidBody *body;
    std::vector<btPersistentManifold *> mf;
    int used; /* manifolds filled this step */
};

/* The solver (lib/sim_solver.cpp): Bullet's sequential impulse with packed
 * rows, joint warm starting and an interleaved row order. */
class TravSolver : public btSequentialImpulseConstraintSolver {
  public:
    /* Joint warm starting and the interleaved row order change the iterates
     * (not the constraints): both off, exact on, reproduce Bullet's own
     * solver bit for bit. */
    virtual void set_warm_joints(bool on) = 0;
    virtual void set_interleave(bool on) = 0;
    /* exact: every float operation of Bullet's row update, even those on
     * the fixed body's zero velocities */
    virtual void set_exact(bool on) = 0;
    /* drop the joint warm-start cache (spawn, anchor changes) */
    virtual void forget() = 0;
    /* scratch for up to n rows and nb bodies, allocated once per world */
    virtual void reserve(int n, int nb) = 0;
};
TravSolver *sim_solver_new();

/* Ownership (docs/architecture.md, Allocation): the world's machinery by
 * unique_ptr, declared so that it goes in the right order (world, solvers,
 * broadphase, dispatcher, configuration, shape); bodies, joints, ground and
 * anchor by the lists and pointers below, each recorded as soon as it is
 * built and before the world knows it, and freed by ~trav_sim (sim.cpp)
 * after they left the world.  So a std::bad_alloc anywhere in the build
 * unwinds into a destructor that frees exactly what exists. */
struct trav_sim {
    trav_sim() = default;
    ~trav_sim();
    trav_sim(const trav_sim &) = delete;
    trav_sim &operator=(const trav_sim &) = delete;

    const trav_hmap *hm = nullptr;
    trav_vehicle v;
    trav_sim_params p;
    double ox = 0, oy = 0, oz = 0; /* local origin in map coordinates */
    double heading0 = 0;

    std::unique_ptr<btEmptyShape> shape;
    std::unique_ptr<btDefaultCollisionConfiguration> cfg;
    std::unique_ptr<btCollisionDispatcher> disp; /* its manifolds live in cfg's pool */
    std::unique_ptr<btBroadphaseInterface> bp;
    std::unique_ptr<btSequentialImpulseConstraintSolver> reference; /* Bullet's own, when selected */
    std::unique_ptr<TravSolver> solver;
    std::unique_ptr<btDiscreteDynamicsWorld> world;
    btRigidBody *ground = nullptr;   /* owned */
    btRigidBody *front = nullptr, *rear = nullptr, *bogie[4] = {}, *wheel[8] = {}; /* in bodies */
    btHingeConstraint *bogie_hinge[4] = {}, *wheel_hinge[8] = {};                   /* in joints */
    btJointFeedback wheel_fb[8];
    btGeneric6DofSpring2Constraint *waist = nullptr; /* in joints */
    btGeneric6DofSpring2Constraint *anchor = nullptr; /* owned */
    std::vector<btRigidBody *> bodies;      /* owned */
    std::vector<btTypedConstraint *> joints; /* owned */
    /* a std::bad_alloc left Bullet half-way through a step (its solver's
     * per-step state): only trav_sim_destroy and the setters work then */
    int broken = 0;

    /* body-local data */
    btVector3 rear_com_v;   /* rear body COM in the vehicle frame (load included) */
    btVector3 front_com_v;
    btVector3 bogie_pos_v[4], wheel_pos_v[8];
    btVector3 accel_local;  /* accelerometer point in the rear body's frame */

    /* contacts */
    BodyContacts wheel_bc[8], front_bc, rear_bc, bogie_bc[4];
    Plate front_plate, rear_plate;
    std::vector<Slot> slots;
    std::vector<Added> added;
    /* tyre rays: angle cos/sin (as the contact code rounds them), sector, scratch directions */
    std::vector<btScalar> ray_cos, ray_sin;
    std::vector<int> ray_sec;
    std::vector<btVector3> ray_dir;
    std::vector<double> ray_depth;
    /* terrain maxima per block of MB x MB cells (see build_maxmap) */
    std::vector<float> bmax;
    int64_t bnx = 0, bny = 0;
    int n_slots_wheel = 0; /* per wheel */
    int off_terrain = 0;

    /* control */
    double target_v = 0;
    int steering = 0;
    int wheel_split = 1; /* 1: kinematic wheel speeds while steering, 0: one speed (the paper's) */
    double wheel_w[8] = {}; /* each wheel's drive speed (rad/s), see set_motor_targets */
    double steer_target = 0;

    /* observables */
    double t = 0, work = 0, power = 0, accel = 0;
    btVector3 acc_prev_vel;
    int acc_valid = 0;
    double wheel_omega[8] = {}, wheel_torque[8] = {}, wheel_load[8] = {};
    double motor_err[8] = {}; /* drive reference angle - actual (rad), see set_motor_targets */
    double chassis_load = 0;
    int n_contacts = 0;
    double sub_dt = 1.0 / 60;
};

/* Height of the terrain at local (xl, yl), relative to the local origin;
 * false off the terrain. */
static inline bool height_at(const trav_sim *s, double xl, double yl, double *z)
{
    double u, v;
    if (!trav__hmap_uv(s->hm, xl + s->ox, yl + s->oy, &u, &v)) return false;
    *z = trav__hmap_bilinear_uv(s->hm, u, v) - s->oz;
    return true;
}

/* lib/sim_spawn.cpp: the vehicle frame's basis for a heading on the
 * terrain's local plane; the bodies placed at rest for the frame at local
 * height z0 with basis R; the lowest z0 at which nothing touches (false when
 * the footprint leaves the terrain). */
btMatrix3x3 sim_terrain_basis(trav_sim *s, double heading_rad);
void sim_place(trav_sim *s, double z0, const btMatrix3x3 &R);
bool sim_clearance_z0(trav_sim *s, const btMatrix3x3 &R, double *z0);

/* lib/sim_contacts.cpp */
void sim_plate_init(Plate *pl, const double belly[4], double spacing_m); /* sample points */
void sim_build_maxmap(trav_sim *s);   /* terrain block maxima, once per world */
void sim_build_contacts(trav_sim *s); /* fill the manifolds before a step */
void sim_read_contacts(trav_sim *s);  /* loads and warm-start cache after it */

#endif
