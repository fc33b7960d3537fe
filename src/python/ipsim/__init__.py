"""ipsim's Python helpers.  ``from ipsim import raw; d = raw.read("out.raw")``
reads a SPICE3 rawfile (ipsim's or ngspice's) into numpy arrays; numpy is the
only dependency."""
__all__ = ["raw"]
