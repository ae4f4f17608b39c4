/* The report's section "Beyond the paper" (src/reproduce/beyond.c; docs/reproduce.md):
 * the verdict rule on numbers known by hand (within the tolerance, within the tolerance
 * + 2 sigma: marginal, beyond it: differs, explained only with a known cause), the
 * parser of presets/beyond_values.tsv and its refusals, the shipped table (every row
 * parses and names a preset figure of figures.list and groups of it), and rough_hcs end
 * to end at tiny statistics: the section, its counts and beyond.tsv come from the runs. */
#include "test_support.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <glob.h>
#include <sys/stat.h>

#include "../../src/reproduce/reproduce_internal.h"

#define PRESETS GRAINS_SOURCE_DIR "/presets"

static void verdict_rule(void **state)
{
    (void)state;
    char out[512];
    int marginal;
    /* 2% off with sigma 0.5%, tolerance 3%: agrees, resolved */
    assert_int_equal(rp_beyond_verdict(1.02, 0.003, 1.0, 0.004, 0.03, 1, "", &marginal, out, sizeof out), RP_AGREES);
    assert_int_equal(marginal, 0);
    assert_non_null(strstr(out, "+2.00% ± 0.50%"));
    /* 4% off, sigma 0.5%: beyond 3% + 2 sigma = 4% by a hair? 3% + 1% = 4%: agrees, marginal */
    assert_int_equal(rp_beyond_verdict(1.039, 0.003, 1.0, 0.004, 0.03, 1, "", &marginal, out, sizeof out), RP_AGREES);
    assert_int_equal(marginal, 1);
    /* 4.2% off: differs (0.4 sigma beyond the tolerance), unexplained without a cause */
    assert_int_equal(rp_beyond_verdict(0.958, 0.003, 1.0, 0.004, 0.03, 1, "", &marginal, out, sizeof out),
                     RP_UNEXPLAINED);
    assert_non_null(strstr(out, "-4.20%"));
    assert_non_null(strstr(out, "2.4 σ beyond it"));
    assert_int_equal(rp_beyond_verdict(0.958, 0.003, 1.0, 0.004, 0.03, 1, "theory", &marginal, out, sizeof out),
                     RP_EXPLAINED);
    /* within the tolerance at face value, but 2 sigma larger than it: agrees, marginal */
    assert_int_equal(rp_beyond_verdict(1.01, 0.02, 1.0, 0.0, 0.03, 1, "", &marginal, out, sizeof out), RP_AGREES);
    assert_int_equal(marginal, 1);
    assert_non_null(strstr(out, "not resolved"));
    /* an absolute tolerance (an exponent): -1.60 against -5/3 within 0.05 + 2 x 0.01 */
    assert_int_equal(rp_beyond_verdict(-1.60, 0.01, -5.0 / 3.0, 0.0, 0.05, 0, "", &marginal, out, sizeof out),
                     RP_AGREES);
    assert_int_equal(marginal, 1);
    assert_int_equal(rp_beyond_verdict(-1.55, 0.01, -5.0 / 3.0, 0.0, 0.05, 0, "", &marginal, out, sizeof out),
                     RP_UNEXPLAINED);
    assert_int_equal(rp_beyond_verdict(NAN, 0.01, 1.0, 0.0, 0.05, 0, "", &marginal, out, sizeof out), RP_NOT_EVALUATED);
}

static void rows_parsed_and_refused(void **state)
{
    (void)state;
    rp_beyond_row row;
    char line[1024];
    snprintf(line, sizeof line, "id1\tfig\tstatement\tsource\tmd{beta=0}@summary:rotational_ratio\t-1.5\tkind\t3%%\tnote");
    assert_int_equal(rp_parse_beyond_row(line, &row), 0);
    assert_string_equal(row.ours, "md{beta=0}@summary:rotational_ratio");
    assert_true(row.tol_relative && fabs(row.tol - 0.03) < 1e-15);
    assert_string_equal(row.note, "note");
    snprintf(line, sizeof line, "id1\tfig\tstatement\tsource\tmd@summary:x\tdsmc@analysis:y\tkind\t0.05");
    assert_int_equal(rp_parse_beyond_row(line, &row), 0);
    assert_true(!row.tol_relative && row.tol == 0.05);
    snprintf(line, sizeof line, "id1\tfig\tstatement\tsource\tmd@summary:x\t1\tkind");
    assert_int_equal(rp_parse_beyond_row(line, &row), -1);
    snprintf(line, sizeof line, "id1\tfig\tstatement\tsource\tmd@summary:x\t1\tkind\tthree");
    assert_int_equal(rp_parse_beyond_row(line, &row), -2);
    snprintf(line, sizeof line, "id1\tfig\tstatement\tsource\tmd:x\t1\tkind\t3%%");
    assert_int_equal(rp_parse_beyond_row(line, &row), -3);
    snprintf(line, sizeof line, "id1\tfig\tstatement\tsource\tmd@table:x\t1\tkind\t3%%");
    assert_int_equal(rp_parse_beyond_row(line, &row), -3);
    snprintf(line, sizeof line, "id1\tfig\tstatement\tsource\tmd@summary:x\t1\tkind\t3%%\tnote\tguess\twhy");
    assert_int_equal(rp_parse_beyond_row(line, &row), -4);
}

/* every row of the shipped table parses and names a figure of figures.list whose preset
 * folder has the groups the row reads */
