/* The stable C API (grains/api.h) through the shared library itself, loaded with
 * dlopen as another language would load it: only the API is exported, a run from a
 * parameter string is the command line's run to the byte, bad input is refused with
 * grains' own message and nothing written, and the caller's signal handlers are put
 * back. */
#include "test_support.h"

#include "grains/api.h"

#include <dlfcn.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef int (*version_fn)(void);
typedef const char *(*build_fn)(void);
typedef int (*run_fn)(const char *, const char *, char *, size_t);
typedef int (*run_flags_fn)(const char *, const char *, unsigned, char *, size_t);
typedef int (*resume_fn)(const char *, char *, size_t);

typedef struct api {
    void *handle;
    version_fn version;
    build_fn build;
    run_fn run;
    run_flags_fn run_flags;
    resume_fn resume;
} api;

static int api_open(void **state)
{
    api *a = calloc(1, sizeof *a);
    a->handle = dlopen(GRAINS_SHARED_LIBRARY, RTLD_NOW | RTLD_LOCAL);
    if (!a->handle) {
        fprintf(stderr, "dlopen %s: %s\n", GRAINS_SHARED_LIBRARY, dlerror());
        free(a);
        return -1;
    }
    /* POSIX: a function pointer travels through void * from dlsym */
    *(void **)&a->version = dlsym(a->handle, "grains_api_version");
    *(void **)&a->build = dlsym(a->handle, "grains_api_build");
    *(void **)&a->run = dlsym(a->handle, "grains_api_run");
    *(void **)&a->run_flags = dlsym(a->handle, "grains_api_run_flags");
    *(void **)&a->resume = dlsym(a->handle, "grains_api_resume");
    *state = a;
    return 0;
}

static int api_close(void **state)
{
    api *a = *state;
    dlclose(a->handle);
    free(a);
    return 0;
}

