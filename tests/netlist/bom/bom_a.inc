* an included file saved with a byte-order mark
r2 b 0 2k
c1 b 0 1u
