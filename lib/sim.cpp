/* The forwarder on Bullet: bodies, joints, motors, heightmap contacts.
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
#include "hmap_internal.h"
#include "internal.h"
#include "sim_internal.h"

#include <btBulletDynamicsCommon.h>
#include <LinearMath/btQuickprof.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <cstdlib>
#include <mutex>
#include <new>
#include <vector>

namespace {

const double PI = 3.14159265358979323846;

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

/* ---- the sequential-impulse iterations ----
 *
 * Bullet 3.24 as packaged by Debian is built without BT_USE_SSE: every
 * constraint row goes through the scalar reference row solver behind two
 * indirections, on 248-byte solver bodies and 160-byte rows (~130
 * instructions a row); 50 iterations over the ~136 joint and contact rows of
 * a forwarder were 78% of a step.  FastSolver overrides
 * solveGroupCacheFriendlyIterations(): it packs the rows and the bodies'
 * velocity deltas into small aligned arrays, runs Bullet's projected
 * Gauss-Seidel sweeps (joints, contact normals, then friction clamped to mu
 * times the current normal impulse; same residual and early-exit test) with
 * a row update that performs the reference's float operations in the
 * reference's order, only with packed products, and writes impulses and
 * deltas back.  With set_exact(true) and warm joints and interleaving off
 * (the -DTRAV_SIM_BULLET_SOLVER build) the results are bit-identical to
 * Bullet's own solver.  The default adds three things that change the
 * iterates, not the constraints: joint rows start from last step's impulses
 * (Bullet restarts them from zero, so the joint chain never converged in 50
 * iterations; warm, 30 converge further), rows are interleaved so that
 * neighbours touch different bodies (the CPU overlaps them), and the fixed
 * ground's zero terms are skipped.  A configuration it does not handle
 * (split impulse, randomised order, interleaved friction, rolling friction,
 * constraints with an obsolete-style solve, non-unit linear/angular factors)
 * goes to Bullet's code. */
/* 4-float vectors: SSE2 on x86-64, plain floats elsewhere (the same
 * per-lane operations in the same order, so the same results). */
#if defined(__SSE2__) && !defined(TRAV_SIM_NO_SSE)
#include <emmintrin.h>
typedef __m128 v4;
static inline v4 v4_load(const float *p) { return _mm_loadu_ps(p); }
static inline void v4_store(float *p, v4 a) { _mm_storeu_ps(p, a); }
static inline v4 v4_add(v4 a, v4 b) { return _mm_add_ps(a, b); }
static inline v4 v4_mul(v4 a, v4 b) { return _mm_mul_ps(a, b); }
static inline v4 v4_set1(float x) { return _mm_set1_ps(x); }
static inline v4 v4_zero() { return _mm_setzero_ps(); }
/* per lane a > b ? a : b */
static inline v4 v4_max(v4 a, v4 b) { return _mm_max_ps(a, b); }
/* w lane cleared */
static inline v4 v4_xyz(v4 a)
{
    return _mm_and_ps(a, _mm_castsi128_ps(_mm_set_epi32(0, -1, -1, -1)));
}
/* dot3 of four products in btVector3::dot's order ((x + y) + z); returns
 * dot(p0) + dot(p1) and dot(p2) + dot(p3) */
static inline void v4_dots(v4 p0, v4 p1, v4 p2, v4 p3, float *s01, float *s23)
{
    _MM_TRANSPOSE4_PS(p0, p1, p2, p3);
    v4 d = _mm_add_ps(_mm_add_ps(p0, p1), p2);
    v4 dh = _mm_movehl_ps(d, d);
    *s01 = _mm_cvtss_f32(_mm_add_ss(d, _mm_shuffle_ps(d, d, 1)));
    *s23 = _mm_cvtss_f32(_mm_add_ss(dh, _mm_shuffle_ps(dh, dh, 1)));
}
/* dot(p0) + dot(p1), the same order */
static inline float v4_dots2(v4 p0, v4 p1)
{
    v4 t = _mm_unpacklo_ps(p0, p1); /* x0 x1 y0 y1 */
    v4 u = _mm_unpackhi_ps(p0, p1); /* z0 z1 .. .. */
    v4 d = _mm_add_ps(_mm_add_ps(t, _mm_movehl_ps(t, t)), u);
    return _mm_cvtss_f32(_mm_add_ss(d, _mm_shuffle_ps(d, d, 1)));
}
#else
struct alignas(16) v4 {
    float f[4];
};
static inline v4 v4_load(const float *p) { return v4{{p[0], p[1], p[2], p[3]}}; }
static inline void v4_store(float *p, v4 a) { memcpy(p, a.f, sizeof a.f); }
static inline v4 v4_add(v4 a, v4 b)
{
    return v4{{a.f[0] + b.f[0], a.f[1] + b.f[1], a.f[2] + b.f[2], a.f[3] + b.f[3]}};
}
static inline v4 v4_mul(v4 a, v4 b)
{
    return v4{{a.f[0] * b.f[0], a.f[1] * b.f[1], a.f[2] * b.f[2], a.f[3] * b.f[3]}};
}
static inline v4 v4_set1(float x) { return v4{{x, x, x, x}}; }
static inline v4 v4_zero() { return v4{{0, 0, 0, 0}}; }
static inline v4 v4_max(v4 a, v4 b)
{
    v4 r;
    for (int k = 0; k < 4; k++) r.f[k] = a.f[k] > b.f[k] ? a.f[k] : b.f[k];
    return r;
}
static inline v4 v4_xyz(v4 a)
{
    a.f[3] = 0;
    return a;
}
static inline void v4_dots(v4 p0, v4 p1, v4 p2, v4 p3, float *s01, float *s23)
{
    *s01 = (p0.f[0] + p0.f[1] + p0.f[2]) + (p1.f[0] + p1.f[1] + p1.f[2]);
    *s23 = (p2.f[0] + p2.f[1] + p2.f[2]) + (p3.f[0] + p3.f[1] + p3.f[2]);
}
static inline float v4_dots2(v4 p0, v4 p1)
{
    return (p0.f[0] + p0.f[1] + p0.f[2]) + (p1.f[0] + p1.f[1] + p1.f[2]);
}
#endif

