/*
 * petrel_lqi.c -- the workbench's LQI autopilot (petrel_ctrl.kinds.lqi.LQIAutopilot) step
 * for step: the estimate, the governor, the limits and rates, the integrators and their
 * back-calculation, the glide's re-engagement at each inflection.  Its matrix products sum
 * in index order (the workbench's BLAS may not), so the commands agree with the Python's
 * to rounding, not bit for bit (the back-to-back test asks 1e-9 of each actuator's range).
 */
#include "petrel_autopilot.h"
#include "petrel_common.h"

#include <math.h>
#include <string.h>

/* y = M x, M (rows x cols) row-major */
static void matvec(const double *M, const double *x, int rows, int cols, double *y)
{
    int i, j;
    for (i = 0; i < rows; i++) {
        double s = 0.0;
        for (j = 0; j < cols; j++) {
            s += M[i * cols + j] * x[j];
        }
        y[i] = s;
    }
}

static const double *field(const petrel_measurement *m, int k)
{
    switch (k) {
    case 0: return &m->z;
    case 1: return &m->phi;
    case 2: return &m->theta;
    case 3: return &m->psi;
    case 4: return &m->u;
    case 5: return &m->q;
    case 6: return &m->r;
    default: return &m->act[k - 7];
    }
}

/* LQIAutopilot._y: the measured outputs less their trim values (the depth less z_ref) */
static void outputs(const petrel_controller *c, const petrel_lqi_phase *p, const petrel_measurement *m,
                    double *y)
{
    int i;
    for (i = 0; i < p->ny; i++) {
        y[i] = p->meas[i] == PETREL_MEAS_Z ? m->z - c->z_ref : *field(m, p->meas[i]) - p->y_trim[i];
    }
}

/* LQIAutopilot._r: the integrated outputs' references (deviations) through the governor */
static void references(petrel_controller *c, const petrel_lqi_phase *p, const petrel_measurement *m,
                       const petrel_references *r, const double *x_hat, double *ref, int *governed)
{
    const petrel_design *d = c->design;
    int j;
    for (j = 0; j < p->nq; j++) {
        int n = p->integrated[j], s = p->integrated_state[j];
        double want = n == PETREL_INT_Z ? r->depth - c->z_ref
                      : n == PETREL_INT_PSI ? heading_setpoint(m->psi, r->heading) - p->psi_trim
                      : r->speed - p->speed_trim;
        double leash = n == PETREL_INT_Z ? d->depth_leash : n == PETREL_INT_PSI ? d->heading_leash : INFINITY;
        int key = n == PETREL_INT_Z ? PETREL_COUNT_REFERENCE_GOVERNED : PETREL_COUNT_HEADING_GOVERNED;
        double est = x_hat[s] * p->s_x[s];
        governed[j] = fabs(want - est) > leash;
        if (governed[j]) {
            c->counts[key]++;
            want = est + copysign(leash, want - est);
        }
        if (n == PETREL_INT_Z && d->depth_rate_max < INFINITY) {
            double step = d->depth_rate_max * p->h;
            double last = c->has_z_target && isfinite(c->z_target) ? c->z_target : est;
            if (fabs(want - last) > step) {
                governed[j] = 1;
                c->counts[key]++;
                want = last + copysign(step, want - last);
            }
            c->z_target = want;
            c->has_z_target = 1;
        }
        ref[j] = want;
    }
}

/* physical_input: the six commands of the scaled deviation input, inside Table 3 */
static void physical(const petrel_lqi_phase *p, const double *u_dev, double u[PETREL_N_CONTROLS])
{
    int i;
    memcpy(u, p->u_trim, sizeof p->u_trim);
    for (i = 0; i < p->nu; i++) {
        u[p->input_control[i]] += p->s_u[i] * u_dev[i];
    }
    for (i = 0; i < PETREL_N_CONTROLS; i++) {
        double v = u[i] > p->lower[i] ? u[i] : p->lower[i];
        u[i] = v < p->upper[i] ? v : p->upper[i];
    }
}

/* LQIAutopilot._engage: the estimate from the measurements, integrators so that the next
 * command is u_last (physical) */
