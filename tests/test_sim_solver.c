/* The forwarder's solver after the speed work (lib/sim.cpp FastSolver):
 * warm-started joints keep a parked vehicle still and its wheel loads
 * symmetric, and no solver state leaks from one spawn into the next. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <trav.h>
#include <trav/sim.h>
#include <trav/terrain.h>
#include <trav/vehicle.h>

static trav_hmap *flat(double size)
{
    trav_synth_params p = trav_synth_params_default(TRAV_SYNTH_FLAT);
    p.size_m = size;
    p.cell_m = 0.05;
    trav_hmap *hm = NULL;
    trav_error err;
    assert_int_equal(trav_terrain_synthetic(TRAV_SYNTH_FLAT, &p, &hm, &err), TRAV_OK);
    return hm;
}

/* Parked on flat ground: practically no creep, left/right loads equal. */
static void test_parked_converged(void **state)
{
    (void)state;
    trav_hmap *hm = flat(30);
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_sim *s;
    trav_error err;
    assert_int_equal(trav_sim_create(hm, &v, NULL, &s, &err), TRAV_OK);
    trav_pose pose = {15, 15, 0.7};
    assert_int_equal(trav_sim_spawn(s, &pose, &err), TRAV_OK);
    int settled = 0;
    assert_int_equal(trav_sim_relax(s, &settled, &err), TRAV_OK);
    assert_true(settled);
    assert_int_equal(trav_sim_step(s, 120, &err), TRAV_OK);
    trav_sim_state a, b;
    trav_sim_get_state(s, &a);
    assert_int_equal(trav_sim_step(s, 600, &err), TRAV_OK);
    trav_sim_get_state(s, &b);
    double creep = hypot(b.pose.x_m - a.pose.x_m, b.pose.y_m - a.pose.y_m);
    printf("parked: creep %.2e m in 10 s, left/right load asymmetry %.2e\n", creep,
           fabs(b.wheel_load_n[0] - b.wheel_load_n[2]) / b.wheel_load_n[0]);
    assert_true(creep < 5e-5); /* Bullet's own solver at 50 iterations: 6e-4 */
    for (int w = 0; w < 2; w++) /* wheel w of the left bogies vs the right ones */
        for (int f = 0; f < 2; f++) {
            int l = f * 4 + w, r = f * 4 + 2 + w;
            assert_true(fabs(b.wheel_load_n[l] - b.wheel_load_n[r]) < 1e-3 * b.wheel_load_n[l]);
        }
    trav_sim_destroy(s);
    trav_hmap_destroy(hm);
}

static void run(trav_sim *s, const trav_pose *pose, trav_sim_state *out)
{
    trav_error err;
    assert_int_equal(trav_sim_spawn(s, pose, &err), TRAV_OK);
    int settled = 0;
    assert_int_equal(trav_sim_relax(s, &settled, &err), TRAV_OK);
    trav_sim_set_speed(s, 1.5, NULL);
    assert_int_equal(trav_sim_step(s, 90, &err), TRAV_OK);
    trav_sim_get_state(s, out);
}

/* A respawned vehicle behaves exactly like a fresh one (warm-start caches
 * are dropped at every spawn). */
static void test_respawn_is_fresh(void **state)
{
    (void)state;
    trav_terrain_params tp = trav_terrain_params_default();
    tp.seed = 11;
    tp.size_m = 30;
    tp.cell_m = 0.1;
    tp.difficulty = 0.7;
    trav_hmap *hm;
    trav_error err;
    assert_int_equal(trav_terrain_procedural(&tp, &hm, &err), TRAV_OK);
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_sim *s1, *s2;
    assert_int_equal(trav_sim_create(hm, &v, NULL, &s1, &err), TRAV_OK);
    assert_int_equal(trav_sim_create(hm, &v, NULL, &s2, &err), TRAV_OK);
    trav_pose p1 = {12, 14, 0.4}, p2 = {17, 15, 2.0};
    trav_sim_state a, b, c;
    run(s1, &p1, &a); /* s1 has history ... */
    run(s1, &p2, &b); /* ... when it drives p2 */
    run(s2, &p2, &c); /* fresh */
    (void)a;
    assert_memory_equal(&b.pose, &c.pose, sizeof b.pose);
    assert_true(b.z_m == c.z_m && b.work_j == c.work_j);
    assert_memory_equal(b.wheel_load_n, c.wheel_load_n, sizeof b.wheel_load_n);
    trav_sim_destroy(s1);
    trav_sim_destroy(s2);
    trav_hmap_destroy(hm);
}

