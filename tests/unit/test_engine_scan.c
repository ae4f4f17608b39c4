/* The neighbour scan's forms give the same trajectory to the bit: the fast scans
 * (sim->scan_fast: blocks and crossing rows that need no periodic wrap gathered without
 * image shifts) against the reference scans, and the four-lane AVX2 kernel and the
 * eight-lane AVX-512 kernel (chosen at init on machines that have them) against the
 * simple scalar one, event by event and in the final state, in both boxes, elastic and
 * inelastic, dilute and dense, with crowded cells (overflow lists) and with a
 * heating-step horizon; and the AVX-512 kernel against the scalar one call by call for
 * every candidate count from 1 to 40 (its masked last group), symmetric or not.
 * And the prediction of all disks at once, each pair tested once (half the neighbour
 * cells), against a full scan of every disk in turn: the same predictions to the bit. */
#include "test_support.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "grains/sim.h"

#include "../../src/engine/neighbour.h" /* grains_engine_predict_local, for the call-by-call comparison */
#include "../../src/engine/scan.h"      /* the kernels, for the call-by-call comparison */

/* what the second simulation changes: the scalar kernel, or the reference scans
 * (sim->scan_fast = 0: every block wrapped and gathered with its shifts) */
enum { OTHER_SCALAR, OTHER_REFERENCE_SCANS, OTHER_BUCKETED_CALENDAR, AVX512_AGAINST_SCALAR, ONE_PASS_AGAINST_SCALAR,
       OTHER_TREE_CALENDAR, OTHER_SCALAR_BLOCKS, OTHER_LOCAL_BRANCHING, OTHER_WRAP_REFERENCE,
       WRAP_REFERENCE_SCALAR };

