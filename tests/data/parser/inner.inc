* included inside a .subckt body; .end stops only this file
R2 b 0 2k
.model dinner d is=1e-15
.end
R3 this line is never read