struct alignas(16) PBody {
    v4 dv, dw; /* delta linear / angular velocity, w lane kept */
};

struct alignas(16) PRow {
    v4 n1, r1, n2, r2;         /* jacobian: normal and relpos x normal of A and B */
    v4 lin1, ang1, lin2, ang2; /* n1 * invMassA (w = 0), angular components (w = 0) */
    float rhs, cfm, jac, lo, hi, imp, fric;
    double inv_jac;            /* 1. / jac, as the reference computes it per row */
    int a, b;                  /* packed body indices */
    int apply_a, apply_b;      /* the body has an original (dynamic) body */
    int normal;                /* friction rows: packed index of their contact row */
    int iters;                 /* joints: m_overrideNumSolverIterations */
    int static_b;              /* B is the fixed body (zero deltas): its terms are +-0 */
    btSolverConstraint *src;
};

static inline v4 ldu(const btVector3 &v) { return v4_load(v.m_floats); }

/* One row; returns Bullet's residual, delta impulse / jacobian diagonal inverse. */
template <bool LOWER_ONLY>
static inline btScalar solve_row(PBody *bodies, PRow &c)
{
    PBody &A = bodies[c.a], &B = bodies[c.b];
    btScalar di = c.rhs - c.imp * c.cfm;
    if (c.static_b) {
        /* the fixed body's term is a signed zero: dropping it changes at
         * most the sign of a zero impulse (only done off the verification
         * build, see set_exact) */
        di -= v4_dots2(v4_mul(c.n1, A.dv), v4_mul(c.r1, A.dw)) * c.jac;
    } else {
        float dv1, dv2;
        v4_dots(v4_mul(c.n1, A.dv), v4_mul(c.r1, A.dw), v4_mul(c.n2, B.dv), v4_mul(c.r2, B.dw),
                &dv1, &dv2);
        di -= dv1 * c.jac;
        di -= dv2 * c.jac;
    }
    const btScalar sum = c.imp + di;
    if (sum < c.lo) {
        di = c.lo - c.imp;
        c.imp = c.lo;
    } else if (!LOWER_ONLY && sum > c.hi) {
        di = c.hi - c.imp;
        c.imp = c.hi;
    } else {
        c.imp = sum;
    }
    /* x, y, z as btSolverBody::internalApplyImpulse with unit factors
     * (a product by 1 is exact); lin/ang have w = 0, so w stays put */
    const v4 imp = v4_set1(di);
    if (c.apply_a) {
        A.dv = v4_add(A.dv, v4_mul(c.lin1, imp));
        A.dw = v4_add(A.dw, v4_mul(c.ang1, imp));
    }
    if (c.apply_b) {
        B.dv = v4_add(B.dv, v4_mul(c.lin2, imp));
        B.dw = v4_add(B.dw, v4_mul(c.ang2, imp));
    }
    return (btScalar)(di * c.inv_jac);
}

class FastSolver : public btSequentialImpulseConstraintSolver {
    btAlignedObjectArray<PBody> pb_;
    btAlignedObjectArray<PRow> pr_;
    btAlignedObjectArray<int> contact_pos_;

    /* joint warm starting: last step's impulses per constraint */
    enum { WS_MAX_ROWS = 16, WS_MAX_JOINTS = 32 };
    struct WarmJoint {
        const void *c;
        int n;
        float imp[WS_MAX_ROWS];
    };
    WarmJoint ws_[WS_MAX_JOINTS];
    int n_ws_ = 0;
    bool warm_joints_ = false;

    WarmJoint *ws_find(const void *c)
    {
        for (int k = 0; k < n_ws_; k++)
            if (ws_[k].c == c) return &ws_[k];
        return nullptr;
    }

    /* Start the joint rows [0, nj) from last step's impulses (clamped to
     * this step's limits), applied to the bodies in row order. */
    void warm_start_joints(PRow *J, int nj, PBody *B)
    {
        for (int j = 0; j < nj;) {
            const void *c = J[j].src->m_originalContactPoint;
            int e = j;
            while (e < nj && J[e].src->m_originalContactPoint == c) e++;
            WarmJoint *w = ws_find(c);
            if (w && w->n == e - j) {
                for (int k = j; k < e; k++) {
                    PRow &r = J[k];
                    float x = w->imp[k - j];
                    if (x < r.lo) x = r.lo;
                    if (x > r.hi) x = r.hi;
                    if (!(x == x)) x = 0; /* NaN */
                    r.imp = x;
                    const v4 imp = v4_set1(x);
                    if (r.apply_a) {
                        B[r.a].dv = v4_add(B[r.a].dv, v4_mul(r.lin1, imp));
                        B[r.a].dw = v4_add(B[r.a].dw, v4_mul(r.ang1, imp));
                    }
                    if (r.apply_b) {
                        B[r.b].dv = v4_add(B[r.b].dv, v4_mul(r.lin2, imp));
                        B[r.b].dw = v4_add(B[r.b].dw, v4_mul(r.ang2, imp));
                    }
                }
            }
            j = e;
        }
    }

