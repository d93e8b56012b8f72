* found only through -I or RESONA_VENDOR_MODELS
.subckt divider top mid
r1 top mid 1k
r2 mid 0 1k
.ends divider
