/* Run directories: identity, refusal, forced replacement (grains/rundir.h). */
#include "grains/rundir.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "grains/keyvalue.h"
#include "grains/output.h"

/* What a run and its analysis write into DIR, in the order a forced run removes
 * them: the summaries first, so that no moment shows them beside other data. */
static const char *const run_outputs[] = {
    "summary.json", "analysis.json", "data.h5", "snapshots.xyz", "snapshot.xyz", "trajectory.gsd",
    "movie.mp4", "last_frame.png", /* grains movie DIR, drawn from the snapshots */
    "checkpoint-0.h5", "checkpoint-1.h5", GRAINS_RUN_IDENTITY_FILE, NULL};

char *grains_run_identity(const char *command, const grains_param_spec *table, const void *params)
{
    size_t cap = strlen(command) + 16, used = 0;
    for (const grains_param_spec *t = table; t->name; ++t) cap += strlen(t->name) + 64;
    char *text = malloc(cap);
    if (!text) return NULL;
    used += (size_t)snprintf(text + used, cap - used, "command=%s\n", command);
    for (const grains_param_spec *t = table; t->name; ++t) {
        char value[64];
        grains_param_format(t, params, value, sizeof value);
        used += (size_t)snprintf(text + used, cap - used, "%s=%s\n", t->name, value);
    }
    return text;
}

int grains_rundir_check(const char *dir, int force, char *err, size_t errlen)
{
    if (force) return 0;
    struct stat st;
    if (stat(dir, &st) != 0) return 0;
    for (int k = 0; run_outputs[k]; ++k) {
        /* an identity alone is a run killed before its first checkpoint: nothing to lose */
        if (!strcmp(run_outputs[k], GRAINS_RUN_IDENTITY_FILE)) continue;
        char path[4200];
        snprintf(path, sizeof path, "%s/%s", dir, run_outputs[k]);
        if (access(path, F_OK) != 0) continue;
        if (!strncmp(run_outputs[k], "checkpoint-", 11))
            snprintf(err, errlen, "'%s' holds an interrupted run (%s): continue it with 'grains resume %s', or "
                     "pass --force to replace it", dir, run_outputs[k], dir);
        else
            snprintf(err, errlen, "'%s' holds another run (%s): pass --force to replace it, or choose another --out",
                     dir, run_outputs[k]);
        return 2;
    }
    return 0;
}

static int remove_file(const char *dir, const char *name, char *err, size_t errlen)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    if (unlink(path) == 0 || errno == ENOENT) return 0;
    snprintf(err, errlen, "cannot remove '%s' of the previous run: %s", path, strerror(errno));
    return -1;
}

/* *.tsv (the analysis tables) and .NAME.tmp.PID (an atomic write cut short) */
static int is_leftover(const char *name)
{
    size_t n = strlen(name);
    if (n > 4 && !strcmp(name + n - 4, ".tsv")) return 1;
    return name[0] == '.' && strstr(name, ".tmp.") != NULL;
}

int grains_rundir_claim(const char *dir, const char *command, const char *identity, char *err, size_t errlen)
{
    if (grains_output_make_dir(dir, err, errlen) != 0) return 1;
    for (int k = 0; run_outputs[k]; ++k)
        if (remove_file(dir, run_outputs[k], err, errlen) != 0) return 1;
    DIR *d = opendir(dir);
    if (!d) {
        snprintf(err, errlen, "cannot read '%s': %s", dir, strerror(errno));
        return 1;
    }
    struct dirent *e;
    int rc = 0;
    while (!rc && (e = readdir(d)))
        if (is_leftover(e->d_name)) rc = remove_file(dir, e->d_name, err, errlen);
    closedir(d);
    if (rc) return 1;
    cJSON *j = cJSON_CreateObject();
    char digest[16];
    snprintf(digest, sizeof digest, "%08lx", crc32(crc32(0L, Z_NULL, 0), (const Bytef *)identity, (uInt)strlen(identity)));
    cJSON_AddStringToObject(j, "command", command);
    cJSON_AddStringToObject(j, "identity_crc32", digest);
    cJSON_AddStringToObject(j, "identity", identity);
    char *text = cJSON_Print(j);
    cJSON_Delete(j);
    if (!text) {
        snprintf(err, errlen, "cannot write '%s/%s': out of memory", dir, GRAINS_RUN_IDENTITY_FILE);
        return 1;
    }
    /* the checked writer (grains/output.h): every write, fsync and close checked */
    size_t len = strlen(text);
    char *line = realloc(text, len + 2);
    if (!line) {
        free(text);
        snprintf(err, errlen, "cannot write '%s/%s': out of memory", dir, GRAINS_RUN_IDENTITY_FILE);
        return 1;
    }
    line[len] = '\n';
    line[len + 1] = '\0';
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, GRAINS_RUN_IDENTITY_FILE);
    rc = grains_write_file_atomic(path, line, len + 1, err, errlen);
    free(line);
    return rc != 0 ? 1 : 0;
}

char *grains_rundir_identity(const char *dir, char *err, size_t errlen)
{
    char path[4200], why[GRAINS_ERR_LEN];
    snprintf(path, sizeof path, "%s/%s", dir, GRAINS_RUN_IDENTITY_FILE);
    char *bytes;
    size_t len;
    if (grains_kv_read_bytes(path, &bytes, &len, why, sizeof why) != 0) {
        snprintf(err, errlen, "no run identity in '%s' (%s)", dir, why);
        return NULL;
    }
    cJSON *j = cJSON_ParseWithLength(bytes, len);
    free(bytes);
    const cJSON *id = j ? cJSON_GetObjectItemCaseSensitive(j, "identity") : NULL;
    char *identity = cJSON_IsString(id) ? strdup(id->valuestring) : NULL;
    cJSON_Delete(j);
    if (!identity) snprintf(err, errlen, "'%s' is damaged (no identity field)", path);
    return identity;
}
