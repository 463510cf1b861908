"""The tracker's state rows and parameter slots, declared once (:mod:`refshaper._kernels.layout`).

Every kernel of the tracker (:mod:`._predictor_kernel`, :mod:`._law_kernel`, :mod:`._tracker_kernel`) reads the
constants below; the Python side (:mod:`.design`, :mod:`.tracker`) reads :data:`STATE` and :data:`PARAMS`. The state
is ``(N_STATE, n_axes)``: the output and the presets, the predictor's estimate and its bookkeeping, then working
rows of one step (they carry nothing from one sample to the next) and a cache of what depends only on the interval,
the limits and ``p`` (valid for the interval ``C_DT``, NaN after ``init``).
"""

from __future__ import annotations

from ..._kernels.layout import Declaration

NBUF = 24  #: samples the start-up buffer holds (``NWARM`` <= NBUF)
NB = 20  #: members of the predictor's bank (:mod:`.bank`): 20 steady Kalman filters
NBC = 10  #: parameter columns of a member: log omega, g0, g1, g2, 1/S, log(S)/2, px, pv, pa, S (:mod:`.bank`)
NLAG = 64  #: innovations the declared-lag smoother holds (``lag <= NLAG`` nominal periods, :mod:`.lag`)
NA = 77  #: grid points of the adapted predictor's table (:mod:`.adaptive`): 1/8 octave over the bank's span
NAC = 17  #: columns of a grid point (:data:`.adaptive.COLUMNS`)
NBL = 9  #: lag columns of a member: its predicted covariance p00, p01, p02, p11, p12, p22, its lagged px, pv, pa

