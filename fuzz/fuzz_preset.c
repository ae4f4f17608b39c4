/* Fuzz target: presets of grains reproduce. The input is split at "\n%%\n":
 * part 1 is presets/f/figure.conf (and, read separately, presets/figures.list),
 * parts 2.. are the group specs of figure f, each starting with a line naming
 * the group: "main\n<SPEC>" is written as f/main.spec (a name that is not
 * [A-Za-z0-9_]{1,40} becomes gK.spec). Each figure is loaded as plain and as
 * --quick, with and without --scale. */
#include "fuzz_common.h"

#include "grains/reproduce.h"
#include "../src/reproduce/reproduce_internal.h"

/* Writes part k (>= 1) as dir/NAME.spec, NAME from its first line. */
static void write_group(const char *dir, size_t k, fuzz_part part)
{
    const uint8_t *nl = memchr(part.data, '\n', part.size);
    size_t len = nl ? (size_t)(nl - part.data) : part.size;
    int ok = len >= 1 && len <= 40;
    for (size_t i = 0; ok && i < len; ++i)
        ok = (part.data[i] >= 'a' && part.data[i] <= 'z') || (part.data[i] >= 'A' && part.data[i] <= 'Z') ||
             (part.data[i] >= '0' && part.data[i] <= '9') || part.data[i] == '_';
    char name[64];
    if (ok) snprintf(name, sizeof name, "%.*s.spec", (int)len, (const char *)part.data);
    else snprintf(name, sizeof name, "g%zu.spec", k);
    size_t skip = nl ? len + 1 : part.size;
    fuzz_write_file(dir, name, part.data + skip, part.size - skip);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *dir = fuzz_scratch();
    fuzz_part parts[FUZZ_MAX_PARTS];
    size_t nparts = fuzz_split(data, size, parts, FUZZ_MAX_PARTS);
    char fig_dir[4200], err[1024];
    snprintf(fig_dir, sizeof fig_dir, "%s/f", dir);
    if (mkdir(fig_dir, 0700) != 0) abort();
    fuzz_write_file(dir, "figures.list", parts[0].data, parts[0].size);
    fuzz_write_file(fig_dir, "figure.conf", parts[0].data, parts[0].size);
    for (size_t k = 1; k < nparts; ++k) write_group(fig_dir, k, parts[k]);

    char names[GRAINS_REPRODUCE_MAX_FIGURES][64];
    grains_reproduce_list(dir, names, GRAINS_REPRODUCE_MAX_FIGURES, err, sizeof err);

    static const struct { int quick; double scale; } modes[] = {{0, 1.0}, {1, 1.0}, {1, 0.01}};
    rp_figure *fig = malloc(sizeof *fig);
    if (!fig) abort();
    for (size_t m = 0; m < sizeof modes / sizeof modes[0]; ++m) {
        if (rp_load_figure(dir, "f", modes[m].quick, modes[m].scale, fig, err, sizeof err) == 0) {
            for (int g = 0; g < fig->ngroups; ++g) {
                const rp_group *grp = &fig->groups[g];
                if (!grp->has_references && !grp->spec) abort(); /* parsed unless it needs other runs */
            }
        }
        rp_free_figure(fig);
    }
    free(fig);
    return 0;
}
