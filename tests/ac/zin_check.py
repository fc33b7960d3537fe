#!/usr/bin/env python3
"""zin_check.py — the IFOC drive's dc-link input impedance (validation/stability/
drive_zin.cir): the linearization at the transient state (.options ac_at) against
(1) the negative incremental resistance -V^2/P = -V/I of the operating point at the
sweep's lowest frequency, and (2) a simulation-based injection: the deck's dc sources
carry a small sinusoid (5 V on 5255 V) at each of a set of frequencies, the response is
the DFT over whole periods (inject.py), Zin = V / (-I) of rail 1 (all three rails
perturbed alike, as the .ac); and the motor torque's response Te/v, an element
signal the .ac linearizes by directional differences.

Usage: zin_check.py IPSIM DECK WORKDIR [--tol 0.02] [--freqs 0.1,1,...] [--table FILE]

Prints a table; exit 1 when a check fails.  Pure Python.
"""
import cmath
import math
import os
import re
import subprocess
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, here)
import inject  # noqa: E402
import rawcmp  # noqa: E402

AMPL = 5.0  # V, the injected sinusoid (0.1 % of the link voltage)


def run(ipsim, deck, out, cwd):
    r = subprocess.run([ipsim, "-q", "-o", out, deck], cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("FAIL: ipsim %s: %s" % (deck, r.stderr.strip()[:400]))


def injection_deck(text, f, ddir):
    """The deck with the AC sources made SIN(5255 AMPL f td), no .ac, and a .tran
    whose output grid has 32 samples per period over the DFT window."""
    # start the injection once the drive has settled (2 s), on a whole period
    td = max(2.0, math.ceil(2.0 * f - 1e-9) / f)
    td = round(td * f) / f
    # settle: the rotor-flux mode (L_r/r_r = 4.3 s) for about 6 time constants at the
    # low frequencies, 10 periods above; window: 2 periods at 0.1 Hz, 10 above
    nset = 10 if f >= 10 else int(math.ceil(25.0 * f)) + 1
    nper = 2 if f < 0.3 else 10
    t0 = td + nset / f
    t1 = t0 + nper / f
    ts = 1.0 / (32 * f)
    text = re.sub(r"(?im)^(Vd[123] p[123] 0) DC (\S+) AC 1\s*$",
                  lambda m: "%s SIN(%s %g %.15g %.15g)" % (m.group(1), m.group(2), AMPL, f, td),
                  text)
    text = re.sub(r"(?im)^\.options ac_at=.*$", "", text)
    text = re.sub(r"(?im)^\.ac .*$", "", text)
    text = re.sub(r"(?im)^\.tran .*$", ".tran %.15g %.15g %.15g uic" % (ts, t1, t0), text)
    text = re.sub(r"(?im)^\.save .*$", ".save v(p1) i(vd1) @nm[te]", text)
    # the deck is written elsewhere: its .include paths made absolute
    text = re.sub(r"(?im)^(\.include\s+)(\S+)",
                  lambda m: m.group(1) + os.path.join(ddir, m.group(2)), text)
    return text, t0, nper


def main():
    args = sys.argv[1:]
    tol = 0.02
    freqs = [0.1, 0.316227766016838, 1, 3.16227766016838, 10, 31.6227766016838, 100,
             316.227766016838, 1000]
    table = None
    pos = []
    i = 0
    while i < len(args):
        if args[i] == "--tol":
            tol = float(args[i + 1]); i += 2
        elif args[i] == "--freqs":
            freqs = [float(x) for x in args[i + 1].split(",")]; i += 2
        elif args[i] == "--table":
            table = args[i + 1]; i += 2
        else:
            pos.append(args[i]); i += 1
    ipsim, deck, work = [os.path.abspath(p) for p in pos]
    deck = os.path.abspath(deck)
    ddir = os.path.dirname(deck)
    fail = 0

    # the linearization, and the operating point it was taken at
    run(ipsim, deck, os.path.join(work, "zin.raw"), ddir)
    names, cols = rawcmp.read(os.path.join(work, "zin.ac.raw"))
    fac = [z.real for z in cols[0]]
    zac = [-1 / z for z in cols[names.index("i(vd1)")]]
    # the motor torque's response to the links' voltage (an element signal: .ac
    # linearizes it along the solution), N m per V
    tac = cols[names.index("@nm[te]")]
    tn, tc = inject.read_real(os.path.join(work, "zin.raw"))
    v0, i0 = tc[tn.index("v(p1)")][-1], -tc[tn.index("i(vd1)")][-1]
    r_inc = -v0 / i0  # -V^2/P with P = V I
    zlf = zac[0]
    e_lf = abs(zlf - r_inc) / abs(r_inc)
    ok = e_lf < 1e-3 and abs(abs(math.degrees(cmath.phase(zlf))) - 180) < 0.1
    fail |= not ok
    print("operating point: V = %.6g V, I = %.6g A, P = %.6g MW per rail; -V^2/P = %.6g ohm"
          % (v0, i0, v0 * i0 / 1e6, r_inc))
    print("Zin at %.3g Hz: %.6g %+.6gj ohm (|Z| %.6g, %.3f deg): %.2g from -V^2/P  %s"
          % (fac[0], zlf.real, zlf.imag, abs(zlf), math.degrees(cmath.phase(zlf)), e_lf,
             "ok" if ok else "FAIL"))

    # the injection at each frequency
    text = open(deck).read()
    rows = []
    print("%10s %24s %24s %8s %9s" % ("f (Hz)", "Zin linearized (ohm)", "Zin injection (ohm)", "diff",
                                     "Te/v diff"))
    for f in freqs:
        k = min(range(len(fac)), key=lambda j: abs(fac[j] - f))
        if abs(fac[k] - f) > 1e-6 * f:
            sys.exit("FAIL: %g Hz is not on the .ac grid" % f)
        d, t0, nper = injection_deck(text, fac[k], ddir)
        path = os.path.join(work, "inj.cir")
        open(path, "w").write(d)
        raw = os.path.join(work, "inj.raw")
        run(ipsim, path, raw, ddir)
        tn, tc = inject.read_real(raw)
        v = inject.amplitude(tc[0], tc[tn.index("v(p1)")], fac[k], t0, nper)
        i = inject.amplitude(tc[0], tc[tn.index("i(vd1)")], fac[k], t0, nper)
        zi = v / (-i)
        e = abs(zi - zac[k]) / abs(zac[k])
        te = inject.amplitude(tc[0], tc[tn.index("@nm[te]")], fac[k], t0, nper) / v
        et = abs(te - tac[k]) / abs(tac[k])
        ok = e <= tol and et <= tol
        fail |= not ok
        rows.append((fac[k], zac[k], zi, e, tac[k], te, et))
        print("%10.4g %11.5g %+11.5gj %11.5g %+11.5gj %8.2g %9.2g %s"
              % (fac[k], zac[k].real, zac[k].imag, zi.real, zi.imag, e, et, "ok" if ok else "FAIL"))
    if table:
        with open(table, "w") as fp:
            fp.write("# f_Hz re_lin im_lin re_inj im_inj reldiff  Te/v: re_lin im_lin re_inj im_inj reldiff\n")
            for f, a, b, e, ta, ti, et in rows:
                fp.write("%.9g %.9g %.9g %.9g %.9g %.3g %.9g %.9g %.9g %.9g %.3g\n"
                         % (f, a.real, a.imag, b.real, b.imag, e, ta.real, ta.imag, ti.real, ti.imag, et))
    print("worst injection difference: Zin %.3g, Te/v %.3g (bound %g)"
          % (max(r[3] for r in rows), max(r[6] for r in rows), tol))
    return 1 if fail else 0


if __name__ == "__main__":
    sys.exit(main())
