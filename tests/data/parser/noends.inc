* a subcircuit that is never closed
.subckt open a b
R1 a b 1k