_s = Declaration("tracker state")
# the output (rows 0-2: what record and emit copy), the last jerk, the last valid sample
P = _s.add("P", doc="position output")
V = _s.add("V", doc="velocity output (preset: the initial velocity)")
A = _s.add("A", doc="acceleration output (preset: the initial acceleration)")
JERK = _s.add("JERK", doc="the jerk applied over the last step")
HELD = _s.add("HELD", doc="the last valid sample (the NaN policy 'hold')")
# the per-axis limits (presets)
VLO = _s.add("VLO", label="v_lo", doc="lower velocity limit")
VHI = _s.add("VHI", label="v_hi", doc="upper velocity limit")
AMAX = _s.add("AMAX", label="a_max", doc="acceleration limit")
JMAX = _s.add("JMAX", label="j_max", doc="jerk limit")
# the predictor's estimate of the target
XR = _s.add("XR", label="r_hat", doc="target position estimate")
XV = _s.add("XV", label="v_hat", doc="target velocity estimate")
XA = _s.add("XA", label="a_hat", doc="target acceleration estimate")
XJ = _s.add("XJ", label="j_hat", doc="target jerk estimate (0 for the order-3 predictor)")
# the noise estimate
S2 = _s.add("S2", doc="robust EWMA of the squared third differences / 20")
ND3 = _s.add("ND3", label="n_d3", doc="third differences seen")
Y1 = _s.add("Y1", doc="the previous sample")
Y2 = _s.add("Y2", doc="the sample before")
Y3 = _s.add("Y3", doc="the sample before that")
I1 = _s.add("I1", doc="the previous interval")
I2 = _s.add("I2", doc="the interval before")
# the gate and the mode
REJ = _s.add("REJ", label="rejected", doc="rejections in a row")
SNU = _s.add("SNU", label="s_nu", doc="robust EWMA of the squared innovation")
FADE = _s.add("FADE", label="fading", doc="1 once the fading-memory gains replaced the Kalman start-up")
WE = _s.add("WE", label="omega_e", doc="the predictor's bandwidth omega_e")
NKF = _s.add("NKF", label="n_kf", doc="Kalman corrections since the (re)start")
NSEEN = _s.add("NSEEN", label="n_seen", doc="samples seen")
V0 = _s.add("V0", doc="the initial velocity (the estimator's prior)")
PK = _s.add("PK", size=16, doc="Kalman covariance, 4 x 4 row-major (order 3: the upper-left 3 x 3 block)")
BUF = _s.add("BUF", size=NBUF, doc="start-up buffer: samples")
BUFI = _s.add("BUFI", size=NBUF, doc="start-up buffer: intervals")
# counters
NFILT = _s.add("NFILT", label="n_filtered", doc="steps the safety filter corrected")
NREJ = _s.add("NREJ", label="n_rejected", doc="samples rejected as outliers")
NRESET = _s.add("NRESET", label="n_reacquired", doc="re-acquisitions (a real step)")
# working rows of one step
K1 = _s.add("K1", doc="the law's slope k1 (for the bandwidth KW)")
K2 = _s.add("K2", doc="the law's slope k2")
K3 = _s.add("K3", doc="the law's slope k3")
M1 = _s.add("M1", doc="the law's velocity amplitude max(v_hi, -v_lo)")
VCMD = _s.add("VCMD", label="v_cmd", doc="the velocity command")
ACMD = _s.add("ACMD", label="a_cmd", doc="the acceleration command")
RNOISE = _s.add("RNOISE", label="r_noise", doc="the sample's noise variance R")
GO = _s.add("GO", doc="1: the sample goes on to the correction")
# the cache of what depends only on the interval, the limits and p
C_DT = _s.add("C_DT", doc="the interval the cache is valid for")
C_N = _s.add("C_N", doc="steps per interval")
C_H = _s.add("C_H", doc="the step h")
C_W0 = _s.add("C_W0", doc="the bandwidth's bound min(COMEGA J / A, HK / (3 h))")
C_DTT = _s.add("C_DTT", doc="dt / TEWMA")
C_MM = _s.add("C_MM", doc="the largest rounding margin of step_ok")
KW = _s.add("KW", label="k_w", doc="the bandwidth K1 .. K3 were computed for")
# the bank (predictor "bank", docs/tracker.md section 4): its members, their likelihoods, the mixture's uncertainty
BX = _s.add("BX", size=3 * NB, label="bank_x", doc="member i: position, velocity, acceleration at BX + 3 i + 0, 1, 2")
BL = _s.add("BL", size=NB, label="bank_l", doc="member i: log-likelihood with forgetting")
XSD = _s.add("XSD", label="x_std", doc="std of the target position estimate")
VSD = _s.add("VSD", label="dx_std", doc="std of the target velocity estimate")
ASD = _s.add("ASD", label="ddx_std", doc="std of the target acceleration estimate")
SMIX = _s.add("SMIX", label="s_mix", doc="the mixture's innovation variance over R (the gate's scale)")
WMIX = _s.add("WMIX", label="omega_mix", doc="the mixture's bandwidth exp(sum w_i log omega_i), rad/s")
# the declared lag (issue 19, :mod:`.lag`; docs/tracker.md section 4): between samples XR .. XJ hold the estimate of
# t_k - lag that the law follows, these rows the causal one
CXR = _s.add("CXR", label="r_causal", doc="lag: the causal target position estimate")
CXV = _s.add("CXV", label="v_causal", doc="lag: the causal target velocity estimate")
CXA = _s.add("CXA", label="a_causal", doc="lag: the causal target acceleration estimate")
CXJ = _s.add("CXJ", label="j_causal", doc="lag: the causal target jerk estimate")
LFADE = _s.add("LFADE", label="lag_fade", doc="lag: FADE before this sample's correction")
LPTR = _s.add("LPTR", label="lag_ptr", doc="lag: where the next innovation goes in LNU (mod NLAG)")
LCNT = _s.add("LCNT", label="lag_count", doc="lag: innovations of the running bank in LNU (at most NLAG)")
LPRED = _s.add("LPRED", label="lag_pred", doc="lag: the causal prediction of this sample (its innovation's base)")
LNU = _s.add("LNU", size=NLAG, label="lag_nu", doc="lag: ring of the mixture's last innovations (0: not used)")
# the recovery into new limits (Tracker.set_limits, docs/tracker.md section 2; issue 20 part 3)
REC = _s.add("REC", label="recovering", doc="1 while the axis lands into the set S of new limits (set_limits)")
# the law's bandwidth from the estimate's own noise (issue 19 item 2, :mod:`._band_kernel`)
ER = _s.add("ER", label="fed_r", doc="band: the estimate the law followed at the previous sample, position")
EV = _s.add("EV", label="fed_v", doc="band: ... velocity")
EA = _s.add("EA", label="fed_a", doc="band: ... acceleration")
DR2 = _s.add("DR2", label="band_r2", doc="band: EWMA of the squared position increment the estimate's dynamics do not explain")
DV2 = _s.add("DV2", label="band_v2", doc="band: ... velocity increment")
DA2 = _s.add("DA2", label="band_a2", doc="band: ... acceleration increment")
NBAND = _s.add("NBAND", label="band_n", doc="band: increments seen since the bank runs")
BW = _s.add("BW", label="band_w", doc="band: the last bound, rad/s (Newton's start for the next; 0: none yet)")
# the law's jerk feedforward (issue 25 part 2, docs/tracker.md section 3): order 4 the predictor's XJ, order 3 (which
# estimates no jerk) the slope of its acceleration estimate low-passed at the law's bandwidth
AHP = _s.add("AHP", label="a_hat_prev", doc="the acceleration estimate the law followed over the previous interval")
JF = _s.add("JF", label="j_ff", doc="the law's jerk feedforward (order 4: XJ; order 3: JS, scaled to the room its "
            "noise has)")
