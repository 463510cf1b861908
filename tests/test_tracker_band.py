"""The law's bandwidth from the estimate's own noise (issue 19 item 2, docs/tracker.md section 3): the bound is the
root of the RMS jerk demand of the estimate's increments, a clean estimate sets none (the law of before, bit for
bit), and it only acts with the bank."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from refshaper import Limits, Tracker, TrackingGenerator, track
from refshaper.methods.tracker import _band_kernel, band
from refshaper.methods.tracker import _tracker_layout as lay

DT = 0.01
P0 = np.zeros(lay.N_PARAMS)  # the kernel reads p only for a deferred omega_e (WE NaN): none here


@pytest.mark.parametrize("d", [(1e-4, 2e-3, 0.3), (0.0, 0.0, 0.5), (1e-5, 0.0, 0.0), (0.0, 4e-3, 0.0)])
def test_the_bound_is_the_root_of_the_rms_jerk_demand(d):
    st = np.zeros((lay.N_STATE, 1))
    st[lay.FADE, 0], st[lay.JMAX, 0], st[lay.C_DTT, 0], st[lay.WE, 0] = 1.0, 40.0, DT / 1.5, 123.0
    st[[lay.XR, lay.XV, lay.XA], 0] = 1.0, 2.0, 3.0
    _band_kernel.band(st, 0, DT, P0)         # the first increment needs a previous estimate: none yet
    assert st[lay.WE, 0] == 123.0 and st[lay.NBAND, 0] == 1.0
    r, v, a = 1.0 + DT * (2.0 + 0.5 * DT * 3.0), 2.0 + DT * 3.0, 3.0  # the estimate's own prediction ...
    st[[lay.XR, lay.XV, lay.XA], 0] = r + d[0], v + d[1], a + d[2]   # ... and the increments on top
    _band_kernel.band(st, 0, DT, P0)         # the second: weight 1, the mean squares are these increments
    w = st[lay.WE, 0]
    sr, sv, sa = (abs(x) for x in d)
    assert w == pytest.approx(band.bound(sr, sv, sa, 40.0), rel=1e-10)
    assert 3 * w * sa + 3 * w * w * sv + w ** 3 * sr == pytest.approx(40.0, rel=1e-10)


def test_a_clean_estimate_sets_no_bound_and_the_law_is_that_of_before():
    t = np.arange(0.0, 20.0, DT)
    lim = Limits(5.0, 3.0, 4.0)
    for x in (2.0 * t, 0.1 * t * t):  # the bank predicts both exactly: no increment beyond rounding
        est = TrackingGenerator(lim, dt=DT, predictor="bank")
        off = TrackingGenerator(lim, dt=DT, predictor="bank")
        off.design = dataclasses.replace(off.design, band=False)
        a, b = est.run(t, x), off.run(t, x)
        assert np.allclose(a.x, b.x, rtol=0, atol=1e-9) and np.allclose(a.dx, b.dx, rtol=0, atol=1e-9)


def test_the_bound_follows_the_noise_and_acts_only_with_the_bank():
    t = np.arange(0.0, 10.0, DT)
    lim = Limits(50.0, 300.0, 3000.0)
    rng = np.random.default_rng(4)
    est = TrackingGenerator(lim, dt=DT, predictor="bank")
    p = est.params()
    assert p[lay.PARAMS.offset("BAND")] == 1.0
    assert TrackingGenerator(lim, dt=DT, predictor="fading").params()[lay.PARAMS.offset("BAND")] == 0.0
    ws = []
    for sd in (0.01, 0.1):
        y = np.sin(t) + sd * rng.normal(size=t.size)
        s = Tracker(lim, dt=DT, predictor="bank")
        w = []
        for k, yk in enumerate(y):
            s.update([yk])
            if k > 300:
                w.append(s._state[lay.WE, 0])
        ws.append(float(np.median(w)))
    assert ws[1] < ws[0]  # ten times the noise: a slower law
    res = track(lim, np.sin(t) + 0.1 * rng.normal(size=t.size), DT, predictor="bank")
    assert np.abs(res.dddx).max() <= lim.jerk_max * (1 + 1e-9)


def test_while_the_bound_sets_the_bandwidth_the_acceleration_loop_is_deadbeat_on_the_step():
    # docs/tracker.md section 3: kappa3 = J k3 / 2 = 1 / h while the band rule's bound sets w (below the limits'
    # bound C_W0); kappa1 = w / 3 and kappa2 = w as before, and the triple pole's kappa3 = 3 w elsewhere
    t = np.arange(0.0, 6.0, DT)
    lim = Limits(50.0, 300.0, 3000.0)
    y = np.sin(t) + 0.1 * np.random.default_rng(5).normal(size=t.size)
    s = Tracker(lim, dt=DT, predictor="bank")
    bound, other = 0, 0
    for yk in y:
        s.update([yk])
        st = s._state
        w, jm, am, m1 = st[lay.KW, 0], st[lay.JMAX, 0], st[lay.AMAX, 0], st[lay.M1, 0]
        assert st[lay.K1, 0] * m1 / 2 == pytest.approx(w / 3, rel=1e-14)
        assert st[lay.K2, 0] * am / 2 == pytest.approx(w, rel=1e-14)
        if st[lay.BW, 0] > 0.0 and w < st[lay.C_W0, 0]:
            bound += 1
            assert st[lay.K3, 0] * jm / 2 * st[lay.C_H, 0] == pytest.approx(1.0, rel=1e-14)
        else:
            other += 1
            assert st[lay.K3, 0] * jm / 2 == pytest.approx(3 * w, rel=1e-14)
    assert bound > 50 and other > 50  # both cases met on this record


def test_while_the_noise_member_is_the_most_likely_the_band_sets_no_bound():
    # docs/tracker.md section 3: on a clean record the noise member is the most likely (the record clean at its
    # scale), and the estimate's increments there are the target's motion and the bank's hand-overs, not noise: no
    # bound while it is on top, and the output follows the target. (Until session 10 the record was the late 4 Hz
    # heading of tests/test_tracker_angles.py, where the bank handed over to its noise member 16.5 s in; with the
    # members at the measurement interval, docs/tracker.md s.4, the members fit it and the noise member never leads
    # there: a clean sinusoid at the nominal period, where it leads throughout.)
    s = Tracker(Limits(1.0, 2.0, 3.0), dt=DT)
    top = 0
    for k in range(2000):
        y = 0.5 * np.sin(k * DT)
        s.update([y])
        st = s._state
        if st[lay.FMTOP, 0] > 0.0 and st[lay.NBAND, 0] > 1.0 and st[lay.DA2, 0] > 0.0:  # the band's increments
            top += 1
            assert st[lay.BW, 0] == 0.0
    assert top > 1000 and abs(s._state[lay.P, 0] - y) < 1e-3




def deadbeat_state():
    """The bank's state (the noisy sine above) at the first sample where the band rule sets w (the deadbeat K3), and
    the tracker's parameters (also tests/test_c_core.py's case of the C law)."""
    t = np.arange(0.0, 6.0, DT)
    y = np.sin(t) + 0.1 * np.random.default_rng(5).normal(size=t.size)
    s = Tracker(Limits(50.0, 300.0, 3000.0), dt=DT, predictor="bank")
    for yk in y:
        s.update([yk])
        st = s._state
        if st[lay.BW, 0] > 0.0 and st[lay.KW, 0] < st[lay.C_W0, 0]:
            return st.copy(), s._p.copy()
    raise AssertionError("the band rule never set w")


def test_the_law_gains_follow_the_band_verdict_even_where_w_stays_the_same():
    # docs/tracker.md section 3: kappa3 is a function of w and of whether the band rule sets w, not of history: the
    # band clearing its bound (the noise member on top) with w exactly unchanged, then setting it again, gives the
    # gains of a fresh state (KW NaN: every gain recomputed). Before session 9 K3 was recomputed only when w changed
    from refshaper.methods.tracker import _law_kernel
    st, p = deadbeat_state()
    w, root, jm = st[lay.KW, 0], st[lay.BW, 0], st[lay.JMAX, 0]
    for bw, k3 in ((0.0, 6.0 * w / jm), (root, 2.0 * (p[lay.HK] / st[lay.C_H, 0]) / jm)):
        st[lay.BW, 0] = bw  # WE (the root) kept: w the same
        fresh = st.copy()
        fresh[lay.KW, 0] = np.nan
        _law_kernel.integrate(st, DT, p)
        _law_kernel.integrate(fresh, DT, p)
        assert st[lay.KW, 0] == w and st[lay.K3, 0] == k3
        np.testing.assert_array_equal(st, fresh)
