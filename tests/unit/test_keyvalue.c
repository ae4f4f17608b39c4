/* The shared `name = value` reader (grains/keyvalue.h): lines of any length,
 * every byte accounted for (NUL, control bytes, invalid UTF-8 are errors naming
 * the line), only regular files, duplicate keys refused with both lines, and
 * every file of the repository's presets still read by it. */
#include "test_support.h"

#include <dirent.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "grains/config.h"
#include "grains/keyvalue.h"
#include "grains/run.h"
#include "grains/sweep.h"
#include "../../src/reproduce/reproduce_internal.h"

static void parse_ok(const char *text, size_t len, const grains_kv_options *opt, grains_kv_doc *doc)
{
    char err[1024];
    if (grains_kv_parse(text, len, "t.conf", opt, doc, err, sizeof err) != 0) fail_msg("did not parse: %s", err);
}

static void parse_fails(const char *text, size_t len, const grains_kv_options *opt, const char *expect)
{
    char err[1024] = "";
    grains_kv_doc doc;
    if (grains_kv_parse(text, len, "t.conf", opt, &doc, err, sizeof err) == 0)
        fail_msg("parsed, expected an error naming '%s'", expect);
    if (!strstr(err, expect)) fail_msg("message '%s' does not name '%s'", err, expect);
    assert_null(strchr(err, '\n'));
    assert_int_equal(doc.n, 0);
    assert_null(doc.entry);
}

static void pairs_sections_comments_and_text_lines(void **state)
{
    (void)state;
    static const char *const sections[] = {"sweep", "points", NULL};
    static const char *const text_sections[] = {"points", NULL};
    const grains_kv_options opt = {sections, text_sections, NULL, 0};
    const char *text = "# comment\n\n  n =  100  # trailing\r\nlabel =\n[points]\nn = 1, phi = 2\n[sweep]\neta=0.5";
    grains_kv_doc doc;
    parse_ok(text, strlen(text), &opt, &doc);
    assert_int_equal(doc.n, 6);
    assert_int_equal(doc.entry[0].kind, GRAINS_KV_PAIR);
    assert_string_equal(doc.entry[0].key, "n");
    assert_string_equal(doc.entry[0].value, "100");
    assert_int_equal(doc.entry[0].line, 3);
    assert_string_equal(doc.entry[1].key, "label");
    assert_string_equal(doc.entry[1].value, "");
    assert_int_equal(doc.entry[2].kind, GRAINS_KV_SECTION);
    assert_string_equal(doc.entry[2].key, "points");
    assert_int_equal(doc.entry[3].kind, GRAINS_KV_TEXT);
    assert_string_equal(doc.entry[3].value, "n = 1, phi = 2");
    assert_string_equal(doc.entry[3].section, "points");
    assert_int_equal(doc.entry[5].line, 8);
    assert_string_equal(doc.entry[5].value, "0.5");
    assert_string_equal(grains_kv_find(&doc, "eta")->value, "0.5");
    assert_null(grains_kv_find(&doc, "phi"));
    grains_kv_free(&doc);
    parse_fails("[other]\n", 8, &opt, "t.conf:1: unknown section '[other]'");
    parse_fails("n = 1\n[sweep\n", 13, &opt, "t.conf:2: malformed section header");
    parse_fails("n = 1\nphi 2\n", 12, &opt, "t.conf:2: expected 'name = value'");
    parse_fails(" = 2\n", 5, &opt, "t.conf:1: missing parameter name");
    /* whole-line comments only: '#' inside a value is text */
    const grains_kv_options hash_kept = {NULL, NULL, NULL, 1};
    parse_ok("# c\ntitle = #1 of 2\n", 20, &hash_kept, &doc);
    assert_int_equal(doc.n, 1);
    assert_string_equal(doc.entry[0].value, "#1 of 2");
    grains_kv_free(&doc);
}

