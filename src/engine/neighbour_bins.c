/* Re-listing (neighbour.c, "Re-listing"): the bins of the build positions and the
 * re-listing of the disks that drifted half the skin. */
#include <math.h>
#include <string.h>

#include "engine_internal.h"
#include "neighbour.h"
#include "scan.h" /* grains_cpu_avx2 */

/* an empty slot's position: its distance to any position is +inf, never listed */
#define NBR_BIN_EMPTY 1e300

/* The bin of a build position: floor(x mb / L) wrapped into [0, mb) (for x in
 * [-L, 2L), the positions of a periodic box, the truncation of x mb / L + mb; else
 * floor and a remainder). */
static inline int32_t bin_coordinate(double u, int32_t mb)
{
    if (u >= -(double)mb && u < 2.0 * mb) {
        int32_t c = (int32_t)(u + mb) - mb; /* floor(u): u + mb >= 0 */
        c = c < 0 ? c + mb : c;
        return c >= mb ? c - mb : c;
    }
    int32_t c = (int32_t)fmod(floor(u), (double)mb);
    return c < 0 ? c + mb : c;
}

static inline int32_t bin_index(const grains_neighbours *nb, double x, double y)
{
    return bin_coordinate(x * nb->bin_inv, nb->mb) + bin_coordinate(y * nb->bin_inv, nb->mb) * nb->mb;
}

/* Disk i (build position x, y) into a free slot of `bin`; -1 if the bin is full. */
static inline int bin_insert(grains_neighbours *nb, int32_t i, int32_t bin, double x, double y)
{
    const int32_t c = nb->bin_count[bin];
    if (c == NBR_BIN_SLOTS) return -1;
    const size_t k = (size_t)bin * NBR_BIN_SLOTS + (size_t)c;
    nb->bin_id[k] = i;
    nb->bin_x[k] = x;
    nb->bin_y[k] = y;
    nb->bin_count[bin] = c + 1;
    nb->bin_of[i] = bin;
    nb->slot_of[i] = c;
    return 0;
}

/* Disk i out of its bin: the bin's last slot moved into its own, the last made empty. */
static inline void bin_remove(grains_neighbours *nb, int32_t i)
{
    const int32_t bin = nb->bin_of[i], last = --nb->bin_count[bin];
    const size_t k = (size_t)bin * NBR_BIN_SLOTS + (size_t)nb->slot_of[i];
    const size_t kl = (size_t)bin * NBR_BIN_SLOTS + (size_t)last;
    const int32_t moved = nb->bin_id[kl];
    nb->bin_id[k] = moved;
    nb->bin_x[k] = nb->bin_x[kl];
    nb->bin_y[k] = nb->bin_y[kl];
    nb->slot_of[moved] = nb->slot_of[i];
    nb->bin_id[kl] = -1;
    nb->bin_x[kl] = nb->bin_y[kl] = NBR_BIN_EMPTY;
}

/* every disk into the bin of its build position (after a full build); bins_valid = 0
 * if a bin is full (a crowded gas: no re-listing until the next full build) */
void grains_nbr_bins_rebuild(const grains_sim *sim, grains_neighbours *nb)
{
    const size_t bins = (size_t)nb->mb * (size_t)nb->mb;
    for (size_t b = 0; b < bins; ++b) nb->bin_count[b] = 0;
    for (size_t k = 0; k < bins * NBR_BIN_SLOTS; ++k) {
        nb->bin_id[k] = -1;
        nb->bin_x[k] = nb->bin_y[k] = NBR_BIN_EMPTY;
    }
    nb->bins_valid = 0;
    for (int32_t i = 0; i < sim->n; ++i)
        if (bin_insert(nb, i, bin_index(nb, nb->bx[i], nb->by[i]), nb->bx[i], nb->by[i]) != 0) return;
    nb->bins_valid = 1;
}

/* The 3x3 bins around bin b, and whether the differences of the positions in them are
 * their own minimum images (0: an inner bin) or need the image (1). An inner bin's 3x3
 * bins (mb > 6) hold positions less than 3 bin widths < L / 2 apart; a border bin can
 * hold a position whose raw coordinate is off by L (a build position within rounding of
 * the box's edge), but that one lies at the far edge of the border bin, farther than a
 * bin width > reach from every position of an inner bin next to it, and the raw
 * difference is larger still: both say not listed. */
static inline int bins_around(const grains_neighbours *nb, int32_t b, int32_t out[9])
{
    const int32_t mb = nb->mb, row = b / mb, col = b - row * mb;
    if (col > 0 && col + 1 < mb && row > 0 && row + 1 < mb && mb > 6) {
        out[0] = b - mb - 1, out[1] = b - mb, out[2] = b - mb + 1;
        out[3] = b - 1, out[4] = b, out[5] = b + 1;
        out[6] = b + mb - 1, out[7] = b + mb, out[8] = b + mb + 1;
        return 0;
    }
    const int32_t xl = col > 0 ? col - 1 : mb - 1, xh = col + 1 < mb ? col + 1 : 0;
    const int32_t yl = (row > 0 ? row - 1 : mb - 1) * mb, y0 = row * mb, yh = (row + 1 < mb ? row + 1 : 0) * mb;
    out[0] = xl + yl, out[1] = col + yl, out[2] = xh + yl;
    out[3] = xl + y0, out[4] = col + y0, out[5] = xh + y0;
    out[6] = xl + yh, out[7] = col + yh, out[8] = xh + yh;
    return 1;
}

