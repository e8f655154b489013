/*
 * petrel_autopilot.c -- the workbench's PID autopilots (petrel_ctrl.control.pid,
 * .autopilot.cruise and .autopilot.glide) line for line, so that the commands agree with
 * the Python controller's to rounding: every expression keeps the Python's order of
 * operations, and the build turns off floating-point contraction (CMakeLists.txt).
 */
#include "petrel_autopilot.h"
#include "petrel_common.h"

#include <math.h>
#include <string.h>

static double py_max(double a, double b) { return b > a ? b : a; }
static double py_min(double a, double b) { return b < a ? b : a; }

/* PID.t_t: the back-calculation time constant [s] */
static double pid_t_t(const petrel_pid *p, double h)
{
    const petrel_pid_gains *g = &p->gains;
    double ti, td;
    if (p->limits.t_t > 0.0) {
        return p->limits.t_t;
    }
    if (g->ki == 0.0) {
        return INFINITY;
    }
    ti = g->kp != 0.0 ? fabs(g->kp / g->ki) : 1.0 / fabs(g->ki);
    td = g->kp != 0.0 ? fabs(g->kd / g->kp) : 0.0;
    return py_max(td != 0.0 ? sqrt(ti * td) : 0.3 * ti, 2.0 * h);
}

/* PID.reset(y=y, u_prev=u_prev): empty integral, the rate limit from u_prev (if any) */
static void pid_reset(petrel_pid *p, double y, int has_u_prev, double u_prev)
{
    p->d_state = 0.0;
    p->y_prev = y;
    p->has_y_prev = 1;
    p->y_filt = y;
    p->has_y_filt = 1;
    p->saturated = 0;
    p->integral = 0.0;
    p->u_prev = u_prev;
    p->has_u_prev = has_u_prev;
}

/* PID.reset(u0, r, y): the next output for (r, y) is u0 */
static void pid_reset_bumpless(petrel_pid *p, double u0, double r, double y)
{
    pid_reset(p, y, 1, u0);
    p->integral = u0 - p->u_ff - p->gains.kp * (p->gains.b * r - y);
}

/* PID.step(r, y, y_rate) */
static double pid_step(petrel_pid *p, double h, double r, double y, int has_rate, double y_rate)
{
    const petrel_pid_gains *g = &p->gains;
    const petrel_pid_limits *lim = &p->limits;
    double e, dy, v, u, tt;
    if (g->t_y > 0.0) { /* measurement low-pass, backward Euler */
        p->y_filt = p->has_y_filt ? (g->t_y * p->y_filt + h * y) / (g->t_y + h) : y;
        p->has_y_filt = 1;
        y = p->y_filt;
    }
    if (!p->has_y_prev) {
        p->y_prev = y;
        p->has_y_prev = 1;
    }
    e = r - y;
    /* derivative on the measurement (or its gyro), first-order filter, backward Euler */
    dy = has_rate ? h * y_rate : y - p->y_prev;
    p->d_state = (g->t_f * p->d_state - g->kd * dy) / (g->t_f + h);
    p->y_prev = y;
    v = p->u_ff + g->kp * (g->b * r - y) + p->integral + p->d_state;
    u = py_min(py_max(v, lim->u_min), lim->u_max);
    if (p->has_u_prev && isfinite(lim->rate_max)) {
        double du = lim->rate_max * h;
        u = py_min(py_max(u, p->u_prev - du), p->u_prev + du);
    }
    p->saturated = u != v;
    if (lim->anti_windup == PETREL_AW_BACK_CALCULATION) {
        tt = pid_t_t(p, h);
        p->integral += h * g->ki * e + (h / tt) * (isfinite(tt) ? u - v : 0.0);
    } else if (lim->anti_windup == PETREL_AW_CONDITIONAL) {
        /* integrate unless saturated and the error would drive further into the limit */
        if (!(p->saturated && (u - v) * (g->ki * e) < 0.0)) {
            p->integral += h * g->ki * e;
        }
    } else {
        p->integral += h * g->ki * e;
    }
    p->u_prev = u;
    p->has_u_prev = 1;
    return u;
}

/* numpy.interp(clip(x, xp[0], xp[n-1]), xp, fp) */
static double interp(double x, const double *xp, const double *fp, int n)
{
    int j = 0;
    x = py_min(py_max(x, xp[0]), xp[n - 1]);
    if (x == xp[n - 1]) {
        return fp[n - 1];
    }
    while (j + 1 < n && xp[j + 1] <= x) {
        j++;
    }
    if (xp[j] == x) {
        return fp[j];
    }
    return ((fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])) * (x - xp[j]) + fp[j];
}

