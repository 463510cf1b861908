"""A slow, plain-Python twin of the tracking generator, written from docs/tracker.md (no numba, no kernel code).

Per axis, per sample: the predictor of order 4 (position .. jerk, white snap) or 3 (position .. acceleration, white
jerk; ``opts["order"]``) (noise estimate from third differences, Kalman start-up with a buffered replay,
fading-memory gains, the innovation gate; or, with ``opts["bank"]``, the bank of steady white-jerk Kalman filters over
log-spaced bandwidths weighted by their innovation likelihood with forgetting, docs/tracker.md section 4), then the
tracking law over the interval in equal steps, each jerk
passed through the safety filter; the state advances exactly for a constant jerk. Scalars and lists only, so that an
indexing slip in the kernel's state layout cannot be copied here.
"""

from __future__ import annotations

import math

import numpy as np

EPS = 2.220446049250313e-16
AUTH_FLOOR = 0.1  # docs/tracker.md, section 3: the braking authority left by the feedforward, at least 0.1 A (0.1 J)


def v_stop(v, a, J, hmax):
    d = a * a / (2.0 * J) + min(abs(a) * hmax / 2.0, J * hmax * hmax / 8.0)
    return v + d if a > 0 else v - d


def brake(a, J, h):
    return -min(J, a / h) if a > 0 else (min(J, -a / h) if a < 0 else 0.0)


def step_ok(v, a, j, vlo, vhi, A, J, h, hmax):
    a1 = a + j * h
    v1 = v + a * h + j * h * h / 2.0
    margin = 4.0 * EPS * (abs(vhi) + abs(vlo)) * (abs(a1) / (J * h) + 2.0)
    if abs(a1) > A or not (vlo <= v1 <= vhi):
        return False
    if not (vlo + margin <= v_stop(v1, a1, J, hmax) <= vhi - margin):
        return False
    if a * a1 < 0 and not (vlo <= v - a * a / (2.0 * j) <= vhi):
        return False
    return True


def safe_jerk(v, a, jn, vlo, vhi, A, J, h, hmax):
    """The filter by its definition: j_nom if feasible, else the feasible jerk closest to it on the segment toward
    the braking jerk (by bisection; the kernel finds the same interval end analytically, to rounding)."""
    js = brake(a, J, h)
    if not math.isfinite(jn):
        return js
    jn = min(max(jn, -J), J)
    if step_ok(v, a, jn, vlo, vhi, A, J, h, hmax):
        return jn
    lo, hi = 0.0, 1.0
    for _ in range(60):
        mid = (lo + hi) / 2.0
        if step_ok(v, a, (1 - mid) * jn + mid * js, vlo, vhi, A, J, h, hmax):
            hi = mid
        else:
            lo = mid
    return js if hi == 1.0 else (1 - hi) * jn + hi * js


def sig(x):  # the paper's sigma(x) = (1 - exp(-x)) / (1 + exp(-x)) = tanh(x / 2)
    e = math.exp(-abs(x))
    return math.copysign((1.0 - e) / (1.0 + e), x)


