/* The tab-separated tables grains writes, named once: the writers
 * (analysis/analyze_dir.c, sweep/aggregate.c) and the readers (reproduce/plot.c,
 * reproduce/runner.c) use these names, so a file or a column cannot be renamed on
 * one side only. The names and column orders are a contract (docs/analysis.md,
 * docs/sweep.md): add columns at the end, never rename.
 *
 * Analysis tables (grains analyze DIR, into DIR/): a header line "# name\tname..."
 * (GRAINS_TABLE_*_HEADER) then one row per bin. Columns are numbered from 1, as
 * gnuplot's `using` counts them. The velocity tables exist for the whole
 * histogram (NAME) and for each ring k that has data (ring<k>_NAME,
 * GRAINS_TABLE_RING_PREFIX). Grains model writes no table; `grains analyze` of a
 * model folder writes the velocity tables. */
#ifndef GRAINS_TABLES_H
#define GRAINS_TABLES_H

/* "ring%d_" + a velocity table's name: the same table for ring k (0 .. GRAINS_RINGS-1) */
#define GRAINS_TABLE_RING_PREFIX "ring%d_"
/* "scaled_" + a velocity table's name: the same table for velocity/scaled_histogram
 * (each sample scaled by its own temperature: a cooling gas's distribution) */
#define GRAINS_TABLE_SCALED_PREFIX "scaled_"
/* "species%d_" and "species%d_scaled_" + a velocity table's name: a mixture's species
 * k = 1, 2 (data.h5 species/<k>/histogram and scaled_histogram) */
#define GRAINS_TABLE_SPECIES_PREFIX "species%d_"
#define GRAINS_TABLE_SPECIES_SCALED_PREFIX "species%d_scaled_"

/* ---- velocity tables ---- */

/* The distribution P(v_x/sigma_x), every bin. */
#define GRAINS_TABLE_PDF "pdf.tsv"
#define GRAINS_TABLE_PDF_HEADER "# v_x\tu=v_x/sigma_x\tcount\tP(max=1)\tP_err\tdensity(u)\tdensity_err"
enum {
    GRAINS_PDF_COL_V = 1,
    GRAINS_PDF_COL_U,
    GRAINS_PDF_COL_COUNT,
    GRAINS_PDF_COL_P,
    GRAINS_PDF_COL_P_ERR,
    GRAINS_PDF_COL_DENSITY,
    GRAINS_PDF_COL_DENSITY_ERR
};

/* The transform y = -ln(-ln P) against x = ln u: the positive side and the folded |v_x|
 * (the one the fits use); usable bins only. */
#define GRAINS_TABLE_TRANSFORM_POSITIVE "transform_positive.tsv"
#define GRAINS_TABLE_TRANSFORM_FOLDED "transform_folded.tsv"
#define GRAINS_TABLE_TRANSFORM_HEADER "# u=v_x/sigma_x\tx=ln(u)\tcount\tP\tP_err\ty=-ln(-ln P)\ty_err"
enum {
    GRAINS_TRANSFORM_COL_U = 1,
    GRAINS_TRANSFORM_COL_X,
    GRAINS_TRANSFORM_COL_COUNT,
    GRAINS_TRANSFORM_COL_P,
    GRAINS_TRANSFORM_COL_P_ERR,
    GRAINS_TRANSFORM_COL_Y,
    GRAINS_TRANSFORM_COL_Y_ERR
};

/* The local exponent alpha(u) = -dy/dx over adaptive windows. */
#define GRAINS_TABLE_LOCAL_EXPONENT "local_exponent.tsv"
#define GRAINS_TABLE_LOCAL_EXPONENT_HEADER \
    "# u\tx=ln(u)\tcount\tbins_merged\ty\ty_err\talpha=-dy/dx\talpha_err\thalf_window"
enum {
    GRAINS_LOCAL_COL_U = 1,
    GRAINS_LOCAL_COL_X,
    GRAINS_LOCAL_COL_COUNT,
    GRAINS_LOCAL_COL_BINS_MERGED,
    GRAINS_LOCAL_COL_Y,
    GRAINS_LOCAL_COL_Y_ERR,
    GRAINS_LOCAL_COL_ALPHA,
    GRAINS_LOCAL_COL_ALPHA_ERR,
    GRAINS_LOCAL_COL_HALF_WINDOW
};

