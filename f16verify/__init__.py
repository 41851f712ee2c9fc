"""f16verify — verification of nonlinear dynamic inversion control of the F-16 pitch dynamics.

Reproduces and verifies Leitão (2008), *Dynamic Inversion Based Control of Aircraft Pitch
Dynamics*: plant (``f16verify.plant``), flight control system (``f16verify.fcs``),
simulation (``f16verify.sim``), linear analysis (``f16verify.analysis``), verification
cases (``f16verify.verify``), the report (``f16verify.report``) and the command line
(``f16verify.cli``); the results document is described by ``f16verify.schema``, the spec's
registers are read by ``f16verify.registers``.
"""
__version__ = "0.1.0"
