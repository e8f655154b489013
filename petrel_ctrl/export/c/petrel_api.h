/*
 * petrel_api.h -- the API every exported autopilot has (included at the end of
 * petrel_autopilot.h, after the kind's own petrel_design and petrel_controller).
 */
#ifndef PETREL_API_H
#define PETREL_API_H

/* the design this library was generated from (petrel_design.c) */
extern const petrel_design PETREL_DESIGN;

int petrel_init(petrel_controller *c, const petrel_design *d);
int petrel_start(petrel_controller *c, const petrel_measurement *m, const petrel_references *r,
                 const double u_now[PETREL_N_CONTROLS]);
int petrel_step(petrel_controller *c, double t, const petrel_measurement *m, const petrel_references *r,
                double u_cmd[PETREL_N_CONTROLS]);

/* the glide phase (PETREL_DIVE or PETREL_CLIMB; 0 in cruise) */
int petrel_phase(const petrel_controller *c);
/* a measurement, references and commands at the design's trim (a first test's inputs) */
void petrel_trim_point(const petrel_design *d, petrel_measurement *m, petrel_references *r,
                       double u[PETREL_N_CONTROLS]);
/* sizes for a caller that does not include this header (the workbench's SIL binding) */
unsigned long petrel_controller_size(void);
unsigned long petrel_design_size(void);

#endif
