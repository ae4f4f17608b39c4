/* ts_run_engine (test_support.h): the one helper that needs the application
 * library (grains_run_execute); tests of the core library link without it. */
#include "test_support.h"

#include "grains/run.h"

cJSON *ts_run_engine(const char *const *sets, const char *tag, const char **dir_out)
{
    grains_run_params p;
    grains_run_params_defaults(&p);
    char err[GRAINS_ERR_LEN];
    for (; *sets; ++sets)
        if (grains_params_set(grains_run_param_table, &p, *sets, err, sizeof err) != 0) fail_msg("%s", err);
    if (grains_run_params_resolve(&p, err, sizeof err) != 0) fail_msg("%s", err);
    const char *dir = ts_tmpdir(tag);
    if (!dir) fail_msg("cannot make a temporary folder");
    grains_run_options opt = {.quiet = 1};
    if (grains_run_execute(&p, dir, &opt, err, sizeof err) != 0) fail_msg("run failed: %s", err);
    cJSON *s = ts_read_json(dir, "summary.json");
    if (!s) fail_msg("no summary.json in %s", dir);
    *dir_out = dir;
    return s;
}