/* The old readers split lines at 4096 bytes and parsed the tail as a new line. */
static void lines_of_any_length(void **state)
{
    (void)state;
    size_t n = 200000;
    char *text = malloc(n + 6000);
    size_t used = (size_t)sprintf(text, "title = ");
    memset(text + used, 'x', n);
    used += n;
    used += (size_t)sprintf(text + used, " n = 3\n# ");
    memset(text + used, 0x30, 5000);
    used += 5000;
    used += (size_t)sprintf(text + used, " n = 4\n");
    grains_kv_doc doc;
    parse_ok(text, used, NULL, &doc);
    assert_int_equal(doc.n, 1);
    assert_int_equal(strlen(doc.entry[0].value), n + 6);
    grains_kv_free(&doc);
    /* the same through the run's configuration file: a long comment sets nothing */
    const char *dir = ts_tmpdir("kv_long");
    char path[600];
    snprintf(path, sizeof path, "%s/long.conf", dir);
    FILE *f = fopen(path, "w");
    fprintf(f, "# ");
    for (int k = 0; k < 10000; ++k) fputc('y', f);
    fprintf(f, " n = 7\nphi = 0.02\n");
    fclose(f);
    grains_run_params p;
    char err[1024];
    assert_int_equal(grains_params_apply_defaults(grains_run_param_table, &p, err, sizeof err), 0);
    int64_t n_default = p.n;
    if (grains_params_load_file(grains_run_param_table, &p, path, err, sizeof err) != 0) fail_msg("%s", err);
    assert_int_equal(p.n, n_default);
    assert_true(p.phi == 0.02);
    free(text);
    ts_rmtree(dir);
}

static void every_byte_is_accounted_for(void **state)
{
    (void)state;
    parse_fails("n = 1\nphi = 0.1\0 n = 3\n", 23, NULL, "t.conf:2: NUL byte");
    parse_fails("n = 1\x01\n", 7, NULL, "t.conf:1: control character 0x01");
    parse_fails("a = 1\nb = 2\n\x7f", 13, NULL, "t.conf:3: control character 0x7f");
    parse_fails("n = 1\rphi = 2\n", 14, NULL, "control character 0x0d");
    parse_fails("t = caf\xc3\n", 9, NULL, "t.conf:1: byte 0xc3");
    parse_fails("t = \xff\n", 6, NULL, "not valid UTF-8");
    parse_fails("t = \xc0\xaf\n", 7, NULL, "not valid UTF-8");        /* overlong '/' */
    parse_fails("t = \xed\xa0\x80\n", 8, NULL, "not valid UTF-8");    /* surrogate */
    parse_fails("t = \xf4\x90\x80\x80\n", 9, NULL, "not valid UTF-8"); /* above U+10FFFF */
    grains_kv_doc doc;
    parse_ok("t = \xcf\x86 \xe2\x89\xa4 \xf0\x9f\x98\x80\n", 16, NULL, &doc); /* φ ≤ 😀 */
    grains_kv_free(&doc);
    /* the length is the buffer: bytes after it are never read */
    const char buffer[] = {'a', ' ', '=', ' ', '1', '\n', 'b', '=', '2'};
    parse_ok(buffer, 6, NULL, &doc);
    assert_int_equal(doc.n, 1);
    grains_kv_free(&doc);
    parse_fails(buffer, 7, NULL, "t.conf:2: expected 'name = value'");
    parse_ok(buffer, sizeof buffer, NULL, &doc);
    assert_int_equal(doc.n, 2);
    assert_string_equal(doc.entry[1].value, "2");
    grains_kv_free(&doc);
    parse_ok("", 0, NULL, &doc);
    assert_int_equal(doc.n, 0);
    grains_kv_free(&doc);
}

