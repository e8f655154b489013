/* petrel_footprint.c -- prints the static memory of the exported autopilot (JSON), and
 * runs one engagement and one step of it at the design's trim: the smallest use of the
 * library. */
#include "petrel_autopilot.h"

#include <stdio.h>

int main(void)
{
    static petrel_controller c; /* the caller owns the state: here, static storage */
    petrel_measurement m;
    petrel_references r;
    double u_now[PETREL_N_CONTROLS], u[PETREL_N_CONTROLS];
    int rc = petrel_init(&c, &PETREL_DESIGN);
    petrel_trim_point(&PETREL_DESIGN, &m, &r, u_now);
    if (rc == PETREL_OK) {
        rc = petrel_start(&c, &m, &r, u_now);
    }
    if (rc == PETREL_OK) {
        rc = petrel_step(&c, 0.0, &m, &r, u);
    }
    printf("{\"controller_state_bytes\": %lu, \"design_bytes\": %lu, \"smoke_step_status\": %d}\n",
           petrel_controller_size(), petrel_design_size(), rc);
    return rc == PETREL_OK ? 0 : 1;
}
