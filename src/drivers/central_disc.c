/* central-disc: uniform's step applied only to the disks within heat_radius of the box
 * centre; the centre-of-mass velocity of all disks is removed (grains_drive_heat_step). */
#include <stdio.h>

#include "drive_internal.h"

static const grains_driver_ops central_ops = {
    .name = "central-disc", .next_time = grains_drive_periodic_next_time, .apply = grains_drive_heat_step,
    .changes_all = 0, .samples_at_events = 1};
/* the reference: every prediction rebuilt at every step */
static const grains_driver_ops central_full_ops = {
    .name = "central-disc", .next_time = grains_drive_periodic_next_time, .apply = grains_drive_heat_step,
    .changes_all = 1, .samples_at_events = 1};

static int central_check(const grains_drive_check *c, char *err, size_t errlen)
{
    if (c->heat_radius > 0.5 * c->size) {
        snprintf(err, errlen, "parameter 'heat_radius': %g is larger than half the box side", c->heat_radius);
        return -1;
    }
    return 0;
}

const grains_drive_desc grains_drive_central_disc_desc = {
    .doc = "uniform applied only inside a disc of radius heat_radius around the centre; centre-of-mass removal of all disks",
    .boxes = GRAINS_BOXES_PERIODIC, .wall = GRAINS_WALL_ELASTIC, .uses_dt = 1, .samples_at_steps = 1,
    .cell_occupancy = 0.3, .kick_scratch = 1, .ops = &central_ops, .ops_full_rebuild = &central_full_ops,
    .check = central_check};
