/*
 * petrel_autopilot.h -- a PETREL LQI autopilot exported by petrel-ctrl (C99, no dynamic
 * allocation, no mutable global state: all state lives in the petrel_controller the
 * caller owns).  LQR with integral action on the workbench's prediction model, its
 * steady-state Kalman filter with constant disturbances, the reference governor, the
 * limits and rates with back-calculation, and (glide) the sawtooth's dive/climb designs.
 *
 * Units: SI and radians, the frames of the workbench's model (docs/model.md sec. 1):
 * depth z [m, positive down], roll phi, pitch theta, heading psi [rad] (psi not wrapped),
 * surge speed u [m/s], pitch and yaw rates q, r [rad/s].  Commands and actuator positions
 * are in the order m0 [kg], lp [m], gamma_r [rad], n [rev/s], delta_h [rad], delta_v [rad].
 *
 * Use:
 *     petrel_controller c;
 *     petrel_init(&c, &PETREL_DESIGN);          once
 *     petrel_start(&c, &meas, &refs, u_now);    at engagement (u_now: current commands)
 *     petrel_step(&c, t, &meas, &refs, u_cmd);  once every PETREL_DESIGN.phase[0].h seconds
 * Each returns PETREL_OK or an error code; on an error the commands are not written and
 * the state is left as it was.
 */
#ifndef PETREL_AUTOPILOT_H
#define PETREL_AUTOPILOT_H

#include "petrel_io.h"
#include "petrel_sizes.h" /* this design's dimensions (generated) */

/* what petrel_count reports */
#define PETREL_COUNT_STEPS 0
#define PETREL_COUNT_CLIPPED 1
#define PETREL_COUNT_REFERENCE_GOVERNED 2
#define PETREL_COUNT_HEADING_GOVERNED 3
#define PETREL_COUNT_SWITCHES 4

/* a measured output: the measurement's field (0 z, 1 phi, 2 theta, 3 psi, 4 u, 5 q, 6 r)
 * or 7 + k, the position of actuator k */
#define PETREL_MEAS_Z 0
/* an integrated output */
#define PETREL_INT_Z 0
#define PETREL_INT_PSI 1
#define PETREL_INT_U 2

/* one phase's design (row-major matrices; scaled states and inputs as in the workbench) */
typedef struct {
    int nx, na, ny, nq, nu;
    double h;      /* sample time [s] */
    double z_rate; /* the trim's depth rate [m/s] (the depth reference moves with it) */
    double A_a[PETREL_NA * PETREL_NA], L[PETREL_NA * PETREL_NY], C_a[PETREL_NY * PETREL_NA];
    double B[PETREL_NX * PETREL_NU], K_x[PETREL_NU * PETREL_NX], K_q[PETREL_NU * PETREL_NQ];
    double Pi[PETREL_NX * PETREL_NQ], C_i[PETREL_NQ * PETREL_NX];
    double C_m_pinv[PETREL_NX * PETREL_NY]; /* least squares of the engagement's estimate */
    double K_q_pinv[PETREL_NQ * PETREL_NU]; /* least squares of the integrators' updates */
    double u_lo[PETREL_NU], u_hi[PETREL_NU], du_max[PETREL_NU], s_u[PETREL_NU], s_x[PETREL_NX];
    int meas[PETREL_NY];     /* what each measured output is (above) */
    double y_trim[PETREL_NY];  /* its trim value (the depth's is z_ref, not this) */
    int input_control[PETREL_NU]; /* the control index of each input */
    int integrated[PETREL_NQ];    /* PETREL_INT_* */
    int integrated_state[PETREL_NQ];
    double psi_trim, speed_trim, z_trim; /* trim heading [rad], surge speed [m/s], depth [m] */
    double u_trim[PETREL_N_CONTROLS];
    double lower[PETREL_N_CONTROLS], upper[PETREL_N_CONTROLS]; /* Table 3 */
} petrel_lqi_phase;

typedef struct {
    int mode;
    int n_phases; /* 1 cruise, 2 glide (dive, climb) */
    petrel_lqi_phase phase[PETREL_NPHASES];
    double depth_top, depth_bottom;     /* glide: the yo band [m, down] */
    double depth_leash, heading_leash;  /* the governor [m], [rad]; INFINITY: none */
    double depth_rate_max;              /* [m/s]; INFINITY: none */
    double t_track;                     /* back-calculation time constant [s] */
} petrel_design;

typedef struct {
    const petrel_design *design;
    int phase, started, has_z_target;
    double xa[PETREL_NA], q[PETREL_NQ], u_prev[PETREL_NU];
    double z_ref, z_target;
    long counts[5];
} petrel_controller;

#include "petrel_api.h"

/* what the controller counts (which: PETREL_COUNT_*) */
long petrel_count(const petrel_controller *c, int which);

#endif
