* amplifier with a typo in a parameter name
.subckt amp in out params: gain=1
e1 out 0 in 0 {gian}
.ends amp
