/* Fuzz target: checkpoints, through the path `grains resume DIR` takes
 * (grains_run_resume: the newest readable DIR/checkpoint-*.h5, the engine state
 * by grains_sim_load, the drive and the observers). The input is split at
 * "\n%%\n": part 1 is checkpoint-0.h5, part 2 (if any) checkpoint-1.h5. A
 * checkpoint that loads is run on for at most one progress tick (65536 events,
 * --stop-after-events), so an accepted state is also stepped. */
#include "fuzz_common.h"

#include "grains/run.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *dir = fuzz_scratch();
    fuzz_part parts[2];
    size_t nparts = fuzz_split(data, size, parts, 2);
    fuzz_write_file(dir, "checkpoint-0.h5", parts[0].data, parts[0].size);
    if (nparts > 1) fuzz_write_file(dir, "checkpoint-1.h5", parts[1].data, parts[1].size);
    grains_run_options opt = {.quiet = 1, .checkpoint_every = 0.0, .stop_after_events = 1};
    char err[GRAINS_ERR_LEN];
    int rc = grains_run_resume(dir, &opt, err, sizeof err);
    if (rc < 0 || rc > 3) abort(); /* documented statuses only */
    return 0;
}
