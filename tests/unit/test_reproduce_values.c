/* The report's numbers over replicas and its verdict classes, on synthetic runs whose
 * means and standard errors are known by hand: runs of one point (every parameter but
 * the seed equal) are grouped, a field's mean and s.e. s/sqrt(n) are taken over the
 * finished ones, the q law is fitted to the points' means (not to every replica), and a
 * statement's class follows from the comparison and the cause column. */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "../../src/reproduce/reproduce_internal.h"
#include "grains/analyze.h"

static void set_param(rp_run *r, const char *name, const char *value)
{
    rp_param *p = &r->params[r->nparams++];
    snprintf(p->name, sizeof p->name, "%s", name);
    snprintf(p->value, sizeof p->value, "%s", value);
}

/* A finished wall-heated run at (n, phi) with the given seed, alpha and q. */
static void make_run(rp_run *r, const char *n, const char *phi, long seed, double alpha, double q)
{
    memset(r, 0, sizeof *r);
    snprintf(r->command, sizeof r->command, "run");
    set_param(r, "drive", "wall");
    set_param(r, "n", n);
    set_param(r, "phi", phi);
    char s[32];
    snprintf(s, sizeof s, "%ld", seed);
    set_param(r, "seed", s);
    r->state = RP_DONE;
    r->summary = cJSON_CreateObject();
    cJSON_AddNumberToObject(r->summary, "q", q);
    cJSON_AddNumberToObject(r->summary, "collisions", 1e4);
    cJSON_AddNumberToObject(r->summary, "heatings", 2e4 * q);
    r->analysis = cJSON_CreateObject();
    cJSON_AddNumberToObject(r->analysis, "alpha", alpha);
}

static void free_runs(rp_run *runs, int n)
{
    for (int i = 0; i < n; ++i) {
        cJSON_Delete(runs[i].summary);
        cJSON_Delete(runs[i].analysis);
    }
}

/* Point A: four replicas with alpha 1.0, 1.2, 1.4, 1.6 (mean 1.3, s = sqrt(0.2/3),
 * s.e. s/2 = 0.129099...), interleaved with point B's two replicas (alpha 2.0, 2.2:
 * mean 2.1, s = 0.141421..., s.e. 0.1); a fifth replica of A that failed is not
 * counted. */
static void replicas_grouped_mean_and_sem(void **state)
{
    (void)state;
    rp_run runs[7];
    make_run(&runs[0], "100", "0.1", 11, 1.0, 0.1);
    make_run(&runs[1], "200", "0.1", 21, 2.0, 0.2);
    make_run(&runs[2], "100", "0.1", 12, 1.2, 0.1);
    make_run(&runs[3], "100", "0.1", 13, 1.4, 0.1);
    make_run(&runs[4], "200", "0.1", 22, 2.2, 0.2);
    make_run(&runs[5], "100", "0.1", 14, 1.6, 0.1);
    make_run(&runs[6], "100", "0.1", 15, 9.9, 0.1);
    runs[6].state = RP_FAILED;
    rp_context ctx = {.runs = runs, .nruns = 7};
    int idx[7] = {0, 1, 2, 3, 4, 5, 6};

    assert_true(rp_same_point(&runs[0], &runs[5]));  /* only the seed differs */
    assert_false(rp_same_point(&runs[0], &runs[1])); /* n differs */
    rp_run extra = runs[0];
    set_param(&extra, "eta", "0.8"); /* one more parameter: another point */
    assert_false(rp_same_point(&runs[0], &extra));
    assert_false(rp_same_point(&extra, &runs[0]));

    int point_of[7], first[7];
    assert_int_equal(rp_group_points(&ctx, idx, 7, point_of, first), 2);
    const int expect_point[7] = {0, 1, 0, 0, 1, 0, 0};
    for (int i = 0; i < 7; ++i) assert_int_equal(point_of[i], expect_point[i]);
    assert_int_equal(first[0], 0);
    assert_int_equal(first[1], 1);

    int reps[7];
    int n = rp_replicas_of(&ctx, idx, 7, 3, reps, 7); /* the replicas of run 3: point A, finished */
    assert_int_equal(n, 4);
    rp_stat a = rp_field_stat(&ctx, reps, n, "analysis", "alpha");
    assert_int_equal(a.n, 4);
    assert_float_equal(a.mean, 1.3, 1e-12);
    assert_float_equal(a.sd, sqrt(0.2 / 3.0), 1e-12);
    assert_float_equal(a.sem, sqrt(0.2 / 3.0) / 2.0, 1e-12);
    n = rp_replicas_of(&ctx, idx, 7, 1, reps, 7);
    assert_int_equal(n, 2);
    rp_stat b = rp_field_stat(&ctx, reps, n, "analysis", "alpha");
    assert_float_equal(b.mean, 2.1, 1e-12);
    assert_float_equal(b.sem, 0.1, 1e-12);

    /* one replica: no s.e.; q then carries its counting error q sqrt(1/C + 1/H) */
    double counting;
    rp_stat q1 = rp_q_stat(&ctx, &idx[1], 1, &counting);
    assert_int_equal(q1.n, 1);
    assert_true(isnan(q1.sem));
    assert_float_equal(counting, 0.2 * sqrt(1.0 / 1e4 + 1.0 / 4e3), 1e-12);
    rp_stat q2 = rp_q_stat(&ctx, reps, n, &counting);
    assert_int_equal(q2.n, 2);
    assert_true(isnan(counting));
    assert_float_equal(q2.sem, 0.0, 1e-15);

    /* a missing field does not count: mean over the finite values only */
    cJSON_DeleteItemFromObject(runs[0].analysis, "alpha");
    n = rp_replicas_of(&ctx, idx, 7, 0, reps, 7);
    a = rp_field_stat(&ctx, reps, n, "analysis", "alpha");
    assert_int_equal(a.n, 3);
    assert_float_equal(a.mean, 1.4, 1e-12);
    free_runs(runs, 7);
}