static void compare_with(grains_box_kind box, int32_t n, double phi, double eta, double occupancy,
                         double horizon, uint64_t seed, int other)
{
    grains_sim_config cfg = {.n = n, .phi = phi, .eta = eta, .box = box,
                             .size = box == GRAINS_BOX_PERIODIC ? 2.0 : 1.0, .tc = 1e-6,
                             .init_temperature = 1.0, .sample_dt = 0.0, .seed = seed,
                             .cell_occupancy = occupancy};
    grains_sim fast, simple;
    char err[512];
    assert_int_equal(grains_sim_init(&fast, &cfg, err, sizeof err), 0);
    const int kernels = other == OTHER_SCALAR || other == AVX512_AGAINST_SCALAR || other == ONE_PASS_AGAINST_SCALAR;
    if ((kernels && !fast.scan_avx2) || (other == AVX512_AGAINST_SCALAR && !grains_scan_avx512_available())) {
        grains_sim_free(&fast);
        skip(); /* this machine has no AVX2 (AVX-512): that form does not run here */
    }
    assert_int_equal(grains_sim_init(&simple, &cfg, err, sizeof err), 0);
    assert_int_equal(fast.scan_fast, 1);
    /* OTHER_SCALAR: the default kernel (four lanes, two passes) */
    assert_int_equal(fast.scan_two_pass, 1);
    assert_int_equal(fast.scan_avx512, 0);
    if (other == AVX512_AGAINST_SCALAR) fast.scan_avx512 = 1;
    if (other == ONE_PASS_AGAINST_SCALAR) fast.scan_two_pass = 0;
    if (kernels) {
        simple.scan_avx2 = simple.scan_avx512 = 0;
        /* the first predictions too by the kernel under test (init used the machine's) */
        grains_sim_repredict_all(&fast);
        grains_sim_repredict_all(&simple);
    }
    else if (other == OTHER_REFERENCE_SCANS) simple.scan_fast = 0;
    else if (other == OTHER_WRAP_REFERENCE || other == WRAP_REFERENCE_SCALAR) {
        /* the wrapped scans through wrap_cell, gather_cell and scan_finish, the reference
         * (the scans that need no wrap the same fast ones in both) */
        assert_int_equal(fast.scan_wrap_fast, 1);
        simple.scan_wrap_fast = 0;
        if (other == WRAP_REFERENCE_SCALAR) fast.scan_avx2 = simple.scan_avx2 = 0; /* both kernels scalar */
        grains_sim_repredict_all(&fast);
        grains_sim_repredict_all(&simple);
    }
    else if (other == OTHER_LOCAL_BRANCHING) {
        /* the branching prediction of the cell crossings, the reference */
        assert_int_equal(fast.local_branch_free, 1);
        simple.local_branch_free = 0;
        grains_sim_repredict_all(&fast);
        grains_sim_repredict_all(&simple);
    } else if (other == OTHER_SCALAR_BLOCKS) {
        /* the blocked calendar's scalar scans instead of its four-lane ones */
        assert_int_equal(fast.calendar.use_blocks, 1);
        if (!fast.calendar.blocks_avx2) {
            grains_sim_free(&fast);
            grains_sim_free(&simple);
            skip(); /* no AVX2: both would run the scalar scans */
        }
        simple.calendar.blocks_avx2 = 0;
    } else {
        /* the bucketed calendar or the tournament tree instead of the blocked calendar
         * of small systems */
        assert_int_equal(fast.calendar.use_blocks, 1);
        grains_calendar_free(&simple.calendar);
        assert_int_equal(grains_calendar_init_kind(&simple.calendar, n,
                                                   other == OTHER_TREE_CALENDAR ? GRAINS_CALENDAR_TREE
                                                                                : GRAINS_CALENDAR_BUCKETS),
                         0);
        memcpy(simple.calendar.key, fast.calendar.key, (size_t)n * sizeof *fast.calendar.key);
        grains_calendar_rebuild(&simple.calendar);
    }
    if (horizon < INFINITY) {
        /* predictions cut at a horizon, as under a heating step every dt */
        fast.horizon = simple.horizon = horizon;
        grains_sim_repredict_all(&fast);
        grains_sim_repredict_all(&simple);
    }
    for (int k = 0; k < 30000; ++k) {
        int32_t fi, fj, si, sj;
        grains_status a = grains_sim_step_physical(&fast, &fi, &fj);
        grains_status b = grains_sim_step_physical(&simple, &si, &sj);
        assert_int_equal(a, b);
        if (fi != si || fj != sj || fast.time != simple.time)
            fail_msg("event %d differs: default (%d,%d) at %.17g, %s (%d,%d) at %.17g", k, fi, fj, fast.time,
                     kernels ? "scalar" : other == OTHER_REFERENCE_SCANS ? "reference scans"
                     : other == OTHER_TREE_CALENDAR ? "tournament tree"
                     : other == OTHER_SCALAR_BLOCKS ? "scalar blocks"
                     : other == OTHER_LOCAL_BRANCHING ? "branching crossings"
                     : other == OTHER_WRAP_REFERENCE || other == WRAP_REFERENCE_SCALAR ? "reference wrapped scans"
                     : "bucketed calendar",
                     si, sj, simple.time);
        if (fi < 0) break; /* nothing left before the horizon */
    }
    assert_true(fast.collisions > 1000 || horizon < INFINITY);
    assert_int_equal(fast.events, simple.events);
    assert_int_equal(fast.cell_crossings, simple.cell_crossings);
    assert_memory_equal(fast.p, simple.p, (size_t)n * sizeof *fast.p);
    assert_int_equal(fast.overlaps, 0);
    grains_sim_free(&fast);
    grains_sim_free(&simple);
}

static void compare_forms(grains_box_kind box, int32_t n, double phi, double eta, double occupancy,
                          double horizon, uint64_t seed)
{
    compare_with(box, n, phi, eta, occupancy, horizon, seed, OTHER_SCALAR);
}

/* the fast scans (blocks and crossing rows that need no wrap gathered without shifts)
 * against the reference scans: the same events, times and final state to the bit */
static void compare_scans(grains_box_kind box, int32_t n, double phi, double eta, double occupancy,
                          double horizon, uint64_t seed)
{
    compare_with(box, n, phi, eta, occupancy, horizon, seed, OTHER_REFERENCE_SCANS);
}

/* the blocked calendar of small systems (n <= GRAINS_CALENDAR_TREE_MAX) against the
 * bucketed calendar, the tournament tree and its own scalar form: the same (key, index)
 * order, so the same events to the bit */
