/* The stable C API of libgrains.so (grains/api.h): `grains run` and `grains resume`
 * from a parameter string, through the same steps as the command line (src/cli/cmd_run.c):
 * defaults, the parameters, the output directory check, the cross-parameter checks,
 * then grains_run_execute, quiet. */
#include "grains/api.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "grains/config.h"
#include "grains/output.h"
#include "grains/run.h"
#include "grains/sweep.h"
#include "grains/util.h"

#define GRAINS_API_KNOWN_FLAGS (GRAINS_API_FORCE | GRAINS_API_PROGRESS)

int grains_api_version(void) { return GRAINS_API_VERSION; }

const char *grains_api_build(void)
{
    static char build[128];
    if (!build[0]) snprintf(build, sizeof build, "grains %s (git %s)", grains_version(), grains_git_revision());
    return build;
}

/* The caller's buffer, or a local one when it has none (messages are then dropped). */
typedef struct api_err {
    char local[GRAINS_ERR_LEN];
    char *buf;
    size_t len;
} api_err;

static void api_err_init(api_err *e, char *err, size_t errlen)
{
    e->local[0] = '\0';
    e->buf = (err && errlen > 0) ? err : e->local;
    e->len = (err && errlen > 0) ? errlen : sizeof e->local;
    e->buf[0] = '\0';
}

/* The message as the CLI prints it: its control characters escaped (grains/util.h),
 * so that a path or value holding a newline gives one line. Returns rc. */
static int api_done(int rc, char *err, size_t errlen)
{
    if (!err || !errlen || !*err) return rc;
    char *copy = strdup(err);
    if (copy) {
        grains_escape_controls(err, errlen, copy);
        free(copy);
    }
    return rc;
}

/* PARAMS into p: items separated by newlines or ';' (each ';' becomes a line end, so
 * the reader of parameter files counts items as lines). */
static int load_params(grains_run_params *p, const char *params, char *err, size_t errlen)
{
    if (!params || !*params) return 0;
    size_t len = strlen(params);
    char *text = malloc(len + 1);
    if (!text) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    for (size_t k = 0; k <= len; ++k) text[k] = params[k] == ';' ? '\n' : params[k];
    int rc = grains_params_load_text(grains_run_param_table, p, text, len, "params", err, errlen);
    free(text);
    return rc;
}

static int api_run_flags_impl(const char *params, const char *dir, unsigned flags, char *err, size_t errlen)
{
    api_err e;
    api_err_init(&e, err, errlen);
    if (flags & ~GRAINS_API_KNOWN_FLAGS) {
        snprintf(e.buf, e.len, "flags: unknown bits 0x%x", flags & ~GRAINS_API_KNOWN_FLAGS);
        return 2;
    }
    if (!dir) {
        snprintf(e.buf, e.len, "dir: no output directory given");
        return 2;
    }
    grains_run_params p;
    grains_run_params_defaults(&p);
    if (load_params(&p, params, e.buf, e.len) != 0) return 2;
    char why[GRAINS_ERR_LEN];
    if (grains_output_check_dir(dir, 0, why, sizeof why) != 0) {
        snprintf(e.buf, e.len, "dir %s", why);
        return 2;
    }
    if (grains_run_params_resolve(&p, e.buf, e.len) != 0) return 2;
    grains_run_options opt = {.quiet = !(flags & GRAINS_API_PROGRESS), .force = (flags & GRAINS_API_FORCE) != 0};
    return grains_run_execute(&p, dir, &opt, e.buf, e.len);
}

int grains_api_run(const char *params, const char *dir, char *err, size_t errlen)
{
    return grains_api_run_flags(params, dir, 0u, err, errlen);
}

static int api_resume_impl(const char *dir, char *err, size_t errlen)
{
    api_err e;
    api_err_init(&e, err, errlen);
    if (!dir) {
        snprintf(e.buf, e.len, "dir: no run directory given");
        return 2;
    }
    char why[GRAINS_ERR_LEN];
    if (grains_output_check_dir(dir, 1, why, sizeof why) != 0) {
        snprintf(e.buf, e.len, "dir %s", why);
        return 2;
    }
    grains_run_options opt = {.quiet = 1};
    return grains_run_resume(dir, &opt, e.buf, e.len);
}

static int api_sweep_impl(const char *spec, const char *name, const char *dir, int jobs, unsigned flags, char *err,
                          size_t errlen)
{
    api_err e;
    api_err_init(&e, err, errlen);
    if (flags & ~(unsigned)GRAINS_API_PROGRESS) {
        snprintf(e.buf, e.len, "flags: 0x%x not accepted by a sweep (only GRAINS_API_PROGRESS)",
                 flags & ~(unsigned)GRAINS_API_PROGRESS);
        return 2;
    }
    if (!dir || !spec) {
        snprintf(e.buf, e.len, "%s: not given", !dir ? "dir" : "spec");
        return 2;
    }
    grains_sweep_spec *s = NULL;
    if (grains_sweep_spec_parse_string(spec, name && *name ? name : "spec", &s, e.buf, e.len) != 0) return 2;
    char why[GRAINS_ERR_LEN];
    if (grains_output_check_runs_dir(dir, why, sizeof why) != 0) {
        snprintf(e.buf, e.len, "dir %s", why);
        grains_sweep_spec_free(s);
        return 2;
    }
    grains_sweep_options opt = {.jobs = jobs, .quiet = !(flags & GRAINS_API_PROGRESS)};
    int rc = grains_sweep_run(s, dir, &opt, e.buf, e.len);
    grains_sweep_spec_free(s);
    return rc;
}

int grains_api_run_flags(const char *params, const char *dir, unsigned flags, char *err, size_t errlen)
{
    return api_done(api_run_flags_impl(params, dir, flags, err, errlen), err, errlen);
}

int grains_api_resume(const char *dir, char *err, size_t errlen)
{
    return api_done(api_resume_impl(dir, err, errlen), err, errlen);
}

int grains_api_sweep(const char *spec, const char *name, const char *dir, int jobs, unsigned flags, char *err,
                     size_t errlen)
{
    return api_done(api_sweep_impl(spec, name, dir, jobs, flags, err, errlen), err, errlen);
}