static char *file_of(const char *dir, const char *name, size_t *len)
{
    char path[1200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    return ts_read_file(path, len);
}

static void exports_only_the_api(void **state)
{
    api *a = *state;
    assert_non_null(a->version);
    assert_non_null(a->build);
    assert_non_null(a->run);
    assert_non_null(a->run_flags);
    assert_non_null(a->resume);
    assert_int_equal(a->version(), GRAINS_API_VERSION);
    assert_non_null(strstr(a->build(), "grains 0."));
    /* the internal library stays inside (version script src/api/libgrains.map) */
    assert_null(dlsym(a->handle, "grains_run_execute"));
    assert_null(dlsym(a->handle, "grains_params_load_text"));
    assert_null(dlsym(a->handle, "grains_histogram_init"));
}

#define SETS "--set n=50 --set measure=20 --set eta=0.7 --set seed=11 --set snapshot_every=0.5 --set max_snapshots=3"

static void run_is_the_cli_run_to_the_byte(void **state)
{
    api *a = *state;
    const char *base = ts_tmpdir("api");
    char lines[1100], semis[1100], cli[1100], cmd[4096], err[1024];
    snprintf(lines, sizeof lines, "%s/lines", base);
    snprintf(semis, sizeof semis, "%s/semis", base);
    snprintf(cli, sizeof cli, "%s/cli", base);
    assert_int_equal(a->run("# a comment line\nn = 50\nmeasure = 20\n[any section]\neta = 0.7  # a comment\nseed = 11\n"
                            "snapshot_every = 0.5\nmax_snapshots = 3\n", lines, err, sizeof err), 0);
    assert_int_equal(a->run("n=50; measure=20;eta = 0.7;seed=11;snapshot_every=0.5;max_snapshots=3", semis, err,
                            sizeof err), 0);
    snprintf(cmd, sizeof cmd, "run --quiet " SETS " --out '%s'", cli);
    assert_int_equal(ts_run_cli(cmd, err, sizeof err), 0);
    size_t la, lb, lc;
    char *da = file_of(lines, "data.h5", &la), *db = file_of(semis, "data.h5", &lb), *dc = file_of(cli, "data.h5", &lc);
    assert_non_null(da);
    assert_non_null(db);
    assert_non_null(dc);
    assert_true(la > 1000);
    assert_int_equal(la, lc);
    assert_int_equal(lb, lc);
    assert_memory_equal(da, dc, lc);
    assert_memory_equal(db, dc, lc);
    free(da);
    free(db);
    free(dc);
    char *sa = ts_summary_without_timing(lines), *sc = ts_summary_without_timing(cli);
    assert_string_equal(sa, sc);
    free(sa);
    free(sc);
    ts_rmtree(base);
}

/* The message after the location is the command line's own. */
static void bad_input_is_refused_with_the_message(void **state)
{
    api *a = *state;
    const char *base = ts_tmpdir("apibad");
    char dir[1100], err[1024];
    snprintf(dir, sizeof dir, "%s/out", base);
    assert_int_equal(a->run("n = 50\neta = 2", dir, err, sizeof err), 2);
    assert_string_equal(err, "params:2: parameter 'eta': 2 is out of range [0, 1]");
    assert_false(ts_exists(dir));
    char cli[1024], cmd[2048];
    snprintf(cmd, sizeof cmd, "run --set eta=2 --out '%s'", dir);
    assert_int_equal(ts_run_cli(cmd, cli, sizeof cli), 2);
    assert_non_null(strstr(cli, "parameter 'eta': 2 is out of range [0, 1]"));

    assert_int_equal(a->run("n=50;bogus=1", dir, err, sizeof err), 2);
    assert_string_equal(err, "params:2: unknown parameter 'bogus'");
    assert_int_equal(a->run("n=50;n=60", dir, err, sizeof err), 2);
    assert_non_null(strstr(err, "'n'"));
    assert_non_null(strstr(err, "params:"));
    assert_int_equal(a->run("n = 50\nthis is not an assignment", dir, err, sizeof err), 2);
    assert_non_null(strstr(err, "params:2"));
    assert_int_equal(a->run("drive = wall", dir, err, sizeof err), 2);
    assert_non_null(strstr(err, "'drive'"));
    assert_false(ts_exists(dir));
    assert_int_equal(a->run("n = 50", NULL, err, sizeof err), 2);
    assert_string_equal(err, "dir: no output directory given");
    assert_int_equal(a->run("n = 50", "", err, sizeof err), 2);
    assert_non_null(strstr(err, "dir "));
    assert_int_equal(a->run_flags("n = 50", dir, 0x80u, err, sizeof err), 2);
    assert_string_equal(err, "flags: unknown bits 0x80");
    /* a message is truncated to the buffer, and a caller may want none */
    char small[8];
    assert_int_equal(a->run("eta = 2", dir, small, sizeof small), 2);
    assert_string_equal(small, "params:");
    assert_int_equal(a->run("eta = 2", dir, NULL, 0), 2);
    assert_false(ts_exists(dir));
    ts_rmtree(base);
}

/* a path with a newline in a message: escaped as the CLI prints it (grains/util.h),
 * one line for Python's exception too (issue 28) */
static void control_characters_in_messages_are_escaped(void **state)
{
    api *a = *state;
    const char *base = ts_tmpdir("apictl");
    char dir[1100], err[1024];
    /* a regular file where a folder must be: --out cannot be made */
    snprintf(dir, sizeof dir, "%s/no\nsuch", base);
    FILE *f = fopen(dir, "w");
    assert_non_null(f);
    fclose(f);
    snprintf(dir, sizeof dir, "%s/no\nsuch/out", base);
    assert_int_equal(a->run("n = 50", dir, err, sizeof err), 2);
    if (strchr(err, '\n') || !strstr(err, "no\\nsuch")) fail_msg("run: %s", err);
    assert_int_equal(a->resume(dir, err, sizeof err), 2);
    if (strchr(err, '\n') || !strstr(err, "no\\nsuch")) fail_msg("resume: %s", err);
    assert_int_equal(a->run("drive = \033[2J", dir, err, sizeof err), 2);
    if (strchr(err, '\033')) fail_msg("run: %s", err);
    ts_rmtree(base);
}

static void a_run_directory_needs_force(void **state)
{
    api *a = *state;
    const char *base = ts_tmpdir("apiforce");
    char dir[1100], err[1024];
    snprintf(dir, sizeof dir, "%s/out", base);
    assert_int_equal(a->run("n=40;measure=5;seed=1", dir, err, sizeof err), 0);
    size_t l1;
    char *d1 = file_of(dir, "data.h5", &l1);
    assert_int_equal(a->run("n=40;measure=5;seed=2", dir, err, sizeof err), 2);
    assert_non_null(strstr(err, "--force"));
    size_t l2;
    char *d2 = file_of(dir, "data.h5", &l2);
    assert_true(l1 == l2 && memcmp(d1, d2, l1) == 0); /* refused: the old run is untouched */
    free(d2);
    assert_int_equal(a->run_flags("n=40;measure=5;seed=2", dir, GRAINS_API_FORCE, err, sizeof err), 0);
    d2 = file_of(dir, "data.h5", &l2);
    assert_true(l1 != l2 || memcmp(d1, d2, l1) != 0);
    free(d1);
    free(d2);
    /* nothing to resume in a finished run */
    assert_int_equal(a->resume(dir, err, sizeof err), 2);
    assert_true(strlen(err) > 0);
    assert_int_equal(a->resume(NULL, err, sizeof err), 2);
    ts_rmtree(base);
}

static void signal_handlers_are_put_back(void **state)
{
    api *a = *state;
    struct sigaction mine, before, after;
    memset(&mine, 0, sizeof mine);
    mine.sa_handler = SIG_IGN;
    sigemptyset(&mine.sa_mask);
    sigaction(SIGINT, &mine, &before);
    const char *base = ts_tmpdir("apisig");
    char dir[1100], err[1024];
    snprintf(dir, sizeof dir, "%s/out", base);
    assert_int_equal(a->run("n=40;measure=5", dir, err, sizeof err), 0);
    sigaction(SIGINT, &before, &after);
    assert_true(after.sa_handler == SIG_IGN);
    ts_rmtree(base);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(exports_only_the_api),
        cmocka_unit_test(run_is_the_cli_run_to_the_byte),
        cmocka_unit_test(bad_input_is_refused_with_the_message),
        cmocka_unit_test(control_characters_in_messages_are_escaped),
        cmocka_unit_test(a_run_directory_needs_force),
        cmocka_unit_test(signal_handlers_are_put_back),
    };
    return cmocka_run_group_tests(tests, api_open, api_close);
}
