R1 a 0 1
.include rec_b.inc
