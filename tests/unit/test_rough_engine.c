/* Rough disks and viscoelastic restitution in the engine, exact limits (issue 26;
 * collision.h, docs/theory.md):
 *   - the energy accounts: translational + rotational + lost = the start, to round-off,
 *     and the running sums equal the exact ones; with e = 1 and beta = 1 nothing is lost;
 *   - e = 1, beta = 1 (elastic, perfectly rough) gives equipartition of all three degrees
 *     of freedom: from spins at rest, T_rot -> T_tr (Huthmann & Zippelius 1997: A = B = C
 *     and the fixed point R = 1), within 4 blocking errors;
 *   - beta = -1 is the smooth engine: no spins, and the trajectory of a config with rough = 0;
 *   - viscoelastic restitution with tiny delta is nearly elastic, with delta = 0 exactly
 *     elastic (e(g) = 1);
 *   - a run (ts_run_engine) of elastic, perfectly rough disks: summary.json's
 *     rotational_ratio 1 and the Maxwellian theory 1; grains analyze's rotation
 *     distribution a unit Gaussian (variance 1 by construction, kurtosis 3); a smooth
 *     run has neither. */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "grains/sim.h"

static grains_sim_config config(void)
{
    grains_sim_config c = {.n = 300, .phi = 0.1, .eta = 0.9, .box = GRAINS_BOX_PERIODIC, .size = 2.0,
                           .init_temperature = 1.0, .seed = 3, .rough = 1, .beta = 0.2, .inertia = 0.5,
                           .init_rotational_temperature = 0.6};
    return c;
}

static void energy_accounts(void **state)
{
    (void)state;
    grains_sim_config c = config();
    char err[256];
    grains_sim sim;
    assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
    assert_non_null(sim.w);
    double e0 = grains_sim_kinetic_energy_exact(&sim) + grains_sim_rotational_energy_exact(&sim);
    assert_true(fabs(grains_sim_rotational_energy_exact(&sim) - 0.5 * 0.6 * c.n) < 1e-9 * c.n);
    assert_int_equal(grains_sim_advance(&sim, 600, INFINITY), GRAINS_DONE); /* 4 per disk: half cooled */
    double tr = grains_sim_kinetic_energy_exact(&sim), rot = grains_sim_rotational_energy_exact(&sim);
    printf("E0 %.12g, E_tr %.6g + E_rot %.6g + lost %.6g = %.12g\n", e0, tr, rot, sim.energy_lost,
           tr + rot + sim.energy_lost);
    assert_true(fabs(tr + rot + sim.energy_lost - e0) < 1e-9 * e0);
    assert_true(fabs(sim.kinetic_energy - tr) < 1e-9 * tr && fabs(sim.rotational_energy - rot) < 1e-9 * rot);
    assert_true(rot > 0.05 * e0 && tr > 0.05 * e0 && sim.energy_lost > 0.05 * e0);
    grains_sim_free(&sim);
}

static void elastic_perfectly_rough_equipartition(void **state)
{
    (void)state;
    grains_sim_config c = config();
    c.eta = 1.0;
    c.beta = 1.0;
    c.init_rotational_temperature = 0.0; /* spins at rest: T_rot must rise to T_tr */
    char err[256];
    grains_sim sim;
    assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
    double e0 = grains_sim_kinetic_energy_exact(&sim);
    assert_int_equal(grains_sim_advance(&sim, 15000, INFINITY), GRAINS_DONE); /* 50 collisions per disk */
    /* then T_rot / T_tr per 1/2 collision per disk, blocked */
    double sum = 0.0, sum2 = 0.0;
    int blocks = 40;
    for (int k = 0; k < blocks; ++k) {
        double r = 0.0;
        for (int m = 0; m < 20; ++m) {
            assert_int_equal(grains_sim_advance(&sim, sim.collisions + 150, INFINITY), GRAINS_DONE);
            r += (2.0 * grains_sim_rotational_energy_exact(&sim)) / grains_sim_kinetic_energy_exact(&sim) / 20.0;
        }
        sum += r;
        sum2 += r * r;
    }
    double mean = sum / blocks, err_mean = sqrt((sum2 / blocks - mean * mean) / (blocks - 1));
    double total = grains_sim_kinetic_energy_exact(&sim) + grains_sim_rotational_energy_exact(&sim);
    printf("e = 1, beta = 1: T_rot/T_tr = %.4f +- %.4f; energy %.12g of %.12g; lost %g\n", mean, err_mean, total, e0,
           sim.energy_lost);
    assert_true(fabs(mean - 1.0) < 4.0 * err_mean + 1e-3);
    assert_true(err_mean < 0.02);
    assert_true(fabs(total - e0) < 1e-9 * e0 && sim.energy_lost == 0.0);
    grains_sim_free(&sim);
}

