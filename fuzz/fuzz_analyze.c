/* Fuzz target: data.h5 as `grains analyze DIR` reads it (the whole analysis,
 * grains_analyze_dir, on a folder holding data.h5; it writes analysis.json and the
 * tables beside it). Two kinds of input:
 *  - an HDF5 file (it starts with the HDF5 signature), written as it is. Only the
 *    checksummed format grains writes is run: HDF5's parser of the old unchecked
 *    format is not ours to fix and crashes on some damage (docs/fuzzing.md);
 *    GRAINS_FUZZ_ANY_HDF5=1 in the environment runs every input, to look for those.
 *  - anything else: a recipe for a well-formed file whose contents are the input's
 *    bytes (histogram sizes, attributes, counts, profile arrays), since HDF5's checksums
 *    keep raw mutation away from the attributes (fuzz/make_seeds.c writes two). */
#include "fuzz_common.h"

#include <math.h>

#include "grains/datafile.h"
#include "grains/output.h"
#include "grains/analyze.h"

typedef struct recipe {
    const uint8_t *data;
    size_t size, at;
} recipe;

static uint8_t take_byte(recipe *r) { return r->at < r->size ? r->data[r->at++] : 0; }

static void take(recipe *r, void *out, size_t bytes)
{
    memset(out, 0, bytes);
    size_t n = r->size - r->at < bytes ? r->size - r->at : bytes;
    memcpy(out, r->data + r->at, n);
    r->at += n;
}

/* A histogram dataset with every attribute grains_h5_read_histogram reads. Each
 * attribute is preceded by a flag byte: odd, its value is the next 8 bytes of the input
 * (NaN, infinities, negatives, a size or count that disagrees with the data); even, the
 * value a run would write for these counts (lo = -6, hi = 6, nbins and n from the data,
 * no underflow or overflow, moments of a unit Gaussian), so that a mutation can reach
 * the analysis behind the reader's checks. */
static void write_histogram(hid_t f, const char *path, recipe *r)
{
    size_t nbins = take_byte(r);
    uint64_t *counts = calloc(nbins ? nbins : 1, sizeof *counts), total = 0;
    if (!counts) abort();
    for (size_t k = 0; k < nbins; ++k) {
        take(r, &counts[k], take_byte(r) & 1 ? 8 : 2);
        total += counts[k];
    }
    grains_h5_write_u64s(f, path, counts, nbins);
    free(counts);
    hid_t ds = H5Dopen2(f, path, H5P_DEFAULT);
    if (ds < 0) return;
    static const char *const attrs[] = {GRAINS_DF_HIST_LO, GRAINS_DF_HIST_HI, GRAINS_DF_HIST_NBINS,
                                        GRAINS_DF_HIST_UNDERFLOW, GRAINS_DF_HIST_OVERFLOW, GRAINS_DF_HIST_N,
                                        GRAINS_DF_HIST_SUM1, GRAINS_DF_HIST_SUM2, GRAINS_DF_HIST_SUM4};
    const double t = (double)total;
    const double as_written[] = {-6.0, 6.0, (double)nbins, 0.0, 0.0, t, 0.0, t, 3.0 * t};
    for (size_t a = 0; a < sizeof attrs / sizeof *attrs; ++a) {
        double v = as_written[a];
        if (take_byte(r) & 1) take(r, &v, sizeof v);
        grains_h5_set_attr_double(ds, attrs[a], v);
    }
    H5Dclose(ds);
}

static void write_doubles(hid_t f, const char *path, recipe *r)
{
    size_t n = take_byte(r);
    double *x = calloc(n ? n : 1, sizeof *x);
    if (!x) abort();
    for (size_t k = 0; k < n; ++k) take(r, &x[k], sizeof x[k]);
    grains_h5_write_doubles(f, path, x, n);
    free(x);
}

static void write_recipe(const char *path, const uint8_t *data, size_t size)
{
    recipe r = {data, size, 0};
    hid_t f = grains_h5_create(path);
    if (f < 0) abort();
    uint8_t present = take_byte(&r);
    if (present & 1) write_histogram(f, GRAINS_DF_VELOCITY_HISTOGRAM, &r);
    for (int k = 0; k < 5; ++k)
        if (present & (2 << k)) {
            char ring[32];
            snprintf(ring, sizeof ring, GRAINS_DF_VELOCITY_RING_FMT, k);
            write_histogram(f, ring, &r);
        }
    if (present & 64) {
        write_doubles(f, GRAINS_DF_PROFILES_R_EDGES, &r);
        write_doubles(f, GRAINS_DF_PROFILES_DENSITY, &r);
        write_doubles(f, GRAINS_DF_PROFILES_V2, &r);
        write_doubles(f, GRAINS_DF_PROFILES_OBSERVATIONS, &r);
    }
    if (present & 128) write_histogram(f, GRAINS_DF_NEIGHBOURS_N6R, &r);
    hid_t root = H5Gopen2(f, "/", H5P_DEFAULT);
    /* as the histograms' attributes: a flag byte, then (odd) the value from the input */
    double v = 10.0;
    if (take_byte(&r) & 1) take(&r, &v, sizeof v);
    grains_h5_set_attr_double(root, "size", v); /* read back into analysis.json's "source" */
    v = 20.0;
    if (take_byte(&r) & 1) take(&r, &v, sizeof v);
    grains_h5_set_attr_double(root, "n", v);
    H5Gclose(root);
    char err[512];
    if (grains_h5_commit(f, 1, path, err, sizeof err) != 0) abort();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *dir = fuzz_scratch();
    char path[4200];
    snprintf(path, sizeof path, "%s/data.h5", dir);
    if (size >= 4 && !memcmp(data, "\x89HDF", 4)) {
        fuzz_write_file(dir, "data.h5", data, size);
        static int any = -1;
        if (any < 0) any = getenv("GRAINS_FUZZ_ANY_HDF5") && !strcmp(getenv("GRAINS_FUZZ_ANY_HDF5"), "1");
        if (!any && !grains_h5_has_checksums(path)) {
            fuzz_seed_refused("grains_h5_has_checksums", 2, "an old-format HDF5 file");
            return 0;
        }
    } else {
        write_recipe(path, data, size);
    }
    char err[GRAINS_ERR_LEN];
    int rc = grains_analyze_dir(dir, NULL, NULL, err, sizeof err);
    if (rc < 0 || rc > 2) abort();
    if (rc) fuzz_seed_refused("grains_analyze_dir", rc, err);
    return 0;
}
