* models and a subcircuit; includes a file next to itself
.model dmod D(IS=1e-14 N=1.05)
.include deeper.inc
.subckt amp in out params: gain=2
E1 out 0 in 0 {gain}
.ends amp
