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

#include "petrel_sizes.h" /* PETREL_MAX_SCHEDULE: this design's schedule length (generated) */

#define PETREL_N_CONTROLS 6
#define PETREL_MAX_LOOPS 4

/* return codes */
#define PETREL_OK 0
#define PETREL_ERR_NONFINITE 1  /* a measurement or reference is NaN or infinite */
#define PETREL_ERR_NOT_STARTED 2 /* petrel_step before petrel_start */
#define PETREL_ERR_DESIGN 3     /* the design is not one this code flies */

/* modes, glide phases and anti-windup schemes */
#define PETREL_CRUISE 0
#define PETREL_GLIDE 1
#define PETREL_DIVE 0
#define PETREL_CLIMB 1
#define PETREL_AW_BACK_CALCULATION 0
#define PETREL_AW_CONDITIONAL 1
#define PETREL_AW_NONE 2

/* control indices */
#define PETREL_M0 0
#define PETREL_LP 1
#define PETREL_GAMMA_R 2
#define PETREL_N 3
#define PETREL_DELTA_H 4
#define PETREL_DELTA_V 5

/* loop indices: cruise */
#define PETREL_LOOP_DEPTH 0
#define PETREL_LOOP_PITCH 1
#define PETREL_LOOP_HEADING 2
#define PETREL_LOOP_SPEED 3
/* glide: loop = 2 * phase + (0 pitch, 1 heading) */

typedef struct {
    double z, phi, theta, psi, u, q, r;
    double act[PETREL_N_CONTROLS]; /* actuator positions (encoders) */
} petrel_measurement;

typedef struct {
    double depth;   /* [m, down]; unused in glide */
    double heading; /* [rad] */
    double speed;   /* [m/s]; unused in glide */
} petrel_references;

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

/* the design this library was generated from (petrel_design.c) */
extern const petrel_design PETREL_DESIGN;

int petrel_init(petrel_controller *c, const petrel_design *d);
int petrel_start(petrel_controller *c, const petrel_measurement *m, const petrel_references *r,
                 const double u_now[PETREL_N_CONTROLS]);
int petrel_step(petrel_controller *c, double t, const petrel_measurement *m, const petrel_references *r,
                double u_cmd[PETREL_N_CONTROLS]);

/* what the controller reports: samples a loop's output was limited, the glide phase */
long petrel_saturated_steps(const petrel_controller *c, int loop);
int petrel_phase(const petrel_controller *c);

/* sizes for a caller that does not include this header (the workbench's SIL binding) */
unsigned long petrel_controller_size(void);
unsigned long petrel_design_size(void);

#endif
