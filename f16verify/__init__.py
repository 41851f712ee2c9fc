"""f16verify — verification of nonlinear dynamic inversion control of the F-16 pitch dynamics.

Reproduces and verifies Leitão (2008), *Dynamic Inversion Based Control of Aircraft Pitch
Dynamics*: plant (``f16verify.plant``), flight control system (``f16verify.fcs``),
simulation (``f16verify.sim``), linear analysis (``f16verify.analysis``), verification
cases (``f16verify.verify``) and the report (``f16verify.report``).
"""
__version__ = "0.1.0"