/* The q law over points, not runs (and with the Enskog factor): three points at N phi = 1, 4, 16, each with two
 * replicas at q (1 -+ 0.2) c (N phi)^(-1/2), so the points' means lie on the line with
 * slope -1/2 exactly; fitting every replica instead would be the same line but count 6. */
static void q_law_fits_point_means(void **state)
{
    (void)state;
    rp_run runs[6];
    const char *ns[3] = {"10", "40", "160"};
    for (int k = 0; k < 3; ++k) {
        double nphi = strtod(ns[k], NULL) * 0.1, q = 0.5 / sqrt(nphi);
        make_run(&runs[2 * k], ns[k], "0.1", 2 * k, 1.5, q * 0.8);
        make_run(&runs[2 * k + 1], ns[k], "0.1", 2 * k + 1, 1.5, q * 1.2);
    }
    rp_context ctx = {.runs = runs, .nruns = 6};
    int idx[6] = {0, 1, 2, 3, 4, 5};
    double b, b_err, a;
    assert_int_equal(rp_fit_q_law(&ctx, idx, 6, &b, &b_err, &a), 3);
    assert_float_equal(b, -0.5, 1e-12);
    assert_float_equal(a, log(0.5), 1e-12);
    assert_true(b_err < 1e-9);
    free_runs(runs, 6);

    /* q = 0.5 (N phi)^(-1/2) / g(sigma) at phi = 0.1, 0.2, 0.4 (Henderson's g = 1.181,
     * 1.426, 2.292): ln(q g) has slope -1/2 exactly, ln q does not */
    const char *phis[3] = {"0.1", "0.2", "0.4"};
    for (int k = 0; k < 3; ++k) {
        double phi = strtod(phis[k], NULL), nphi = 100 * phi;
        double g = (1 - 7 * phi / 16) / ((1 - phi) * (1 - phi));
        make_run(&runs[k], "100", phis[k], k, 1.5, 0.5 / sqrt(nphi) / g);
    }
    ctx.nruns = 3;
    assert_int_equal(rp_fit_q_law_enskog(&ctx, idx, 3, &b, &b_err, &a), 3);
    assert_float_equal(b, -0.5, 1e-12);
    assert_int_equal(rp_fit_q_law(&ctx, idx, 3, &b, &b_err, &a), 3);
    assert_true(b < -0.8); /* g(sigma) steepens the plain law */
    free_runs(runs, 3);
}

/* rp_trend: points at eta = 0.9, 0.1, 0.5 (listed out of order), two replicas each with
 * v_c = (2.0, 2.2), (1.0, 1.2), (1.4, 1.6): in order of eta the means 1.1, 1.5, 2.1 with
 * s.e. 0.1 each; a point whose analysis has no v_c is left out. */
