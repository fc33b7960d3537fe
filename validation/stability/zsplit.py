#!/usr/bin/env python3
"""zsplit.py — a rail's source and load impedances from an .ac rawfile of the ship
(ship_rails.cir): a 1 A AC current injected into the link node p of each rail; the
source side is the generator, filter, bridge, Ldc (with its 100 ohm damping) and Cdc, the
load side the rail's five cells with the motor and controller.

  i_src  = i(ldc) + (v(r) - v(m)) / 100        the current Rdc carries into p
  i_load = 1 + i_src - jwC v(p)                 what the cells draw (KCL at p)
  Zin = v(p) / i_load,  Zs = v(p) / (1 - i_load)   (Zs || Zin = v(p))

Usage: zsplit.py FILE.ac.raw PREFIX [CDC] -> prints "f |Zs| argZs |Zin| argZin" rows.
As a module: split(path, prefix, cdc) -> (f, Zs, Zin).
"""
import cmath
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../tests/ac"))
import rawcmp  # noqa: E402


def split(path, prefix, cdc=4e-3, rpl=100.0):
    names, cols = rawcmp.read(path)
    col = lambda n: cols[names.index(n)]
    f = [z.real for z in cols[0]]
    v, il = col("v(%sp1)" % prefix), col("i(%sldc1)" % prefix)
    vr, vm = col("v(%sr1)" % prefix), col("v(%sm1)" % prefix)
    zs, zin = [], []
    for k in range(len(f)):
        w = 2 * math.pi * f[k]
        isrc = il[k] + (vr[k] - vm[k]) / rpl
        iload = 1 + isrc - 1j * w * cdc * v[k]
        zin.append(v[k] / iload)
        zs.append(v[k] / (1 - iload))
    return f, zs, zin


if __name__ == "__main__":
    f, zs, zin = split(sys.argv[1], sys.argv[2], float(sys.argv[3]) if len(sys.argv) > 3 else 4e-3)
    for k in range(len(f)):
        print("%10.4g %10.4g %8.2f %10.4g %8.2f" % (f[k], abs(zs[k]), math.degrees(cmath.phase(zs[k])),
                                                  abs(zin[k]), math.degrees(cmath.phase(zin[k]))))