/* GainSchedule.gains_at(loop, speed) */
static void scheduled_gains(const petrel_design *d, int loop, double speed, petrel_pid_gains *g)
{
    const petrel_pid_gains *s = d->sched_gains[loop];
    double kp[PETREL_MAX_SCHEDULE], ki[PETREL_MAX_SCHEDULE], kd[PETREL_MAX_SCHEDULE];
    double tf[PETREL_MAX_SCHEDULE], ty[PETREL_MAX_SCHEDULE];
    int i;
    for (i = 0; i < d->n_schedule; i++) {
        kp[i] = s[i].kp;
        ki[i] = s[i].ki;
        kd[i] = s[i].kd;
        tf[i] = s[i].t_f;
        ty[i] = s[i].t_y;
    }
    g->kp = interp(speed, d->sched_speed, kp, d->n_schedule);
    g->ki = interp(speed, d->sched_speed, ki, d->n_schedule);
    g->kd = interp(speed, d->sched_speed, kd, d->n_schedule);
    g->t_f = interp(speed, d->sched_speed, tf, d->n_schedule);
    g->t_y = interp(speed, d->sched_speed, ty, d->n_schedule);
    g->b = s[0].b;
}

int petrel_init(petrel_controller *c, const petrel_design *d)
{
    int k, n_loops;
    if (d->mode != PETREL_CRUISE && d->mode != PETREL_GLIDE) {
        return PETREL_ERR_DESIGN;
    }
    if (!(d->h > 0.0) || d->n_schedule < 0 || d->n_schedule > PETREL_MAX_SCHEDULE || d->n_schedule == 1
        || (d->mode == PETREL_GLIDE && d->n_schedule != 0)) {
        return PETREL_ERR_DESIGN;
    }
    memset(c, 0, sizeof *c);
    c->design = d;
    n_loops = PETREL_MAX_LOOPS;
    for (k = 0; k < n_loops; k++) {
        c->pid[k].gains = d->gains[k];
        c->pid[k].limits = d->limits[k];
        c->pid[k].u_ff = d->u_ff[k];
    }
    return PETREL_OK;
}

static int finite_inputs(const petrel_design *d, const petrel_measurement *m, const petrel_references *r)
{
    int ok = isfinite(m->z) && isfinite(m->theta) && isfinite(m->psi) && isfinite(m->q) && isfinite(m->r)
             && isfinite(r->heading);
    if (d->mode == PETREL_CRUISE) {
        ok = ok && isfinite(m->u) && isfinite(r->depth) && isfinite(r->speed);
    }
    return ok;
}

int petrel_start(petrel_controller *c, const petrel_measurement *m, const petrel_references *r,
                 const double u_now[PETREL_N_CONTROLS])
{
    const petrel_design *d = c->design;
    if (d == 0) {
        return PETREL_ERR_NOT_STARTED;
    }
    if (!finite_inputs(d, m, r) || !all_finite(u_now, PETREL_N_CONTROLS)) {
        return PETREL_ERR_NONFINITE;
    }
    if (d->mode == PETREL_CRUISE) {
        /* CruiseAutopilot.start: depth and pitch bumpless, heading and speed from the
         * current command at the rate limit */
        pid_reset_bumpless(&c->pid[PETREL_LOOP_DEPTH], m->theta, r->depth, m->z);
        pid_reset_bumpless(&c->pid[PETREL_LOOP_PITCH], u_now[PETREL_DELTA_H], m->theta, m->theta);
        pid_reset(&c->pid[PETREL_LOOP_HEADING], m->psi, 1, u_now[PETREL_DELTA_V]);
        pid_reset(&c->pid[PETREL_LOOP_SPEED], m->u, 1, u_now[PETREL_N]);
    } else {
        /* GlideAutopilot.start: the sawtooth's phase at this depth */
        c->phase = m->z < d->depth_bottom ? PETREL_DIVE : PETREL_CLIMB;
        pid_reset_bumpless(&c->pid[2 * c->phase], u_now[PETREL_LP], d->theta_trim[c->phase], m->theta);
        pid_reset(&c->pid[2 * c->phase + 1], m->psi, 1, u_now[PETREL_GAMMA_R]);
    }
    c->started = 1;
    return PETREL_OK;
}