static void calendar_kinds_periodic(void **state) { (void)state; compare_with(GRAINS_BOX_PERIODIC, 350, 0.05, 0.5, 0.0, INFINITY, 31, OTHER_BUCKETED_CALENDAR); }
static void calendar_kinds_circle(void **state) { (void)state; compare_with(GRAINS_BOX_CIRCLE, 350, 0.1, 0.6, 0.0, INFINITY, 32, OTHER_BUCKETED_CALENDAR); }
static void calendar_kinds_horizon(void **state) { (void)state; compare_with(GRAINS_BOX_PERIODIC, 500, 0.1, 0.9, 0.3, 0.05, 33, OTHER_BUCKETED_CALENDAR); }
static void calendar_tree_periodic(void **state) { (void)state; compare_with(GRAINS_BOX_PERIODIC, 350, 0.05, 0.5, 0.0, INFINITY, 34, OTHER_TREE_CALENDAR); }
static void calendar_tree_crowded_circle(void **state) { (void)state; compare_with(GRAINS_BOX_CIRCLE, 350, 0.2, 0.8, 7.0, INFINITY, 35, OTHER_TREE_CALENDAR); }
static void calendar_tree_horizon(void **state) { (void)state; compare_with(GRAINS_BOX_PERIODIC, 512, 0.1, 0.9, 0.3, 0.05, 36, OTHER_TREE_CALENDAR); }
static void calendar_tree_small(void **state) { (void)state; compare_with(GRAINS_BOX_PERIODIC, 40, 0.3, 1.0, 0.0, INFINITY, 37, OTHER_TREE_CALENDAR); }
/* the cell crossings predicted without branches on the velocity's signs against the
 * branching form: the same events to the bit (the circle box: cells at the grid's edge) */
static void local_branch_free_periodic(void **state) { (void)state; compare_with(GRAINS_BOX_PERIODIC, 350, 0.1, 0.7, 0.0, INFINITY, 41, OTHER_LOCAL_BRANCHING); }
static void local_branch_free_circle(void **state) { (void)state; compare_with(GRAINS_BOX_CIRCLE, 800, 0.1, 0.8, 0.0, INFINITY, 42, OTHER_LOCAL_BRANCHING); }
static void local_branch_free_crowded(void **state) { (void)state; compare_with(GRAINS_BOX_CIRCLE, 1000, 0.2, 0.8, 7.0, INFINITY, 43, OTHER_LOCAL_BRANCHING); }

/* Call by call: the crossing of disks placed anywhere in their cell (on its walls too)
 * with velocities of either sign, zero (+0.0 and -0.0), tiny (times that overflow to
 * +inf) and ties between the axes, in every cell of a circle box's grid (edges without
 * an outer neighbour) and of a periodic one: the same time (bits) and kind. */
static void local_branch_free_calls(void **state)
{
    (void)state;
    const grains_box_kind boxes[2] = {GRAINS_BOX_CIRCLE, GRAINS_BOX_PERIODIC};
    for (int bx = 0; bx < 2; ++bx) {
        grains_sim_config cfg = {.n = 200, .phi = 0.05, .eta = 1.0, .box = boxes[bx],
                                 .size = boxes[bx] == GRAINS_BOX_PERIODIC ? 2.0 : 1.0, .init_temperature = 1.0,
                                 .sample_dt = 0.0, .seed = 44, .cell_occupancy = 0.0};
        grains_sim sim;
        char err[512];
        assert_int_equal(grains_sim_init(&sim, &cfg, err, sizeof err), 0);
        const int32_t m = sim.cells_per_side;
        assert_true(m > 2);
        const double speeds[] = {1.0, -1.0, 0.0, -0.0, 1e-310, -1e-310, 0.37, -2.5};
        const int ns = (int)(sizeof speeds / sizeof *speeds);
        uint64_t u = 12345;
        int tested = 0;
        for (int32_t c = 0; c < m * m; ++c)
            for (int k = 0; k < 40; ++k) {
                int32_t cx = c % m, cy = c / m;
                grains_particle *p = &sim.p[0];
                u = u * 6364136223846793005u + 1442695040888963407u;
                double fx = (double)(u >> 11) * 0x1p-53, fy = (double)((u >> 3) & 0xffff) / 65535.0;
                if (k % 5 == 0) fx = 0.0; /* on the lower wall */
                if (k % 7 == 0) fy = 1.0; /* on the upper wall */
                p->x = sim.cell_origin + (cx + fx) * sim.cell_width;
                p->y = sim.cell_origin + (cy + fy) * sim.cell_width;
                p->t = sim.time;
                p->vx = speeds[(u >> 20) % ns] * (k % 3 ? 1.0 : 0.5);
                p->vy = k % 11 == 0 ? p->vx : speeds[(u >> 30) % ns];
                if (k % 13 == 0) { p->x = sim.cell_origin + (cx + 0.5) * sim.cell_width; p->y = sim.cell_origin + (cy + 0.5) * sim.cell_width; p->vy = p->vx; } /* a tie */
                sim.local_branch_free = 1;
                grains_engine_predict_local(&sim, 0, cx, cy);
                double t1 = sim.loc[0].local_time;
                int k1 = sim.loc[0].local_kind;
                sim.local_branch_free = 0;
                grains_engine_predict_local(&sim, 0, cx, cy);
                if (memcmp(&t1, &sim.loc[0].local_time, sizeof t1) != 0 || k1 != sim.loc[0].local_kind)
                    fail_msg("cell (%d,%d) v (%g,%g): branch-free %.17g kind %d, branching %.17g kind %d", cx, cy,
                             p->vx, p->vy, t1, k1, sim.loc[0].local_time, sim.loc[0].local_kind);
                ++tested;
            }
        assert_true(tested > 1000);
        grains_sim_free(&sim);
    }
}

