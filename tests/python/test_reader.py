"""Checks for tests/python_reader.sh: argv = ipsim rawstat source_dir tmp_dir."""
import math
import os
import subprocess
import sys

import numpy as np

from ipsim import raw

ipsim, rawstat, src, tmp = sys.argv[1:5]
fails = 0
passes = 0


def check(what, cond, detail=""):
    global fails, passes
    if cond:
        passes += 1
        print(f"ok   {what}")
    else:
        fails += 1
        print(f"FAIL {what}: {detail}")


def run(cmd, env=None, cwd=tmp):
    e = dict(os.environ)
    e.update(env or {})
    r = subprocess.run(cmd, cwd=cwd, env=e, capture_output=True, text=True)
    if r.returncode != 0:
        print(f"FAIL: {' '.join(cmd)} exited {r.returncode}: {r.stderr[-800:]}")
        sys.exit(1)
    return r.stdout


def write(name, text):
    with open(os.path.join(tmp, name), "w") as f:
        f.write(text)
    return os.path.join(tmp, name)


NET = """v1 in 0 {src}
r1 in out 1k
c1 out 0 1u
l1 out x 1m
r2 x 0 10k
"""

# --- ngspice AC (complex), binary and ASCII, against the analytic response
write("ac.cir", "rc ladder ac\n" + NET.format(src="dc 0 ac 1") + ".ac dec 10 10 100k\n.end\n")
run(["ngspice", "-b", "ac.cir", "-r", "ac_bin.raw"])
run(["ngspice", "-b", "ac.cir", "-r", "ac_asc.raw"], env={"SPICE_ASCIIRAWFILE": "1"})
def analytic(f):
    """NET's v(out)/v(in) and the impedance of its l1 + r2 branch at f."""
    w = 2 * np.pi * f
    zc = 1 / (1j * w * 1e-6)
    zrl = 1j * w * 1e-3 + 10e3
    zp = zc * zrl / (zc + zrl)
    return zp / (1e3 + zp), zrl


for kind in ("bin", "asc"):
    d = raw.read(os.path.join(tmp, f"ac_{kind}.raw"))
    f = d["frequency"]
    h, zrl = analytic(f)
    err = np.max(np.abs(d["v(out)"] - h) / np.abs(h))
    check(f"ngspice AC {kind}: complex plot, 41 points, scale real",
          d.complex and d.plotname == "AC Analysis" and d.npoints == 41
          and f.dtype == np.float64 and d["v(out)"].dtype == np.complex128
          and abs(f[0] - 10) < 1e-9 and abs(f[-1] - 1e5) < 1e-6,
          f"{d!r} {f.dtype} {f[:1]} {f[-1:]}")
    check(f"ngspice AC {kind}: v(out) = analytic H(jw) within 1e-9 (max rel {err:.2e})", err < 1e-9)
    il = d["i(l1)"]
    err = np.max(np.abs(il - d["v(out)"] / zrl) / np.abs(il))
    check(f"ngspice AC {kind}: i(l1) = v(out)/(jwL+R2) within 1e-9 ({err:.2e})", err < 1e-9)
    check(f"ngspice AC {kind}: alias lookups out, l1#branch, types",
          d["out"] is d["v(out)"] and d["l1#branch"] is d["i(l1)"]
          and d.types["v(out)"] == "voltage" and d.types["i(v1)"] == "current")
a, b = raw.read(os.path.join(tmp, "ac_bin.raw")), raw.read(os.path.join(tmp, "ac_asc.raw"))
err = max(np.max(np.abs(a[k] - b[k]) / np.maximum(np.abs(a[k]), 1e-300)) for k in a)
check(f"ngspice AC: binary = ASCII within 1e-14 relative ({err:.1e})", err < 1e-14)

# --- ipsim's own AC rawfile (complex), binary and ASCII, against the same analytic H
for kind, extra in (("bin", []), ("asc", ["--ascii"])):
    out = os.path.join(tmp, f"ipsim_ac_{kind}.raw")
    run([ipsim, "-q"] + extra + ["-o", out, os.path.join(tmp, "ac.cir")])
    d = raw.read(out)
    f = d["frequency"]
    h, _ = analytic(f)
    err = np.max(np.abs(d["v(out)"] - h) / np.abs(h))
    check(f"ipsim AC {kind}: complex plot of 41 points, v(out) = H(jw) within 1e-9 ({err:.2e})",
          d.complex and d.npoints == 41 and d["v(out)"].dtype == np.complex128 and err < 1e-9,
          f"{d!r}")
    err = np.max(np.abs(d["v(out)"] - a["v(out)"]) / np.abs(a["v(out)"]))
    check(f"ipsim AC {kind} = ngspice's within 1e-9 ({err:.2e})", err < 1e-9)

# --- ngspice transient (real) with an .op first: two plots
write("tran.cir", "rc ladder tran\n" + NET.format(src="pulse(0 1 0 1u 1u 1m 2m)")
      + ".op\n.tran 10u 4m\n.end\n")