    /* after the write-back: impulses per joint, in Bullet's row order */
    void save_joints()
    {
        n_ws_ = 0;
        const int nj = m_tmpSolverNonContactConstraintPool.size();
        auto row = [&](int j) -> const btSolverConstraint & {
            return m_tmpSolverNonContactConstraintPool[m_orderNonContactConstraintPool[j]];
        };
        for (int j = 0; j < nj;) {
            const void *c = row(j).m_originalContactPoint;
            int e = j;
            while (e < nj && row(e).m_originalContactPoint == c) e++;
            if (e - j <= WS_MAX_ROWS && n_ws_ < WS_MAX_JOINTS) {
                WarmJoint &w = ws_[n_ws_++];
                w.c = c;
                w.n = e - j;
                for (int k = j; k < e; k++) w.imp[k - j] = row(k).m_appliedImpulse;
            }
            j = e;
        }
    }

    /* Row order for throughput: consecutive rows of one joint (or of one
     * body's contacts) act on the same bodies, so each row waits for the
     * previous row's velocity update (~40 cycles of latency).  interleave()
     * reorders the rows [0, n) of R round robin over their groups (runs of
     * rows on the same body pair), the groups sequenced greedily so that
     * neighbours share no dynamic body: the sweep then has independent
     * neighbours that the CPU overlaps.  Same rows, same projected
     * Gauss-Seidel, another (fixed, deterministic) order. */
    std::vector<int> g_start_, g_size_, g_seq_;
    std::vector<char> g_used_;

    static bool share(const PRow &x, const PRow &y)
    {
        return (x.apply_a && ((y.apply_a && x.a == y.a) || (y.apply_b && x.a == y.b))) ||
               (x.apply_b && ((y.apply_a && x.b == y.a) || (y.apply_b && x.b == y.b)));
    }

    void interleave(const PRow *R, int n, PRow *out, int *inv)
    {
        g_start_.clear();
        g_size_.clear();
        for (int j = 0; j < n; j++) {
            bool same = j > 0 && R[j].a == R[j - 1].a && R[j].b == R[j - 1].b &&
                        R[j].src->m_originalContactPoint == R[j - 1].src->m_originalContactPoint;
            if (!same) {
                g_start_.push_back(j);
                g_size_.push_back(0);
            }
            g_size_.back()++;
        }
        const int G = (int)g_start_.size();
        g_used_.assign((size_t)G, 0);
        g_seq_.clear();
        int last = -1, maxsz = 0;
        for (int k = 0; k < G; k++) {
            int pick = -1;
            for (int g = 0; g < G && pick < 0; g++)
                if (!g_used_[(size_t)g] &&
                    (last < 0 || !share(R[g_start_[(size_t)g]], R[g_start_[(size_t)last]])))
                    pick = g;
            for (int g = 0; g < G && pick < 0; g++)
                if (!g_used_[(size_t)g]) pick = g;
            g_used_[(size_t)pick] = 1;
            g_seq_.push_back(pick);
            last = pick;
            if (g_size_[(size_t)pick] > maxsz) maxsz = g_size_[(size_t)pick];
        }
        int m = 0;
        for (int r = 0; r < maxsz; r++)
            for (int g : g_seq_)
                if (r < g_size_[(size_t)g]) {
                    int src = g_start_[(size_t)g] + r;
                    out[m] = R[src];
                    if (inv) inv[src] = m;
                    m++;
                }
    }

    btAlignedObjectArray<PRow> po_;
    btAlignedObjectArray<int> inv_c_;
    bool interleave_ = false;
    bool exact_ = true;

  public:
    /* Joint warm starting and the interleaved row order change the iterates
     * (not the constraints): both off reproduce Bullet's own solver bit for
     * bit. */
    void set_warm_joints(bool on)
    {
        warm_joints_ = on;
        n_ws_ = 0;
    }
    void set_interleave(bool on) { interleave_ = on; }
    /* exact: every float operation of Bullet's row update, even those on
     * the fixed body's zero velocities */
    void set_exact(bool on) { exact_ = on; }
    void forget() { n_ws_ = 0; }
    /* scratch for up to n rows and nb bodies, allocated once per world */
    void reserve(int n, int nb)
    {
        pb_.reserve(nb);
        pr_.reserve(n);
        po_.reserve(n);
        contact_pos_.reserve(n);
        inv_c_.reserve(n);
        g_start_.reserve((size_t)n);
        g_size_.reserve((size_t)n);
        g_seq_.reserve((size_t)n);
        g_used_.reserve((size_t)n);
    }

  private:
    static bool unit(const btVector3 &v) { return v.x() == 1 && v.y() == 1 && v.z() == 1; }

