/* A time series kept in bounded memory: when its capacity is reached every other point is
 * dropped and the stride between kept samples doubles, so a run of any length keeps at
 * most cap points, evenly spaced in samples (the time series and rotation observers). */
#ifndef GRAINS_THINNING_H
#define GRAINS_THINNING_H

#include <stddef.h>
#include <stdint.h>

#include <hdf5.h>

typedef struct grains_thinning {
    size_t len, cap;      /* points kept, capacity (>= 2) */
    uint64_t stride, seen; /* samples per kept point, samples offered */
} grains_thinning;

void grains_thinning_init(grains_thinning *t, size_t cap);
/* Offer one sample: the index to store it at, or -1 if it is not kept. *halve is set to 1
 * when the caller must first halve its columns (grains_thinning_halve_*: point k <- 2k). */
long grains_thinning_slot(grains_thinning *t, int *halve);
void grains_thinning_halve_doubles(double *column, size_t old_len);
void grains_thinning_halve_u64s(uint64_t *column, size_t old_len);
/* len, stride and seen under group (checkpoint.h); load refuses len > cap or stride 0 */
int grains_thinning_save(const grains_thinning *t, hid_t file, const char *group);
int grains_thinning_load(grains_thinning *t, hid_t file, const char *group);

#endif