run(["ngspice", "-b", "tran.cir", "-r", "tran_bin.raw"])
run(["ngspice", "-b", "tran.cir", "-r", "tran_asc.raw"], env={"SPICE_ASCIIRAWFILE": "1"})
for kind in ("bin", "asc"):
    path = os.path.join(tmp, f"tran_{kind}.raw")
    plots = raw.read_all(path)
    d = raw.read(path)
    check(f"ngspice tran {kind}: op + transient plots, read() takes the transient",
          [p.plotname.split()[0] for p in plots] == ["Operating", "Transient"]
          and d.plotname.startswith("Transient") and not d.complex and d.scale == "time"
          and raw.read(path, plot="operating").npoints == 1 and raw.read(path, plot=0) is not None,
          str([p.plotname for p in plots]))
    # KVL/KCL on the arrays: the source current is the resistor's
    ir = (d["v(in)"] - d["v(out)"]) / 1e3
    err = np.max(np.abs(d["i(v1)"] + ir))
    check(f"ngspice tran {kind}: i(v1) = -(v(in)-v(out))/R1 within 1e-12 A ({err:.1e})", err < 1e-12)
    # the window average against the C reader (rawstat), an independent reader
    w = d.window(1e-3, 3e-3)
    t, v = w["time"], w["v(out)"]
    mean_py = np.trapz(v, t) / (t[-1] - t[0])
    out = run([rawstat, path, "--from", repr(t[0]), "--to", repr(t[-1]), "--csv", "v(out)"])
    mean_c = float(out.strip().splitlines()[-1].split(",")[1])
    check(f"ngspice tran {kind}: window mean of v(out) = rawstat's ({mean_py:.9g} vs {mean_c:.9g})",
          abs(mean_py - mean_c) < 1e-9 * max(1, abs(mean_c)))
a, b = raw.read(os.path.join(tmp, "tran_bin.raw")), raw.read(os.path.join(tmp, "tran_asc.raw"))
err = max(np.max(np.abs(a[k] - b[k])) for k in a)
check(f"ngspice tran: binary = ASCII within 1e-12 ({err:.1e})", a.npoints == b.npoints and err < 1e-12)

# --- ipsim's rawfiles of the same deck: binary, ASCII, against ngspice
write("tran_ipsim.cir", "rc ladder tran\n" + NET.format(src="pulse(0 1 0 1u 1u 1m 2m)")
      + ".tran 10u 4m\n.end\n")
run([ipsim, "-q", "-o", "ip_bin.raw", "tran_ipsim.cir"])
run([ipsim, "-q", "--ascii", "-o", "ip_asc.raw", "tran_ipsim.cir"])
ib = raw.read(os.path.join(tmp, "ip_bin.raw"))
ia = raw.read(os.path.join(tmp, "ip_asc.raw"))
err = max(np.max(np.abs(ib[k] - ia[k])) for k in ib)
check(f"ipsim: binary = ASCII within 1e-12 ({err:.1e}), {ib.npoints} points",
      ib.npoints == ia.npoints == 401 and err < 1e-12)
ng = raw.read(os.path.join(tmp, "tran_bin.raw"))
sel = (ib["time"] > 0.2e-3) & (ib["time"] < 0.9e-3)  # smooth part of the first pulse
vng = np.interp(ib["time"][sel], ng["time"], ng["v(out)"])
err = np.max(np.abs(ib["v(out)"][sel] - vng))
check(f"ipsim vs ngspice: v(out) within 2e-3 V over the first pulse ({err:.1e})", err < 2e-3)
# an ipsim file cut short mid-point: the whole points present
with open(os.path.join(tmp, "ip_bin.raw"), "rb") as f:
    data = f.read()
cut = os.path.join(tmp, "ip_cut.raw")
with open(cut, "wb") as f:
    f.write(data[: len(data) - 100 * 6 * 8 - 13])
c = raw.read(cut)
check(f"ipsim cut short: {c.npoints} of {c.npoints_declared} points, values intact",
      c.npoints == 401 - 101 and c.npoints_declared == 401
      and np.array_equal(c["v(out)"], ib["v(out)"][:c.npoints]))

# --- CSV with internal names (i(nim#i1)) and v(a,b): numpy names=True, pandas
deck = open(os.path.join(src, "netlists", "im3hp_freeaccel.cir")).read()
deck = deck.replace("../machines/", os.path.join(src, "machines") + "/")
deck = "\n".join(".save all v(a1,n)" if l.startswith(".save") else l for l in deck.splitlines())
deck = deck.replace("1.0 uic", "0.05 uic")
write("im.cir", deck + "\n")
run([ipsim, "-q", "-o", "im.csv", "im.cir"])
run([ipsim, "-q", "-o", "im.raw", "im.cir"])
r = raw.read(os.path.join(tmp, "im.raw"))
header = open(os.path.join(tmp, "im.csv")).readline().strip().split(",")
check("rawfile has the internal names with '#' and v(a1,n)",
      "i(nim#i1)" in r and "v(a1,n)" in r, str(list(r)[:12]))
arr = np.genfromtxt(os.path.join(tmp, "im.csv"), delimiter=",", names=True)
check(f"CSV through numpy genfromtxt(names=True): {len(arr.dtype.names)} columns = the rawfile's {len(r)}",
      len(arr.dtype.names) == len(r) and arr.shape == (r.npoints,))
check("numpy names=True: time and the torque by name",
      np.array_equal(arr["time"], r["time"]) and np.array_equal(arr["nimte"], r["@nim[te]"]))
arr = np.genfromtxt(os.path.join(tmp, "im.csv"), delimiter=",", names=True, deletechars="")
vab = r["v(a1)"] - r["v(n)"]
check("numpy names=True, deletechars='': v(a1)-v(n), i(nim.i1) by their CSV names",
      np.allclose(arr["v(a1)-v(n)"], vab, rtol=0, atol=1e-9)
      and np.array_equal(arr["i(nim.i1)"], r["i(nim#i1)"])
      and np.array_equal(arr["@nim[te]"], r["@nim[te]"]))
try:
    import pandas
except ImportError:
    print("note: pandas not installed; pandas.read_csv not checked")
else:
    df = pandas.read_csv(os.path.join(tmp, "im.csv"))
    check("pandas.read_csv: every column by its name",
          list(df.columns) == header and np.array_equal(df["@nim[te]"].to_numpy(), r["@nim[te]"]))

print(f"{passes} passed, {fails} failed")
sys.exit(1 if fails else 0)
