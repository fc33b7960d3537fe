#!/usr/bin/python3
"""plots.py OUTDIR -- the figures and margins of validation/stability/README.md from the
runs of run.sh (Debian's python3 with numpy and matplotlib; scipy, if present, for the
eigenvalues of the unstable variant's linearization)."""
import cmath
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
sys.path.insert(0, os.path.join(here, "../../tests/ac"))
import inject  # noqa: E402
import rawcmp  # noqa: E402
import zsplit  # noqa: E402

out = sys.argv[1]
deg = lambda z: np.degrees(np.angle(z))


def margins(name, f, zs, zin):
    """Middlebrook: the gain margin min |Zin|/|Zs| (dB) and, where |Zs/Zin| crosses 1,
    the phase margin 180 - |arg(Zs/Zin)|."""
    f = np.asarray(f)
    t = np.asarray(zs) / np.asarray(zin)
    r = -20 * np.log10(np.abs(t))
    k = int(np.argmin(r))
    print("%s: min |Zin|/|Zs| = %.2f dB at %.4g Hz (|Zs| %.3g ohm, |Zin| %.3g ohm)"
          % (name, r[k], f[k], abs(zs[k]), abs(zin[k])))
    cross = np.where(np.diff(np.sign(np.abs(t) - 1)) != 0)[0]
    for c in cross:
        print("   |Zs| = |Zin| at %.4g Hz: arg(Zs/Zin) = %.1f deg" % (f[c], deg(t[c])))
    # Nyquist on Tm = Zs/Zin: where |Tm| > 1 and Tm crosses the negative real axis, the
    # locus passes outside -1 (an encirclement): the link is unstable
    big = np.abs(t) > 1
    neg = np.where(big[:-1] & big[1:] & (np.sign(t.imag[:-1]) != np.sign(t.imag[1:]))
                   & (t.real[:-1] < 0))[0]
    for c in neg:
        print("   Tm = Zs/Zin crosses the negative real axis at %.4g Hz with |Tm| = %.3g > 1: "
              "it encircles -1, unstable (Nyquist)" % (f[c], abs(t[c])))
    if len(cross) and not len(neg):
        print("   |Tm| > 1 only where Tm stays off the negative real axis: no encirclement")
    if not len(cross):
        print("   |Zs| < |Zin| everywhere from %.3g to %.3g Hz: Middlebrook's condition holds"
              % (f[0], f[-1]))


# --- 1. the drive's input impedance: linearized vs injection vs -V^2/P
names, cols = rawcmp.read(os.path.join(out, "zin.ac.raw"))
fz = np.array([z.real for z in cols[0]])
zin = -1 / np.array(cols[names.index("i(vd1)")])
tab = np.loadtxt(os.path.join(out, "drive_zin.tab"))
zi = tab[:, 3] + 1j * tab[:, 4]
tn, tc = inject.read_real(os.path.join(out, "zin.raw"))
rinc = -tc[tn.index("v(p1)")][-1] / -tc[tn.index("i(vd1)")][-1]
fig, ax = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
ax[0].loglog(fz, np.abs(zin), label="linearized at 2 s (.ac, ac_at=2)")
ax[0].loglog(tab[:, 0], np.abs(zi), "o", label="injection, DFT over whole periods")
ax[0].axhline(abs(rinc), ls="--", c="gray", label="|-V^2/P| = %.4g ohm" % abs(rinc))
ax[0].set_ylabel("|Zin| (ohm)")
ax[0].legend()
ax[0].set_title("IFOC drive: dc-link input impedance per rail (rails' common mode)")
ax[1].semilogx(fz, deg(zin))
ax[1].semilogx(tab[:, 0], deg(zi), "o")
ax[1].set_ylabel("arg Zin (deg)")
ax[1].set_xlabel("f (Hz)")
ax[1].grid(True, which="both", alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(here, "fig_drive_zin.png"), dpi=110)

# --- 2. the ship's rail 1 at 30 s: source and load impedances, stable and unstable
f, zs, zl = zsplit.split(os.path.join(out, "ship_rails.ac.raw"), "x1.", 4e-3)
fu, zsu, zlu = zsplit.split(os.path.join(out, "ship_rails_unstable.ac.raw"), "x1.", 1e-3)
tn, tc = inject.read_real(os.path.join(out, "ship_rails.raw"))
v0, i0 = tc[tn.index("v(x1.p1)")][-1], tc[tn.index("i(x1.ldc1)")][-1]
print("ship at 30 s, IPS 1 rail 1: V = %.5g V, rectifier current %.5g A, P = %.4g MW, "
      "-V^2/P = %.4g ohm" % (v0, i0, v0 * i0 / 1e6, -v0 / i0))
