/*
 * petrel_autopilot.h -- a PETREL autopilot exported by petrel-ctrl (C99, no dynamic
 * allocation, no mutable global state: all state lives in the petrel_controller the
 * caller owns).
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
 *     petrel_step(&c, t, &meas, &refs, u_cmd);  once every PETREL_DESIGN.h seconds
 * Each returns PETREL_OK or an error code; on an error the commands are not written and
 * the state is left as it was.
 */
#ifndef PETREL_AUTOPILOT_H
#define PETREL_AUTOPILOT_H

#include "petrel_io.h"
#include "petrel_sizes.h" /* PETREL_MAX_SCHEDULE: this design's schedule length (generated) */

#define PETREL_MAX_LOOPS 4

/* anti-windup schemes */
#define PETREL_AW_BACK_CALCULATION 0
#define PETREL_AW_CONDITIONAL 1
#define PETREL_AW_NONE 2

/* loop indices: cruise */
#define PETREL_LOOP_DEPTH 0
#define PETREL_LOOP_PITCH 1
#define PETREL_LOOP_HEADING 2
#define PETREL_LOOP_SPEED 3
/* glide: loop = 2 * phase + (0 pitch, 1 heading) */

/* C(s) = (kp + ki/s + kd s/(t_f s + 1)) / (t_y s + 1) in the loop's SI units; b weights
 * the set point in the proportional term */
typedef struct {
    double kp, ki, kd, t_f, b, t_y;
} petrel_pid_gains;

typedef struct {
    double u_min, u_max; /* output range */
    double rate_max;     /* [unit/s]; INFINITY: none */
    int anti_windup;     /* PETREL_AW_* */
    double t_t;          /* back-calculation time constant [s]; <= 0: from the gains */
} petrel_pid_limits;

typedef struct {
    petrel_pid_gains gains; /* in use (a speed schedule rewrites them every sample) */
    petrel_pid_limits limits;
    double u_ff; /* feed-forward (the trim command) */
    double integral, d_state, y_filt, y_prev, u_prev;
    int has_y_filt, has_y_prev, has_u_prev, saturated;
} petrel_pid;

typedef struct {
    int mode; /* PETREL_CRUISE or PETREL_GLIDE */
    double h; /* sample time [s] */
    petrel_pid_gains gains[PETREL_MAX_LOOPS];
    petrel_pid_limits limits[PETREL_MAX_LOOPS];
    double u_ff[PETREL_MAX_LOOPS];
    double u_trim[2][PETREL_N_CONTROLS]; /* cruise: [0]; glide: per phase */
    double theta_trim[2];                /* glide: the phase's pitch set-point [rad] */
    double depth_top, depth_bottom;      /* glide: the yo band [m, down] */
    double trim_speed;                   /* cruise: the trim's surge speed [m/s] */
    int n_schedule;                      /* cruise speed schedule points; 0: none */
    double sched_speed[PETREL_MAX_SCHEDULE];                  /* [m/s], increasing */
    petrel_pid_gains sched_gains[PETREL_MAX_LOOPS][PETREL_MAX_SCHEDULE];
    double sched_ff[3][PETREL_MAX_SCHEDULE];                  /* delta_h, delta_v, n trims */
} petrel_design;

typedef struct {
    const petrel_design *design;
    petrel_pid pid[PETREL_MAX_LOOPS];
    long saturated_steps[PETREL_MAX_LOOPS]; /* samples each loop's output was limited */
    int phase;                               /* glide: PETREL_DIVE or PETREL_CLIMB */
    long switches;                           /* glide: dive/climb switches so far */
    int started;
} petrel_controller;

#include "petrel_api.h"

/* samples each loop's output was limited (loop: PETREL_LOOP_*, or 2 * phase + loop in glide) */
long petrel_saturated_steps(const petrel_controller *c, int loop);

#endif