static void duplicate_keys_name_both_lines(void **state)
{
    (void)state;
    parse_fails("a = 1\nb = 2\n[s]\nb = 3\na = 4\n", 28, NULL, "t.conf:4: 'b' is already set at line 2");
    static const char *const repeatable[] = {"panel", NULL};
    const grains_kv_options opt = {NULL, NULL, repeatable, 0};
    grains_kv_doc doc;
    parse_ok("panel = a\npanel = b\npanel = c\n", 30, &opt, &doc);
    assert_int_equal(doc.n, 3);
    assert_string_equal(grains_kv_find(&doc, "panel")->value, "c");
    grains_kv_free(&doc);
    parse_fails("panel = a\nx = 1\npanel = b\nx = 2\n", 32, &opt, "t.conf:4: 'x' is already set at line 2");
}

static double seconds(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void only_regular_files_of_bounded_size(void **state)
{
    (void)state;
    const char *dir = ts_tmpdir("kv_files");
    char fifo[600], big[600], ok[600], err[1024];
    snprintf(fifo, sizeof fifo, "%s/fifo", dir);
    snprintf(big, sizeof big, "%s/big", dir);
    snprintf(ok, sizeof ok, "%s/ok.conf", dir);
    assert_int_equal(mkfifo(fifo, 0600), 0);
    int fd = open(big, O_WRONLY | O_CREAT, 0600);
    assert_true(fd >= 0);
    assert_int_equal(ftruncate(fd, (off_t)GRAINS_KV_MAX_BYTES + 1), 0); /* sparse */
    close(fd);
    FILE *f = fopen(ok, "w");
    fprintf(f, "n = 5\n");
    fclose(f);
    const struct {
        const char *path, *expect;
    } cases[] = {
        {dir, "is a directory, not a regular file"},
        {fifo, "is a FIFO, not a regular file"},
        {"/dev/zero", "is a character device, not a regular file"},
        {"/dev/null", "is a character device, not a regular file"},
        {big, "is larger than 16777216 bytes"},
        {"/nonexistent/x.conf", "cannot open '/nonexistent/x.conf'"},
    };
    for (size_t k = 0; k < sizeof cases / sizeof *cases; ++k) {
        grains_kv_doc doc;
        double t0 = seconds();
        if (grains_kv_read_file(cases[k].path, NULL, &doc, err, sizeof err) == 0)
            fail_msg("%s was read", cases[k].path);
        assert_true(seconds() - t0 < 1.0);
        if (!strstr(err, cases[k].expect)) fail_msg("%s: '%s' lacks '%s'", cases[k].path, err, cases[k].expect);
    }
    grains_kv_doc doc;
    if (grains_kv_read_file(ok, NULL, &doc, err, sizeof err) != 0) fail_msg("%s", err);
    assert_int_equal(doc.n, 1);
    grains_kv_free(&doc);
    ts_rmtree(dir);
}

/* Every preset of the repository (figure.conf with its repeated `panel` lines,
 * the group specs with quick.X lines) is read by the shared reader, with and
 * without --quick. */
static void every_preset_still_loads(void **state)
{
    (void)state;
    const char *presets = GRAINS_SOURCE_DIR "/presets";
    DIR *d = opendir(presets);
    assert_non_null(d);
    struct dirent *e;
    int figures = 0;
    rp_figure *fig = malloc(sizeof *fig);
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.') continue;
        char conf[1024];
        snprintf(conf, sizeof conf, "%s/%s/figure.conf", presets, e->d_name);
        if (!ts_exists(conf)) continue;
        for (int quick = 0; quick < 2; ++quick) {
            char err[1024];
            if (rp_load_figure(presets, e->d_name, quick, 1.0, fig, err, sizeof err) != 0)
                fail_msg("preset %s (quick %d): %s", e->d_name, quick, err);
            assert_true(fig->npanels >= 1);
            rp_free_figure(fig);
        }
        ++figures;
    }
    closedir(d);
    free(fig);
    assert_true(figures >= 10);
}

