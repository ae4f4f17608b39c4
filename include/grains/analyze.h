/* The whole analysis of a run folder, as `grains analyze DIR` does it.
 *
 *     grains_analyze_options opt = grains_analyze_defaults();
 *     grains_analyze_summary s;
 *     int rc = grains_analyze_dir(dir, &opt, &s, err, sizeof err);
 *
 * Reads DIR/data.h5 (the velocity histograms, the rings, the radial profiles,
 * N_6r and the clustering data, whichever are present), runs every fit of
 * grains/analysis.h and writes the tables DIR/NAME.tsv (grains/tables.h names
 * them and their columns) and, last, DIR/analysis.json (docs/analysis.md).
 * Bad input (no DIR, no data.h5, an unreadable dataset) is found before
 * anything is written; a failure while writing removes the tables this call
 * wrote, and an older analysis.json is removed before the first table is
 * written, so DIR never shows a half set of results as complete. */
#ifndef GRAINS_ANALYZE_H
#define GRAINS_ANALYZE_H

#include <stddef.h>
#include <stdint.h>

typedef struct grains_analyze_options {
    double fit_min, fit_max;    /* range of v_x/sigma_x for the fits (0, INFINITY: everything) */
    uint64_t min_count;         /* bins with fewer counts are left out of the transform */
    double cluster_threshold;   /* N_6r at or above which a particle counts as in a cluster */
    double p_threshold;         /* F-test p-value below which two regimes beat one */
    unsigned skip_tables;       /* GRAINS_ANALYZE_TABLE_* bits of tables not to write (0: all) */
} grains_analyze_options;

/* The tables of an analysis (grains/tables.h), as bits: a bit set in skip_tables leaves
 * that table out, for the whole system and every ring (SCALED: every scaled_* table).
 * analysis.json is the same whichever tables are written; its "files" lists them and
 * options.tables names them. `grains reproduce` writes only the tables its figures read
 * (docs/reproduce.md); `grains analyze DIR` writes all of them again. */
enum {
    GRAINS_ANALYZE_TABLE_PDF = 1u << 0,
    GRAINS_ANALYZE_TABLE_TRANSFORM_POSITIVE = 1u << 1,
    GRAINS_ANALYZE_TABLE_TRANSFORM_FOLDED = 1u << 2,
    GRAINS_ANALYZE_TABLE_LOCAL_EXPONENT = 1u << 3,
    GRAINS_ANALYZE_TABLE_FIT = 1u << 4,
    GRAINS_ANALYZE_TABLE_PROFILES = 1u << 5,
    GRAINS_ANALYZE_TABLE_N6R = 1u << 6,
    GRAINS_ANALYZE_TABLE_FREE_FLIGHT = 1u << 7,
    GRAINS_ANALYZE_TABLE_COLLISION_LOSS = 1u << 8,
    GRAINS_ANALYZE_TABLE_SCALED = 1u << 9,
    GRAINS_ANALYZE_TABLES_ALL = (1u << 10) - 1
};
/* "pdf,fit,...", "all" or "none" (the tables to write, names as in
 * grains_analyze_table_name) to the bits of the others in *skip. Returns 0, or -1 with
 * a message naming the unknown name. */
int grains_analyze_tables_parse(const char *list, unsigned *skip, char *err, size_t errlen);
/* The name of table bit `bit` (one of the GRAINS_ANALYZE_TABLE_*): "pdf",
 * "transform_positive", "transform_folded", "local_exponent", "fit", "profiles", "n6r",
 * "free_flight", "collision_loss", "scaled"; NULL for another value. */
const char *grains_analyze_table_name(unsigned bit);
/* The tables written under skip as a list for grains_analyze_tables_parse ("all",
 * "none" or names joined by commas) into buf. */
void grains_analyze_tables_format(unsigned skip, char *buf, size_t len);

/* cluster_threshold is refused outside (0, this]: hexagonal packing puts about 43 other
 * centres within 6r, so any larger value already means "never"; this only bounds typos. */
#define GRAINS_ANALYZE_MAX_CLUSTER_THRESHOLD 1000

/* The version of the analysis, written to analysis.json as "analysis_version". Raise it
 * whenever a change of the analysis changes its numbers: `grains reproduce` analyses a
 * finished run again when its analysis.json has another version (or none), so a report
 * never mixes fits of two versions. 2: sparse tail bins merged to
 * GRAINS_FIT_MIN_POINT_COUNT counts per fit point (session 5; 1 or absent before). 3:
 * counting errors x sqrt(statistical_inefficiency), the scaled histogram and the
 * temperature-mixing check; the runs' samples on the collisions clock (sampling.h). */
#define GRAINS_ANALYSIS_VERSION 3

/* fit_min 0, fit_max INFINITY, min_count 10, GRAINS_N6R_CLUSTER_THRESHOLD,
 * GRAINS_REGIME_P_THRESHOLD (grains/analysis.h). */
grains_analyze_options grains_analyze_defaults(void);

/* The headline numbers of an analysis (what the command prints); the full
 * results are in analysis.json. A flag is 0 when its numbers were not found. */
typedef struct grains_analyze_summary {
    int have_fit;               /* one stretched exponential fitted to the whole histogram */
    double sigma_x, kurtosis_x, alpha, alpha_err;
    int one_exponent_enough;
    int have_two;               /* two-regime fit */
    double alpha_1, alpha_1_err, alpha_2, alpha_2_err, v_c, v_c_err;
    int second_crossover;       /* three regimes resolved and the exponent rising again */
    double v_c2, alpha_3, alpha_3_err;
    int have_cluster;
    char cluster_class[32];
    double largest_fraction, dense_fraction;
    /* the kinetic energy's drift in the measurement: the mean of the first tenth of its
     * time series over that of the last (or its inverse, whichever is above 1; NaN: fewer
     * than 20 points): above GRAINS_ANALYZE_MIXING_RATIO the raw histogram mixes
     * temperatures (a cooling gas) and its shape is not a distribution of the gas;
     * analysis.json's "temperature_mixing" says so, and "scaled" is the distribution of
     * c = v / sqrt(T(t)) */
    double energy_ratio;
} grains_analyze_summary;
#define GRAINS_ANALYZE_MIXING_RATIO 1.5

/* Analyse dir (opt NULL: the defaults). summary may be NULL. Returns 0; 2 for
 * bad input (nothing written); 1 for a failure while writing (nothing of this
 * analysis left behind). err gets one line naming the file and the cause. */
int grains_analyze_dir(const char *dir, const grains_analyze_options *opt, grains_analyze_summary *summary,
                       char *err, size_t errlen);

#endif