JS = _s.add("JS", label="j_slope", doc="order 3: the slope of XA over the interval, low-passed at the law's bandwidth")
# the bank's gate on clean records and its noise member (issue 19, docs/tracker.md section 4)
D3 = _s.add("D3", label="d3", doc="bank: the sample's third difference (NaN: fewer than four equally spaced samples)")
FMX = _s.add("FMX", size=3, label="noise_member_x", doc="bank: the noise member's position, velocity, acceleration")
FML = _s.add("FML", label="noise_member_l", doc="bank: the noise member's log-likelihood with forgetting")
FMR = _s.add("FMR", label="noise_member_rho", doc="bank: the noise member's eigenvalue exp(-omega_e dt) this sample "
             "(NaN: dormant, the noise above the members' reach)")
FMTOP = _s.add("FMTOP", label="noise_member_top", doc="bank: 1 while the noise member is the most likely member")
S2F = _s.add("S2F", doc="bank: robust EWMA of the squared third differences beyond J dt^3 / 20 (the noise member's)")
RF = _s.add("RF", label="r_feasible", doc="bank: the noise member's noise variance (the part of the samples a "
            "feasible jerk does not explain)")
# the follower (issue 19 item 2, ``follow="estimate"``, :mod:`._follower_kernel`): the reference the law follows
FR = _s.add("FR", label="follow_r", doc="follow: the reference position at the end of the last interval")
FJ2 = _s.add("FJ2", label="follow_j2", doc="follow: EWMA of the squared position jump of the estimate the offset absorbs")
FN = _s.add("FN", label="follow_n", doc="follow: jumps seen since the bank runs (0: the reference is the estimate)")
FXR = _s.add("FXR", label="follow_xr", doc="follow, working: the estimate's position while the law reads the reference")
FXV = _s.add("FXV", label="follow_xv", doc="follow, working: the estimate's velocity while the law reads the reference")
FV = _s.add("FV", label="follow_v", doc="follow: the reference velocity at the end of the last interval")
FA = _s.add("FA", label="follow_a", doc="follow: the reference acceleration at the end of the last interval")
FDR2 = _s.add("FDR2", label="follow_r2", doc="follow: EWMA of the squared position increment the reference's dynamics "
              "do not explain")
