* back to a
  .include rec_a.inc
