/* Run directories: identity, refusal, forced replacement (grains/rundir.h). */
#include "grains/rundir.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/file.h>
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

void grains_identity_digest(const char *identity, char digest[16])
{
    snprintf(digest, 16, "%08lx", crc32(crc32(0L, Z_NULL, 0), (const Bytef *)identity, (uInt)strlen(identity)));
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
    char shown[256];
    int e = errno;
    snprintf(err, errlen, "cannot remove '%s' of the previous run: %s", grains_path_shown(path, shown, sizeof shown),
             strerror(e));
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
    grains_identity_digest(identity, digest);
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
        int e = errno; /* kept for the caller: a resource failure is not a damaged folder */
        snprintf(err, errlen, "no run identity in '%s' (%s)", dir, why);
        errno = e;
        return NULL;
    }
    cJSON *j = cJSON_ParseWithLength(bytes, len);
    free(bytes);
    const cJSON *id = j ? cJSON_GetObjectItemCaseSensitive(j, "identity") : NULL;
    char *identity = cJSON_IsString(id) ? strdup(id->valuestring) : NULL;
    cJSON_Delete(j);
    if (!identity) snprintf(err, errlen, "'%s' is damaged (no identity field)", path);
    errno = 0;
    return identity;
}

/* The pid a holder wrote into the lock file, or 0 if it has not yet. */
static long lock_holder(int fd)
{
    char text[32] = "";
    for (int attempt = 0; attempt < 20; ++attempt) {
        ssize_t got = pread(fd, text, sizeof text - 1, 0);
        if (got > 0) {
            text[got] = '\0';
            long pid = strtol(text, NULL, 10);
            if (pid > 0) return pid;
        }
        usleep(5000); /* the holder writes its pid right after taking the lock */
    }
    return 0;
}

int grains_rundir_lock(const char *dir, grains_run_lock *lock, char *err, size_t errlen)
{
    lock->fd = -1;
    char shown[256];
    int k = snprintf(lock->path, sizeof lock->path, "%s/%s", dir, GRAINS_RUN_LOCK_FILE);
    if (k < 0 || (size_t)k >= sizeof lock->path) {
        snprintf(err, errlen, "cannot lock '%.400s...': path too long", dir);
        return 1;
    }
    for (int attempt = 0; attempt < 100; ++attempt) {
        int fd = open(lock->path, O_RDWR | O_CREAT | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0666);
        struct stat mine, named;
        /* a file with other hard links is not one grains made: writing the pid into it
         * would write into whatever file it is linked to */
        if (fd < 0 || fstat(fd, &mine) != 0 || !S_ISREG(mine.st_mode) || mine.st_nlink != 1) {
            int e = fd < 0 ? errno : !S_ISREG(mine.st_mode) ? EINVAL : EMLINK;
            if (fd >= 0) close(fd);
            snprintf(err, errlen, "cannot lock '%s': %s", grains_path_shown(lock->path, shown, sizeof shown),
                     e == ELOOP    ? "it is a symbolic link"
                     : e == EINVAL ? "not a regular file"
                     : e == EMLINK ? "it has other hard links (not a lock file grains made)"
                                   : strerror(e));
            return 1;
        }
        if (flock(fd, LOCK_EX | LOCK_NB) != 0) {
            int e = errno;
            if (e != EWOULDBLOCK) {
                close(fd);
                snprintf(err, errlen, "cannot lock '%s': %s", grains_path_shown(lock->path, shown, sizeof shown), strerror(e));
                return 1;
            }
            long pid = lock_holder(fd);
            close(fd);
            if (pid > 0)
                snprintf(err, errlen, "'%s' is being written by another grains process (pid %ld); wait for it "
                         "to end or choose another folder", grains_path_shown(dir, shown, sizeof shown), pid);
            else
                snprintf(err, errlen, "'%s' is being written by another grains process; wait for it to end or "
                         "choose another folder", grains_path_shown(dir, shown, sizeof shown));
            return 2;
        }
        /* still the file at that name (not one a holder removed meanwhile)? */
        if (lstat(lock->path, &named) != 0 || named.st_ino != mine.st_ino || named.st_dev != mine.st_dev) {
            close(fd);
            continue;
        }
        char text[32];
        int len = snprintf(text, sizeof text, "%ld\n", (long)getpid());
        if (ftruncate(fd, 0) != 0 || pwrite(fd, text, (size_t)len, 0) != len) {
            int e = errno;
            close(fd);
            snprintf(err, errlen, "cannot lock '%s': %s", grains_path_shown(lock->path, shown, sizeof shown), strerror(e));
            return 1;
        }
        lock->fd = fd;
        return 0;
    }
    snprintf(err, errlen, "cannot lock '%s': it keeps being replaced", grains_path_shown(lock->path, shown, sizeof shown));
    return 1;
}

void grains_rundir_unlock(grains_run_lock *lock)
{
    if (lock->fd < 0) return;
    unlink(lock->path); /* while still held: see grains_rundir_lock */
    close(lock->fd);
    lock->fd = -1;
}
