"""Read SPICE3 rawfiles -- the ones ipsim writes and the ones ngspice writes
(``ngspice -b deck.cir -r out.raw``, ``write``), binary or ASCII
(``--ascii``, ``SPICE_ASCIIRAWFILE=1``), real (transient) or complex (AC).

    from ipsim import raw
    d = raw.read("out.raw")          # the first analysis plot of the file
    t, v = d["time"], d["v(out)"]    # numpy arrays, by vector name
    d.plotname, d.title, d.types["v(out)"], d.complex
    w = d.window(0.1, 0.2)           # the points with 0.1 <= time <= 0.2

A file can hold several plots (ngspice writes an "Operating Point" before a
"Transient Analysis" when a deck has .op and .tran): ``read`` returns the first
plot that is not an operating point (``plot=`` picks one by index or by name
prefix), ``read_all`` returns every plot.  A complex plot's vectors are
complex128, its scale (frequency) is real: ngspice stores it with an
imaginary part that is not always zero-initialised.  A file cut short (a run
still going, or killed) yields the whole points present.

Names are the file's own; a lookup that misses tries the other spellings of
the same vector: "out" <-> "v(out)", "i(v1)" <-> "v1#branch", and ngspice 39's
subcircuit currents "i(l.x1.l5)" <-> ipsim's "i(x1.l5)"; case is ignored.
numpy is the only dependency.
"""
import re

import numpy as np

__all__ = ["read", "read_all", "Plot"]


class Plot(dict):
    """One plot of a rawfile: a dict of numpy arrays by vector name, in file
    order, with the header's fields as attributes (title, date, plotname,
    flags, command, options, types, scale, complex, npoints)."""

    def __init__(self):
        super().__init__()
        self.title = ""
        self.date = ""
        self.plotname = ""
        self.flags = ""
        self.command = ""
        self.options = ""
        self.header = {}      # every "Key: value" line of the header
        self.types = {}       # vector name -> "time", "voltage", "current", ...
        self.scale = None     # name of the first vector (time, frequency, ...)
        self.complex = False
        self.npoints_declared = 0

    @property
    def npoints(self):
        return len(self[self.scale]) if self.scale else 0

    def __missing__(self, key):
        name = self.find(key)
        if name is None:
            raise KeyError(f"{key!r} (vectors: {', '.join(list(self)[:12])}"
                           f"{', ...' if len(self) > 12 else ''})")
        return dict.__getitem__(self, name)

    def find(self, key):
        """The file's name for vector key under any of its spellings, or None."""
        lower = {k.lower(): k for k in self}
        for cand in _spellings(key):
            if cand.lower() in lower:
                return lower[cand.lower()]
        return None

    def window(self, t0, t1):
        """A new Plot with only the points whose scale lies in [t0, t1]."""
        sel = (self[self.scale].real >= t0) & (self[self.scale].real <= t1)
        w = Plot()
        w.__dict__.update({k: v for k, v in self.__dict__.items()})
        w.types = dict(self.types)
        for k, v in self.items():
            dict.__setitem__(w, k, v[sel])
        return w

    def __repr__(self):
        return (f"<Plot {self.plotname!r}: {len(self)} vectors x {self.npoints} points"
                f"{' complex' if self.complex else ''}>")


def _spellings(key):
    out = [key]
    m = re.fullmatch(r"([vViI])\((.*)\)", key)
    if m:
        kind, inner = m.group(1).lower(), m.group(2)
        if kind == "v":
            out.append(inner)
        else:
            out.append(inner + "#branch")
            parts = inner.split(".")
            if len(parts) > 1:  # ngspice 39: i(l.x1.l5) <-> ipsim i(x1.l5)
                if len(parts[0]) == 1 and len(parts) > 2:
                    out.append("i(" + ".".join(parts[1:]) + ")")
                    out.append(".".join(parts[1:]) + "#branch")
                else:
                    letter = parts[-1][:1]
                    out.append(f"i({letter}.{inner})")
                    out.append(f"{letter}.{inner}#branch")
    elif key.endswith("#branch"):
        out.append("i(" + key[:-7] + ")")
    else:
        out.append("v(" + key + ")")
    return out


def read_all(path):
    """Every plot of the rawfile at path, in file order."""
    with open(path, "rb") as f:
        buf = f.read()
    plots = []
    pos = 0
    while pos < len(buf):
        while pos < len(buf) and buf[pos:pos + 1] in (b"\n", b"\r", b" ", b"\t"):
            pos += 1
        if pos >= len(buf):
            break
        plot, pos = _read_plot(buf, pos, path)
        plots.append(plot)
    if not plots:
        raise ValueError(f"{path}: no plot in the file (not a SPICE rawfile?)")
    return plots


