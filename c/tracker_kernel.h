/*
 * tracker_kernel.h -- what the tracker's C files share: the state accessor and the functions one stage calls in
 * another (each file mirrors one part of the Python kernel of the tracking generator, docs/c.md).
 */
#ifndef RS_TRACKER_KERNEL_H
#define RS_TRACKER_KERNEL_H

#include "rs_internal.h"

/** Row `row` (an RS_TRK_* name without the prefix), axis j, of the tracker state st. */
#define ST(row, j) RS_AT(st, RS_TRK_##row, j)
/** Parameter slot `slot` (an RS_TRK_PAR_* name without the prefix). */
#define PAR(slot) (p[RS_TRK_PAR_##slot])

/* tracker_safety.c: the guarantee */
double rs_trk_safe_jerk(double v, double a, double j_nom, double vlo, double vhi, double amax, double jmax, double h,
                        double hmax);

/* tracker_law.c: the nested law and the exact advance */
void rs_trk_cache(double *st, int n_axes, double dt, const double *p);
void rs_trk_integrate(double *st, int n_axes, double dt, const double *p);

/* tracker_predictor.c: the target's estimate and the noise */
int rs_trk_noise(double *st, int j, double y, double dt, const double *p);
void rs_trk_correct(double *st, int j, double y, double dt, const double *p);
double rs_trk_omega_e(double *st, int j, double dt, const double *p);
void rs_trk_estimate(double *st, int j, double y, double dt, const double *p);

/* tracker_bank.c: the predictor's bank, where the Python kernel has one (its layout declares RS_TRK_NB) */
#ifdef RS_TRK_NB
#define RS_TRK_HAS_BANK 1
void rs_trk_bank_start(double *st, int j, const double *p);
void rs_trk_bank_correct(double *st, int j, double y, double dt, const double *p, double R, int reject, double rho,
                         double lwf);
void rs_trk_kalman_std(double *st, int j);
void rs_trk_bank_prime(double *st, int j, double y, double dt, const double *p, double R, int reject, int ready);

/* tracker_bank_design.c: the bank's members (the design-time half, bank.py) */
void rs_trk_bank_table(double w_max, double dt, double *table);
void rs_trk_bank_edge(double w_max, double dt, const double *table, double *edge);
#ifdef RS_TRK_PAR_BAND
/* tracker_band.c: the law's bandwidth from the estimate's noise (_band_kernel.py) */
void rs_trk_band(double *st, int j, double dt);
double rs_trk_one_term_bound(double sa, double sv, double sr, double jm);
double rs_trk_band_root(double sa, double sv, double sr, double jm, double w);
#endif
#else
#define RS_TRK_HAS_BANK 0
#define RS_TRK_DEFAULT_BANK 0
#endif

#endif /* RS_TRACKER_KERNEL_H */