static void engage(petrel_controller *c, const petrel_measurement *m, const petrel_references *r,
                   const double u_last[PETREL_N_CONTROLS])
{
    const petrel_lqi_phase *p = &c->design->phase[c->phase];
    double y[PETREL_NY], ref[PETREL_NQ], tmp[PETREL_NX], rhs[PETREL_NU], kx[PETREL_NU];
    int governed[PETREL_NQ], i;
    c->z_ref = p->z_rate != 0.0 ? m->z : p->z_trim;
    c->has_z_target = 0;
    c->z_target = 0.0;
    memset(c->xa, 0, sizeof c->xa);
    outputs(c, p, m, y);
    matvec(p->C_m_pinv, y, p->nx, p->ny, c->xa);
    for (i = 0; i < p->nu; i++) {
        int k = p->input_control[i];
        c->u_prev[i] = (u_last[k] - p->u_trim[k]) / p->s_u[i];
    }
    references(c, p, m, r, c->xa, ref, governed);
    matvec(p->Pi, ref, p->nx, p->nq, tmp);
    for (i = 0; i < p->nx; i++) {
        tmp[i] = c->xa[i] - tmp[i];
    }
    matvec(p->K_x, tmp, p->nu, p->nx, kx);
    for (i = 0; i < p->nu; i++) {
        rhs[i] = -c->u_prev[i] - kx[i];
    }
    matvec(p->K_q_pinv, rhs, p->nq, p->nu, c->q);
}

int petrel_init(petrel_controller *c, const petrel_design *d)
{
    if ((d->mode != PETREL_CRUISE && d->mode != PETREL_GLIDE) || d->n_phases != (d->mode == PETREL_GLIDE ? 2 : 1)
        || d->n_phases > PETREL_NPHASES) {
        return PETREL_ERR_DESIGN;
    }
    memset(c, 0, sizeof *c);
    c->design = d;
    return PETREL_OK;
}

