/*
 * petrel_common.h -- what every exported autopilot's code shares (included by its .c
 * only): Python's float modulo, the workbench's heading set-point, a finiteness check.
 */
#ifndef PETREL_COMMON_H
#define PETREL_COMMON_H

#include <math.h>

#define PETREL_PI 3.141592653589793 /* math.pi */

/* Python's float modulo: the result takes the divisor's sign */
static double py_mod(double x, double p)
{
    double m = fmod(x, p);
    if (m != 0.0) {
        if ((p < 0.0) != (m < 0.0)) {
            m += p;
        }
    } else {
        m = copysign(0.0, p);
    }
    return m;
}

/* frames.heading_setpoint: the equivalent of psi_ref nearest psi (the short way round) */
static double heading_setpoint(double psi, double psi_ref)
{
    const double period = 2.0 * PETREL_PI;
    return psi + (py_mod((psi_ref - psi) + period / 2.0, period) - period / 2.0);
}

/* every one of v[0..n) finite */
static int all_finite(const double *v, int n)
{
    int i;
    for (i = 0; i < n; i++) {
        if (!isfinite(v[i])) {
            return 0;
        }
    }
    return 1;
}

#endif
