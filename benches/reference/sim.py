#!/usr/bin/env python3
"""A researcher's own simulation of the same closed loop, without smartjoint:
the same Liang-Rogers/Brinson wires, joint moment balance and DISMC + DOB +
arbiter + thermal estimator, in numpy/scipy. Used to check trajectories against
the Rust crates and to quote a speed ratio on the same machine (BENCHMARKS-HISTORY.md).

Needs scipy (numpy comes with it): `python3 -m pip install -r benches/reference/requirements.txt`.

    python3 benches/reference/sim.py open-loop OUT.csv     # thesis Fig. 11 cycle, 1.0 A
    python3 benches/reference/sim.py bend-10 OUT.csv       # DISMC, 0 -> 10 deg, 20 s, encoder
"""
import math
import sys
import time

from scipy.optimize import brentq

# Thesis Table 1 and the calibrated rig (smartjoint-model PlantParams::thesis_joint).
RHO, CP, D, L, LC, M = 6500.0, 837.2, 0.64e-3, 20e-3, 10e-3, 4.186e-5
AC = math.pi * D * L
H, R_AVG, TA, AS, AF, EPS_L, CA = 250.0, 0.9, 20.0, 35.0, 65.0, 0.0768, 6.7e6
EA, EM, MS, MF, CM = 67e9, 26.3e9, 30.0, 20.0, 8e6
SIG_S, SIG_F, R_M, R_A = 50e6, 120e6, 0.8, 1.0
THETA_B, KB, HX = math.radians(60.0), 1.0e-3, 1.0e-3
THETA_R, LOWER = math.radians(-2.0), 0.0  # SMA_R's pre-strain; the links meet when straight
LATENT = 24.2e3  # J/kg, Flexinol
K_STRAIN = D / (2 * LC)
S_MOD = math.pi * D ** 3 / 32
DT, TAU = 1e-3, 0.05
ENC = math.radians(0.6)


class Wire:
    __slots__ = ("T", "xi", "etr", "xa", "xm", "sig")

    def __init__(self, strain):
        self.T, self.xi, self.etr, self.xa, self.xm, self.sig = TA, 1.0, max(-EPS_L, min(EPS_L, strain)), 1.0, 1.0, 0.0

    def copy(self):
        w = Wire.__new__(Wire)
        w.T, w.xi, w.etr, w.xa, w.xm, w.sig = self.T, self.xi, self.etr, self.xa, self.xm, self.sig
        return w


def modulus(xi):
    return EA + xi * (EM - EA)


def orient(s):
    x = min(1.0, max(0.0, (s - SIG_S) / (SIG_F - SIG_S)))
    return 0.5 * (1 - math.cos(math.pi * x))


def rev_curve(xm, ta):
    aa = math.pi / (AF - AS)
    return xm if ta <= AS else (0.0 if ta >= AF else 0.5 * xm * (math.cos(aa * (ta - AS)) + 1))


def fwd_curve(xa, tm):
    am = math.pi / (MS - MF)
    return xa if tm >= MS else (1.0 if tm <= MF else 0.5 * (1 - xa) * math.cos(am * (tm - MF)) + 0.5 * (1 + xa))


def latent_temperature(w, T):
    """The step's temperature once its transformation (at the committed stress)
    has paid its latent heat: T* = T + (L/c_p)(xi(T*) - xi_prev)."""
    lam = LATENT / CP
    s = abs(w.sig)
    rev = rev_curve(w.xm, T - s / CA)
    if rev < w.xi:
        curve, target = (lambda t: rev_curve(w.xm, t - s / CA)), rev
    else:
        fwd = fwd_curve(w.xa, T - s / CM)
        if not fwd > w.xi:
            return T
        curve, target = (lambda t: fwd_curve(w.xa, t - s / CM)), fwd
    a, b = sorted((T, T + lam * (target - w.xi)))
    h = lambda t: t - T - lam * (curve(t) - w.xi)
    if lam == 0.0 or h(a) >= 0:
        return a
    if h(b) <= 0:
        return b
    return brentq(h, a, b, xtol=1e-12, rtol=1e-15)


