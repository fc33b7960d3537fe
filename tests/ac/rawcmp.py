#!/usr/bin/env python3
"""rawcmp.py — compare two AC (complex) SPICE3 rawfiles, binary or ASCII.

Usage: rawcmp.py A.raw B.raw [--mag 1e-6] [--phase 0.01] [--floor F] [vec ...]

The frequency axes must be identical (bit for bit when both are binary);
every vector named (default: every vector of A also in B) must agree in
magnitude within --mag relative and in phase within --phase degrees.  A
value below --floor times the vector's largest magnitude is compared in
magnitude only (its phase is noise).  Pure Python (struct), no numpy.
Prints the worst errors; exit 1 on a mismatch.
"""
import cmath
import math
import struct
import sys


def read(path):
    data = open(path, "rb").read()
    pos = 0
    names = []
    flags = ""
    npts = nvars = 0
    while True:
        end = data.index(b"\n", pos)
        line = data[pos:end].decode("latin-1")
        pos = end + 1
        if line.startswith("Flags:"):
            flags = line.split(":", 1)[1].strip()
        elif line.startswith("No. Variables:"):
            nvars = int(line.split(":", 1)[1])
        elif line.startswith("No. Points:"):
            npts = int(line.split(":", 1)[1])
        elif line.startswith("Variables:"):
            for _ in range(nvars):
                end = data.index(b"\n", pos)
                f = data[pos:end].decode("latin-1").split()
                pos = end + 1
                names.append(f[1].lower())
        elif line.startswith("Binary:") or line.startswith("Values:"):
            binary = line.startswith("Binary:")
            break
    if "complex" not in flags:
        sys.exit("%s: not a complex plot (Flags: %s)" % (path, flags))
    cols = [[] for _ in names]
    if binary:
        vals = struct.unpack_from("<%dd" % (2 * nvars * npts), data, pos)
        for p in range(npts):
            for v in range(nvars):
                k = 2 * (p * nvars + v)
                cols[v].append(complex(vals[k], vals[k + 1]))
    else:
        toks = data[pos:].decode("latin-1").split()
        k = 0
        for p in range(npts):
            k += 1  # the point index
            for v in range(nvars):
                re, im = toks[k].split(",")
                cols[v].append(complex(float(re), float(im)))
                k += 1
    return names, cols


def main():
    args = sys.argv[1:]
    opts = {"--mag": 1e-6, "--phase": 0.01, "--floor": 1e-9}
    rest = []
    i = 0
    while i < len(args):
        if args[i] in opts:
            opts[args[i]] = float(args[i + 1])
            i += 2
        else:
            rest.append(args[i])
            i += 1
    a, b = rest[0], rest[1]
    na, ca = read(a)
    nb, cb = read(b)
    fa = [z.real for z in ca[0]]
    fb = [z.real for z in cb[0]]
    if len(fa) != len(fb):
        print("frequency grids differ: %d vs %d points" % (len(fa), len(fb)))
        return 1
    worst_f = max(abs(x - y) / y for x, y in zip(fa, fb))
    if worst_f > 0:
        print("frequency grids differ: worst relative %.3g" % worst_f)
        return 1
    want = [v.lower() for v in rest[2:]] or [n for n in na[1:] if n in nb]
    bad = 0
    for v in want:
        if v not in na or v not in nb:
            print("missing vector %s" % v)
            bad = 1
            continue
        x, y = ca[na.index(v)], cb[nb.index(v)]
        peak = max(abs(z) for z in y)
        em = ep = 0.0
        at = 0
        for j, (p, q) in enumerate(zip(x, y)):
            if abs(q) <= opts["--floor"] * peak:
                e = abs(p - q) / peak if peak > 0 else abs(p - q)
                em = max(em, e)
                continue
            e = abs(abs(p) - abs(q)) / abs(q)
            if e > em:
                em, at = e, j
            d = abs(math.degrees(cmath.phase(p / q))) if abs(p) > 0 else 180.0
            ep = max(ep, d)
        ok = em <= opts["--mag"] and ep <= opts["--phase"]
        bad |= not ok
        print("%-22s %4d points  |mag| rel %.3g  phase %.3g deg  %s" %
              (v, len(x), em, ep, "ok" if ok else "FAIL (at %g Hz)" % fa[at]))
    print("frequency grid: %d points, identical" % len(fa))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
