/* Fuzz target: sweep SPEC files (grains_sweep_spec_parse_file), then every run
 * the spec expands to (the statepoint, id and the --set list each run is given).
 * An input without NUL bytes is parsed from memory with a bound of FUZZ_MAX_RUNS runs
 * (grains_sweep_spec_parse_string_max, as grains reproduce bounds its groups): the
 * command line's bound of 10^6 runs is a few seconds of expansion in a release build
 * but more than the 30 s timeout under the sanitizers, and one range can reach it
 * (docs/fuzzing.md). Inputs with a NUL go through the file reader, which refuses them. */
#include "fuzz_common.h"

#include "grains/sweep.h"

#define FUZZ_MAX_RUNS 4096

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *dir = fuzz_scratch();
    fuzz_write_file(dir, "sweep.spec", data, size);
    char path[4200], err[512];
    snprintf(path, sizeof path, "%s/sweep.spec", dir);
    grains_sweep_spec *spec = NULL;
    int rc;
    if (memchr(data, 0, size)) {
        rc = grains_sweep_spec_parse_file(path, &spec, err, sizeof err);
    } else {
        char *text = fuzz_strndup(data, size);
        rc = grains_sweep_spec_parse_string_max(text, path, FUZZ_MAX_RUNS, &spec, err, sizeof err);
        free(text);
    }
    if (rc != 0) {
        if (spec) abort(); /* a failed parse hands nothing back */
        return 0;
    }
    size_t runs = grains_sweep_spec_size(spec);
    if (runs != grains_sweep_spec_points(spec) * (size_t)grains_sweep_spec_replicas(spec)) abort();
    (void)grains_sweep_spec_command(spec);
    (void)grains_sweep_spec_analyze(spec);
    for (size_t k = 0; k < runs; ++k) {
        const grains_sweep_job *job = grains_sweep_spec_job(spec, k);
        if (!job || strlen(job->id) != 32 || !job->statepoint) abort();
        for (size_t s = 0; s < job->nsets; ++s)
            if (!strchr(job->sets[s], '=')) abort();
    }
    grains_sweep_spec_free(spec);
    return 0;
}
