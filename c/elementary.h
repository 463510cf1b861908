/*
 * elementary.h -- mirrors refshaper/_kernels/elementary.py: tanh through exp, the tracker's sigmoid.
 */
#ifndef RS_ELEMENTARY_H
#define RS_ELEMENTARY_H

#include <math.h>

/** sign(x) (1 - e) / (1 + e), e = exp(-2 |x|) (elementary.tanh_exp). */
static inline double rs_tanh_exp(double x)
{
    double e = exp(-2.0 * fabs(x));
    return copysign((1.0 - e) / (1.0 + e), x);
}

#endif /* RS_ELEMENTARY_H */
