/* Fuzz target: data.h5 as `grains analyze DIR` reads it (the whole command,
 * grains_cmd_analyze, on a folder holding the input as data.h5; it writes
 * analysis.json and the tables beside it). Only inputs in the checksummed format
 * grains writes are run: HDF5's parser of the old unchecked format is not ours to
 * fix and crashes on some damage (docs/fuzzing.md); GRAINS_FUZZ_ANY_HDF5=1 in the
 * environment runs every input, to look for those crashes. */
#include "fuzz_common.h"

#include "grains/output.h"

#include "../src/cli/cli.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *dir = fuzz_scratch();
    fuzz_write_file(dir, "data.h5", data, size);
    char path[4200];
    snprintf(path, sizeof path, "%s/data.h5", dir);
    static int any = -1;
    if (any < 0) any = getenv("GRAINS_FUZZ_ANY_HDF5") && !strcmp(getenv("GRAINS_FUZZ_ANY_HDF5"), "1");
    if (!any && !grains_h5_has_checksums(path)) return 0;
    char arg0[] = "analyze", arg2[] = "--quiet", dir_arg[4096];
    snprintf(dir_arg, sizeof dir_arg, "%s", dir);
    char *argv[] = {arg0, dir_arg, arg2, NULL};
    int rc = grains_cmd_analyze(3, argv);
    if (rc < 0 || rc > 2) abort();
    return 0;
}
