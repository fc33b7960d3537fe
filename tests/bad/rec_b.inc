* included by rec_a.inc
R2 a 0 1k
.include rec_a.inc
