/* Fuzz target: checkpoints, through the path `grains resume DIR` takes
 * (grains_run_resume: the newest usable DIR/checkpoint-*.h5, the run's parameters and
 * baseline, the engine state by grains_sim_load, the drive, the wall rule and the
 * observers, every part as named fields). The input is split at "\n%%\n": part 1 is
 * checkpoint-0.h5, part 2 (if any) checkpoint-1.h5. A checkpoint that loads is run on for
 * at most one progress tick (--stop-after-events; at most FUZZ_STEP events ahead, below),
 * so an accepted state is also stepped.
 *
 * Two things would stop almost every input before the reader (docs/fuzzing.md): the
 * harness writes DIR/run_identity.json with the identity the first checkpoint carries
 * (resume uses only checkpoints of the run that owns DIR), and resume runs with
 * grains_run_options.fuzz_steps, under which it computes each checkpoint's CRC-32 over
 * the mutated contents (every dataset and attribute walked, as always) but does not
 * compare it with the stored one, which a mutation of the data would never match. It also
 * writes no checkpoint at the stop: nothing the reader does not depend on is written or
 * recomputed. GRAINS_FUZZ_VERBOSE=1 prints each input's exit status and message (to see
 * how far inputs get); GRAINS_FUZZ_FULL_TICK=1 keeps the checkpoint's own tick (65536
 * events). */
#define _GNU_SOURCE /* memmem */
#include "fuzz_common.h"

#include <cjson/cJSON.h>

#include "grains/checkpoint.h"
#include "grains/datafile.h"
#include "grains/output.h"
#include "grains/rundir.h"
#include "grains/run.h"

/* An accepted state is stepped up to its next progress tick (where --stop-after-events
 * stops it): a seed's is 65536 events away, about 0.3 s under the sanitizers. Resume
 * brings the tick to at most FUZZ_STEP events ahead (grains_run_options.fuzz_steps), so
 * an accepted state is still stepped, through equilibration, collisions, the drive and
 * the wall, at some 30 times the rate. */
#define FUZZ_STEP 2048u

/* The run identity a checkpoint carries (malloc'ed), or NULL, found in its bytes: the
 * value of the root attribute run_identity, stored in the root object header as
 * "command=...\n...\n" up to a NUL. No HDF5 open of the file for it (each costs a fresh
 * metadata cache, the harness's largest cost after resume's own): the header is
 * checksummed, so a mutation inside it is refused by resume whatever the harness reads
 * here, and one elsewhere leaves it as the seed had it. */
static char *identity_of(const uint8_t *data, size_t size)
{
    static const char key[] = "command=";
    const uint8_t *p = data, *end = data + size;
    while ((p = memmem(p, (size_t)(end - p), key, sizeof key - 1))) {
        const uint8_t *nul = memchr(p, 0, (size_t)(end - p));
        /* a parameter list: several lines, the last ended by a newline before the NUL */
        if (nul && nul - p > 64 && nul[-1] == '\n' && memchr(p, '\n', (size_t)(nul - p)) != nul - 1)
            return fuzz_strndup(p, (size_t)(nul - p));
        p += sizeof key - 1;
    }
    return NULL;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *dir = fuzz_scratch();
    fuzz_part parts[2];
    size_t nparts = fuzz_split(data, size, parts, 2);
    fuzz_write_file(dir, "checkpoint-0.h5", parts[0].data, parts[0].size);
    if (nparts > 1) fuzz_write_file(dir, "checkpoint-1.h5", parts[1].data, parts[1].size);
    char *identity = identity_of(parts[0].data, parts[0].size);
    char *identity1 = nparts > 1 && !identity ? identity_of(parts[1].data, parts[1].size) : NULL;
    if (!identity) identity = identity1, identity1 = NULL;
    if (identity) {
        cJSON *j = cJSON_CreateObject();
        cJSON_AddStringToObject(j, "identity", identity);
        char *text = cJSON_PrintUnformatted(j);
        if (!text) abort();
        fuzz_write_file(dir, GRAINS_RUN_IDENTITY_FILE, (const uint8_t *)text, strlen(text));
        free(text);
        cJSON_Delete(j);
    }
    free(identity);
    free(identity1);
    static int full_tick = -1;
    if (full_tick < 0) full_tick = getenv("GRAINS_FUZZ_FULL_TICK") != NULL;
    /* fuzz_steps: the CRC-32 computed, not compared (a mutated file needs no restamp),
     * at most FUZZ_STEP events stepped and no checkpoint written at the stop */
    grains_run_options opt = {.quiet = 1, .checkpoint_every = 0.0, .stop_after_events = 1,
                              .fuzz_steps = full_tick ? UINT64_MAX : FUZZ_STEP};
    char err[GRAINS_ERR_LEN];
    int rc = grains_run_resume(dir, &opt, err, sizeof err);
    if (rc < 0 || rc > 3) abort(); /* documented statuses only */
    if (getenv("GRAINS_FUZZ_VERBOSE")) fprintf(stderr, "resume: exit %d: %s\n", rc, rc ? err : "");
    if (rc != 3) fuzz_seed_refused("grains_run_resume", rc, rc ? err : "(no stop)");
    return 0;
}