class Axis:
    """One axis of the tracker; ``update(y, dt)`` returns ``(p, v, a, jerk)`` at the sample."""

    def __init__(self, y0, p0, v0, a0, lims, design, opts):
        self.vlo, self.vhi, self.A, self.J = lims
        self.h_max, self.q, self.noise = design
        self.o = opts  # gate, k_accept, c_clip, t_ewma, n_warm, beta, floor, c_omega, hk, b1, b2, [c_e, order]
        self.m = opts.get("order", 4)  # the predictor's number of states
        self.p, self.v, self.a, self.j = p0, v0, a0, 0.0
        self.v0 = v0
        self.held = y0
        self.s2, self.nd3, self.ys, self.dts = 0.0, 0, [], []
        self.s2f, self.rf, self.nm_top = 0.0, 0.0, False
        self.n = 0
        self.rej, self.snu, self.fade, self.nkf = 0, 0.0, False, 0
        self.we = math.inf
        self.x = [0.0] * 4  # the jerk estimate x[3] stays 0 for order 3
        self.P = [[0.0] * self.m for _ in range(self.m)]
        self.buf, self.bufi = [], []
        self.bank = opts.get("bank")  # rows (log omega, g0, g1, g2, 1/S, log(S)/2, px, pv, pa, S) per member, or None
        self.members, self.ll, self.std = [], [], (0.0, 0.0, 0.0)
        self.shadow, self.sl, self.sa, self.l0, self.g, self.primed = [], [], [], [], 0.0, None  # the hand-over
        self.pn = 0
        self.s_mix = 0.0
        self.jf, self.a_prev = 0.0, 0.0  # order 3: the law's jerk feedforward, the acceleration estimate it followed
        self.nband, self.d2, self.fed = 0, [0.0, 0.0, 0.0], (y0, v0, 0.0)
        self.bound = False  # the band rule has set a bound (the kernel's BW > 0)
        self.estimate(y0, 0.0)
        self.fed = tuple(self.x[:3])

    # --- the bank (docs/tracker.md, section 4)
    def shadow_update(self, y, dt, R, reject, ready):
        """The start-up's shadow bank (docs/tracker.md s.4, the hand-over): each member's model as a Kalman filter
        beside the start-up filter, from its estimate and covariance at its first correction where the hand-over can
        come (``ready``) on; only their likelihoods outlive the start-up (bank_start's ``l0``, the noise part at the
        hand-over's noise estimate). ``pn``: 0 before it starts, 1 running, -1 stopped (not finite)."""
        if self.nkf == 1 and not reject:
            self.pn = 0
        if self.pn == 0:
            if ready and not reject:
                p3 = np.array(self.P)[:3, :3] / R  # over R
                self.shadow = [(np.array(self.x[:3], float), p3.copy()) for _ in self.bank]
                self.sl, self.sa, self.pn = [0.0] * len(self.bank), [0.0] * len(self.bank), 1
            return
        if self.pn < 0:
            return
        gam = math.exp(-dt / self.o["t_forget"])
        f = np.array([[1.0, dt, dt * dt / 2], [0.0, 1.0, dt], [0.0, 0.0, 1.0]])
        qj = np.array([[dt ** 5 / 20, dt ** 4 / 8, dt ** 3 / 6], [dt ** 4 / 8, dt ** 3 / 3, dt ** 2 / 2],
                       [dt ** 3 / 6, dt ** 2 / 2, dt]])
        for i, b in enumerate(self.bank):
            x, p = self.shadow[i]
            x = f @ x
            p = f @ p @ f.T + math.exp(6 * b[0]) * dt * qj  # white jerk at q_i / R = omega_i^6 dt
            if not reject:
                s = max(p[0, 0], 0.0) + 1.0
                k = p[:, 0] / s
                nu = y - x[0]
                x = x + k * nu
                p = p - np.outer(k, k) * s
                self.sl[i] = gam * self.sl[i] - math.log(s) / 2
                self.sa[i] = gam * self.sa[i] + nu * nu / s
            if not (np.all(np.isfinite(x)) and np.all(np.isfinite(p)) and math.isfinite(self.sl[i] + self.sa[i])):
                self.pn = -1
                return
            self.shadow[i] = (x, p)

    def bank_start(self):
        self.members = [list(self.x[:3]) for _ in self.bank]
        self.ll = [0.0] * len(self.bank)
        l0 = [self.sl[i] - self.sa[i] / (2 * self.R) for i in range(len(self.bank))]  # at the hand-over's R
        self.l0 = [v - max(l0) for v in l0]  # the shadows' likelihoods, for the sd only
        self.g, self.pn = (1.0 if self.pn > 0 and all(map(math.isfinite, self.l0)) else 0.0), 0
        self.s_mix = sum(b[9] for b in self.bank) / len(self.bank)
        self.ed2 = [0.0, 0.0, 0.0]
        self.nm, self.nm_l, self.nm_awake = list(self.x[:3]), 0.0, True  # the noise member starts with them
        self.nm_top = True

    def bank_update(self, y, dt, R, reject, we):
        gam = math.exp(-dt / self.o["t_forget"])
        for i, b in enumerate(self.bank):
            x0, x1, x2 = self.members[i]
            x0, x1 = x0 + dt * x1 + dt * dt / 2 * x2, x1 + dt * x2
            if not reject:
                nu = y - x0
                x0, x1, x2 = x0 + b[1] * nu, x1 + b[2] * nu / dt, x2 + b[3] * nu / dt ** 2
                self.ll[i] = gam * self.ll[i] - nu * nu * b[4] / (2 * R) - b[5]  # -nu^2 / (2 S R) - log(S) / 2
            self.members[i] = [x0, x1, x2]
        if not reject:  # the mean square of the two fastest members' difference, over the likelihoods' memory
            self.ed2 = [self.ed2[k] + (1 - gam) * ((self.members[0][k] - self.members[1][k]) ** 2 - self.ed2[k])
                        for k in range(3)]
        xs = [list(m) for m in self.members]
        ll = list(self.ll)
        ss = [b[9] for b in self.bank]
        pv = [[R * b[6], R * b[7], R * b[8]] for b in self.bank]
        lo = [b[0] for b in self.bank]
        # the noise member (docs/tracker.md section 4): the order-3 fading observer at omega_e, in the mixture only
        # where omega_e exceeds the fastest member's bandwidth
        if we > self.o["w_max"]:
            rho = math.exp(-we * dt)
            if self.nm_awake:
                x0, x1, x2 = self.nm
                x0, x1 = x0 + dt * x1 + dt * dt / 2 * x2, x1 + dt * x2
            else:  # waking: from the mixture's prediction, as likely as the best member
                x0, x1, x2 = self.x[:3]
                self.nm_l = max(self.ll)
            sf = self.ratio3(rho)
            if not reject:
                g = self.gains3(rho)
                nu = y - x0
                x0, x1, x2 = x0 + g[0] * nu, x1 + g[1] * nu / dt, x2 + g[2] * nu / dt ** 2
                self.nm_l = gam * self.nm_l - nu * nu / (2 * sf * R) - math.log(sf) / 2
            self.nm, self.nm_awake = [x0, x1, x2], True
            self.nm_top = self.nm_l >= max(self.ll)
            s = 1 - rho
            px = s * (19 * rho ** 4 + 24 * rho ** 3 + 16 * rho ** 2 + 6 * rho + 1) / (1 + rho) ** 5
            pvv = s ** 3 * (49 * rho ** 2 + 50 * rho + 13) / (2 * (1 + rho) ** 5) / dt ** 2
            pa = 6 * s ** 5 / (1 + rho) ** 5 / dt ** 4
            xs.append(self.nm)
            ll.append(self.nm_l)
            ss.append(sf)
            pv.append([R * px, R * pvv, R * pa])
            lo.append(math.log(min(we, 1 / dt)))
        else:
            self.nm_awake = self.nm_top = False
            # the bank's edge: the fastest member's lag is part of its variance (docs/tracker.md s.4, "The uncertainty
            # published"): the mean square of x_0 - x_1 beyond its value under member 0's model, times 1 / (r^(3-k) - 1)^2
            r = math.exp(lo[0] - lo[1])
            dtn = self.o["dt"]  # the nominal period of the members' gains
            e0 = edge_variance(self.o["w_max"] * dtn, self.bank[0][1:4], self.bank[1][1:4], dtn)
            pv[0] = [pv[0][k] + max(self.ed2[k] - R * e0[k], 0.0) / (r ** (3 - k) - 1.0) ** 2 for k in range(3)]
        top = max(ll)
        w = [math.exp(v - top) for v in ll]
        ws = sum(w)
        w = [v / ws for v in w]
        mean = [sum(w[i] * xs[i][k] for i in range(len(w))) for k in range(3)]
        var = [sum(w[i] * (pv[i][k] + (xs[i][k] - mean[k]) ** 2) for i in range(len(w))) for k in range(3)]
        self.x = mean + [0.0]
        self.std = tuple(math.sqrt(v) for v in var)
        self.s_mix = sum(w[i] * ss[i] for i in range(len(w)))
        # the primed posterior: weights exp(l_i + g L0_i) (the noise member's exp(l_f)), until g stops moving them
        self.primed = None
        if self.g > 0.0:
            if not reject:
                self.g *= gam
            if self.g * (max(self.l0) - min(self.l0)) < 2.0 ** -52:
                self.g = 0.0
                return
            lp = [ll[i] + self.g * self.l0[i] if i < len(self.bank) else ll[i] for i in range(len(ll))]
            top = max(lp)
            w = [math.exp(v - top) for v in lp]
            w = [v / sum(w) for v in w]
            pm = [sum(w[i] * xs[i][k] for i in range(len(w))) for k in range(3)]
            pvar = [sum(w[i] * (pv[i][k] + (xs[i][k] - pm[k]) ** 2) for i in range(len(w))) for k in range(3)]
            self.primed = (pm, [math.sqrt(v) for v in pvar])
            self.std = tuple(math.sqrt(pvar[k] + (mean[k] - pm[k]) ** 2) for k in range(3))

    def output_std(self):
        """The output's sd ``sqrt((o - e)^2 + s^2)`` about the posterior (the primed one where it runs)."""
        e, s = self.primed if self.primed else (self.x[:3], self.std)
        return tuple(math.sqrt((o - e[k]) ** 2 + s[k] ** 2) for k, o in enumerate((self.p, self.v, self.a)))

    def we_f(self, dt):  # the noise member's bandwidth (q / (R_f dt))^(1/6)
        return (self.q / (self.rf * dt)) ** (1.0 / 6.0)

    @staticmethod
    def gains3(rho):  # the order-3 fading gains L_i dt^i (a triple eigenvalue rho)
        return [1 - rho ** 3, 1.5 * (1 - rho) ** 2 * (1 + rho), (1 - rho) ** 3]

    @staticmethod
    def ratio3(rho):  # its steady innovation variance / sigma^2
        return 2 * (rho * rho + 5 * rho + 10) / (1 + rho) ** 5

    # --- predictor
    def prior(self, pos_var):
        vm = max(self.vhi, -self.vlo)
        d = [pos_var, vm * vm, self.A ** 2, self.J ** 2][:self.m]
        self.P = [[d[i] if i == k else 0.0 for k in range(self.m)] for i in range(self.m)]

    def predict(self, dt):
        x = self.x
        self.x = [x[0] + dt * x[1] + dt ** 2 / 2 * x[2] + dt ** 3 / 6 * x[3], x[1] + dt * x[2] + dt ** 2 / 2 * x[3],
                  x[2] + dt * x[3], x[3]]

    def kf_predict(self, dt):
        # the chain of m integrators, F_ik = dt^(k-i) / (k-i)!, driven by white noise of intensity q on its last
        # derivative: Q_ik = q dt^(2m-1-i-k) / ((m-1-i)! (m-1-k)! (2m-1-i-k))
        m = self.m
        F = [[dt ** (k - i) / math.factorial(k - i) if k >= i else 0.0 for k in range(m)] for i in range(m)]
        FP = [[sum(F[i][r] * self.P[r][k] for r in range(m)) for k in range(m)] for i in range(m)]
        P = [[sum(FP[i][r] * F[k][r] for r in range(m)) for k in range(m)] for i in range(m)]
        for i in range(m):
            for k in range(m):
                e = 2 * m - 1 - i - k
                P[i][k] += self.q * dt ** e / (math.factorial(m - 1 - i) * math.factorial(m - 1 - k) * e)
        self.P = [[(P[i][k] + P[k][i]) / 2 for k in range(m)] for i in range(m)]

    def startup_increments(self, R):
        """The bank's start-up: the mean squares K_i^2 S of the start-up filter's correction under its own model are
        the increments the law's feedforward room reads until the band rule measures its own (docs section 4)."""
        if self.bank and self.o.get("band"):
            S = self.P[0][0] + R
            self.d2 = [(self.P[i][0] / S) ** 2 * S for i in range(3)]

    def kf_correct(self, nu, R):
        m = self.m
        S = self.P[0][0] + R
        K = [self.P[i][0] / S for i in range(m)]
        self.P = [[self.P[i][k] - K[i] * K[k] * S for k in range(m)] for i in range(m)]
        self.x = [self.x[i] + K[i] * nu for i in range(m)] + self.x[m:]
        return K[0]

    def ratio(self, rho):  # steady innovation variance / sigma^2 of the fading-memory observer
        r1 = 1 + rho
        if self.m == 3:
            return 2 * (rho ** 2 + 5 * rho + 10) / r1 ** 5
        return 2 * (rho ** 3 + 7 * rho ** 2 + 21 * rho + 35) / r1 ** 7

    def gains(self, rho):  # L_i dt^i: an m-fold eigenvalue rho of (I - L H) F
        s = 1 - rho
        if self.m == 3:
            return [1 - rho ** 3, 1.5 * s * s * (1 + rho), s ** 3]
        return [1 - rho ** 4, s * s * (11 * rho ** 2 + 14 * rho + 11) / 6, 2 * s ** 3 * (1 + rho), s ** 4]

    def estimate(self, y, dt):
        self._estimate(y, dt)
        if not (self.bank and self.fade):  # the Kalman filter's own variances (start-up, re-acquisition)
            self.std = tuple(math.sqrt(self.P[k][k]) for k in range(3))
            self.primed = None

    def _estimate(self, y, dt):
        o = self.o
        auto = self.noise < 0
        even = self.n >= 3 and abs(dt - self.dts[-1]) <= 1e-6 * dt and abs(dt - self.dts[-2]) <= 1e-6 * dt
        d3_gate = y - 3 * self.ys[-1] + 3 * self.ys[-2] - self.ys[-3] if even else math.nan
        if auto:
            if even:
                d3 = y - 3 * self.ys[-1] + 3 * self.ys[-2] - self.ys[-3]
                if self.bank:  # the noise member's estimate: the part beyond what a jerk within J makes
                    zf = max(abs(d3) - self.J * dt ** 3, 0.0) ** 2 / 20
                    if self.nd3 + 1 > 4:
                        zf = min(zf, o["c_clip"] ** 2 * self.s2f)
                    self.s2f += max(dt / o["t_ewma"], 1.0 / (self.nd3 + 1)) * (zf - self.s2f)
                if self.m == 3 and not self.bank:  # a jerk within J makes up to J dt^3 of it: not noise (section 4)
                    d3 = max(abs(d3) - self.J * dt ** 3, 0.0)
                z = d3 * d3 / 20
                m = self.nd3 + 1
                if m > 4:
                    z = min(z, o["c_clip"] ** 2 * self.s2)
                self.s2 += max(dt / o["t_ewma"], 1.0 / m) * (z - self.s2)
                self.nd3 = m
            sigma = math.sqrt(self.s2 / o["beta"]) if self.nd3 > 0 else 0.0
        else:
            sigma = self.noise
        sigma = max(sigma, o["floor"] * (1 + abs(y)))
        R = sigma * sigma
        self.R = R  # (the hand-over scores the shadows at it)
        sf = (math.sqrt(self.s2f / o["beta"]) if self.nd3 > 0 else 0.0) if auto else self.noise
        self.rf = max(sf, o["floor"] * (1 + abs(y))) ** 2
        self.ys = (self.ys + [y])[-3:]
        self.dts = (self.dts + [dt])[-2:] if self.n > 0 else [0.0, 0.0]
        self.we = (self.q / (R * dt)) ** (1.0 / (2 * self.m)) if R > 0 and dt > 0 else math.inf
        n = self.n
        self.n += 1
        if n == 0:
            self.x = [y, self.v0, 0.0, 0.0]
            self.prior(R)
            self.buf, self.bufi = [y], [0.0]
            return
        if auto and n < o["n_warm"]:
            self.buf.append(y)
            self.bufi.append(dt)
            if self.nd3 < 3:  # too few third differences to tell noise from motion: the level only
                self.x[0] = y
                return
            self.x = [self.buf[0], self.v0, 0.0, 0.0]
            self.prior(R)
            for yi, di in zip(self.buf[1:], self.bufi[1:]):
                self.predict(di)
                self.kf_predict(di)
                self.startup_increments(R)
                self.kf_correct(yi - self.x[0], R)
            return
        self.predict(dt)
        rho = math.exp(-self.we * dt)
        if self.fade:
            scale2 = max((self.s_mix if self.bank else self.ratio(rho)) * R, self.snu)
        else:
            self.kf_predict(dt)
            scale2 = self.P[0][0] + R
        nu = y - self.x[0]
        if self.fade:
            self.snu += dt / o["t_ewma"] * (min(nu * nu, o["c_clip"] ** 2 * scale2) - self.snu)
        # order 3 (fading): a jerk within J adds at most J dt^3 / (1 - rho)^3 to the innovation: never an outlier
        sg = 1 - math.exp(-self.we * dt)
        mj = (self.J * dt ** 3 / sg ** 3 if sg > 0 else math.inf) if (self.m == 3 and not self.bank) else 0.0
        # the bank: where the noise member is the most likely, a sample a jerk within J makes is no outlier
        feasible = (self.bank and self.fade and self.nm_top
                    and abs(d3_gate) <= self.J * dt ** 3 + o["gate"] * math.sqrt(20 * self.rf))
        if abs(nu) > o["gate"] * math.sqrt(scale2) + mj and not feasible:
            self.rej += 1
            if self.rej <= o["k_accept"]:
                if self.bank and self.fade:
                    self.bank_update(y, dt, R, True, self.we_f(dt))
                elif self.bank:
                    self.shadow_update(y, dt, R, True, False)
                return
            self.rej = 0
            self.prior(nu * nu)
            self.fade, self.nkf = False, 0
        else:
            self.rej = 0
        if self.fade and self.bank:
            self.bank_update(y, dt, R, False, self.we_f(dt))
        elif self.fade:
            g = self.gains(rho)
            self.x = [self.x[i] + g[i] * nu / dt ** i for i in range(self.m)] + self.x[self.m:]
        else:
            self.startup_increments(R)
            k0 = self.kf_correct(nu, R)
            self.std = tuple(math.sqrt(self.P[k][k]) for k in range(3))
            self.nkf += 1
            if self.bank:
                self.shadow_update(y, dt, R, False, not auto or self.nd3 >= o["n_warm"])
            if k0 <= 1 - rho ** self.m and self.nkf >= self.m and (not auto or self.nd3 >= o["n_warm"]):
                self.fade = True
                self.snu = self.ratio(rho) * R
                if self.bank:
                    self.bank_start()
                    self.snu = self.s_mix * R

    # --- tracking law and filter
    def capped(self, m, k, e, b):
        c = m * sig(k * e)
        cap = math.sqrt(2 * b * abs(e))
        return min(max(c, -cap), cap)

    def capped_jerk(self, m, k, e, b):
        c = m * sig(k * e)
        u = b * b / (2 * self.J)
        cap = math.sqrt(u * u + 2 * b * abs(e)) - u
        return min(max(c, -cap), cap)

    def integrate(self, dt):
        o = self.o
        n = max(1, math.ceil(dt / self.h_max * (1 - 1e-12)))
        h = dt / n
        w0 = min(o["c_omega"] * self.J / self.A, o["hk"] / (3 * h))
        w = min(w0, o.get("c_e", 1.0) * self.we)
        m1 = max(self.vhi, -self.vlo)
        k1, k2, k3 = 2 * (w / 3) / m1, 2 * w / self.A, 6 * w / self.J
        if self.bank and self.o.get("band") and self.bound and w < w0:  # the band rule sets w: kappa3 h = 1
            k3 = 2 * (o["hk"] / h) / self.J
        x0, x1, x2, x3 = self.x
        if self.m == 3:  # no jerk estimate: the slope of a^ over the interval, low-passed at the law's bandwidth w ...
            g = min(1.0, w * dt)
            self.jf += g * ((x2 - self.a_prev) / dt - self.jf)
            self.a_prev = x2
            f = 1.0
            if self.bank and self.o.get("band"):  # ... its noise within the room the feedback's leaves
                sr, sv, sa = (math.sqrt(q) for q in self.d2)
                room = self.J - (3 * w * sa + 3 * w * w * sv + w ** 3 * sr)
                sj = sa * math.sqrt(g / (2 - g)) / dt
                f = min(1.0, max(room, 0.0) / sj) if sj > 0 else 1.0
            x3 = f * self.jf
        for i in range(n):
            tau = -dt + i * h
            r = x0 + tau * x1 + tau ** 2 / 2 * x2 + tau ** 3 / 6 * x3
            vh = min(max(x1 + tau * x2 + tau ** 2 / 2 * x3, self.vlo), self.vhi)
            ah = min(max(x2 + tau * x3, -self.A), self.A)
            jh = min(max(x3, -self.J), self.J)
            b1 = o["b1"] * max(self.A - abs(ah), AUTH_FLOOR * self.A)  # the authority the feedforward leaves
            taken = abs(jh)  # the jerk the feedforward takes
            b2 = o["b2"] * max(self.J - taken, AUTH_FLOOR * self.J)
            v_cmd = min(max(vh - self.capped_jerk(m1, k1, self.p - r, b1), self.vlo), self.vhi)
            a_cmd = min(max(ah - self.capped(self.A, k2, self.v - v_cmd, b2), -self.A), self.A)
            jn = min(max(jh - self.J * sig(k3 * (self.a - a_cmd)), -self.J), self.J)
            j = safe_jerk(self.v, self.a, jn, self.vlo, self.vhi, self.A, self.J, h, self.h_max)
            self.p += h * self.v + h * h / 2 * self.a + h ** 3 / 6 * j
            self.v += h * self.a + h * h / 2 * j
            self.a += h * j
            self.j = j

    def band(self, dt):
        """The law's bandwidth from the estimate's increments (``_band_kernel``): the root of the RMS jerk demand
        ``3 w s_a + 3 w^2 s_v + w^3 s_r = J``, by bisection."""
        r, v, a = self.x[:3]
        if not self.fade:
            self.nband = 0
            self.bound = False
        else:
            m = self.nband + 1
            if m > 1:
                d = (r - (self.fed[0] + dt * self.fed[1] + dt * dt / 2 * self.fed[2]), v - (self.fed[1] + dt * self.fed[2]),
                     a - self.fed[2])
                g = max(dt / self.o["t_ewma"], 1.0 / (m - 1))
                self.d2 = [q + g * (di * di - q) for q, di in zip(self.d2, d)]
                sr, sv, sa = (math.sqrt(q) for q in self.d2)
                if self.nm_top:  # the noise member on top: a clean record, no bound (_band_kernel)
                    self.bound = False
                elif sr > 0 or sv > 0 or sa > 0:
                    demand = lambda w: 3 * w * sa + 3 * w * w * sv + w ** 3 * sr  # noqa: E731
                    lo, hi = 0.0, 1.0
                    while demand(hi) < self.J:
                        hi *= 2.0
                    for _ in range(200):
                        mid = 0.5 * (lo + hi)
                        lo, hi = (mid, hi) if demand(mid) < self.J else (lo, mid)
                    self.we = 0.5 * (lo + hi)
                    self.bound = True
            self.nband = m
        self.fed = (r, v, a)

    def update(self, y, dt):
        if not math.isfinite(y):
            y = self.held
        self.held = y
        self.estimate(y, dt)
        if self.bank and self.o.get("band"):
            self.band(dt)
        self.integrate(dt)
        return self.p, self.v, self.a, self.j


