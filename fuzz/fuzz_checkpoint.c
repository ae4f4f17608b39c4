/* Fuzz target: checkpoints, through the path `grains resume DIR` takes
 * (grains_run_resume: the newest usable DIR/checkpoint-*.h5, the run's parameters and
 * baseline, the engine state by grains_sim_load, the drive, the wall rule and the
 * observers, every part as named fields). The input is split at "\n%%\n": part 1 is
 * checkpoint-0.h5, part 2 (if any) checkpoint-1.h5. A checkpoint that loads is run on for
 * at most one progress tick (--stop-after-events; the harness brings the tick to at most
 * FUZZ_STEP events ahead, below), so an accepted state is also stepped.
 *
 * Two things would stop almost every input before the reader, so the harness does them
 * as a run would (docs/fuzzing.md): it writes DIR/run_identity.json with the identity the
 * first checkpoint carries (resume uses only checkpoints of the run that owns DIR), and it
 * stamps each checkpoint's CRC-32 afresh over the mutated contents (a resume refuses any
 * file whose CRC does not match, which is what a mutation of the data would be). Only
 * files with checksummed HDF5 metadata are restamped (grains_h5_has_checksums: others are
 * refused before HDF5 reads them, as by resume). GRAINS_FUZZ_VERBOSE=1 prints each
 * input's exit status and message (to see how far inputs get); GRAINS_FUZZ_FULL_TICK=1
 * keeps the checkpoint's own tick (65536 events). */
#include "fuzz_common.h"

#include <cjson/cJSON.h>

#include "grains/checkpoint.h"
#include "grains/datafile.h"
#include "grains/output.h"
#include "grains/rundir.h"
#include "grains/run.h"

/* One uint64 field of the checkpoint (a dataset of one element); 0 or -1. */
static int field_u64(hid_t f, const char *path, uint64_t *v, int write)
{
    if (H5Lexists(f, "engine", H5P_DEFAULT) <= 0 || H5Lexists(f, "engine/sim", H5P_DEFAULT) <= 0 ||
        H5Lexists(f, path, H5P_DEFAULT) <= 0)
        return -1;
    hid_t ds = H5Dopen2(f, path, H5P_DEFAULT);
    if (ds < 0) return -1;
    hid_t space = H5Dget_space(ds);
    int rc = -1;
    if (space >= 0 && H5Sget_simple_extent_npoints(space) == 1)
        rc = (write ? H5Dwrite(ds, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v)
                    : H5Dread(ds, H5T_NATIVE_UINT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, v)) >= 0
                 ? 0
                 : -1;
    if (space >= 0) H5Sclose(space);
    H5Dclose(ds);
    return rc;
}

/* An accepted state is stepped up to its next progress tick (where --stop-after-events
 * stops it): a seed's is 65536 events away, about 0.3 s under the sanitizers, which
 * held the target at a few executions per second. The harness brings the tick to at
 * most FUZZ_STEP events ahead (the saved engine/sim/next_progress_work, lowered, never
 * raised), so an accepted state is still stepped, through equilibration, collisions,
 * the drive and the wall, and then checkpointed, at some 30 times the rate. */
#define FUZZ_STEP 2048u

static void bring_tick_closer(hid_t f)
{
    uint64_t events = 0, next = 0;
    if (field_u64(f, "engine/sim/events", &events, 0) != 0 ||
        field_u64(f, "engine/sim/next_progress_work", &next, 0) != 0)
        return;
    if (events <= UINT64_MAX - FUZZ_STEP && next > events + FUZZ_STEP) {
        next = events + FUZZ_STEP;
        field_u64(f, "engine/sim/next_progress_work", &next, 1);
    }
}

/* Restamp the CRC-32 of dir/name over its contents (after bring_tick_closer); returns its
 * run identity (malloc'ed) or NULL. */
static char *restamp(const char *dir, const char *name)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if (!grains_h5_has_checksums(path)) return NULL;
    hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
    H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
    hid_t f = H5Fopen(path, H5F_ACC_RDWR, fapl);
    H5Pclose(fapl);
    if (f < 0) return NULL;
    char *identity = grains_h5_get_attr_string(f, GRAINS_CK_ATTR_RUN_IDENTITY, (size_t)1 << 20);
    if (!getenv("GRAINS_FUZZ_FULL_TICK")) bring_tick_closer(f);
    uint32_t crc;
    hid_t root = H5Gopen2(f, "/", H5P_DEFAULT);
    if (root >= 0 && grains_h5_state_crc32(f, GRAINS_CK_ATTR_CRC, &crc) == 0) {
        if (H5Aexists(root, GRAINS_CK_ATTR_CRC) > 0) H5Adelete(root, GRAINS_CK_ATTR_CRC);
        grains_h5_set_attr_double(root, GRAINS_CK_ATTR_CRC, (double)crc);
    }
    if (root >= 0) H5Gclose(root);
    H5Fclose(f);
    return identity;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *dir = fuzz_scratch();
    fuzz_part parts[2];
    size_t nparts = fuzz_split(data, size, parts, 2);
    fuzz_write_file(dir, "checkpoint-0.h5", parts[0].data, parts[0].size);
    if (nparts > 1) fuzz_write_file(dir, "checkpoint-1.h5", parts[1].data, parts[1].size);
    char *identity = restamp(dir, "checkpoint-0.h5");
    char *identity1 = nparts > 1 ? restamp(dir, "checkpoint-1.h5") : NULL;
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
    grains_run_options opt = {.quiet = 1, .checkpoint_every = 0.0, .stop_after_events = 1};
    char err[GRAINS_ERR_LEN];
    int rc = grains_run_resume(dir, &opt, err, sizeof err);
    if (rc < 0 || rc > 3) abort(); /* documented statuses only */
    if (getenv("GRAINS_FUZZ_VERBOSE")) fprintf(stderr, "resume: exit %d: %s\n", rc, rc ? err : "");
    if (rc != 3) fuzz_seed_refused("grains_run_resume", rc, rc ? err : "(no stop)");
    return 0;
}