/* Two vehicles over the same rough procedural terrain (seed, 30 m, difficulty
 * 0.8), each set up by setup(sim, k) after its creation, spawned at (15, 15)
 * heading `heading`, settled 0.5 s and driven 4 s at 1.5 m/s: their states
 * must be the same bit for bit (pose, velocity, wheel loads, work, height),
 * and the vehicle must have moved.  Prints x of both when `label` is set. */
static void same_two_drives(int seed, double heading, int iterations,
                            trav_status (*setup)(trav_sim *, int), const char *label)
{
    trav_terrain_params tp = trav_terrain_params_default();
    tp.seed = (uint64_t)seed;
    tp.size_m = 30;
    tp.cell_m = 0.1;
    tp.difficulty = 0.8;
    trav_hmap *hm;
    trav_error err;
    assert_int_equal(trav_terrain_procedural(&tp, &hm, &err), TRAV_OK);
    trav_vehicle v;
    trav_vehicle_default(&v);
    trav_sim_params sp = trav_sim_params_default();
    if (iterations) sp.solver_iterations = iterations;
    trav_sim *s[2];
    trav_sim_state st[2];
    for (int k = 0; k < 2; k++) {
        assert_int_equal(trav_sim_create(hm, &v, &sp, &s[k], &err), TRAV_OK);
        assert_int_equal(setup(s[k], k), TRAV_OK);
        trav_pose p = {15, 15, heading};
        assert_int_equal(trav_sim_spawn(s[k], &p, &err), TRAV_OK);
        assert_int_equal(trav_sim_step(s[k], 30, &err), TRAV_OK);
        trav_sim_set_speed(s[k], 1.5, NULL);
        assert_int_equal(trav_sim_step(s[k], 240, &err), TRAV_OK);
        trav_sim_get_state(s[k], &st[k]);
    }
    if (label)
        fprintf(stderr, "  %s x %.9f / %.9f (moved %.2f m)\n", label, st[0].pose.x_m, st[1].pose.x_m,
                hypot(st[0].pose.x_m - 15, st[0].pose.y_m - 15));
    assert_true(hypot(st[0].pose.x_m - 15, st[0].pose.y_m - 15) > 1.0);
    assert_memory_equal(&st[0].pose, &st[1].pose, sizeof st[0].pose);
    assert_memory_equal(st[0].vel_mps, st[1].vel_mps, sizeof st[0].vel_mps);
    assert_memory_equal(st[0].wheel_load_n, st[1].wheel_load_n, sizeof st[0].wheel_load_n);
    assert_true(st[0].work_j == st[1].work_j && st[0].z_m == st[1].z_m);
    trav_sim_destroy(s[0]);
    trav_sim_destroy(s[1]);
    trav_hmap_destroy(hm);
}

/* The packed solver in its exact mode reproduces Bullet's own solver bit
 * for bit: the same trajectory, wheel loads and work over 4 s of driving
 * across rough terrain (contacts, friction, joints, motors).  (The packed
 * solver as shipped differs: another Gauss-Seidel order.) */
trav_status trav__sim_select_solver(trav_sim *s, int mode);

static trav_status exact_or_bullet(trav_sim *s, int k) { return trav__sim_select_solver(s, k == 0 ? 1 : 2); }

static void test_exact_mode_is_bullet(void **state)
{
    (void)state;
    same_two_drives(5, 0.3, 50, exact_or_bullet, "exact mode / Bullet");
}

/* The steered wheel-speed split (lib/sim.cpp, wheel_speeds) never acts on
 * a vehicle whose waist is locked, as in collection and the truth maps:
 * with it and without it (every wheel at v / r, the paper's drive) 4 s over
 * rough terrain are the same bit for bit, so the datasets of the simulator
 * before the split are this simulator's. */
trav_status trav__sim_set_wheel_split(trav_sim *s, int on);

static trav_status split_or_not(trav_sim *s, int k) { return trav__sim_set_wheel_split(s, k == 0); }

static void test_wheel_split_straight_is_one_speed(void **state)
{
    (void)state;
    same_two_drives(7, -0.4, 0, split_or_not, NULL);
}

int main(void)
{
    if (!trav_has_feature("bullet")) {
        printf("skip: libtrav was built without Bullet (WITH_BULLET=0)\n");
        return 77; /* tests/run_all.sh: skipped, not passed */
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parked_converged),
        cmocka_unit_test(test_respawn_is_fresh),
        cmocka_unit_test(test_exact_mode_is_bullet),
        cmocka_unit_test(test_wheel_split_straight_is_one_speed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