def twin_input(kind: str, seed: int, dt: float, n: int = 700):
    """The sample times and values the kernel-vs-twin tests feed both: a sinusoid with a step (``clean``), with noise,
    with noise and outliers, or a sinusoid at irregular times."""
    rng = np.random.default_rng(seed)
    t = dt * np.arange(n)
    x = 3.0 * np.sin(0.5 * t) + (0.5 * t > 1.5) * 2.0
    if kind in ("noise", "outliers"):
        x = x + 0.05 * rng.normal(size=n)
    if kind == "outliers":
        x[rng.integers(50, n, 8)] += 5.0
    if kind == "irregular":
        t = np.cumsum(dt * rng.uniform(0.5, 1.5, n))
        x = 3.0 * np.sin(0.5 * t)
    return t, x


def edge_variance(w0dt, g0, g1, dt):
    """The variance over R of x_0 - x_1 under member 0's model (scipy's Lyapunov solver on the joint errors
    e_i <- (I - L_i H)(F e_i + w) - L_i v; dt = 1 units, then x, dx, ddx)."""
    import numpy as np
    from scipy.linalg import solve_discrete_lyapunov

    F = np.array([[1.0, 1.0, 0.5], [0.0, 1.0, 1.0], [0.0, 0.0, 1.0]])
    QJ = np.array([[1 / 20, 1 / 8, 1 / 6], [1 / 8, 1 / 3, 1 / 2], [1 / 6, 1 / 2, 1.0]])
    A, B, Bv = np.zeros((6, 6)), np.zeros((6, 3)), np.zeros(6)
    for b, g in ((0, g0), (3, g1)):
        ik = np.eye(3) - np.outer(g, [1.0, 0.0, 0.0])
        A[b:b + 3, b:b + 3], B[b:b + 3], Bv[b:b + 3] = ik @ F, ik, -np.asarray(g)
    C = solve_discrete_lyapunov(A, w0dt ** 6 * B @ QJ @ B.T + np.outer(Bv, Bv))
    return [(C[k, k] + C[3 + k, 3 + k] - 2 * C[k, 3 + k]) / dt ** (2 * k) for k in range(3)]