static void trend_orders_points_by_parameter(void **state)
{
    (void)state;
    rp_run runs[7];
    const char *etas[3] = {"0.9", "0.1", "0.5"};
    const double vc[3][2] = {{2.0, 2.2}, {1.0, 1.2}, {1.4, 1.6}};
    for (int k = 0; k < 3; ++k)
        for (int r = 0; r < 2; ++r) {
            rp_run *x = &runs[2 * k + r];
            make_run(x, "500", "0.02", 10 * k + r, 1.5, 0.1);
            set_param(x, "eta", etas[k]);
            cJSON_AddNumberToObject(x->analysis, "v_c", vc[k][r]);
        }
    make_run(&runs[6], "500", "0.02", 99, 1.5, 0.1);
    set_param(&runs[6], "eta", "0.7"); /* no v_c */
    rp_context ctx = {.runs = runs, .nruns = 7};
    int idx[7] = {0, 1, 2, 3, 4, 5, 6};
    double at[8];
    rp_stat st[8];
    assert_int_equal(rp_trend(&ctx, idx, 7, "analysis", "v_c", "eta", at, st, 8), 3);
    const double want_at[3] = {0.1, 0.5, 0.9}, want_mean[3] = {1.1, 1.5, 2.1};
    for (int k = 0; k < 3; ++k) {
        assert_float_equal(at[k], want_at[k], 1e-12);
        assert_float_equal(st[k].mean, want_mean[k], 1e-12);
        assert_float_equal(st[k].sem, 0.1, 1e-12);
        assert_int_equal(st[k].n, 2);
    }
    free_runs(runs, 7);
}

/* rp_find_transition judges each eta by its replicas' majority: four replicas at each
 * of eta = 0.7, 0.75, 0.8, 0.85 with 4, 2, 1, 0 of them clustered. At least half
 * clustered: 0.7 and 0.75 (2 of 4); so the transition lies between 0.75 and 0.8. The
 * single clustered replica at 0.8 must not move it (judging each run alone put lo at
 * 0.8 and hi at 0.85). */
static void transition_by_replica_majority(void **state)
{
    (void)state;
    enum { NE = 4, NR = 4 };
    rp_run runs[NE * NR];
    const char *etas[NE] = {"0.8", "0.7", "0.85", "0.75"}; /* out of order */
    const int clustered[NE] = {1, 4, 0, 2};
    int idx[NE * NR];
    for (int e = 0; e < NE; ++e)
        for (int r = 0; r < NR; ++r) {
            rp_run *x = &runs[NR * e + r];
            make_run(x, "350", "0.1", 100 * e + r, 1.5, 0.1);
            set_param(x, "eta", etas[e]);
            cJSON *c = cJSON_AddObjectToObject(x->analysis, "cluster");
            cJSON_AddBoolToObject(c, "clustered", r < clustered[e]);
            idx[NR * e + r] = NR * e + r;
        }
    rp_context ctx = {.runs = runs, .nruns = NE * NR};
    rp_transition t = rp_find_transition(&ctx, idx, NE * NR, "cluster.clustered");
    assert_float_equal(t.lo, 0.75, 1e-12);
    assert_float_equal(t.hi, 0.8, 1e-12);
    assert_int_equal(t.lo_true, 2);
    assert_int_equal(t.lo_replicas, 4);
    assert_int_equal(t.hi_true, 1);
    assert_int_equal(t.hi_replicas, 4);
    /* no eta with a clustered majority: lo = -1 */
    t = rp_find_transition(&ctx, &idx[NR * 2], NR, "cluster.clustered");
    assert_true(t.lo < 0.0);
    free_runs(runs, NE * NR);
}

