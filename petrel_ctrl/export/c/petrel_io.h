/*
 * petrel_io.h -- what every exported autopilot takes and gives (included first by
 * petrel_autopilot.h): the measurement and reference records, the return codes, modes
 * and glide phases.  SI units and radians; commands in the order m0 [kg], lp [m],
 * gamma_r [rad], n [rev/s], delta_h [rad], delta_v [rad].
 */
#ifndef PETREL_IO_H
#define PETREL_IO_H

#define PETREL_N_CONTROLS 6

/* return codes: on an error the commands are not written and the state is as it was */
#define PETREL_OK 0
#define PETREL_ERR_NONFINITE 1  /* a measurement or reference is NaN or infinite */
#define PETREL_ERR_NOT_STARTED 2 /* petrel_step before petrel_start */
#define PETREL_ERR_DESIGN 3     /* the design is not one this code flies */

#define PETREL_CRUISE 0
#define PETREL_GLIDE 1
#define PETREL_DIVE 0
#define PETREL_CLIMB 1

/* control indices */
#define PETREL_M0 0
#define PETREL_LP 1
#define PETREL_GAMMA_R 2
#define PETREL_N 3
#define PETREL_DELTA_H 4
#define PETREL_DELTA_V 5

typedef struct {
    double z, phi, theta, psi, u, q, r; /* [m, down], [rad], [rad], [rad, not wrapped], [m/s], [rad/s] x 2 */
    double act[PETREL_N_CONTROLS];      /* actuator positions (encoders) */
} petrel_measurement;

typedef struct {
    double depth;   /* [m, down]; unused in glide */
    double heading; /* [rad] */
    double speed;   /* [m/s]; unused in glide */
} petrel_references;

#endif
