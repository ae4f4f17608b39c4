/* Small helpers shared by every layer. */
#ifndef GRAINS_UTIL_H
#define GRAINS_UTIL_H

/* Seconds on the monotonic clock (CLOCK_MONOTONIC): for durations only
 * (wall_seconds, rates, progress), never recorded as a time of day. */
double grains_now_seconds(void);

#endif
