/* Fuzz target: summary.json and analysis.json of finished sweep runs, as the
 * sweep's tables read them (grains_sweep_aggregate writes results.tsv and
 * summary.tsv). The input is split at "\n%%\n": part 1 is summary.json,
 * part 2 analysis.json (absent: no analysis.json); run 0 of a two-replica
 * sweep gets both files, run 1 only summary.json. */
#include "fuzz_common.h"

#include "grains/sweep.h"

static grains_sweep_spec *spec;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char err[512];
    if (!spec &&
        grains_sweep_spec_parse_string("command = run\nreplicas = 2\nn = 20\neta = 0.5, 0.9\nmeasure = 1\n",
                                       "fuzz", &spec, err, sizeof err) != 0) {
        fprintf(stderr, "fuzz_aggregate: %s\n", err);
        abort();
    }
    const char *dir = fuzz_scratch();
    fuzz_part parts[2];
    size_t nparts = fuzz_split(data, size, parts, 2);
    char path[4400];
    snprintf(path, sizeof path, "%s/workspace", dir);
    if (mkdir(path, 0700) != 0) abort();
    for (size_t k = 0; k < 2; ++k) {
        snprintf(path, sizeof path, "%s/workspace/%s", dir, grains_sweep_spec_job(spec, k)->id);
        if (mkdir(path, 0700) != 0) abort();
        fuzz_write_file(path, "summary.json", parts[0].data, parts[0].size);
        if (k == 0 && nparts > 1) fuzz_write_file(path, "analysis.json", parts[1].data, parts[1].size);
    }
    grains_sweep_aggregate(spec, dir, err, sizeof err);
    return 0;
}