static void cruise_step(petrel_controller *c, const petrel_measurement *m, const petrel_references *r,
                        double u[PETREL_N_CONTROLS])
{
    const petrel_design *d = c->design;
    petrel_pid *p = c->pid;
    double theta_cmd, delta_h, delta_v, n;
    int k;
    if (d->n_schedule > 0) {
        for (k = 0; k < PETREL_MAX_LOOPS; k++) {
            scheduled_gains(d, k, m->u, &p[k].gains);
        }
        p[PETREL_LOOP_PITCH].u_ff = interp(m->u, d->sched_speed, d->sched_ff[0], d->n_schedule);
        p[PETREL_LOOP_HEADING].u_ff = interp(m->u, d->sched_speed, d->sched_ff[1], d->n_schedule);
        /* the thrust feed-forward at the commanded speed, not the measured one */
        p[PETREL_LOOP_SPEED].u_ff = interp(r->speed, d->sched_speed, d->sched_ff[2], d->n_schedule);
    }
    theta_cmd = pid_step(&p[PETREL_LOOP_DEPTH], d->h, r->depth, m->z, 0, 0.0);
    delta_h = pid_step(&p[PETREL_LOOP_PITCH], d->h, theta_cmd, m->theta, 1, m->q);
    delta_v = pid_step(&p[PETREL_LOOP_HEADING], d->h, heading_setpoint(m->psi, r->heading), m->psi, 1, m->r);
    n = pid_step(&p[PETREL_LOOP_SPEED], d->h, r->speed, m->u, 0, 0.0);
    for (k = 0; k < PETREL_MAX_LOOPS; k++) {
        c->saturated_steps[k] += p[k].saturated;
    }
    memcpy(u, d->u_trim[0], sizeof d->u_trim[0]);
    u[PETREL_N] = n;
    u[PETREL_DELTA_H] = delta_h;
    u[PETREL_DELTA_V] = delta_v;
}

static void glide_step(petrel_controller *c, const petrel_measurement *m, const petrel_references *r,
                       double u[PETREL_N_CONTROLS])
{
    const petrel_design *d = c->design;
    int ph = c->phase, k;
    /* the sawtooth: a dive turns at the band's bottom, a climb at its top */
    int next = ph == PETREL_DIVE && m->z >= d->depth_bottom ? PETREL_CLIMB
               : ph == PETREL_CLIMB && m->z <= d->depth_top ? PETREL_DIVE : ph;
    petrel_pid *pitch, *heading;
    if (next != ph) {
        const petrel_pid *old_pitch = &c->pid[2 * ph], *old_heading = &c->pid[2 * ph + 1];
        /* the new trim's feed-forward, approached at the actuators' rate limits */
        pid_reset(&c->pid[2 * next], m->theta, old_pitch->has_u_prev, old_pitch->u_prev);
        pid_reset(&c->pid[2 * next + 1], m->psi, old_heading->has_u_prev, old_heading->u_prev);
        c->phase = ph = next;
        c->switches++;
    }
    pitch = &c->pid[2 * ph];
    heading = &c->pid[2 * ph + 1];
    for (k = 0; k < PETREL_N_CONTROLS; k++) {
        u[k] = 0.0;
    }
    u[PETREL_M0] = d->u_trim[ph][PETREL_M0];
    u[PETREL_LP] = pid_step(pitch, d->h, d->theta_trim[ph], m->theta, 1, m->q);
    u[PETREL_GAMMA_R] = pid_step(heading, d->h, heading_setpoint(m->psi, r->heading), m->psi, 1, m->r);
    c->saturated_steps[2 * ph] += pitch->saturated;
    c->saturated_steps[2 * ph + 1] += heading->saturated;
}

int petrel_step(petrel_controller *c, double t, const petrel_measurement *m, const petrel_references *r,
                double u_cmd[PETREL_N_CONTROLS])
{
    (void)t; /* the PID autopilots are time-invariant; t is the caller's clock [s] */
    if (c->design == 0 || !c->started) {
        return PETREL_ERR_NOT_STARTED;
    }
    if (!finite_inputs(c->design, m, r)) {
        return PETREL_ERR_NONFINITE;
    }
    if (c->design->mode == PETREL_CRUISE) {
        cruise_step(c, m, r, u_cmd);
    } else {
        glide_step(c, m, r, u_cmd);
    }
    return PETREL_OK;
}

long petrel_saturated_steps(const petrel_controller *c, int loop)
{
    return loop >= 0 && loop < PETREL_MAX_LOOPS ? c->saturated_steps[loop] : -1;
}

int petrel_phase(const petrel_controller *c) { return c->phase; }

void petrel_trim_point(const petrel_design *d, petrel_measurement *m, petrel_references *r,
                       double u[PETREL_N_CONTROLS])
{
    memset(m, 0, sizeof *m);
    memset(r, 0, sizeof *r);
    memcpy(u, d->u_trim[0], sizeof d->u_trim[0]);
    memcpy(m->act, d->u_trim[0], sizeof d->u_trim[0]);
    if (d->mode == PETREL_GLIDE) {
        m->z = r->depth = 0.5 * (d->depth_top + d->depth_bottom);
        m->theta = d->theta_trim[PETREL_DIVE];
    } else {
        m->u = r->speed = d->trim_speed;
    }
}

unsigned long petrel_controller_size(void) { return (unsigned long)sizeof(petrel_controller); }

unsigned long petrel_design_size(void) { return (unsigned long)sizeof(petrel_design); }