    void pack(PRow &r, btSolverConstraint &c)
    {
        r.n1 = ldu(c.m_contactNormal1);
        r.r1 = ldu(c.m_relpos1CrossNormal);
        r.n2 = ldu(c.m_contactNormal2);
        r.r2 = ldu(c.m_relpos2CrossNormal);
        const btSolverBody &A = m_tmpSolverBodyPool[c.m_solverBodyIdA];
        const btSolverBody &B = m_tmpSolverBodyPool[c.m_solverBodyIdB];
        /* the reference's first products, n * invMass, exactly */
        r.lin1 = v4_xyz(v4_mul(r.n1, ldu(A.internalGetInvMass())));
        r.lin2 = v4_xyz(v4_mul(r.n2, ldu(B.internalGetInvMass())));
        r.ang1 = v4_xyz(ldu(c.m_angularComponentA));
        r.ang2 = v4_xyz(ldu(c.m_angularComponentB));
        r.rhs = c.m_rhs;
        r.cfm = c.m_cfm;
        r.jac = c.m_jacDiagABInv;
        r.lo = c.m_lowerLimit;
        r.hi = c.m_upperLimit;
        r.imp = c.m_appliedImpulse;
        r.fric = c.m_friction;
        r.inv_jac = 1. / c.m_jacDiagABInv;
        r.a = c.m_solverBodyIdA;
        r.b = c.m_solverBodyIdB;
        r.apply_a = A.m_originalBody != nullptr;
        r.apply_b = B.m_originalBody != nullptr;
        r.normal = -1;
        r.iters = c.m_overrideNumSolverIterations;
        r.static_b = 0;
        if (!exact_ && !r.apply_b) {
            const btVector3 &dv = B.m_deltaLinearVelocity, &dw = B.m_deltaAngularVelocity;
            r.static_b = dv.x() == 0 && dv.y() == 0 && dv.z() == 0 && dw.x() == 0 && dw.y() == 0 &&
                         dw.z() == 0;
        }
        r.src = &c;
    }

    bool supported(btTypedConstraint **constraints, int numConstraints,
                   const btContactSolverInfo &info)
    {
        const int other =
            SOLVER_RANDMIZE_ORDER | SOLVER_INTERLEAVE_CONTACT_AND_FRICTION_CONSTRAINTS;
        const int rows =
            m_tmpSolverNonContactConstraintPool.size() + m_tmpSolverContactConstraintPool.size();
        if (info.m_splitImpulse || (info.m_solverMode & other) ||
            m_tmpSolverContactRollingFrictionConstraintPool.size() ||
            m_tmpSolverBodyPool.size() == 0 || rows == 0)
            return false;
        for (int j = 0; j < numConstraints; j++) {
            int type = constraints[j]->getConstraintType();
            /* these solve through their rows only (no solveConstraintObsolete) */
            if (type != HINGE_CONSTRAINT_TYPE && type != D6_SPRING_2_CONSTRAINT_TYPE) return false;
        }
        for (int i = 0; i < m_tmpSolverBodyPool.size(); i++) {
            const btSolverBody &b = m_tmpSolverBodyPool[i];
            if (b.m_originalBody && (!unit(b.m_linearFactor) || !unit(b.m_angularFactor)))
                return false;
        }
        return true;
    }

  protected:
    btScalar solveGroupCacheFriendlyIterations(btCollisionObject **bodies, int numBodies,
                                               btPersistentManifold **manifolds, int numManifolds,
                                               btTypedConstraint **constraints, int numConstraints,
                                               const btContactSolverInfo &info,
                                               btIDebugDraw *dd) override
    {
        if (!supported(constraints, numConstraints, info))
            return btSequentialImpulseConstraintSolver::solveGroupCacheFriendlyIterations(
                bodies, numBodies, manifolds, numManifolds, constraints, numConstraints, info, dd);
        const int nb = m_tmpSolverBodyPool.size();
        const int nj = m_tmpSolverNonContactConstraintPool.size();
        const int nc = m_tmpSolverContactConstraintPool.size();
        const int nf = m_tmpSolverContactFrictionConstraintPool.size();
        pb_.resizeNoInitialize(nb);
        pr_.resizeNoInitialize(nj + nc + nf);
        contact_pos_.resizeNoInitialize(nc);
        for (int i = 0; i < nb; i++) {
            pb_[i].dv = ldu(m_tmpSolverBodyPool[i].internalGetDeltaLinearVelocity());
            pb_[i].dw = ldu(m_tmpSolverBodyPool[i].internalGetDeltaAngularVelocity());
        }
        PRow *J = &pr_[0], *C = J + nj, *F = C + nc;
        for (int j = 0; j < nj; j++)
            pack(J[j], m_tmpSolverNonContactConstraintPool[m_orderNonContactConstraintPool[j]]);
        for (int j = 0; j < nc; j++) {
            int k = m_orderTmpConstraintPool[j];
            pack(C[j], m_tmpSolverContactConstraintPool[k]);
            contact_pos_[k] = j;
        }
        for (int j = 0; j < nf; j++) {
            btSolverConstraint &c =
                m_tmpSolverContactFrictionConstraintPool[m_orderFrictionConstraintPool[j]];
            pack(F[j], c);
            F[j].normal = contact_pos_[c.m_frictionIndex];
        }
        PBody *B = &pb_[0];
        if (warm_joints_) warm_start_joints(J, nj, B);
        if (interleave_) {
            po_.resizeNoInitialize(nj + nc + nf);
            inv_c_.resizeNoInitialize(nc);
            PRow *O = &po_[0];
            interleave(J, nj, O, nullptr);
            interleave(C, nc, O + nj, nc ? &inv_c_[0] : nullptr);
            interleave(F, nf, O + nj + nc, nullptr);
            J = O;
            C = O + nj;
            F = O + nj + nc;
            for (int j = 0; j < nf; j++) F[j].normal = inv_c_[F[j].normal];
        }
        const int maxIterations = m_maxOverrideNumSolverIterations > info.m_numIterations
                                      ? m_maxOverrideNumSolverIterations
                                      : info.m_numIterations;
        for (int iteration = 0; iteration < maxIterations; iteration++) {
            btScalar lsr = 0.f;
            for (int j = 0; j < nj; j++) {
                if (iteration < J[j].iters) {
                    btScalar r = solve_row<false>(B, J[j]);
                    lsr = btMax(lsr, r * r);
                }
            }
            if (iteration < info.m_numIterations) {
                for (int j = 0; j < nc; j++) {
                    btScalar r = solve_row<true>(B, C[j]);
                    lsr = btMax(lsr, r * r);
                }
                for (int j = 0; j < nf; j++) {
                    PRow &f = F[j];
                    btScalar total = C[f.normal].imp;
                    if (total > btScalar(0)) {
                        f.lo = -(f.fric * total);
                        f.hi = f.fric * total;
                        btScalar r = solve_row<false>(B, f);
                        lsr = btMax(lsr, r * r);
                    }
                }
            }
            m_leastSquaresResidual = lsr;
            if (lsr <= info.m_leastSquaresResidualThreshold || iteration >= maxIterations - 1) {
                m_analyticsData.m_numSolverCalls++;
                m_analyticsData.m_numIterationsUsed = iteration + 1;
                m_analyticsData.m_islandId = numBodies > 0 ? bodies[0]->getCompanionId() : -2;
                m_analyticsData.m_numBodies = numBodies;
                m_analyticsData.m_numContactManifolds = numManifolds;
                m_analyticsData.m_remainingLeastSquaresResidual = lsr;
                break;
            }
        }
        /* write back: impulses, friction limits, velocity deltas */
        for (int j = 0; j < nj + nc + nf; j++) {
            PRow &r = J[j];
            r.src->m_appliedImpulse = r.imp;
            r.src->m_lowerLimit = r.lo;
            r.src->m_upperLimit = r.hi;
        }
        if (warm_joints_) save_joints();
        for (int i = 0; i < nb; i++) {
            v4_store(m_tmpSolverBodyPool[i].internalGetDeltaLinearVelocity().m_floats, pb_[i].dv);
            v4_store(m_tmpSolverBodyPool[i].internalGetDeltaAngularVelocity().m_floats, pb_[i].dw);
        }
        return 0.f;
    }
};

