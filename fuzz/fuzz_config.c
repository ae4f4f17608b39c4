/* Fuzz target: run and model parameter files (grains_params_load_file) and --set
 * assignments (grains_params_set), then the cross-parameter checks and the
 * write-back of every value. The whole input is the file; each of its lines is
 * also given as one --set. */
#include "fuzz_common.h"

#include "grains/config.h"
#include "grains/model.h"
#include "grains/run.h"

static void format_all(const grains_param_spec *table, const void *params)
{
    char buf[128];
    for (const grains_param_spec *s = table; s->name; ++s) grains_param_format(s, params, buf, sizeof buf);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *dir = fuzz_scratch();
    fuzz_write_file(dir, "params.conf", data, size);
    char path[4200], err[GRAINS_ERR_LEN];
    snprintf(path, sizeof path, "%s/params.conf", dir);

    grains_run_params run;
    grains_run_params_defaults(&run);
    if (grains_params_load_file(grains_run_param_table, &run, path, err, sizeof err) == 0) {
        format_all(grains_run_param_table, &run);
        if (grains_run_params_resolve(&run, err, sizeof err) == 0) format_all(grains_run_param_table, &run);
    }
    grains_model_params model;
    if (grains_params_apply_defaults(grains_model_param_table, &model, err, sizeof err) != 0) abort();
    if (grains_params_load_file(grains_model_param_table, &model, path, err, sizeof err) == 0) {
        format_all(grains_model_param_table, &model);
        if (grains_model_resolve(&model, err, sizeof err) == 0) format_all(grains_model_param_table, &model);
    }

    /* every line as a --set (the command line hands over NUL-free strings) */
    grains_run_params_defaults(&run);
    if (grains_params_apply_defaults(grains_model_param_table, &model, err, sizeof err) != 0) abort();
    char *text = fuzz_strndup(data, size);
    for (char *save = NULL, *line = strtok_r(text, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
        grains_params_set(grains_run_param_table, &run, line, err, sizeof err);
        grains_params_set(grains_model_param_table, &model, line, err, sizeof err);
    }
    free(text);
    format_all(grains_run_param_table, &run);
    format_all(grains_model_param_table, &model);
    if (grains_run_params_resolve(&run, err, sizeof err) == 0) format_all(grains_run_param_table, &run);
    if (grains_model_resolve(&model, err, sizeof err) == 0) format_all(grains_model_param_table, &model);
    return 0;
}
