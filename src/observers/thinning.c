#include "grains/thinning.h"
#include "grains/checkpoint.h"

void grains_thinning_init(grains_thinning *t, size_t cap)
{
    t->len = 0;
    t->cap = cap < 2 ? 2 : cap;
    t->stride = 1;
    t->seen = 0;
}

long grains_thinning_slot(grains_thinning *t, int *halve)
{
    *halve = 0;
    if (t->seen++ % t->stride) return -1;
    if (t->len == t->cap) {
        *halve = 1;
        t->len /= 2;
        t->stride *= 2;
        if ((t->seen - 1) % t->stride) return -1;
    }
    return (long)t->len++;
}

void grains_thinning_halve_doubles(double *column, size_t old_len)
{
    for (size_t k = 0; k < old_len / 2; ++k) column[k] = column[2 * k];
}

void grains_thinning_halve_u64s(uint64_t *column, size_t old_len)
{
    for (size_t k = 0; k < old_len / 2; ++k) column[k] = column[2 * k];
}

int grains_thinning_save(const grains_thinning *t, hid_t file, const char *group)
{
    int rc = 0;
    rc |= grains_ckpt_put_u64(file, group, "len", (uint64_t)t->len);
    rc |= grains_ckpt_put_u64(file, group, "stride", t->stride);
    rc |= grains_ckpt_put_u64(file, group, "seen", t->seen);
    return rc ? -1 : 0;
}

int grains_thinning_load(grains_thinning *t, hid_t file, const char *group)
{
    uint64_t len, stride, seen;
    if (grains_ckpt_get_u64(file, group, "len", &len) || grains_ckpt_get_u64(file, group, "stride", &stride) ||
        grains_ckpt_get_u64(file, group, "seen", &seen) || len > t->cap || stride < 1)
        return -1;
    t->len = (size_t)len;
    t->stride = stride;
    t->seen = seen;
    return 0;
}