/* The listed disks of a build position (xi, yi): every disk j != i in the bins
 * `around` whose build position is within reach (|d|^2 < reach2, with the minimum image
 * when `wrap`), in the order of the bins and their slots, into out (9 NBR_BIN_SLOTS at
 * most); their number returned. The scalar form; bins_query_avx2 the same, four slots
 * at once. */
int32_t grains_nbr_bins_query_scalar(const grains_neighbours *nb, const int32_t around[9], int wrap, int32_t i,
                                 double xi, double yi, double L, double reach2, int32_t *out)
{
    int32_t found = 0;
    for (int c = 0; c < 9; ++c)
        for (int l = 0; l < NBR_BIN_SLOTS; ++l) {
            const size_t k = (size_t)around[c] * NBR_BIN_SLOTS + (size_t)l;
            double dx = xi - nb->bin_x[k], dy = yi - nb->bin_y[k];
            if (wrap) dx = grains_minimum_image(dx, L), dy = grains_minimum_image(dy, L);
            const int32_t j = nb->bin_id[k];
            if (dx * dx + dy * dy < reach2 && j != i) out[found++] = j;
        }
    return found;
}

int32_t grains_nbr_bins_query(const grains_sim *sim, const grains_neighbours *nb, int32_t i, double reach2,
                                 int32_t *out)
{
    int32_t around[9];
    const int wrap = bins_around(nb, nb->bin_of[i], around);
    const double xi = nb->bx[i], yi = nb->by[i];
    return grains_cpu_avx2() ? grains_nbr_bins_query_avx2(nb, around, wrap, i, xi, yi, sim->size, reach2, out)
                          : grains_nbr_bins_query_scalar(nb, around, wrap, i, xi, yi, sim->size, reach2, out);
}


/* Re-listing (the argument at the top): the disks nb->relist[0 .. k - 1], whose clocks
 * are at sim->time, get their position now as build position, every pair of theirs is
 * dropped, and each is listed against every disk whose build position is within
 * d + skin of its own (each pair once: a pair of two re-listed disks from the later
 * one's side). */
int grains_nbr_relist(grains_sim *sim, grains_neighbours *nb, int32_t k)
{
    const int32_t *S = nb->relist;
    unsigned char *marked = nb->marked;
    const grains_particle *P = sim->p;
    const double L = sim->size, reach = sim->diameter + nb->skin, reach2 = reach * reach;
    double *bx = nb->bx, *by = nb->by;
    const double ahead = NBR_AHEAD * NBR_RELIST * grains_nbr_usable_skin(nb), dt = sim->horizon - sim->time;
    for (int32_t q = 0; q < k; ++q) {
        int32_t i = S[q];
        marked[i] = 1;
        /* b = r + ahead v / |v|, wrapped into [0, L) (so that an inner bin's positions
         * differ by their minimum images); its drift now and at the horizon kept */
        const double vx = P[i].vx, vy = P[i].vy, speed = sqrt(vx * vx + vy * vy);
        const double lead = speed > 0.0 ? ahead / speed : 0.0;
        double x = P[i].x + vx * lead, y = P[i].y + vy * lead;
        x = x >= L ? x - L : x < 0.0 ? x + L : x;
        y = y >= L ? y - L : y < 0.0 ? y + L : y;
        bx[i] = x;
        by[i] = y;
        double ex = grains_minimum_image(P[i].x - x, L), ey = grains_minimum_image(P[i].y - y, L);
        double s0 = ex * ex + ey * ey;
        ex += vx * dt;
        ey += vy * dt;
        double s1 = ex * ex + ey * ey;
        keep_two_largest(sqrt(s0 > s1 ? s0 : s1), &nb->drift1, &nb->drift2);
        const int32_t b = bin_index(nb, x, y);
        if (b != nb->bin_of[i]) {
            bin_remove(nb, i);
            if (bin_insert(nb, i, b, x, y) != 0) { /* full: the caller builds every list */
                nb->bins_valid = 0;
                for (int32_t r = 0; r < k; ++r) marked[S[r]] = 0;
                return -1;
            }
        } else {
            const size_t slot = (size_t)b * NBR_BIN_SLOTS + (size_t)nb->slot_of[i];
            nb->bin_x[slot] = x;
            nb->bin_y[slot] = y;
        }
    }
    /* drop the pairs of the re-listed disks (the others' order kept) */
    int32_t *pi = nb->pi, *pj = nb->pj;
    size_t np = 0;
    const size_t old_np = nb->np;
    for (size_t q = 0; q < old_np; ++q) {
        int32_t i = pi[q], j = pj[q];
        pi[np] = i;
        pj[np] = j;
        np += !(marked[i] | marked[j]);
    }
    int failed = 0;
    for (int32_t q = 0; q < k && !failed; ++q) {
        const int32_t i = S[q];
        int32_t found[9 * NBR_BIN_SLOTS];
        const int32_t nf = grains_nbr_bins_query(sim, nb, i, reach2, found);
        if (np + (size_t)nf > nb->cap && grains_nbr_reserve_pairs(nb, np + (size_t)nf) != 0) {
            failed = 1;
            break;
        }
        pi = nb->pi, pj = nb->pj;
        for (int32_t f = 0; f < nf; ++f) {
            const int32_t j = found[f];
            pi[np] = i;
            pj[np] = j;
            np += !(marked[j] && j < i); /* (a re-listed j < i lists i itself) */
        }
    }
    for (int32_t q = 0; q < k; ++q) marked[S[q]] = 0;
    if (failed) return -1;
    nb->np = np;
    nb->relisted += (uint64_t)k;
    return 0;
}