/* The world without collision detection: every body has broadphase mask 0,
 * so Bullet's AABB update, pair search and pair dispatch find nothing; the
 * contacts are the manifolds build_contacts() fills before each step. */
class ContactlessWorld : public btDiscreteDynamicsWorld {
  public:
    using btDiscreteDynamicsWorld::btDiscreteDynamicsWorld;
    void performDiscreteCollisionDetection() override {}
};

struct BodyContacts {
    btRigidBody *body;
    std::vector<btPersistentManifold *> mf;
    int used; /* manifolds filled this step */
};

} // namespace

struct trav_sim {
    const trav_hmap *hm = nullptr;
    trav_vehicle v;
    trav_sim_params p;
    double ox = 0, oy = 0, oz = 0; /* local origin in map coordinates */
    double heading0 = 0;

    btDefaultCollisionConfiguration *cfg = nullptr;
    btCollisionDispatcher *disp = nullptr;
    btBroadphaseInterface *bp = nullptr;
    FastSolver *solver = nullptr;
    btDiscreteDynamicsWorld *world = nullptr;
    btEmptyShape *shape = nullptr;
    btRigidBody *ground = nullptr;
    btRigidBody *front = nullptr, *rear = nullptr, *bogie[4] = {}, *wheel[8] = {};
    btHingeConstraint *bogie_hinge[4] = {}, *wheel_hinge[8] = {};
    btJointFeedback wheel_fb[8];
    btGeneric6DofSpring2Constraint *waist = nullptr, *anchor = nullptr;
    std::vector<btRigidBody *> bodies;
    std::vector<btTypedConstraint *> joints;

    /* body-local data */
    btVector3 rear_com_v;   /* rear body COM in the vehicle frame (load included) */
    btVector3 front_com_v;
    btVector3 bogie_pos_v[4], wheel_pos_v[8];
    btVector3 accel_local;  /* accelerometer point in the rear body's frame */

