/* q of the wall reading normal-reheat at the paper's three points (12 runs of 3000
 * collisions per particle, ~5 s): within 3% of the values of issue 24's table, per kick
 * and per contact, and within 12% of the paper's 0.08, 1.3, 0.13. test_drives checks the
 * rule itself (wall_kick_reheat_counts, wall_every_reading). Under live asserts (the
 * sanitizer build) the n = 100, phi = 1e-3 runs also check that the clock's round-off at
 * t ~ 1e4 is not taken for an overlap (test_collision_round_off). */
#include "test_support.h"

#include <math.h>
#include <stdio.h>

#include "grains/run.h"

/* normal-reheat at the paper's three quoted points (issue 24's table; 4 replicas, 3000
 * collisions per particle, init_angular_momentum = zero, tc = 1e-5, seeds 1-4): q per kick
 * 0.0738 / 1.232 / 0.1434 and per contact 0.0468 / 1.086 / 0.0989, s.e. 0.1-1%. We ask for
 * 3% (per kick; 5% per contact at the noisiest point), and for the paper's q (0.08, 1.3, 0.13)
 * within the 12% the presets need. Counting one heating per contact, or the kick before the
 * reflection (normal-before: 0.048 / 1.12 / 0.103), fails. */
static void normal_reheat_q_at_the_paper_points(void **state)
{
    (void)state;
    const struct {
        const char *n, *phi, *eta;
        double issue, issue_contact, paper;
    } pts[] = {{"n=350", "phi=0.02", "eta=0.4", 0.0738, 0.0468, 0.08},
               {"n=100", "phi=1e-3", "eta=0.8", 1.232, 1.086, 1.3},
               {"n=400", "phi=0.02", "eta=0.8", 0.1434, 0.0989, 0.13}};
    for (size_t k = 0; k < sizeof pts / sizeof *pts; ++k) {
        double q = 0.0, qc = 0.0;
        for (int seed = 1; seed <= 4; ++seed) {
            char sd[16];
            snprintf(sd, sizeof sd, "seed=%d", seed);
            const char *sets[] = {"box=circle", "drive=wall", "wall_kick=normal-reheat", pts[k].n, pts[k].phi,
                                  pts[k].eta, "init_angular_momentum=zero", "tc=1e-5", "equilibrate=100",
                                  "measure=3000", sd, NULL};
            const char *dir;
            cJSON *s = ts_run_engine(sets, "drives", &dir);
            q += ts_json_number(s, "q_per_kick") / 4.0;
            qc += ts_json_number(s, "q_per_contact") / 4.0;
            assert_true(fabs(ts_json_number(s, "angular_momentum_end")) < 1e-9);
            cJSON_Delete(s);
            ts_rmtree(dir);
        }
        printf("normal-reheat %s %s %s: q per kick %.4g (issue %.4g, paper %.3g), per contact %.4g (issue %.4g)\n",
               pts[k].n, pts[k].phi, pts[k].eta, q, pts[k].issue, pts[k].paper, qc, pts[k].issue_contact);
        assert_true(fabs(q / pts[k].issue - 1.0) < 0.03);
        assert_true(fabs(qc / pts[k].issue_contact - 1.0) < 0.05);
        assert_true(fabs(q / pts[k].paper - 1.0) < 0.12);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(normal_reheat_q_at_the_paper_points),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