margins("ship rail 1 (Cdc 4 mF, stabilizer ks=2)", f, zs, zl)
margins("unstable variant (Cdc 1 mF, ks=0)", fu, zsu, zlu)
fig, ax = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True)
ax[0].loglog(f, np.abs(zs), label="Zs: generator+filter+bridge+Ldc+Cdc 4 mF")
ax[0].loglog(f, np.abs(zl), label="Zin: cells+motor+IFOC, stabilizer ks=2")
ax[0].loglog(fu, np.abs(zsu), "--", label="Zs with Cdc 1 mF")
ax[0].loglog(fu, np.abs(zlu), "--", label="Zin without stabilizer (ks=0)")
ax[0].set_ylabel("|Z| (ohm)")
ax[0].legend(fontsize=8)
ax[0].set_title("Ship at 30 s, IPS 1 rail 1 (rails' common mode), linearized")
ax[1].semilogx(f, deg(zs))
ax[1].semilogx(f, deg(zl))
ax[1].semilogx(fu, deg(zsu), "--")
ax[1].semilogx(fu, deg(zlu), "--")
ax[1].set_ylabel("arg Z (deg)")
ax[1].set_xlabel("f (Hz)")
for a in ax:
    a.grid(True, which="both", alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(here, "fig_ship_rail.png"), dpi=110)

# --- 3. the unstable variant's transient after the kick, and its growth
tn, tc = inject.read_real(os.path.join(out, "ship_rails_unstable.raw"))
t = np.array(tc[0])
p = [np.array(tc[tn.index("v(x1.p%d)" % r)]) for r in (1, 2, 3)]
fig, ax = plt.subplots(figsize=(7.5, 4))
for r in range(3):
    ax.plot(t, p[r], label="v(x1.p%d)" % (r + 1))
ax.set_xlim(29.99, 30.2)
ax.set_xlabel("t (s)")
ax.set_ylabel("link voltage (V)")
ax.set_title("1 mF links without the stabilizer: a 10 A, 1 ms kick at 30.01 s")
ax.legend()
ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(os.path.join(here, "fig_unstable.png"), dpi=110)


def growth(sig, t0, t1):
    m = (t >= t0) & (t <= t1)
    tt, x = t[m], sig[m] - sig[m].mean()
    cr = [tt[i] - x[i] * (tt[i + 1] - tt[i]) / (x[i + 1] - x[i])
          for i in range(len(x) - 1) if x[i] < 0 <= x[i + 1]]
    pk = [(a, np.abs(x[(tt >= a) & (tt < b)]).max()) for a, b in zip(cr, cr[1:])]
    f = (len(cr) - 1) / (cr[-1] - cr[0])
    g = (math.log(pk[-1][1]) - math.log(pk[0][1])) / (pk[-1][0] - pk[0][0])
    return f, g, len(cr) - 1


for name, sig in (("common mode (p1+p2+p3)/3", (p[0] + p[1] + p[2]) / 3),
                  ("rail 1 against 2 and 3, p1-(p2+p3)/2", p[0] - (p[1] + p[2]) / 2)):
    fr, g, nper = growth(sig, 30.015, 30.07)
    print("transient, %s: %.4g Hz, growth %.4g 1/s (30.015..30.07 s, %d periods)" % (name, fr, g, nper))

try:
    import scipy.linalg as sl

    lines = open(os.path.join(out, "ship_rails_unstable.jac")).read().split("\n")
    n, _ = map(int, lines[0].split())
    G = np.zeros((n, n))
    C = np.zeros((n, n))
    for ln in lines[n + 1:]:
        if ln.strip():
            r, c, g, cc = ln.split()
            G[int(r) - 1, int(c) - 1] += float(g)
            C[int(r) - 1, int(c) - 1] += float(cc)
    w = sl.eig(G, -C, right=False)
    w = w[np.isfinite(w) & (np.abs(w) < 1e7) & (w.imag >= 0)]
    for lam in sorted(w, key=lambda z: -z.real)[:3]:
        if lam.real > 1e-3:
            print("linearization eigenvalue %.4g %+.4gj: %.4g Hz, growth %.4g 1/s"
                  % (lam.real, lam.imag, lam.imag / 2 / math.pi, lam.real))
except ImportError:
    print("(scipy not installed: no eigenvalues)")