static void calendar_blocks_scalar(void **state) { (void)state; compare_with(GRAINS_BOX_PERIODIC, 350, 0.1, 0.7, 0.0, INFINITY, 38, OTHER_SCALAR_BLOCKS); }

static void fast_scans_periodic(void **state) { (void)state; compare_scans(GRAINS_BOX_PERIODIC, 3000, 0.05, 1.0, 0.0, INFINITY, 21); }
static void fast_scans_dense_inelastic(void **state) { (void)state; compare_scans(GRAINS_BOX_PERIODIC, 1000, 0.4, 0.7, 0.0, INFINITY, 22); }
static void fast_scans_circle(void **state) { (void)state; compare_scans(GRAINS_BOX_CIRCLE, 800, 0.1, 0.8, 0.0, INFINITY, 23); }
static void fast_scans_crowded(void **state) { (void)state; compare_scans(GRAINS_BOX_PERIODIC, 1000, 0.2, 0.9, 7.0, INFINITY, 24); }
/* the circle box's inner blocks with ~7 disks a cell (the dense centre of a wall-heated
 * gas): the overflow disks through the kernel after the slots */
static void fast_scans_crowded_circle(void **state) { (void)state; compare_scans(GRAINS_BOX_CIRCLE, 1000, 0.2, 0.8, 7.0, INFINITY, 27); }
static void fast_scans_horizon(void **state) { (void)state; compare_scans(GRAINS_BOX_PERIODIC, 1000, 0.1, 0.9, 0.3, 0.05, 25); }
/* the wrapped scans' gather (columns, rows and shifts found once, the overflow disks in
 * the slots' buffer) against wrap_cell + gather_cell + scan_finish: the same events to
 * the bit; a clustered two-point-like state (eta 0.4), crowded cells (overflow lists
 * longer than the buffer's spare room at occupancy 30), a horizon, a box of 4 cells a
 * side, and the scalar kernel */
static void wrap_scans_periodic(void **state) { (void)state; compare_with(GRAINS_BOX_PERIODIC, 350, 0.1, 0.4, 0.0, INFINITY, 51, OTHER_WRAP_REFERENCE); }
static void wrap_scans_dense(void **state) { (void)state; compare_with(GRAINS_BOX_PERIODIC, 1000, 0.4, 0.7, 0.0, INFINITY, 52, OTHER_WRAP_REFERENCE); }
static void wrap_scans_crowded(void **state) { (void)state; compare_with(GRAINS_BOX_PERIODIC, 1000, 0.2, 0.9, 7.0, INFINITY, 53, OTHER_WRAP_REFERENCE); }
static void wrap_scans_very_crowded(void **state) { (void)state; compare_with(GRAINS_BOX_PERIODIC, 600, 0.3, 0.9, 30.0, INFINITY, 54, OTHER_WRAP_REFERENCE); }
static void wrap_scans_horizon(void **state) { (void)state; compare_with(GRAINS_BOX_PERIODIC, 500, 0.1, 0.9, 0.3, 0.05, 55, OTHER_WRAP_REFERENCE); }
static void wrap_scans_small_box(void **state) { (void)state; compare_with(GRAINS_BOX_PERIODIC, 40, 0.3, 1.0, 0.0, INFINITY, 56, OTHER_WRAP_REFERENCE); }
static void wrap_scans_scalar(void **state) { (void)state; compare_with(GRAINS_BOX_PERIODIC, 1000, 0.2, 0.9, 7.0, INFINITY, 57, WRAP_REFERENCE_SCALAR); }
static void fast_scans_small_box(void **state) { (void)state; compare_scans(GRAINS_BOX_PERIODIC, 40, 0.3, 1.0, 0.0, INFINITY, 26); }

