* includes rec_b.inc, which includes this file again
.include rec_b.inc