    /* contacts */
    BodyContacts wheel_bc[8], front_bc, rear_bc, bogie_bc[4];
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

/* ---------------------------------------------------------------------------- */

static inline bool height_at(const trav_sim *s, double xl, double yl, double *z)
{
    double u, v;
    if (!trav__hmap_uv(s->hm, xl + s->ox, yl + s->oy, &u, &v)) return false;
    *z = trav__hmap_bilinear_uv(s->hm, u, v) - s->oz;
    return true;
}

/* Conservative terrain maxima: block (bi, bj) holds the highest node of the
 * cells [MB bi, MB bi + MB) x [MB bj, MB bj + MB) (their corner nodes
 * included), so any bilinear height inside those cells is <= it; +inf where a
 * node is not finite.  The contact code uses them to skip rays and spheres
 * that cannot reach the ground: the skipped tests are exactly those that
 * would have found a gap, so contacts are unchanged. */
static const int64_t MB = 8;

static void build_maxmap(trav_sim *s)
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

static btRigidBody *make_body(trav_sim *s, double mass, const btVector3 &inertia)
{
    btRigidBody::btRigidBodyConstructionInfo ci((btScalar)mass, nullptr, s->shape, inertia);
    ci.m_linearDamping = 0;
    ci.m_angularDamping = 0;
    ci.m_friction = 0;
    ci.m_restitution = 0;
    btRigidBody *b = new btRigidBody(ci);
    b->setActivationState(DISABLE_DEACTIVATION);
    /* group 1, mask 0: never a broadphase pair */
    s->world->addRigidBody(b, 1, 0);
    s->bodies.push_back(b);
    return b;
}

static void add_manifolds(trav_sim *s, BodyContacts &bc, btRigidBody *b, int max_points)
{
    bc.body = b;
    bc.used = 0;
    int n = (max_points + 3) / 4;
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
    s->cfg = new btDefaultCollisionConfiguration();
    s->disp = new btCollisionDispatcher(s->cfg);
    s->bp = new btDbvtBroadphase();
    s->solver = new FastSolver();
#ifdef TRAV_SIM_BULLET_SOLVER
    /* verification build (-DTRAV_SIM_BULLET_SOLVER): Bullet's own
     * iterations bit for bit, 50 by default, as before the speed work */
    s->solver->set_warm_joints(false);
    s->solver->set_interleave(false);
    s->solver->set_exact(true);
#else
    s->solver->set_warm_joints(true);
    s->solver->set_interleave(true);
    s->solver->set_exact(false);
#endif
    s->world = new ContactlessWorld(s->disp, s->bp, s->solver, s->cfg);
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
    s->shape = new btEmptyShape();
    s->sub_dt = s->p.dt_s / s->p.substeps;

    /* static ground: only the solver's fixed body for our manifolds */
    btRigidBody::btRigidBodyConstructionInfo gci(0, nullptr, s->shape);
    s->ground = new btRigidBody(gci);
    s->world->addRigidBody(s->ground, 1, 0);

    const trav_vehicle &v = s->v;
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
        s->waist = new btGeneric6DofSpring2Constraint(*s->rear, *s->front, fa, fb, RO_XYZ);
        for (int k = 0; k < 3; k++) s->waist->setLimit(k, 0, 0);
        double rl = v.waist_roll_limit_rad;
        s->waist->setLimit(3, (btScalar)-rl, (btScalar)rl);
        s->waist->setLimit(4, 0, 0);
        s->waist->setLimit(5, 0, 0);
        s->world->addConstraint(s->waist, true);
        s->joints.push_back(s->waist);
    }
    btVector3 yaxis(0, 1, 0);
    for (int b = 0; b < 4; b++) {
        btRigidBody *frame = b < 2 ? s->front : s->rear;
        btVector3 fcom = b < 2 ? s->front_com_v : s->rear_com_v;
        btHingeConstraint *h = new btHingeConstraint(*frame, *s->bogie[b], s->bogie_pos_v[b] - fcom,
                                                     btVector3(0, 0, 0), yaxis, yaxis, false);
        double lim = v.bogie_pitch_limit_rad;
        h->setLimit((btScalar)-lim, (btScalar)lim, 0.9f, 0.3f, 1.0f);
        s->world->addConstraint(h, true);
        s->bogie_hinge[b] = h;
        s->joints.push_back(h);
        for (int k = 0; k < 2; k++) {
            int w = b * 2 + k;
            btHingeConstraint *hw = new btHingeConstraint(
                *s->bogie[b], *s->wheel[w], s->wheel_pos_v[w] - s->bogie_pos_v[b],
                btVector3(0, 0, 0), yaxis, yaxis, false);
            hw->enableAngularMotor(true, 0, (btScalar)(v.motor_torque_max_nm * s->sub_dt));
            s->wheel_fb[w] = btJointFeedback();
            hw->setJointFeedback(&s->wheel_fb[w]);
            s->world->addConstraint(hw, true);
            s->wheel_hinge[w] = hw;
            s->joints.push_back(hw);
        }
    }