FDV2 = _s.add("FDV2", label="follow_v2", doc="follow: ... velocity increment")
# the bank's edge (issue 19 item 4, docs/tracker.md s.4, "The uncertainty published"; session 6, at the end)
ED2 = _s.add("ED2", size=3, label="edge_d2", doc="bank: EWMA of the squared difference of its two fastest members' "
             "position, velocity, acceleration (the bank's edge, :func:`._bank_kernel.edge_bias2`)")
# the hand-over primed (issue 19 item 4, docs/tracker.md s.4, "The uncertainty published"; session 7, at the end)
PL0 = _s.add("PL0", size=NB, label="prime_l", doc="bank: member i's log-likelihood of the start-up's samples (its "
             "shadow run beside the start-up filter, :func:`._uncertainty_kernel.bank_prime`), less the best one's, kept at "
             "the hand-over")
PG = _s.add("PG", label="prime_g", doc="bank: the weight of PL0 in the primed posterior, the likelihoods' forgetting "
            "since the hand-over (0: the priming has ended)")
PM = _s.add("PM", size=3, label="prime_offset", doc="bank: the primed posterior's mean of x, dx, ddx less the "
            "estimate XR .. XA (the output's sd is taken about their sum, :mod:`.uncertainty`); NaN where no priming "
            "runs (then about XR .. XA)")
PS = _s.add("PS", size=3, label="prime_std", doc="bank: the primed posterior's std about PM (NaN with PM: then "
            "XSD .. ASD)")
PP = _s.add("PP", size=6 * NB, label="prime_p", doc="bank, start-up: member i's shadow Kalman covariance over R, "
            "p00, p01, p02, p11, p12, p22 at PP + 6 i (:func:`._uncertainty_kernel.bank_prime`)")
PA = _s.add("PA", size=NB, label="prime_a", doc="bank, start-up: member i's shadow's forgotten sum of nu^2 / S "
            "(its likelihood's noise part, scored at the hand-over's noise estimate, :func:`._bank_kernel.bank_start`)")
PN = _s.add("PN", label="prime_run", doc="bank, start-up: 1 while the shadow bank runs, 0 before it starts, -1 where its "
            "arithmetic left the finite numbers (then no priming)")
# the time-optimal velocity law (issue 19 item 2, law="time_optimal", :mod:`._velocity_law_kernel`; session 9, at the end)
TOACT = _s.add("TOACT", label="to_acts", doc="time_optimal, working: 1 where the time-optimal law acts this interval")
N_STATE = _s.size
STATE = _s.done(globals())
STATE_NAMES = STATE.names