static void smooth_is_the_paper_engine(void **state)
{
    (void)state;
    grains_sim_config a = config(), b = config();
    a.rough = 0;
    b.rough = 0;
    b.beta = 0.7; /* ignored: rough = 0 */
    char err[256];
    grains_sim sa, sb;
    assert_int_equal(grains_sim_init(&sa, &a, err, sizeof err), 0);
    assert_int_equal(grains_sim_init(&sb, &b, err, sizeof err), 0);
    assert_null(sa.w);
    assert_true(sa.beta == -1.0);
    grains_sim_advance(&sa, 5000, INFINITY);
    grains_sim_advance(&sb, 5000, INFINITY);
    assert_memory_equal(sa.p, sb.p, (size_t)sa.n * sizeof *sa.p);
    assert_true(sa.rotational_energy == 0.0 && grains_sim_rotational_energy_exact(&sa) == 0.0);
    /* rough disks collide otherwise: the same start, other velocities after a while */
    grains_sim_config r = config();
    grains_sim sr;
    assert_int_equal(grains_sim_init(&sr, &r, err, sizeof err), 0);
    grains_sim_advance(&sr, 5000, INFINITY);
    assert_true(memcmp(sa.p, sr.p, (size_t)sa.n * sizeof *sa.p) != 0);
    grains_sim_free(&sa);
    grains_sim_free(&sb);
    grains_sim_free(&sr);
}

static void viscoelastic_limits(void **state)
{
    (void)state;
    grains_sim_config c = config();
    c.rough = 0;
    c.viscoelastic = 1;
    c.viscoelastic_delta = 0.0; /* e(g) = 1: elastic whatever eta says */
    char err[256];
    grains_sim sim;
    assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
    grains_sim_advance(&sim, 5000, INFINITY);
    assert_true(sim.energy_lost == 0.0);
    grains_sim_free(&sim);
    c.viscoelastic_delta = 0.05;
    assert_int_equal(grains_sim_init(&sim, &c, err, sizeof err), 0);
    double e0 = grains_sim_kinetic_energy_exact(&sim);
    grains_sim_advance(&sim, 5000, INFINITY);
    /* 1 - e^2 ~ 2 delta g^(1/5) ~ 0.1: far less lost than at eta = 0.9 (1 - e^2 = 0.19) */
    double lost = sim.energy_lost / e0;
    printf("viscoelastic delta 0.05: %.4f of the energy lost in 5000 collisions\n", lost);
    assert_true(lost > 0.0 && lost < 0.9);
    grains_sim_free(&sim);
}

static void rough_run_and_analysis(void **state)
{
    (void)state;
    const char *dir;
    const char *sets[] = {"n=400", "phi=0.1", "eta=1", "beta=1", "equilibrate=20", "measure=200", "outputs=h5", NULL};
    cJSON *s = ts_run_engine(sets, "rough", &dir);
    double ratio = ts_json_number(s, "rotational_ratio"), err = ts_json_number(s, "rotational_ratio_err");
    printf("rough run: T_rot/T_tr %.4f +- %.4f (theory %g)\n", ratio, err, ts_json_number(s, "rotational_ratio_theory"));
    assert_true(fabs(ratio - 1.0) < 4.0 * err + 1e-3 && err < 0.03);
    assert_true(ts_json_number(s, "rotational_ratio_theory") == 1.0);
    assert_true(ts_json_number(s, "rotational_temperature") > 0.5);
    cJSON_Delete(s);
    char args[1200], msg[512];
    snprintf(args, sizeof args, "analyze '%s'", dir);
    assert_int_equal(ts_run_cli(args, msg, sizeof msg), 0);
    cJSON *a = ts_read_json(dir, "analysis.json");
    assert_non_null(a);
    double var = ts_json_number(a, "rotation.variance"), kurt = ts_json_number(a, "rotation.kurtosis");
    printf("analysis: spin variance %.6f, kurtosis %.4f\n", var, kurt);
    assert_true(fabs(var - 1.0) < 1e-9 && fabs(kurt - 3.0) < 0.15);
    cJSON_Delete(a);
    ts_rmtree(dir);
    /* smooth disks: no spins anywhere */
    const char *smooth[] = {"n=200", "phi=0.1", "eta=0.9", "measure=20", "outputs=h5", NULL};
    s = ts_run_engine(smooth, "smooth", &dir);
    assert_null(cJSON_GetObjectItemCaseSensitive(s, "rotational_ratio"));
    cJSON_Delete(s);
    snprintf(args, sizeof args, "analyze '%s'", dir);
    assert_int_equal(ts_run_cli(args, msg, sizeof msg), 0);
    a = ts_read_json(dir, "analysis.json");
    assert_non_null(a);
    assert_null(cJSON_GetObjectItemCaseSensitive(a, "rotation"));
    cJSON_Delete(a);
    ts_rmtree(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(energy_accounts),
        cmocka_unit_test(elastic_perfectly_rough_equipartition),
        cmocka_unit_test(smooth_is_the_paper_engine),
        cmocka_unit_test(viscoelastic_limits),
        cmocka_unit_test(rough_run_and_analysis),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