def kinetics(p, sig, T):
    aa, am = math.pi / (AF - AS), math.pi / (MS - MF)
    s = abs(sig)
    ta, tm = T - s / CA, T - s / CM
    n = p.copy()
    n.T, n.sig = T, sig
    rev = rev_curve(p.xm, ta)
    fwd = fwd_curve(p.xa, tm)
    if rev < p.xi:
        n.xi = max(rev, 0.0)
        n.etr = p.etr * n.xi / p.xi if p.xi > 0 else 0.0
        if MF < tm < MS:
            g = 0.5 * (1 - math.cos(am * (tm - MF)))
            n.xa = min(max(1 - (1 - n.xi) / g, 0.0), n.xi)
        else:
            n.xa = n.xi
    elif fwd > p.xi:
        n.xi = min(fwd, 1.0)
        n.etr += EPS_L * (n.xi - p.xi) * orient(s) * math.copysign(1.0, sig) if sig != 0 else 0.0
        if AS < ta < AF:
            n.xm = min(max(n.xi / (0.5 * (math.cos(aa * (ta - AS)) + 1)), n.xi), 1.0)
        else:
            n.xm = n.xi
    target = EPS_L * n.xi * orient(s)
    if sig > 0 and n.etr < target:
        n.etr = target
    elif sig < 0 and n.etr > -target:
        n.etr = -target
    b = EPS_L * n.xi
    n.etr = min(max(n.etr, -b), b)
    return n


def solve_wire(p, strain, T):
    f = lambda s: s - modulus(kinetics(p, s, T).xi) * (strain - kinetics(p, s, T).etr)
    g = modulus(p.xi) * (strain - p.etr)
    lo, hi, w = g - 1e6, g + 1e6, 1e6
    while f(lo) > 0:
        w *= 4
        lo -= w
    while f(hi) < 0:
        w *= 4
        hi += w
    s = brentq(f, lo, hi, xtol=1e-4, rtol=1e-15)
    return kinetics(p, s, T)


def heat(w, I, other_T, hx):
    conv = H * AC
    g = conv + hx
    teq = (conv * TA + hx * other_T) / g
    decay = math.exp(-DT * g / (M * CP))
    R = R_A + w.xi * (R_M - R_A)
    return teq + (w.T - teq) * decay + I * I * R / g * (1 - decay)


def balance(theta0, wb, wr, Tb, Tr):
    def F(th):
        b = solve_wire(wb, (THETA_B - th) * K_STRAIN, Tb)
        r = solve_wire(wr, (th - THETA_R) * K_STRAIN, Tr)
        return S_MOD * (b.sig - r.sig) - KB * th, b, r
    f0 = F(theta0)[0]
    step = 1e-6
    a = theta0
    while True:
        c = a + step if f0 > 0 else max(a - step, LOWER)
        if (F(c)[0] > 0) != (f0 > 0):
            break
        if c == LOWER:
            # Still pushing at the straight stop.
            _, b, r = F(LOWER)
            return LOWER, b, r
        a, step = c, step * 2
    th = brentq(lambda t: F(t)[0], min(a, c), max(a, c), xtol=1e-12)
    _, b, r = F(th)
    return th, b, r


class Rig:
    def __init__(self):
        self.th, self.b, self.r = 0.0, Wire(THETA_B * K_STRAIN), Wire(-THETA_R * K_STRAIN)

    def step(self, ib, ir, duration):
        for _ in range(round(duration / DT)):
            tb, tr = heat(self.b, ib, self.r.T, HX), heat(self.r, ir, self.b.T, HX)
            xb, xr = self.b.xi, self.r.xi
            lb, lr = latent_temperature(self.b, tb), latent_temperature(self.r, tr)
            self.th, self.b, self.r = balance(self.th, self.b, self.r, lb, lr)
            # The committed temperature pays exactly for the transformation found.
            self.b.T = tb + LATENT * (self.b.xi - xb) / CP
            self.r.T = tr + LATENT * (self.r.xi - xr) / CP