static void periodic_dilute(void **state) { (void)state; compare_forms(GRAINS_BOX_PERIODIC, 2000, 0.05, 1.0, 0.0, INFINITY, 1); }
static void periodic_dense_inelastic(void **state) { (void)state; compare_forms(GRAINS_BOX_PERIODIC, 1000, 0.4, 0.7, 0.0, INFINITY, 2); }
static void circle_inelastic(void **state) { (void)state; compare_forms(GRAINS_BOX_CIRCLE, 800, 0.1, 0.8, 0.0, INFINITY, 3); }
static void crowded_cells(void **state) { (void)state; compare_forms(GRAINS_BOX_PERIODIC, 1000, 0.2, 0.9, 7.0, INFINITY, 4); }
static void crowded_cells_circle(void **state) { (void)state; compare_forms(GRAINS_BOX_CIRCLE, 1000, 0.2, 0.8, 7.0, INFINITY, 6); }
static void with_horizon(void **state) { (void)state; compare_forms(GRAINS_BOX_PERIODIC, 1000, 0.1, 0.9, 0.3, 0.05, 5); }

/* the one-pass four-lane kernel (session 5's, sim->scan_two_pass = 0) against the scalar one */
static void compare_one_pass(grains_box_kind box, int32_t n, double phi, double eta, double occupancy, double horizon,
                             uint64_t seed)
{
    compare_with(box, n, phi, eta, occupancy, horizon, seed, ONE_PASS_AGAINST_SCALAR);
}
static void one_pass_periodic(void **state) { (void)state; compare_one_pass(GRAINS_BOX_PERIODIC, 2000, 0.05, 1.0, 0.0, INFINITY, 51); }
static void one_pass_crowded_circle(void **state) { (void)state; compare_one_pass(GRAINS_BOX_CIRCLE, 1000, 0.2, 0.8, 7.0, INFINITY, 52); }
static void one_pass_horizon(void **state) { (void)state; compare_one_pass(GRAINS_BOX_PERIODIC, 1000, 0.1, 0.9, 0.3, 0.05, 53); }

/* the eight-lane kernel against the scalar one, whole runs */
static void compare_avx512(grains_box_kind box, int32_t n, double phi, double eta, double occupancy, double horizon,
                           uint64_t seed)
{
    compare_with(box, n, phi, eta, occupancy, horizon, seed, AVX512_AGAINST_SCALAR);
}
static void avx512_periodic(void **state) { (void)state; compare_avx512(GRAINS_BOX_PERIODIC, 2000, 0.05, 1.0, 0.0, INFINITY, 41); }
static void avx512_dense_inelastic(void **state) { (void)state; compare_avx512(GRAINS_BOX_PERIODIC, 1000, 0.4, 0.7, 0.0, INFINITY, 42); }
static void avx512_circle(void **state) { (void)state; compare_avx512(GRAINS_BOX_CIRCLE, 800, 0.1, 0.8, 0.0, INFINITY, 43); }
static void avx512_crowded(void **state) { (void)state; compare_avx512(GRAINS_BOX_PERIODIC, 1000, 0.2, 0.9, 7.0, INFINITY, 44); }
static void avx512_crowded_circle(void **state) { (void)state; compare_avx512(GRAINS_BOX_CIRCLE, 1000, 0.2, 0.8, 7.0, INFINITY, 45); }
static void avx512_horizon(void **state) { (void)state; compare_avx512(GRAINS_BOX_PERIODIC, 1000, 0.1, 0.9, 0.3, 0.05, 46); }

