r3 a 0 3k
.include rec_one.inc