/* The fitted lines over the fit range (200 points; empty when nothing was fitted). */
#define GRAINS_TABLE_FIT "fit.tsv"
#define GRAINS_TABLE_FIT_HEADER "# u\tx=ln(u)\ty_one_exponent\ty_two_regimes"
enum { GRAINS_FIT_COL_U = 1, GRAINS_FIT_COL_X, GRAINS_FIT_COL_Y_ONE, GRAINS_FIT_COL_Y_TWO };

/* ---- space and neighbours ---- */

/* The radial profiles, one row per annulus. */
#define GRAINS_TABLE_PROFILES "profiles.tsv"
#define GRAINS_TABLE_PROFILES_HEADER "# r_lo\tr_hi\tr_mid\tdensity\tdensity_err\tv2\tcount"
enum {
    GRAINS_PROFILES_COL_R_LO = 1,
    GRAINS_PROFILES_COL_R_HI,
    GRAINS_PROFILES_COL_R_MID,
    GRAINS_PROFILES_COL_DENSITY,
    GRAINS_PROFILES_COL_DENSITY_ERR,
    GRAINS_PROFILES_COL_V2,
    GRAINS_PROFILES_COL_COUNT
};

/* The distribution of N_6r (disks within 6 radii). */
#define GRAINS_TABLE_N6R "n6r.tsv"
#define GRAINS_TABLE_N6R_HEADER "# N_6r\tcount\tP\tP_err"
/* rough disks: the scaled spin c_w = w sqrt(I / T_rot(t)), its density and the unit Gaussian */
#define GRAINS_TABLE_ROTATION "rotation_distribution.tsv"
#define GRAINS_TABLE_ROTATION_HEADER "# c_w\tcount\tP\tP_err\tgaussian"
enum { GRAINS_N6R_COL_N6R = 1, GRAINS_N6R_COL_COUNT, GRAINS_N6R_COL_P, GRAINS_N6R_COL_P_ERR };

/* Histograms of the collision observers (free_flight, collision_loss in data.h5): a
 * comment line with the totals, then the column names, then one row per bin. */
#define GRAINS_TABLE_FREE_FLIGHT "free_flight.tsv"
#define GRAINS_TABLE_FREE_FLIGHT_COLUMNS "# t_lo\tt_hi\tt_mid\tcount\tpdf\tpdf_err"
/* The scaled speed c = |v| / sqrt(2 T(t)) (data.h5 velocity/speed_histogram): density P(c)
 * with its counting error (times the square root of the statistical inefficiency), beside
 * the Maxwellian 2 c exp(-c^2) and the first Sonine form 2 c exp(-c^2) (1 + a2 S2(c^2)),
 * S2(x) = x^2/2 - 2 x + 1 (2D), with the a2 of the same values (the table's comment). */
#define GRAINS_TABLE_SPEED "speed.tsv"
#define GRAINS_TABLE_SPEED_COLUMNS "# c_lo\tc_hi\tc_mid\tcount\tP(c)\tP_err\tmaxwell\tsonine"
#define GRAINS_TABLE_COLLISION_LOSS "collision_loss.tsv"
#define GRAINS_TABLE_COLLISION_LOSS_COLUMNS "# dE_lo\tdE_hi\tdE_mid\tcount\tpdf\tpdf_err"
enum { GRAINS_DENSITY_COL_LO = 1, GRAINS_DENSITY_COL_HI, GRAINS_DENSITY_COL_MID, GRAINS_DENSITY_COL_COUNT,
       GRAINS_DENSITY_COL_PDF, GRAINS_DENSITY_COL_PDF_ERR };

/* ---- sweep tables (grains sweep SPEC --out DIR, into DIR/; docs/sweep.md) ----
 * A header line of column names without '#'. results.tsv: one row per finished run,
 * the fixed columns, then the swept parameters, then every number of the run's
 * summary.json and analysis.json. summary.tsv: one row per point, the fixed columns
 * (point, the point's parameters, replicas), then NAME.mean and NAME.sem for each. */
#define GRAINS_TABLE_RESULTS "results.tsv"
#define GRAINS_TABLE_RESULTS_FIXED "id\tpoint\treplica"
#define GRAINS_TABLE_SWEEP_SUMMARY "summary.tsv"
#define GRAINS_TABLE_SWEEP_SUMMARY_POINT "point"
#define GRAINS_TABLE_SWEEP_SUMMARY_REPLICAS "replicas"

#endif
