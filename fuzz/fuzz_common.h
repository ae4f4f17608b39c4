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
            snprintf(child, sizeof child, "%s/%s", path, e->d_name);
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
    }
    fuzz_remove_tree(fuzz_dir_path, 0);
    return fuzz_dir_path;
}

/* Writes bytes to dir/name; aborts if the file system fails (not the reader's fault). */
static inline void fuzz_write_file(const char *dir, const char *name, const uint8_t *data, size_t size)
{
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE *f = fopen(path, "wb");
    if (!f || (size && fwrite(data, 1, size, f) != size) || fclose(f) != 0) {
        perror(path);
        abort();
    }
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
    for (size_t i = 0; n + 1 < max && i + seplen <= size; ++i)
        if (!memcmp(data + i, FUZZ_SEPARATOR, seplen)) {
            parts[n++] = (fuzz_part){data + start, i - start};
            start = i + seplen;
            i = start - 1;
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