/* One call of a kernel and of the scalar one on the same candidates: cand[0 .. nc-1]
 * are the 40 disks nearest to disk i (minimum images, so many pairs meet), for nc =
 * 1 ... 40 (the four-lane kernels: padded with a itself to a multiple of 4, as the
 * callers do). Not symmetric: the same best time, partner and count, to the bit.
 * Symmetric: the same writes to every candidate (the particle arrays byte for byte).
 * With and without an excluded partner (one that meets) and a horizon. */
typedef void kernel_fn(grains_sim *, pair_scan *, const int32_t *, const double *, const double *, int);

static void kernel_counts(kernel_fn *kernel, int lanes_padded)
{
    enum { NC = 40 };
    const int32_t n = 600;
    grains_sim_config cfg = {.n = n, .phi = 0.3, .eta = 0.9, .box = GRAINS_BOX_PERIODIC, .size = 2.0,
                             .init_temperature = 1.0, .sample_dt = 0.0, .seed = 47, .cell_occupancy = 0.0};
    grains_sim sim;
    char err[512];
    assert_int_equal(grains_sim_init(&sim, &cfg, err, sizeof err), 0);
    grains_sim_advance(&sim, (uint64_t)n * 2, INFINITY); /* clocks differ: lazy positions */
    const size_t bytes = (size_t)n * sizeof *sim.p;
    grains_particle *saved = malloc(bytes), *after_scalar = malloc(bytes);
    assert_non_null(saved);
    assert_non_null(after_scalar);
    memcpy(saved, sim.p, bytes);
    const double L = sim.size;
    int found = 0, compared = 0, symmetric_writes = 0;
    for (int32_t i = 0; i < n; i += 7) {
        grains_vec2 pi = grains_sim_position(&sim, i);
        /* the NC nearest disks by minimum image (insertion into a sorted list), with the
         * image shift the kernel adds to (a - b) */
        int32_t cand[NC + 4];
        double dist[NC], csx[NC + 4], csy[NC + 4];
        int have = 0;
        for (int32_t j = 0; j < n; ++j) {
            if (j == i) continue;
            grains_vec2 pj = grains_sim_position(&sim, j);
            double dx = pi.x - pj.x, dy = pi.y - pj.y;
            double sx = dx > 0.5 * L ? -L : dx < -0.5 * L ? L : 0.0, sy = dy > 0.5 * L ? -L : dy < -0.5 * L ? L : 0.0;
            double r2 = (dx + sx) * (dx + sx) + (dy + sy) * (dy + sy);
            int at = have < NC ? have++ : NC;
            while (at > 0 && dist[at - 1] > r2) {
                if (at < NC) { dist[at] = dist[at - 1]; cand[at] = cand[at - 1]; csx[at] = csx[at - 1]; csy[at] = csy[at - 1]; }
                --at;
            }
            if (at < NC) { dist[at] = r2; cand[at] = j; csx[at] = sx; csy[at] = sy; }
        }
        cand[i % NC] = i; /* a itself among them, as the callers' padding */
        double csx_all[NC + 4], csy_all[NC + 4];
        memcpy(csx_all, csx, sizeof csx);
        memcpy(csy_all, csy, sizeof csy);
        for (int variant = 0; variant < 4; ++variant) {
            const int symmetric = variant & 1, limited = variant & 2;
            const grains_particle *a = &sim.p[i];
            const double dta = sim.time - a->t;
            pair_scan ps0 = {.ax = a->x + a->vx * dta, .ay = a->y + a->vy * dta, .avx = a->vx, .avy = a->vy,
                             .now = sim.time, .horizon = limited ? sim.time + 0.002 : INFINITY, .s = sim.diameter,
                             .i = i, .exclude = limited ? cand[(i + 3) % NC] : -1, .symmetric = symmetric,
                             .acount = a->count, .best = INFINITY, .best_j = -1, .best_count = 0};
            for (int nc = 1; nc <= NC; ++nc) {
                pair_scan ps_scalar = ps0, ps_fast = ps0;
                memcpy(sim.p, saved, bytes);
                scan_candidates_scalar(&sim, &ps_scalar, cand, csx, csy, nc);
                memcpy(after_scalar, sim.p, bytes);
                memcpy(sim.p, saved, bytes);
                int padded = nc;
                int32_t kept[4];
                if (lanes_padded)
                    for (; padded & 3; ++padded) {
                        kept[padded - nc] = cand[padded];
                        cand[padded] = i;
                        csx[padded] = csy[padded] = 0.0;
                    }
                kernel(&sim, &ps_fast, cand, csx, csy, padded);
                for (int q = nc; q < padded; ++q) { /* the nearest-disk list back */
                    cand[q] = kept[q - nc];
                    csx[q] = csx_all[q];
                    csy[q] = csy_all[q];
                }
                if (ps_scalar.best_j != ps_fast.best_j || memcmp(&ps_scalar.best, &ps_fast.best, sizeof(double)) ||
                    ps_scalar.best_count != ps_fast.best_count)
                    fail_msg("disk %d, %d candidates, variant %d: scalar (%d at %.17g), kernel (%d at %.17g)", i, nc,
                             variant, ps_scalar.best_j, ps_scalar.best, ps_fast.best_j, ps_fast.best);
                assert_memory_equal(after_scalar, sim.p, bytes);
                symmetric_writes += symmetric && memcmp(after_scalar, saved, bytes) != 0;
                found += ps_scalar.best_j >= 0;
                ++compared;
            }
        }
    }
    memcpy(sim.p, saved, bytes);
    /* the comparisons are not between empty results */
    assert_true(found > compared / 4);
    assert_true(symmetric_writes > compared / 8);
    free(saved);
    free(after_scalar);
    grains_sim_free(&sim);
}