/* agrees wins over any cause; a difference is explained only by a known class. */
static void verdict_classes(void **state)
{
    (void)state;
    assert_int_equal(rp_classify(1, ""), RP_AGREES);
    assert_int_equal(rp_classify(1, "reading"), RP_AGREES);
    const char *classes[] = {"reading", "unstated-parameter", "theory", "statistics", "defect",
                             "paper-inconsistent", "clustered"};
    for (int i = 0; i < 7; ++i) assert_int_equal(rp_classify(0, classes[i]), RP_EXPLAINED);
    assert_int_equal(rp_classify(0, "unexplained"), RP_UNEXPLAINED);
    assert_int_equal(rp_classify(0, ""), RP_UNEXPLAINED);
    assert_int_equal(rp_classify(0, "Reading"), RP_UNEXPLAINED); /* classes are exact words */
    assert_int_equal(rp_classify(-1, "theory"), RP_NOT_EVALUATED);
    assert_string_equal(rp_verdict_class_name(RP_EXPLAINED), "differs, explained");

    char line[] = "q_wall\tfcompare\tq, wall\t0.08\t0.008\tvalue\tsim_wall@summary:q\tnote\treading\t"
                  "the literal vector kick\tdocs/reproduce.md#readings";
    rp_statement st;
    assert_int_equal(rp_parse_statement(line, &st), 0);
    assert_string_equal(st.id, "q_wall");
    assert_float_equal(st.paper_unc, 0.008, 0);
    assert_string_equal(st.cause, "reading");
    assert_string_equal(st.evidence, "docs/reproduce.md#readings");
    st.cls = rp_classify(0, st.cause);
    char out[2048];
    rp_compose_verdict(&st, "by +0.02 (+25%, 3.1 σ)", out, sizeof out);
    assert_string_equal(out, "differs, explained (reading): the literal vector kick — by +0.02 (+25%, 3.1 σ)");

    char old[] = "x\tfig\tstatement\t1.0\t0.1\tvalue\tmain@analysis:alpha"; /* the old 7 columns */
    assert_int_equal(rp_parse_statement(old, &st), 0);
    assert_string_equal(st.cause, "");
    st.cls = rp_classify(0, st.cause);
    rp_compose_verdict(&st, "by -0.5", out, sizeof out);
    assert_string_equal(out, "differs, unexplained: not yet investigated — by -0.5");
    char short_line[] = "x\tfig\tstatement";
    assert_int_equal(rp_parse_statement(short_line, &st), -1);
    /* the twelfth column: the command that reproduces the evidence */
    char with_command[] = "x\tfig\tstatement\t1.0\t0.1\tvalue\tmain@analysis:alpha\tnote\ttheory\twhy\t#anchor\t"
                          "grains run --set n=100";
    assert_int_equal(rp_parse_statement(with_command, &st), 0);
    assert_string_equal(st.evidence, "#anchor");
    assert_string_equal(st.command, "grains run --set n=100");
}

/* An explanation that names a wall reading other than the presets' is found: the readings
 * with a '-' as words, the plain "normal" only as "wall_kick = normal" (it is also English). */
static void other_readings_are_named(void **state)
{
    (void)state;
    assert_null(rp_names_other_reading("our q under normal-reheat, the normal part of the kick", "normal-reheat"));
    assert_string_equal(rp_names_other_reading("with normal-before alpha_2 = 1.25", "normal-reheat"), "normal-before");
    assert_string_equal(rp_names_other_reading("under vector-abs (1 replica) 1.45", "normal-reheat"), "vector-abs");
    assert_string_equal(rp_names_other_reading("with wall_kick = normal (the text's push)", "normal-reheat"), "normal");
    assert_string_equal(rp_names_other_reading("wall_kick=normal gives", "normal-reheat"), "normal");
    assert_null(rp_names_other_reading("wall_kick = normal-reheat gives", "normal-reheat"));
    assert_null(rp_names_other_reading("with normal-before alpha_2 = 1.25", "normal-before"));
    assert_string_equal(rp_names_other_reading("wall_kick = normal-reheat", "normal-before"), "normal-reheat");
}

/* The hard-disk mean N_6r against its integral done here by the midpoint rule:
 * n int_sigma^{3 sigma} (1 + n A(r)) 2 pi r dr with sigma = 1, n = 4 phi/pi. */
static void n6r_hard_disks_integral(void **state)
{
    (void)state;
    const double pi = 3.14159265358979323846;
    for (double phi = 0.02; phi < 0.2; phi *= 2) {
        double n = 4 * phi / pi, sum = 0;
        const int steps = 200000;
        const double h = 2.0 / steps;
        for (int k = 0; k < steps; ++k) {
            double r = 1 + (k + 0.5) * h;
            double overlap = r < 2 ? 2 * acos(r / 2) - 0.5 * r * sqrt(4 - r * r) : 0;
            sum += n * (1 + n * overlap) * 2 * pi * r * h;
        }
        assert_float_equal(rp_n6r_hard_disks(phi), sum, 1e-6);
    }
    assert_float_equal(rp_n6r_hard_disks(0.1), 3.2662, 1e-4); /* not the paper's 36 phi = 3.6 */
}