    /* contact manifolds and slots */
    int per_wheel = v.tyre_slices * 3;
    s->n_slots_wheel = per_wheel;
    for (int w = 0; w < 8; w++) add_manifolds(s, s->wheel_bc[w], s->wheel[w], per_wheel);
    add_manifolds(s, s->front_bc, s->front, v.n_front_spheres);
    add_manifolds(s, s->rear_bc, s->rear, v.n_rear_spheres);
    for (int b = 0; b < 4; b++) add_manifolds(s, s->bogie_bc[b], s->bogie[b], v.n_bogie_spheres);
    int n_slots = 8 * per_wheel + v.n_front_spheres + v.n_rear_spheres + 4 * v.n_bogie_spheres;
    s->slots.assign((size_t)n_slots, Slot());
    for (auto &sl : s->slots) sl.active = 0;
    s->added.reserve((size_t)n_slots);
    /* solver rows: 7 per joint at most, a normal and 2 friction rows per slot */
    s->solver->reserve(7 * (int)s->joints.size() + 8 + 3 * n_slots, (int)s->bodies.size() + 2);
    build_maxmap(s);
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

static void teardown(trav_sim *s)
{
    if (s->world) {
        if (s->anchor) {
            s->world->removeConstraint(s->anchor);
            delete s->anchor;
            s->anchor = nullptr;
        }
        for (auto *j : s->joints) {
            s->world->removeConstraint(j);
            delete j;
        }
        for (auto *b : s->bodies) {
            s->world->removeRigidBody(b);
            delete b;
        }
        if (s->ground) {
            s->world->removeRigidBody(s->ground);
            delete s->ground;
        }
    }
    delete s->world;
    delete s->solver;
    delete s->bp;
    delete s->disp; /* frees the manifolds */
    delete s->cfg;
    delete s->shape;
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

static void reset_bc(BodyContacts &bc)
{
    for (auto *m : bc.mf) m->clearManifold();
    bc.used = 0;
}

static void build_contacts(trav_sim *s)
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
    for (int b = 0; b < 4; b++) {
        /* bogie spheres are given from the pivot of a left bogie */
        sphere_contacts(s, s->bogie_bc[b], v.bogie_spheres, v.n_bogie_spheres, btVector3(0, 0, 0),
                        (b & 1), slot);
        slot += v.n_bogie_spheres;
    }
    for (auto &sl : s->slots) sl.active = 0;
}

/* After the solve: loads, warm-start cache. */
static void read_contacts(trav_sim *s)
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

static void set_motor_targets(trav_sim *s)
{
    /* The hinge motor row drives (wA - wB) . axis to the target; the wheel is
     * body B, so a forward spin w about +y needs target -w. */
    double w = s->target_v / s->v.wheel_radius_m;
    btScalar imp = (btScalar)(s->v.motor_torque_max_nm * s->sub_dt);
    for (int k = 0; k < 8; k++) {
        double cmd = w + MOTOR_GAIN * s->motor_err[k] / s->sub_dt;
        s->wheel_hinge[k]->enableAngularMotor(true, (btScalar)-cmd, imp);
    }
}

static void substep(trav_sim *s)
{
    set_motor_targets(s);
    build_contacts(s);
    s->world->stepSimulation((btScalar)s->sub_dt, 0, (btScalar)s->sub_dt);
    read_contacts(s);
    /* motor power: torque on the wheel about its axle x spin relative to the bogie */
    double P = 0;
    for (int k = 0; k < 8; k++) {
        btVector3 ax = s->wheel[k]->getWorldTransform().getBasis().getColumn(1);
        double wr = (s->wheel[k]->getAngularVelocity() - s->bogie[k / 2]->getAngularVelocity()).dot(ax);
        double M = s->wheel_fb[k].m_appliedTorqueBodyB.dot(ax);
        s->wheel_omega[k] = wr;
        s->wheel_torque[k] = M;
        double e = s->motor_err[k] + (s->target_v / s->v.wheel_radius_m - wr) * s->sub_dt;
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

/* ---------------------------------------------------------------------------- */
/* spawn */

/* The vehicle frame's orientation for heading h on the terrain's local plane:
 * x along h projected on the plane, z the plane's normal.  The plane is the
 * least-squares fit of the heights under the wheels' footprint (a 5 x 3 grid
 * per bogie pair of wheels), so a vehicle spawned on a slope starts on it
 * instead of level above it.  Identity-yaw basis where the footprint leaves
 * the terrain (the caller then reports that the vehicle does not fit). */
static btMatrix3x3 terrain_basis(trav_sim *s, double h)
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

/* Bodies' transforms for the vehicle frame at (0, 0, z0) local with basis R. */
static void place(trav_sim *s, double z0, const btMatrix3x3 &R)
{
    btTransform V(R, btVector3(0, 0, (btScalar)z0));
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
static bool clearance_z0(trav_sim *s, const btMatrix3x3 &R, double *z0)
{
    const trav_vehicle &v = s->v;
    /* vehicle-frame point (x, y, z) -> local map (X, Y) and its height above
     * the vehicle origin (the origin's z is what we solve for) */
    auto tx = [&](double x, double y, double z, double *X, double *Y, double *Z) {
        btVector3 p = R * btVector3((btScalar)x, (btScalar)y, (btScalar)z);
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
    if (!spheres(v.front_spheres, v.n_front_spheres, false)) return false;
    if (!spheres(v.rear_spheres, v.n_rear_spheres, false)) return false;
    if (!spheres(v.bogie_spheres, v.n_bogie_spheres, true)) return false;
    *z0 = need;
    return true;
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

#define TRY_BEGIN try {
#define TRY_END                                                                                 \
    }                                                                                           \
    catch (const std::bad_alloc &) {                                                            \
        return (trav_status)trav_error_set(err, TRAV_E_NOMEM, "sim: out of memory");            \
    }                                                                                           \
    catch (...) {                                                                               \
        return (trav_status)trav_error_set(err, TRAV_E_INTERNAL, "sim: internal error (C++ "    \
                                                                 "exception)");                 \
    }

extern "C" {

trav_sim_params trav_sim_params_default(void)
{
    trav_sim_params p;
    p.dt_s = 1.0 / 60.0;
    p.substeps = 1;
#ifdef TRAV_SIM_BULLET_SOLVER
    p.solver_iterations = 50;
#else
    p.solver_iterations = 30; /* with warm-started joints: see build() */
#endif
    p.gravity_mps2 = 9.81;
    p.drop_clearance_m = 0.05;
    p.relax_max_s = 6.0;
    p.relax_speed_mps = 0.03;
    p.relax_hold_s = 0.5;
    p.overturn_tilt_rad = 60.0 * PI / 180.0;
    p.max_speed_mps = 30.0;
    return p;
}

trav_status trav_sim_params_check(const trav_sim_params *p, trav_error *err)
{
    if (!p) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "sim params: NULL");
#define CHK(c, ...)                                                                             \
    if (!(c)) return (trav_status)trav_error_set(err, TRAV_E_INVALID, __VA_ARGS__)
    CHK(std::isfinite(p->dt_s) && p->dt_s >= 1e-4 && p->dt_s <= 0.05,
        "sim: dt_s = %g is outside [1e-4, 0.05]", p->dt_s);
    CHK(p->substeps >= 1 && p->substeps <= 64, "sim: substeps = %d is outside [1, 64]",
        p->substeps);
    CHK(p->solver_iterations >= 1 && p->solver_iterations <= 1000,
        "sim: solver_iterations = %d is outside [1, 1000]", p->solver_iterations);
    CHK(std::isfinite(p->gravity_mps2) && p->gravity_mps2 >= 0 && p->gravity_mps2 <= 100,
        "sim: gravity = %g is outside [0, 100]", p->gravity_mps2);
    CHK(std::isfinite(p->drop_clearance_m) && p->drop_clearance_m >= 0 &&
            p->drop_clearance_m <= 10,
        "sim: drop clearance %g is outside [0, 10] m", p->drop_clearance_m);
    CHK(std::isfinite(p->relax_max_s) && p->relax_max_s > 0 && p->relax_max_s <= 600,
        "sim: relax_max_s = %g is outside (0, 600]", p->relax_max_s);
    CHK(std::isfinite(p->relax_speed_mps) && p->relax_speed_mps > 0,
        "sim: relax_speed_mps must be > 0");
    CHK(std::isfinite(p->relax_hold_s) && p->relax_hold_s >= 0 && p->relax_hold_s < p->relax_max_s,
        "sim: relax_hold_s must be in [0, relax_max_s)");
    CHK(std::isfinite(p->overturn_tilt_rad) && p->overturn_tilt_rad > 0 &&
            p->overturn_tilt_rad <= PI,
        "sim: overturn tilt must be in (0, pi]");
    CHK(std::isfinite(p->max_speed_mps) && p->max_speed_mps > 0, "sim: max_speed_mps must be > 0");
#undef CHK
    return TRAV_OK;
}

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
    trav_sim *s = nullptr;
    TRY_BEGIN
    s = new trav_sim();
    s->hm = hm;
    s->v = *v;
    s->p = pp;
    build(s);
    set_motor_targets(s);
    *out = s;
    return TRAV_OK;
    }
    catch (const std::bad_alloc &) {
        if (s) {
            teardown(s);
            delete s;
        }
        return (trav_status)trav_error_set(err, TRAV_E_NOMEM, "sim: out of memory");
    }
    catch (...) {
        if (s) {
            teardown(s);
            delete s;
        }
        return (trav_status)trav_error_set(err, TRAV_E_INTERNAL, "sim: internal error");
    }
}

void trav_sim_destroy(trav_sim *s)
{
    if (!s) return;
    try {
        teardown(s);
        delete s;
    } catch (...) {
    }
}

trav_status trav_sim_spawn(trav_sim *s, const trav_pose *pose, trav_error *err)
{
    if (!s || !pose) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "sim: NULL argument");
    if (!std::isfinite(pose->x_m) || !std::isfinite(pose->y_m) || !std::isfinite(pose->heading_rad))
        return (trav_status)trav_error_set(err, TRAV_E_NONFINITE, "sim: non-finite spawn pose");
    TRY_BEGIN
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
    btMatrix3x3 R = terrain_basis(s, pose->heading_rad);
    if (!clearance_z0(s, R, &z0)) {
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
    place(s, z0 + s->p.drop_clearance_m, R);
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
    TRY_END
}

trav_status trav_sim_set_anchor(trav_sim *s, int on, trav_error *err)
{
    if (!s) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "sim: NULL");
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
        s->world->addConstraint(s->anchor, true);
    }
    return TRAV_OK;
    TRY_END
}

trav_status trav_sim_relax(trav_sim *s, int *settled, trav_error *err)
{
    if (!s) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "sim: NULL");
    TRY_BEGIN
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
    TRY_END
}