static void avx512_kernel_counts(void **state)
{
    (void)state;
    if (!grains_scan_avx512_available()) skip(); /* no AVX-512 on this machine */
    kernel_counts(scan_candidates_avx512, 0);
}

static void two_pass_kernel_counts(void **state)
{
    (void)state;
    if (!grains_scan_avx2_available()) skip(); /* no AVX2 on this machine */
    kernel_counts(scan_candidates_avx2_two_pass, 1);
}

static void compare_repredictions(grains_box_kind box, int32_t n, double phi, double occupancy, double horizon,
                                  uint64_t seed, int scalar)
{
    grains_sim_config cfg = {.n = n, .phi = phi, .eta = 0.9, .box = box,
                             .size = box == GRAINS_BOX_PERIODIC ? 2.0 : 1.0,
                             .init_temperature = 1.0, .sample_dt = 0.0, .seed = seed,
                             .cell_occupancy = occupancy};
    grains_sim half, full;
    char err[512];
    assert_int_equal(grains_sim_init(&half, &cfg, err, sizeof err), 0);
    assert_int_equal(grains_sim_init(&full, &cfg, err, sizeof err), 0);
    if (scalar) half.scan_avx2 = full.scan_avx2 = 0;
    /* move on so that clocks differ (lazy positions) and cells have been crossed */
    grains_sim_advance(&half, (uint64_t)n * 3, INFINITY);
    grains_sim_advance(&full, (uint64_t)n * 3, INFINITY);
    half.horizon = full.horizon = half.time + horizon;
    grains_sim_repredict_all(&half);
    grains_sim_repredict_all_full(&full);
    int32_t predicted = 0;
    for (int32_t i = 0; i < n; ++i) {
        if (half.p[i].pair_time != full.p[i].pair_time || half.p[i].partner != full.p[i].partner)
            fail_msg("disk %d: half scan (%d at %.17g), full scan (%d at %.17g)", i, half.p[i].partner,
                     half.p[i].pair_time, full.p[i].partner, full.p[i].pair_time);
        if (half.p[i].partner >= 0) {
            assert_int_equal(half.p[i].partner_count, full.p[i].partner_count);
            ++predicted;
        }
        assert_true(half.calendar.key[i] == full.calendar.key[i]);
    }
    assert_true(predicted > n / 10); /* the comparison is not between empty predictions */
    grains_sim_free(&half);
    grains_sim_free(&full);
}