_p = Declaration("tracker parameters")
HMAX = _p.add("HMAX", doc="the largest integration step h, s")
NOISE = _p.add("NOISE", doc="the noise std, m (>= 0 given, < 0 estimated online)")
Q = _p.add("Q", doc="the predictor's white-snap (order 3: white-jerk) intensity")
GATE = _p.add("GATE", doc="innovation gate, standard deviations (0: no gate)")
KACC = _p.add("KACC", doc="rejections in a row before a re-acquisition")
CCLIP = _p.add("CCLIP", doc="clip of the robust EWMAs, standard deviations")
TEWMA = _p.add("TEWMA", doc="time constant of the noise EWMA, s")
NWARM = _p.add("NWARM", doc="start-up samples replayed (<= NBUF)")
BETA = _p.add("BETA", doc="consistency factor of the clipped EWMA")
SIGFLOOR = _p.add("SIGFLOOR", doc="relative floor of the noise estimate")
COMEGA = _p.add("COMEGA", doc="bandwidth per jerk time: omega <= COMEGA J / A")
HK = _p.add("HK", doc="step bandwidth: omega <= HK / (3 h)")
B1 = _p.add("B1", doc="braking fraction of the velocity correction")
B2 = _p.add("B2", doc="braking fraction of the acceleration correction")
FF = _p.add("FF", doc="1: the predictor's feedforward, 0: the caller's (in XR .. XJ)")
CE = _p.add("CE", doc="bandwidth ratio: omega <= CE omega_e")
ORDER = _p.add("ORDER", doc="the predictor's order, 3 or 4")
BANK = _p.add("BANK", doc="1: the bank of Kalman filters after the start-up, 0: the fading-memory gains")
IFORGET = _p.add("IFORGET", label="iforget", doc="1 / the likelihoods' forgetting time, 1/s")
BT = _p.add("BT", size=NB * NBC, label="bank_table", doc="member i's NBC columns at BT + NBC i (:mod:`.bank`)")
LAG = _p.add("LAG", doc="the declared lag, s (0: causal)")
LAGN = _p.add("LAGN", label="lag_n", doc="lag: innovations the smoother uses, ceil(lag / dt) (<= NLAG)")
LAGF = _p.add("LAGF", label="lag_frac", doc="lag: (LAGN dt - lag) / dt, the step from t_{k - LAGN} to t_k - lag")
LDT = _p.add("LDT", label="lag_dt", doc="lag: the nominal period of the members' gains, s")
BTL = _p.add("BTL", size=NB * NBL, label="lag_table", doc="lag: member i's NBL columns at BTL + NBL i (:mod:`.lag`)")
BAND = _p.add("BAND", doc="1: the law's bandwidth is capped by the estimate's noise (:mod:`._band_kernel`), 0: by omega_e")
# the shape of the limits (issue 20): the horizontal Euclidean norm, angle axes (docs/tracker.md, 2.1 and 2.2)
HNORM = _p.add("HNORM", label="horizontal_norm", doc="0: per-axis limits; 1 + the vertical axis: the other axes "
               "(angle axes aside) share Euclidean limits (:mod:`._norm_filter_kernel`)")
WRAP = _p.add("WRAP", label="wrap_axes", doc="the angle axes, a bit mask (sum of 2^axis): samples unwrapped near "
              "the estimate, the position moved by whole turns to the shortest way")
BWMAX = _p.add("BWMAX", label="bank_omega_max", doc="bank: its fastest member's bandwidth, rad/s (the noise member "
               "wakes where omega_e exceeds it)")
FOLLOW = _p.add("FOLLOW", doc="0: the law follows the estimate; 1: the follower's reference (follow='estimate', "
                ":mod:`._follower_kernel`)")
EDGE = _p.add("EDGE", size=6, label="bank_edge", doc="bank: the variance over R of its two fastest members' difference "
              "under the fastest one's model (x, dx, ddx), then the squared factors 1 / (r^(3 - k) - 1) that map it to "
              "the fastest member's lag (:func:`.bank.edge`)")
# the adapted predictor (predictor="adaptive", docs/tracker.md s.4, :mod:`._adaptive_kernel`; session 7, at the end):
# it runs on the bank's paths (BANK 1) with ONE filter in the bank's rows BX (x, psi, the grid index, the information)
ADAPT = _p.add("ADAPT", doc="1: the bank's members replaced by one filter whose bandwidth is adapted (:mod:`.adaptive`)")
AIP = _p.add("AIP", label="adapt_prior", doc="adaptive: the information of theta = log(omega dt) at the hand-over (a "
             "uniform prior over the grid's span)")
ATAB = _p.add("ATAB", size=NA * NAC, label="adapt_table", doc="adaptive: grid point n's NAC columns at ATAB + NAC n "
              "(:mod:`.adaptive`)")
# the law (issue 19 item 2, session 9, at the end): "nested" (0, the default) or "time_optimal" (1), :mod:`.velocity_law`
LAW = _p.add("LAW", doc="0: the nested law everywhere; 1: where the band rule binds, the time-optimal velocity law "
             "(law='time_optimal', :mod:`._velocity_law_kernel`)")
# the members at the measurement interval (session 10, at the end; docs/tracker.md s.4, :func:`.bank.grid`)
BRDT = _p.add("BRDT", label="bank_rate_dt", doc="bank: the members' nominal period, s, where they run at the "
              "measurement interval (the timed face, :mod:`.timed`); 0: the nominal rows at every interval")
N_PARAMS = _p.size
PARAMS = _p.done(globals())