/* The report's cause checks read tables that `grains reproduce` must keep: a run analysed
 * as reproduce analyses it (skip_tables = RP_ANALYZE_SKIP_TABLES) still has the
 * local_exponent table the `local_exponent:LO-HI` check reads (it once pruned it, and
 * four rows became unexplained), and the check finds no value once the table is gone. */
static void cause_checks_find_their_tables(void **state)
{
    (void)state;
    const char *sets[] = {"drive=uniform", "n=100", "phi=0.02", "eta=0.8", "equilibrate=20", "measure=40", NULL};
    const char *dir;
    cJSON_Delete(ts_run_engine(sets, "cause_tables", &dir));
    grains_analyze_options opt = grains_analyze_defaults();
    opt.skip_tables = RP_ANALYZE_SKIP_TABLES;
    grains_analyze_summary sum;
    char err[GRAINS_ERR_LEN];
    assert_int_equal(grains_analyze_dir(dir, &opt, &sum, err, sizeof err), 0);
    double k = rp_window_local_exponent(dir, "", 0.25, 1.0);
    assert_true(isfinite(k));
    assert_true(k > 0.0 && k < 4.0);
    opt.skip_tables = RP_ANALYZE_SKIP_TABLES | GRAINS_ANALYZE_TABLE_LOCAL_EXPONENT;
    assert_int_equal(grains_analyze_dir(dir, &opt, &sum, err, sizeof err), 0);
    assert_true(isnan(rp_window_local_exponent(dir, "", 0.25, 1.0)));
    ts_rmtree(dir);
}

/* The sensitivity section shows every reading of docs/data/sensitivity_<which>.tsv as a
 * column, the presets' reading (the one the wall runs use) first, each statement a row and
 * the agreements counted per reading. */
static void sensitivity_section_counts_every_reading(void **state)
{
    (void)state;
    const char *root = ts_tmpdir("sensitivity");
    char presets[512], path[600];
    snprintf(presets, sizeof presets, "%s/presets", root);
    snprintf(path, sizeof path, "mkdir -p '%s' '%s/docs/data'", presets, root);
    assert_int_equal(system(path), 0);
    snprintf(path, sizeof path, "%s/docs/data/sensitivity_quick.tsv", root);
    FILE *t = fopen(path, "w");
    assert_non_null(t);
    fprintf(t, "# test table\nnormal\ta\t1.0\tagrees\nnormal\tb\t2.0\tdiffers, unexplained\n"
               "normal-reheat\ta\t1.1\tagrees\nnormal-reheat\tb\t2.1\tagrees\n"
               "vector-abs\ta\t0.9\tnot evaluated\n");
    fclose(t);
    grains_reproduce_options opt = {.presets_dir = presets};
    rp_context ctx = {.opt = &opt};
    ctx.runs = calloc(1, sizeof *ctx.runs);
    assert_non_null(ctx.runs);
    make_run(&ctx.runs[0], "100", "0.01", 1, 1.5, 0.1);
    set_param(&ctx.runs[0], "wall_kick", "normal-reheat");
    ctx.nruns = 1;
    char *html = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&html, &len);
    assert_non_null(f);
    rp_sensitivity_section(&ctx, f);
    fclose(f);
    const char *first = strstr(html, "<th>normal-reheat (the presets')</th>");
    assert_non_null(first);
    assert_true(first < strstr(html, "<th>normal</th>") && strstr(html, "<th>vector-abs</th>"));
    assert_non_null(strstr(html, "<th>2 of 2</th><th>1 of 2</th><th>0 of 2</th>"));
    assert_non_null(strstr(html, "full: <code>")); /* no full table: said, not left out */
    free(html);
    cJSON_Delete(ctx.runs[0].summary);
    cJSON_Delete(ctx.runs[0].analysis);
    free(ctx.runs);
    ts_rmtree(root);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(replicas_grouped_mean_and_sem),
        cmocka_unit_test(q_law_fits_point_means),
        cmocka_unit_test(trend_orders_points_by_parameter),
        cmocka_unit_test(transition_by_replica_majority),
        cmocka_unit_test(verdict_classes),
        cmocka_unit_test(other_readings_are_named),
        cmocka_unit_test(n6r_hard_disks_integral),
        cmocka_unit_test(cause_checks_find_their_tables),
        cmocka_unit_test(sensitivity_section_counts_every_reading),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
