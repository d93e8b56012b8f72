.param mixed=1
