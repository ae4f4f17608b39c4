/* Helpers shared by the tests: running the CLI, temporary folders, JSON. */
#ifndef GRAINS_TEST_SUPPORT_H
#define GRAINS_TEST_SUPPORT_H

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <cjson/cJSON.h>

#include "grains/sim.h"

/* The grains executable the CLI tests run: build/grains, or GRAINS_TEST_CLI when set
 * (to run a test against another build, e.g. the one an issue was filed on). */
const char *ts_cli(void);

/* Run `build/grains ARGS` through /bin/sh; stderr is captured into err (may be NULL).
 * Returns the exit status (or -1 if it did not exit normally). */
int ts_run_cli(const char *args, char *err, size_t errlen);

/* A fresh empty directory under $TMPDIR (or /tmp); the path is static storage per call slot. */
const char *ts_tmpdir(const char *tag);

/* Remove a directory tree (rm -rf). */
void ts_rmtree(const char *path);

/* 1 if path exists. */
int ts_exists(const char *path);

/* Parse DIR/NAME as JSON (NULL on failure). */
cJSON *ts_read_json(const char *dir, const char *name);

/* A number field of a JSON object ("a.b" walks into objects); NAN if absent. */
double ts_json_number(const cJSON *obj, const char *path);

/* DIR/summary.json as compact text without its wall-clock fields (wall_seconds,
 * events_per_second, collisions_per_second): what must be identical between two runs
 * with the same seed. Fails the test if there is no summary. malloc'ed. */
char *ts_summary_without_timing(const char *dir);

/* Run the engine in-process (grains_run_execute) with `name=value` assignments
 * (NULL-terminated) over the defaults, into a fresh folder under $TMPDIR named after
 * tag, whose path goes to *dir_out (the caller removes it). Returns its summary.json;
 * any error fails the test. */
cJSON *ts_run_engine(const char *const *sets, const char *tag, const char **dir_out);

/* Run a shell command made by printf(fmt, ...): its exit status, -1 if it did not exit. */
int ts_sh(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* Write text to path (the test fails if it cannot). */
void ts_write_text(const char *path, const char *text);

/* Read a whole file (malloc'ed, NUL-terminated); NULL if it cannot be read. */
char *ts_read_file(const char *path, size_t *len);

/* The O(N^2) brute-force event finder (tests/support/reference.c), the reference the
 * engine is tested against: from the current state, the time of the next collision or
 * wall contact (absolute) and its particles (j = -1: wall). INFINITY if none. */
double ts_reference_next_event(const grains_sim *sim, int32_t *i, int32_t *j);

/* Pairs closer than their contact distance r_i + r_j (1 - 1e-9), every pair tested: O(N^2). */
uint64_t ts_count_overlaps(const grains_sim *sim);

/* One physical event of sim checked against the O(N^2) brute-force finder: the same pair, or disk and wall, at the same time to 1e-9
 * (a failure names event `index`). If the next timed driver event comes first (the
 * reference's time >= sim->next_driver_time), nothing is stepped and 0 is returned, for
 * the caller to carry out the driver event; else 1, with the partners in *fi, *fj
 * (fi < fj; fj < 0 for a wall contact). */
int ts_step_against_reference(grains_sim *sim, int index, int32_t *fi, int32_t *fj);

/* The reference engine (tests/support/reference.c): plain arrays, the O(N^2) event finder
 * and a plain event loop (masses and radii per disk, spins for rough disks, the
 * engine's collision rules); no drive or the uniform drive (uniform =
 * 1: heating steps every dt of amplitude sqrt(h dt), the kicks from the stream "drive" of
 * seed); the circle's wall specular. Initialised from a simulation's state (its lab
 * positions and velocities, radii, eta, tc, box) before it runs. */
typedef struct ts_ref {
    int32_t n;
    grains_box_kind box;
    double size, eta, tc, t;
    double *x, *y, *vx, *vy, *radius, *last_collision, *mass;
    double *w, beta, inertia; /* spins (NULL: smooth disks) */
    int mixture;
    int uniform;
    double amp, dt, *kick;
    uint64_t steps, collisions, wall_contacts;
    double energy_lost, energy_in;
    grains_rng rng;
} ts_ref;
/* An event: its time, and the disks (i < j; j = -1: i's wall contact; i = -1: none). */
typedef struct ts_ref_event {
    double t;
    int32_t i, j;
} ts_ref_event;
int ts_ref_init(ts_ref *r, const grains_sim *sim, int uniform, double h, double dt, uint64_t seed);
void ts_ref_free(ts_ref *r);
/* The next collision or wall contact (the drive's steps before it carried out), or, if
 * none comes before `until`, everyone moved to `until` and i = -1. */
ts_ref_event ts_ref_step(ts_ref *r, double until);
double ts_ref_kinetic_energy(const ts_ref *r);

#endif