trav_status trav_sim_set_speed(trav_sim *s, double v_mps)
{
    if (!s || !std::isfinite(v_mps) || fabs(v_mps) > 100) return TRAV_E_INVALID;
    s->target_v = v_mps;
    set_motor_targets(s);
    return TRAV_OK;
}

trav_status trav_sim_set_steer(trav_sim *s, double angle_rad)
{
    if (!s || !std::isfinite(angle_rad)) return TRAV_E_INVALID;
    double yl = s->v.waist_yaw_limit_rad;
    if (angle_rad > yl) angle_rad = yl;
    if (angle_rad < -yl) angle_rad = -yl;
    set_steer_mode(s, 1);
    s->steer_target = angle_rad;
    /* the 6-dof joint measures the rear frame (A) relative to the front (B) */
    s->waist->setServoTarget(5, (btScalar)-angle_rad);
    return TRAV_OK;
}

trav_status trav_sim_kick(trav_sim *s, double v_mps)
{
    if (!s || !std::isfinite(v_mps)) return TRAV_E_INVALID;
    double h = body_yaw(s->rear);
    btVector3 vel((btScalar)(v_mps * cos(h)), (btScalar)(v_mps * sin(h)), 0);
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
}

trav_status trav_sim_step(trav_sim *s, int n, trav_error *err)
{
    if (!s || n < 0) return (trav_status)trav_error_set(err, TRAV_E_INVALID, "sim: bad step");
    TRY_BEGIN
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
    TRY_END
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
    /* relative rotation rear -> front */
    btMatrix3x3 Rrel = T.getBasis().transpose() * s->front->getWorldTransform().getBasis();
    btScalar ry, rp, rr;
    Rrel.getEulerZYX(ry, rp, rr);
    o->waist_roll_rad = rr;
    o->waist_yaw_rad = ry;
    o->power_w = s->power;
    o->work_j = s->work;
    o->accel_mps2 = s->accel;
    double vmax = 0;
    for (auto *b : s->bodies) {
        double sp = b->getLinearVelocity().length();
        if (sp > vmax) vmax = sp;
    }
    o->max_body_speed_mps = vmax;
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

/* internal accessors for sim_run.cpp */
const trav_sim_params *trav__sim_params(const trav_sim *s) { return &s->p; }
const trav_vehicle *trav__sim_vehicle(const trav_sim *s) { return &s->v; }