static void shipped_table_names_presets(void **state)
{
    (void)state;
    size_t len;
    char *table = ts_read_file(PRESETS "/beyond_values.tsv", &len);
    char *list = ts_read_file(PRESETS "/figures.list", &len);
    assert_non_null(table);
    assert_non_null(list);
    int rows = 0;
    char *save = NULL;
    for (char *line = strtok_r(table, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
        if (line[0] == '#') continue;
        rp_beyond_row row;
        assert_int_equal(rp_parse_beyond_row(line, &row), 0);
        char want[80];
        snprintf(want, sizeof want, "\n%s\n", row.figure);
        assert_non_null(strstr(list, want));
        const char *refs[2] = {row.ours, row.theory};
        for (int k = 0; k < 2; ++k) {
            if (strchr(refs[k], '@') == NULL) continue; /* a number */
            char group[64], path[512];
            snprintf(group, sizeof group, "%.*s", (int)strcspn(refs[k], "{@"), refs[k]);
            snprintf(path, sizeof path, "%s/%s/%s.spec", PRESETS, row.figure, group);
            struct stat sb;
            if (stat(path, &sb)) fprintf(stderr, "%s: no %s\n", row.id, path);
            assert_int_equal(stat(path, &sb), 0);
        }
        ++rows;
    }
    assert_true(rows >= 13);
    free(table);
    free(list);
}

static int count(const char *text, const char *what)
{
    int n = 0;
    for (const char *p = strstr(text, what); p; p = strstr(p + 1, what)) ++n;
    return n;
}

static void rough_hcs_end_to_end(void **state)
{
    (void)state;
    const char *out = ts_tmpdir("reproduce-beyond");
    ts_rmtree(out);
    char command[4096], err[4096];
    snprintf(command, sizeof command,
             "reproduce --presets %s --figure rough_hcs --quick --scale 0.5 --jobs 2 --quiet --out %s", PRESETS, out);
    assert_int_equal(ts_run_cli(command, err, sizeof err), 0);
    char path[1024];
    size_t len;
    snprintf(path, sizeof path, "%s/report/index.html", out);
    char *html = ts_read_file(path, &len);
    assert_non_null(html);
    assert_non_null(strstr(html, "id=beyond-counts"));
    assert_non_null(strstr(html, "<h2 id=beyond>"));
    assert_non_null(strstr(html, "(beyond the paper: <a href=\"#beyond\">section</a>)"));
    /* the six rough rows are evaluated (12 replicas against 2 DSMC replicas), the others not run */
    assert_non_null(strstr(html, "13 statements against kinetic theory"));
    const char *counts = strstr(html, "id=beyond-counts");
    int agree = -1, expl = -1, unexpl = -1, none = -1;
    assert_int_equal(sscanf(strstr(counts, "</b>") + 5, "%d agree, %d differ (explained), %d differ (unexplained), %d",
                            &agree, &expl, &unexpl, &none), 4);
    assert_int_equal(none, 7);
    assert_int_equal(agree + expl + unexpl, 6);
    assert_int_equal(count(html, "(12 replicas)</td>"), 6);
    assert_int_equal(count(html, "(2 replicas)<br>"), 3);
    free(html);
    snprintf(path, sizeof path, "%s/report/beyond.tsv", out);
    char *tsv = ts_read_file(path, &len);
    assert_non_null(tsv);
    assert_int_equal(count(tsv, "\n"), 14);
    /* the Maxwellian row's theory is the runs' own printed value */
    const char *row = strstr(tsv, "rough_ratio_maxwellian_beta0\t");
    assert_non_null(row);
    char *f[13];
    char copy[2048];
    snprintf(copy, sizeof copy, "%.*s", (int)strcspn(row, "\n"), row);
    int nf = 0;
    for (char *s = NULL, *t = strtok_r(copy, "\t", &s); t && nf < 13; t = strtok_r(NULL, "\t", &s)) f[nf++] = t;
    assert_true(nf >= 12);
    double theory = strtod(f[7], NULL), ours = strtod(f[4], NULL);
    assert_true(fabs(theory - 0.469535) < 1e-5); /* docs/theory.md's table, e = 0.9, k = 1/2, beta = 0 */
    assert_true(ours > 0.3 && ours < 0.6);
    free(tsv);
    /* the figure: one curve per beta from the scaled tables (scaled=yes), which the md runs
     * keep and the DSMC runs (not plotted) do not write */
    glob_t gl;
    snprintf(path, sizeof path, "%s/figures/rough_hcs/data/a_md_*.tsv", out);
    assert_int_equal(glob(path, 0, NULL, &gl), 0);
    assert_int_equal((int)gl.gl_pathc, 3);
    globfree(&gl);
    snprintf(path, sizeof path, "%s/workspace/*/scaled_transform_folded.tsv", out);
    assert_int_equal(glob(path, 0, NULL, &gl), 0);
    assert_int_equal((int)gl.gl_pathc, 36);
    globfree(&gl);
    snprintf(path, sizeof path, "%s/figures/rough_hcs/rough_hcs.png", out);
    struct stat sb;
    assert_int_equal(stat(path, &sb), 0);
    ts_rmtree(out);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(verdict_rule),
        cmocka_unit_test(rows_parsed_and_refused),
        cmocka_unit_test(shipped_table_names_presets),
        cmocka_unit_test(rough_hcs_end_to_end),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