class Controller:
    """DISMC + DOB (back-calculation anti-windup) + arbiter + thermal estimator, the
    smartjoint-core defaults (G = 0.1, I_max = 1.25 x the T_max hold current, interlock 26 C)."""

    def __init__(self):
        k = LC * EPS_L / D
        a_a = math.pi / (AF - AS)
        K = k * a_a * math.sin(a_a * ((AS + AF) / 2 - AS))
        self.gamma = K * R_AVG / (M * CP) * TAU
        self.G = 0.1
        tmax = AF + 25
        self.tmax = tmax
        self.imax = 1.25 * math.sqrt(H * AC * (tmax - TA) / R_AVG)
        self.decay = math.exp(-TAU / (M * CP / (H * AC)))
        self.rise = R_AVG / (H * AC) * (1 - self.decay)
        self.Tb = self.Tr = TA
        self.started, self.e0, self.eps, self.eprev, self.eta = False, 0.0, 0.0, 0.0, 0.0
        self.primed, self.xprev, self.uprev, self.dhat = False, 0.0, 0.0, 0.0
        self.last = None

    def step(self, r, rn, x):
        if self.primed:
            self.dhat = x - self.xprev - self.gamma * self.uprev
        self.xprev, self.primed = x, True
        e = r - x
        if self.started:
            self.eps += self.G * self.eprev
        else:
            self.e0, self.eps, self.started = e, 0.0, True
        self.eprev = e
        self.eta = e - self.e0 + self.eps
        rest = rn - (1 - self.G) * e - x - self.dhat
        u = (rest + self.eta) / self.gamma
        # Arbiter: limits, then gates.
        mag, wire = abs(u), ("B" if u >= 0 else "R")
        own, ant = (self.Tb, self.Tr) if wire == "B" else (self.Tr, self.Tb)
        cool = ant <= 26.0
        lim = min(mag, self.imax ** 2) if cool else 0.0
        margin = (abs(self.tmax) + 1) * 1e-6
        lim = min(lim, max((self.tmax - margin - (TA + (own - TA) * self.decay)) / self.rise, 0.0))
        sgn = 1.0 if wire == "B" else -1.0
        applied = 0.0
        if mag <= 0.005 or (self.last != wire and mag <= 0.3):
            pass
        else:
            self.last = wire
            if cool:
                applied = lim
        ib = min(math.sqrt(applied), self.imax) if wire == "B" else 0.0
        ir = min(math.sqrt(applied), self.imax) if wire == "R" else 0.0
        ua, ul = sgn * applied, sgn * lim
        self.uprev = ua
        if ul != u:
            new_eta = self.gamma * ul - rest
            self.eps += new_eta - self.eta
            self.eta = new_eta
        self.Tb = TA + (self.Tb - TA) * self.decay + ib * ib * self.rise
        self.Tr = TA + (self.Tr - TA) * self.decay + ir * ir * self.rise
        return ib, ir


def open_loop(out):
    rig = Rig()
    rows = []
    for k, (ib, ir, secs) in enumerate([(1.0, 0.0, 5.0), (0.0, 0.0, 20.0), (0.0, 1.0, 5.0), (0.0, 0.0, 15.0)]):
        for _ in range(round(secs / TAU)):
            rig.step(ib, ir, TAU)
            rows.append(rig.th)
    return rows


def bend_10(out):
    rig, ctl = Rig(), Controller()
    ref = math.radians(10.0)
    rows = []
    for _ in range(400):
        meas = round(rig.th / ENC) * ENC
        ib, ir = ctl.step(ref, ref, meas)
        rows.append(rig.th)
        rig.step(ib, ir, TAU)
    return rows


def main():
    case, out = sys.argv[1], sys.argv[2]
    t0 = time.perf_counter()
    rows = {"open-loop": open_loop, "bend-10": bend_10}[case](out)
    wall = time.perf_counter() - t0
    with open(out, "w") as f:
        f.write("sample,angle_rad\n")
        for i, th in enumerate(rows):
            f.write(f"{i},{th:.9f}\n")
    print(f"{case}: {len(rows)} samples ({len(rows) * TAU:.1f} s simulated) in {wall:.2f} s wall")


if __name__ == "__main__":
    main()
