"""Integer codes of the loops and the layout of the per-loop parameter rows (compiled kernels).

The codes are the positions in :data:`f16verify.fcs.loops.LOOP_IDS`.
"""
from __future__ import annotations

from .loops import LOOP_IDS

Q1, V1, THETA1, THETA2, ALPHA1, ALPHA2, GAMMA1, GAMMA2, GAMMA3, NZ1, NZ2 = range(11)
CODE = {lid: i for i, lid in enumerate(LOOP_IDS)}
assert CODE["nz2"] == NZ2 and CODE["gamma1"] == GAMMA1

# one row per loop slot: slot 0 = outermost elevator loop, 1 = its inner loop, 2 = velocity loop
N_SLOTS = 3
SLOT_OUTER, SLOT_INNER, SLOT_VELOCITY = 0, 1, 2
(LP_CODE, LP_ORDER, LP_A0, LP_A1, LP_A2, LP_KP0, LP_KP1, LP_KP2, LP_KI0, LP_KI1, LP_KI2,
 LP_PCH, LP_CMD_FROM, LP_NZ1_THESIS) = range(14)
N_LP = 14
CMD_EXTERNAL = -1.0

# controller state block per slot: reference-model states y_RM, y_RM', y_RM'' and the
# integrators of e, e', e''
N_CTRL_PER_SLOT = 6

# inversion methods of the q-dot inversion (3.40)
ALLOCATION, ANALYTICAL = 0, 1
INVERSION_METHODS = {"allocation": ALLOCATION, "analytical": ANALYTICAL}