static int finite_inputs(const petrel_measurement *m, const petrel_references *r, int mode)
{
    int k, ok = 1;
    for (k = 0; k < 7 + PETREL_N_CONTROLS; k++) {
        ok = ok && isfinite(*field(m, k));
    }
    ok = ok && isfinite(r->heading);
    if (mode == PETREL_CRUISE) {
        ok = ok && isfinite(r->depth) && isfinite(r->speed);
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
    if (!finite_inputs(m, r, d->mode) || !all_finite(u_now, PETREL_N_CONTROLS)) {
        return PETREL_ERR_NONFINITE;
    }
    if (d->mode == PETREL_GLIDE) {
        c->phase = m->z < d->depth_bottom ? PETREL_DIVE : PETREL_CLIMB;
    }
    engage(c, m, r, u_now);
    c->started = 1;
    return PETREL_OK;
}

int petrel_step(petrel_controller *c, double t, const petrel_measurement *m, const petrel_references *r,
                double u_cmd[PETREL_N_CONTROLS])
{
    const petrel_design *d = c->design;
    const petrel_lqi_phase *p;
    double y[PETREL_NY], cy[PETREL_NY], ref[PETREL_NQ], tmp[PETREL_NX], kx[PETREL_NU], kq[PETREL_NU];
    double u_lin[PETREL_NU], u[PETREL_NU], ci[PETREL_NQ], xa[PETREL_NA], du[PETREL_NU], dq[PETREL_NQ];
    int governed[PETREL_NQ], i, clipped = 0;
    (void)t;
    if (d == 0 || !c->started) {
        return PETREL_ERR_NOT_STARTED;
    }
    if (!finite_inputs(m, r, d->mode)) {
        return PETREL_ERR_NONFINITE;
    }
    if (d->mode == PETREL_GLIDE) {
        int ph = c->phase;
        int next = ph == PETREL_DIVE && m->z >= d->depth_bottom ? PETREL_CLIMB
                   : ph == PETREL_CLIMB && m->z <= d->depth_top ? PETREL_DIVE : ph;
        if (next != ph) {
            double u_last[PETREL_N_CONTROLS];
            physical(&d->phase[ph], c->u_prev, u_last);
            c->phase = next;
            c->counts[PETREL_COUNT_SWITCHES]++;
            engage(c, m, r, u_last);
        }
    }
    p = &d->phase[c->phase];
    /* the estimate's measurement update */
    outputs(c, p, m, y);
    matvec(p->C_a, c->xa, p->ny, p->na, cy);
    for (i = 0; i < p->ny; i++) {
        cy[i] = y[i] - cy[i];
    }
    matvec(p->L, cy, p->na, p->ny, xa);
    for (i = 0; i < p->na; i++) {
        c->xa[i] = c->xa[i] + xa[i];
    }
    references(c, p, m, r, c->xa, ref, governed);
    /* u = -K_x (x_hat - Pi r) - K_q q, inside the limits and the rates */
    matvec(p->Pi, ref, p->nx, p->nq, tmp);
    for (i = 0; i < p->nx; i++) {
        tmp[i] = c->xa[i] - tmp[i];
    }
    matvec(p->K_x, tmp, p->nu, p->nx, kx);
    matvec(p->K_q, c->q, p->nu, p->nq, kq);
    for (i = 0; i < p->nu; i++) {
        double lo = p->u_lo[i] > c->u_prev[i] - p->du_max[i] ? p->u_lo[i] : c->u_prev[i] - p->du_max[i];
        double hi = p->u_hi[i] < c->u_prev[i] + p->du_max[i] ? p->u_hi[i] : c->u_prev[i] + p->du_max[i];
        double v;
        u_lin[i] = -kx[i] - kq[i];
        v = u_lin[i] > lo ? u_lin[i] : lo;
        u[i] = v < hi ? v : hi;
        clipped = clipped || u[i] != u_lin[i];
    }
    c->counts[PETREL_COUNT_STEPS]++;
    /* a channel whose reference the governor moved is not integrated this sample */
    matvec(p->C_i, c->xa, p->nq, p->nx, ci);
    for (i = 0; i < p->nq; i++) {
        c->q[i] = c->q[i] + p->h * (governed[i] ? 0.0 : ci[i] - ref[i]);
    }
    if (clipped) {
        double k = p->h / d->t_track < 1.0 ? p->h / d->t_track : 1.0;
        c->counts[PETREL_COUNT_CLIPPED]++;
        for (i = 0; i < p->nu; i++) {
            du[i] = u[i] - u_lin[i];
        }
        matvec(p->K_q_pinv, du, p->nq, p->nu, dq);
        for (i = 0; i < p->nq; i++) {
            c->q[i] -= k * dq[i];
        }
    }
    memcpy(c->u_prev, u, sizeof u);
    /* the estimate's time update: xa+ = A_a xa, x_hat+ += B u */
    matvec(p->A_a, c->xa, p->na, p->na, xa);
    matvec(p->B, u, p->nx, p->nu, tmp);
    for (i = 0; i < p->na; i++) {
        c->xa[i] = xa[i] + (i < p->nx ? tmp[i] : 0.0);
    }
    c->z_ref += p->z_rate * p->h;
    physical(p, u, u_cmd);
    return PETREL_OK;
}

long petrel_count(const petrel_controller *c, int which)
{
    return which >= 0 && which < 5 ? c->counts[which] : -1;
}

int petrel_phase(const petrel_controller *c) { return c->phase; }

void petrel_trim_point(const petrel_design *d, petrel_measurement *m, petrel_references *r,
                       double u[PETREL_N_CONTROLS])
{
    const petrel_lqi_phase *p = &d->phase[0];
    double *f[7];
    int i;
    memset(m, 0, sizeof *m);
    f[0] = &m->z, f[1] = &m->phi, f[2] = &m->theta, f[3] = &m->psi, f[4] = &m->u, f[5] = &m->q, f[6] = &m->r;
    memcpy(u, p->u_trim, sizeof p->u_trim);
    memcpy(m->act, p->u_trim, sizeof p->u_trim);
    for (i = 0; i < p->ny; i++) {
        if (p->meas[i] > PETREL_MEAS_Z && p->meas[i] < 7) {
            *f[p->meas[i]] = p->y_trim[i];
        }
    }
    m->z = r->depth = d->mode == PETREL_GLIDE ? 0.5 * (d->depth_top + d->depth_bottom) : p->z_trim;
    r->heading = p->psi_trim;
    r->speed = p->speed_trim;
}

unsigned long petrel_controller_size(void) { return (unsigned long)sizeof(petrel_controller); }

unsigned long petrel_design_size(void) { return (unsigned long)sizeof(petrel_design); }
