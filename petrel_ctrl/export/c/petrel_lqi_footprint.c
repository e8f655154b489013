/* petrel_footprint.c -- prints the static memory of the exported LQI autopilot (JSON), and
 * runs one engagement and one step of it: the smallest use of the library. */
#include "petrel_autopilot.h"

#include <stdio.h>

int main(void)
{
    static petrel_controller c; /* the caller owns the state: here, static storage */
    petrel_measurement m = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}};
    petrel_references r = {0.0, 0.0, 0.0};
    double u[PETREL_N_CONTROLS];
    int rc = petrel_init(&c, &PETREL_DESIGN);
    m.z = r.depth = PETREL_DESIGN.phase[0].z_trim;
    m.u = r.speed = PETREL_DESIGN.phase[0].speed_trim;
    if (rc == PETREL_OK) {
        rc = petrel_start(&c, &m, &r, PETREL_DESIGN.phase[0].u_trim);
    }
    if (rc == PETREL_OK) {
        rc = petrel_step(&c, 0.0, &m, &r, u);
    }
    printf("{\"controller_state_bytes\": %lu, \"design_bytes\": %lu, \"smoke_step_status\": %d}\n",
           petrel_controller_size(), petrel_design_size(), rc);
    return rc == PETREL_OK ? 0 : 1;
}
