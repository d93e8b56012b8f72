R1 a b 1k
.include rec_a.inc
