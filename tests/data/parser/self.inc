.include self.inc
