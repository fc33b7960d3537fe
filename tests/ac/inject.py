#!/usr/bin/env python3
"""inject.py — the complex amplitude of vectors at one frequency, from a transient
rawfile (ipsim's binary or ASCII, real): a DFT over whole periods.

Usage: inject.py FILE.raw F T0 NPER VEC [VEC ...]

The window is [T0, T0 + NPER/F]; the samples must be uniform (the .tran output grid, an
integer number of samples per period).  A straight line through the window's ends is
removed first, so that a slow transient still decaying (a mode of seconds under a
kilohertz injection) does not leak into the DFT; a sinusoid over whole periods has the
same value at both ends, so the line takes nothing from it.  Prints per vector
"VEC re im" of X with x(t) = Re{X e^{j 2 pi F t}}.  Pure Python (struct), no numpy.
"""
import cmath
import math
import struct
import sys


def read_real(path):
    data = open(path, "rb").read()
    pos = 0
    names = []
    npts = nvars = 0
    while True:
        end = data.index(b"\n", pos)
        line = data[pos:end].decode("latin-1")
        pos = end + 1
        if line.startswith("No. Variables:"):
            nvars = int(line.split(":", 1)[1])
        elif line.startswith("No. Points:"):
            npts = int(line.split(":", 1)[1])
        elif line.startswith("Variables:"):
            for _ in range(nvars):
                end = data.index(b"\n", pos)
                names.append(data[pos:end].decode("latin-1").split()[1].lower())
                pos = end + 1
        elif line.startswith("Binary:") or line.startswith("Values:"):
            binary = line.startswith("Binary:")
            break
    if binary:
        vals = struct.unpack_from("<%dd" % (nvars * npts), data, pos)
    else:
        toks = data[pos:].decode("latin-1").split()
        vals = []
        k = 0
        for _ in range(npts):
            k += 1
            for _ in range(nvars):
                vals.append(float(toks[k]))
                k += 1
    cols = [vals[v::nvars] for v in range(nvars)]
    return names, cols


def amplitude(t, x, f, t0, nper):
    t1 = t0 + nper / f
    idx = [i for i, ti in enumerate(t) if t0 - 1e-9 / f <= ti <= t1 + 1e-9 / f]
    if len(idx) < 8:
        sys.exit("window [%g, %g] holds %d samples" % (t0, t1, len(idx)))
    i0, i1 = idx[0], idx[-1]
    ta, tb, xa, xb = t[i0], t[i1], x[i0], x[i1]
    if abs((tb - ta) * f - nper) > 1e-6:
        sys.exit("window is %g periods, not %d (samples at %g .. %g)" % ((tb - ta) * f, nper, ta, tb))
    acc = 0j
    m = i1 - i0  # samples i0 .. i1-1: whole periods, uniform
    for i in range(i0, i1):
        xl = x[i] - (xa + (xb - xa) * (t[i] - ta) / (tb - ta))
        acc += xl * cmath.exp(-2j * math.pi * f * t[i])
    return 2 * acc / m


def main():
    if len(sys.argv) < 6:
        sys.exit(__doc__)
    path, f, t0, nper = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
    names, cols = read_real(path)
    t = cols[0]
    for v in sys.argv[5:]:
        if v.lower() not in names:
            sys.exit("no vector %s in %s" % (v, path))
        z = amplitude(t, cols[names.index(v.lower())], f, t0, nper)
        print("%s %.12g %.12g" % (v, z.real, z.imag))


if __name__ == "__main__":
    main()
