/* The blocked calendar of small systems (calendar_blocks.c), private to the calendar. */
#ifndef GRAINS_ENGINE_CALENDAR_BLOCKS_H
#define GRAINS_ENGINE_CALENDAR_BLOCKS_H

#include "grains/calendar.h"

/* -1 if out of memory (then grains_calendar_free releases what was taken). */
int grains_calendar_blocks_init(grains_calendar *c, int32_t n);
void grains_calendar_blocks_rebuild(grains_calendar *c);
/* the scalar form (blocks_avx2 = 0) */
void grains_calendar_blocks_update(grains_calendar *c, int32_t i, double key);
/* the four-lane form (blocks_avx2 = 1, only on machines with AVX2) */
void grains_calendar_blocks_update_avx2(grains_calendar *c, int32_t i, double key);
/* grains_calendar_prepare_top_change for the four-lane form */
void grains_calendar_blocks_prepare_avx2(grains_calendar *c);

#endif
