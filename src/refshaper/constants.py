"""Physical constants used by the paper."""

import numpy as np

#: Gravitational acceleration of model (1), g = 9.8 m/s^2 as in the paper (not 9.80665).
GRAVITY = 9.8

#: The vector ``a`` of (6): gravity acts on the altitude axis H (the second axis).
A_GRAVITY = np.array([0.0, -1.0, 0.0])