/* quick.X replaces X, dropped lines keep the line numbers of the file */
static void preset_quick_lines(void **state)
{
    (void)state;
    const char *dir = ts_tmpdir("kv_preset");
    char path[600];
    snprintf(path, sizeof path, "%s/fig", dir);
    mkdir(path, 0700);
    snprintf(path, sizeof path, "%s/fig/figure.conf", dir);
    FILE *f = fopen(path, "w");
    fprintf(f, "# x\ntitle = #1\npanel = pdf groups=main\npanel = transform groups=main slopes=-2\n");
    fclose(f);
    snprintf(path, sizeof path, "%s/fig/main.spec", dir);
    f = fopen(path, "w");
    fprintf(f, "command = run\nmeasure = 50\nquick.measure = 5\nn = 60\n[points]\neta = 0.5\neta = 0.7\n");
    fclose(f);
    rp_figure *fig = malloc(sizeof *fig);
    char err[1024];
    for (int quick = 0; quick < 2; ++quick) {
        if (rp_load_figure(dir, "fig", quick, 1.0, fig, err, sizeof err) != 0) fail_msg("%s", err);
        assert_string_equal(fig->title, "#1");
        assert_int_equal(fig->npanels, 2);
        assert_int_equal(fig->panels[1].nslopes, 1);
        assert_int_equal(grains_sweep_spec_size(fig->groups[0].spec), 2);
        const grains_sweep_job *job = grains_sweep_spec_job(fig->groups[0].spec, 0);
        int found = 0;
        for (size_t k = 0; k < job->nsets; ++k)
            found |= !strcmp(job->sets[k], quick ? "measure=5" : "measure=50");
        assert_true(found);
        rp_free_figure(fig);
    }
    /* a panel's ring is an index 0 .. GRAINS_RINGS - 1 or "all": any other value names no
     * table and is refused when the preset is read, not when the figure is drawn */
    {
        char conf[600];
        snprintf(conf, sizeof conf, "%s/fig/figure.conf", dir);
        const char *rings[] = {"4", "all", "5", "-1", "x", "2x", ""};
        const int ok[] = {1, 1, 0, 0, 0, 0, 0};
        for (int k = 0; k < 7; ++k) {
            f = fopen(conf, "w");
            fprintf(f, "title = r\npanel = pdf groups=main ring=%s\n", rings[k]);
            fclose(f);
            int rc = rp_load_figure(dir, "fig", 1, 1.0, fig, err, sizeof err);
            if ((rc == 0) != ok[k]) fail_msg("ring=%s: status %d (%s)", rings[k], rc, rc ? err : "");
            if (rc == 0) assert_int_equal(fig->panels[0].ring, k == 0 ? 4 : -2);
            rp_free_figure(fig);
        }
        f = fopen(conf, "w");
        fprintf(f, "# x\ntitle = #1\npanel = pdf groups=main\n");
        fclose(f);
    }
    /* an error in the spec names its line in the file */
    f = fopen(path, "w");
    fprintf(f, "command = run\nquick.measure = 5\nmeasure = 50\nn = abc\n");
    fclose(f);
    assert_int_not_equal(rp_load_figure(dir, "fig", 1, 1.0, fig, err, sizeof err), 0);
    if (!strstr(err, "main.spec:4")) fail_msg("'%s' does not name main.spec:4", err);
    rp_free_figure(fig);
    /* a key twice in figure.conf (other than panel) is refused */
    snprintf(path, sizeof path, "%s/fig/figure.conf", dir);
    f = fopen(path, "w");
    fprintf(f, "title = a\npanel = pdf groups=main\ntitle = b\n");
    fclose(f);
    assert_int_not_equal(rp_load_figure(dir, "fig", 0, 1.0, fig, err, sizeof err), 0);
    if (!strstr(err, "figure.conf:3: 'title' is already set at line 1")) fail_msg("%s", err);
    rp_free_figure(fig);
    free(fig);
    ts_rmtree(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(pairs_sections_comments_and_text_lines),
        cmocka_unit_test(lines_of_any_length),
        cmocka_unit_test(every_byte_is_accounted_for),
        cmocka_unit_test(duplicate_keys_name_both_lines),
        cmocka_unit_test(only_regular_files_of_bounded_size),
        cmocka_unit_test(every_preset_still_loads),
        cmocka_unit_test(preset_quick_lines),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
