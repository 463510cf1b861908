"""Physical constants used by the paper."""

#: Gravitational acceleration of model (1), g = 9.8 m/s^2 as in the paper (not 9.80665).
GRAVITY = 9.8
