r2 a 0 2k
.include rec_two.inc