static void repredict_periodic(void **state) { (void)state; compare_repredictions(GRAINS_BOX_PERIODIC, 3000, 0.05, 0.0, INFINITY, 7, 0); }
static void repredict_dense_scalar(void **state) { (void)state; compare_repredictions(GRAINS_BOX_PERIODIC, 1000, 0.4, 0.0, INFINITY, 8, 1); }
static void repredict_circle(void **state) { (void)state; compare_repredictions(GRAINS_BOX_CIRCLE, 1000, 0.2, 0.0, INFINITY, 9, 0); }
static void repredict_crowded(void **state) { (void)state; compare_repredictions(GRAINS_BOX_PERIODIC, 1000, 0.2, 9.0, INFINITY, 10, 0); }
static void repredict_small_box(void **state) { (void)state; compare_repredictions(GRAINS_BOX_PERIODIC, 40, 0.3, 0.0, INFINITY, 11, 0); }
/* sparse cells (occupancy 0.3, the heating drivers' default): scan_half_sparse */
static void repredict_sparse_periodic(void **state) { (void)state; compare_repredictions(GRAINS_BOX_PERIODIC, 2000, 0.05, 0.3, INFINITY, 13, 0); }
static void repredict_sparse_circle(void **state) { (void)state; compare_repredictions(GRAINS_BOX_CIRCLE, 1000, 0.1, 0.3, INFINITY, 14, 0); }
static void repredict_horizon(void **state) { (void)state; compare_repredictions(GRAINS_BOX_PERIODIC, 2000, 0.1, 0.3, 0.2, 12, 0); }

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(periodic_dilute),
        cmocka_unit_test(periodic_dense_inelastic),
        cmocka_unit_test(circle_inelastic),
        cmocka_unit_test(crowded_cells),
        cmocka_unit_test(crowded_cells_circle),
        cmocka_unit_test(with_horizon),
        cmocka_unit_test(avx512_periodic),
        cmocka_unit_test(avx512_dense_inelastic),
        cmocka_unit_test(avx512_circle),
        cmocka_unit_test(avx512_crowded),
        cmocka_unit_test(avx512_crowded_circle),
        cmocka_unit_test(avx512_horizon),
        cmocka_unit_test(avx512_kernel_counts),
        cmocka_unit_test(two_pass_kernel_counts),
        cmocka_unit_test(one_pass_periodic),
        cmocka_unit_test(one_pass_crowded_circle),
        cmocka_unit_test(one_pass_horizon),
        cmocka_unit_test(fast_scans_periodic),
        cmocka_unit_test(fast_scans_dense_inelastic),
        cmocka_unit_test(fast_scans_circle),
        cmocka_unit_test(fast_scans_crowded),
        cmocka_unit_test(fast_scans_crowded_circle),
        cmocka_unit_test(fast_scans_horizon),
        cmocka_unit_test(fast_scans_small_box),
        cmocka_unit_test(wrap_scans_periodic),
        cmocka_unit_test(wrap_scans_dense),
        cmocka_unit_test(wrap_scans_crowded),
        cmocka_unit_test(wrap_scans_very_crowded),
        cmocka_unit_test(wrap_scans_horizon),
        cmocka_unit_test(wrap_scans_small_box),
        cmocka_unit_test(wrap_scans_scalar),
        cmocka_unit_test(calendar_kinds_periodic),
        cmocka_unit_test(calendar_kinds_circle),
        cmocka_unit_test(calendar_kinds_horizon),
        cmocka_unit_test(calendar_tree_periodic),
        cmocka_unit_test(calendar_tree_crowded_circle),
        cmocka_unit_test(calendar_tree_horizon),
        cmocka_unit_test(calendar_tree_small),
        cmocka_unit_test(calendar_blocks_scalar),
        cmocka_unit_test(local_branch_free_periodic),
        cmocka_unit_test(local_branch_free_circle),
        cmocka_unit_test(local_branch_free_crowded),
        cmocka_unit_test(local_branch_free_calls),
        cmocka_unit_test(repredict_periodic),
        cmocka_unit_test(repredict_sparse_periodic),
        cmocka_unit_test(repredict_sparse_circle),
        cmocka_unit_test(repredict_dense_scalar),
        cmocka_unit_test(repredict_circle),
        cmocka_unit_test(repredict_crowded),
        cmocka_unit_test(repredict_small_box),
        cmocka_unit_test(repredict_horizon),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
