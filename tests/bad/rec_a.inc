* included by rec_top.cir and rec_b.inc
R1 a 0 1k
.include rec_b.inc
