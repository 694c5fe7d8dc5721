/* The sequential-impulse iterations of the forwarder's worlds: Bullet's
 * btSequentialImpulseConstraintSolver with its row loop replaced by a packed
 * one (see docs/vehicle.md, Speed).  Built with -DTRAV_SIM_BULLET_SOLVER the
 * worlds use it in its exact mode, which reproduces Bullet's own iterations
 * bit for bit. */
#include "sim_world.h"
#include "sim_v4.h"

#include <cstring>

namespace {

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

class FastSolver : public TravSolver {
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

} // namespace

TravSolver *sim_solver_new() { return bt_new<FastSolver>(); }