def read(path, plot=None):
    """One plot of the rawfile at path: by default the first that is not an
    operating point; plot= an index into read_all's list or a prefix of the
    plot name ("AC", "Transient")."""
    plots = read_all(path)
    if isinstance(plot, int):
        return plots[plot]
    if isinstance(plot, str):
        for p in plots:
            if p.plotname.lower().startswith(plot.lower()):
                return p
        raise KeyError(f"{path}: no plot named {plot!r} "
                       f"(plots: {', '.join(p.plotname for p in plots)})")
    for p in plots:
        if not p.plotname.lower().startswith("operating point"):
            return p
    return plots[0]


def _line(buf, pos):
    end = buf.find(b"\n", pos)
    if end < 0:
        end = len(buf)
    return buf[pos:end].decode("latin-1").rstrip("\r"), end + 1


def _read_plot(buf, pos, path):
    p = Plot()
    nvars = npoints = None
    names, types = [], []
    while True:
        if pos >= len(buf):
            raise ValueError(f"{path}: header ends before Binary:/Values:")
        line, pos = _line(buf, pos)
        key, sep, val = line.partition(":")
        k = key.strip().lower()
        val = val.strip()
        if not sep:
            if line.strip():
                raise ValueError(f"{path}: unexpected header line {line!r}")
            continue
        if k == "variables":
            if nvars is None:
                raise ValueError(f"{path}: Variables: before No. Variables:")
            first = val.split()
            if first:  # spice3 puts the first variable on the same line
                names.append(first[1])
                types.append(first[2] if len(first) > 2 else "")
            while len(names) < nvars:
                vl, pos = _line(buf, pos)
                fields = vl.split()
                if not fields:
                    continue
                if len(fields) < 2:
                    raise ValueError(f"{path}: bad variable line {vl!r}")
                names.append(fields[1])
                types.append(fields[2] if len(fields) > 2 else "")
            continue
        if k in ("binary", "values"):
            break
        p.header[key.strip()] = val
        if k == "title":
            p.title = val
        elif k == "date":
            p.date = val
        elif k == "plotname":
            p.plotname = val
        elif k == "flags":
            p.flags = val
        elif k == "command":
            p.command = val
        elif k == "option":
            p.options = val
        elif k == "no. variables":
            nvars = int(val)
        elif k == "no. points":
            npoints = int(val)
    if nvars is None or npoints is None or len(names) != nvars:
        raise ValueError(f"{path}: header lacks No. Variables, No. Points or Variables")
    p.complex = "complex" in p.flags.lower().split()
    p.npoints_declared = npoints
    p.scale = names[0]
    width = 2 if p.complex else 1
    if k == "binary":
        row = nvars * width * 8
        have = min(npoints, (len(buf) - pos) // row)
        data = np.frombuffer(buf, dtype="<f8", count=have * nvars * width, offset=pos)
        data = data.reshape(have, nvars, width)
        pos += have * row
        if have == npoints:
            # the next plot, if any, starts right after the data
            pass
        else:
            pos = len(buf)
    else:
        data, pos = _read_ascii(buf, pos, nvars, npoints, width, path)
    for j, name in enumerate(names):
        if p.complex:
            col = data[:, j, 0] + 1j * data[:, j, 1]
            if j == 0:
                col = col.real.copy()  # the scale: see the module's text
        else:
            col = data[:, j, 0].copy()
        dict.__setitem__(p, name, col)
        p.types[name] = types[j]
    return p, pos


def _read_ascii(buf, pos, nvars, npoints, width, path):
    """ASCII Values: 'index <tab> value' then one value per line (re,im when
    complex), npoints times; stops early at a cut-short file."""
    out = np.empty((npoints, nvars, width))
    have = 0
    vals = []
    while have < npoints and pos < len(buf):
        start = pos
        line, pos = _line(buf, pos)
        if not line.strip():
            continue
        if line[:1] not in " \t" and line.split(":")[0].strip().lower() == "title":
            pos = start
            break
        fields = line.split()
        if line[:1] not in " \t":  # "index value": a new point
            fields = fields[1:]
        for f in fields:
            vals.append([float(x) for x in f.split(",")] if width == 2 else [float(f)])
        while len(vals) >= nvars:
            pt, vals = vals[:nvars], vals[nvars:]
            if any(len(v) != width for v in pt):
                raise ValueError(f"{path}: point {have}: expected {'re,im pairs' if width == 2 else 'reals'}")
            out[have] = pt
            have += 1
    return out[:have], pos
