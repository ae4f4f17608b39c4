/* Shared by the fuzz targets (docs/fuzzing.md): a per-process temporary folder for
 * readers that only read from a path, and the "\n%%\n" separator that splits one
 * fuzz input into several files. Header-only: each target is one .c file. */
#ifndef GRAINS_FUZZ_COMMON_H
#define GRAINS_FUZZ_COMMON_H

#include <dirent.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <hdf5.h>

#define FUZZ_MAX_PARTS 8
#define FUZZ_SEPARATOR "\n%%\n"

/* Removes everything below path (and path itself when remove_root). */
static inline void fuzz_remove_tree(const char *path, int remove_root)
{
    DIR *d = opendir(path);
    if (d) {
        struct dirent *e;
        while ((e = readdir(d))) {
            if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
            char child[4096];
            if (snprintf(child, sizeof child, "%s/%s", path, e->d_name) >= (int)sizeof child) abort();
            struct stat st;
            if (lstat(child, &st) == 0 && S_ISDIR(st.st_mode)) fuzz_remove_tree(child, 1);
            else unlink(child);
        }
        closedir(d);
    }
    if (remove_root) rmdir(path);
}

static char fuzz_dir_path[4096];

static inline void fuzz_remove_dir_at_exit(void)
{
    if (fuzz_dir_path[0]) fuzz_remove_tree(fuzz_dir_path, 1);
}

/* This process's empty scratch folder ($TMPDIR or /tmp), emptied on every call. */
static inline const char *fuzz_scratch(void)
{
    if (!fuzz_dir_path[0]) {
        const char *tmp = getenv("TMPDIR");
        snprintf(fuzz_dir_path, sizeof fuzz_dir_path, "%s/grains-fuzz-XXXXXX", tmp && *tmp ? tmp : "/tmp");
        if (!mkdtemp(fuzz_dir_path)) {
            perror("fuzz: mkdtemp");
            abort();
        }
        atexit(fuzz_remove_dir_at_exit);
        H5Eset_auto2(H5E_DEFAULT, NULL, NULL); /* HDF5's error stack is noise here */
        H5set_free_list_limits(-1, -1, -1, -1, -1, -1);
    }
    fuzz_remove_tree(fuzz_dir_path, 0);
    return fuzz_dir_path;
}

/* Writes bytes to dir/name; aborts if the file system fails (not the reader's fault). */
static inline void fuzz_write_file(const char *dir, const char *name, const uint8_t *data, size_t size)
{
    char path[4096];
    if (snprintf(path, sizeof path, "%s/%s", dir, name) >= (int)sizeof path) abort();
    FILE *f = fopen(path, "wb");
    if (!f || (size && fwrite(data, 1, size, f) != size) || fclose(f) != 0) {
        perror(path);
        abort();
    }
}

/* With GRAINS_FUZZ_SEEDS=1 (replay_main.c, the unit suite) every input is a committed
 * seed that the reader must accept: a refusal is reported and aborts. */
static inline void fuzz_seed_refused(const char *what, int rc, const char *err)
{
    const char *v = getenv("GRAINS_FUZZ_SEEDS");
    if (!v || strcmp(v, "1")) return;
    fprintf(stderr, "fuzz: a seed was refused by %s (exit %d): %s\n"
            "(stale after a change of the file layout? regenerate the seeds: docs/fuzzing.md)\n",
            what, rc, err);
    abort();
}

typedef struct fuzz_part {
    const uint8_t *data;
    size_t size;
} fuzz_part;

/* Splits the input at each FUZZ_SEPARATOR into at most max parts (the last takes the rest). */
static inline size_t fuzz_split(const uint8_t *data, size_t size, fuzz_part *parts, size_t max)
{
    const size_t seplen = strlen(FUZZ_SEPARATOR);
    size_t n = 0, start = 0;
    /* memchr to each newline, then one memcmp: a memcmp at every byte is one libFuzzer
     * comparison hook per byte (a checkpoint input is 46 kB) */
    size_t i = 0;
    const uint8_t *nl;
    while (n + 1 < max && i + seplen <= size && (nl = memchr(data + i, '\n', size - i))) {
        i = (size_t)(nl - data);
        if (i + seplen > size) break;
        if (!memcmp(data + i, FUZZ_SEPARATOR, seplen)) {
            parts[n++] = (fuzz_part){data + start, i - start};
            start = i + seplen;
            i = start;
        } else {
            ++i;
        }
    }
    parts[n++] = (fuzz_part){data + start, size - start};
    return n;
}

/* A NUL-terminated copy (free it). */
static inline char *fuzz_strndup(const uint8_t *data, size_t size)
{
    char *s = malloc(size + 1);
    if (!s) abort();
    memcpy(s, data, size);
    s[size] = '\0';
    return s;
}

#endif
