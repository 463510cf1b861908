"""The time-optimal velocity law (issue 19 item 2): where the limits bind, the chain follows the estimate's velocity
as fast as the jerk limit allows, its position corrected slowly — the option and its parameter (the kernel is
:mod:`._velocity_law_kernel`).

``law="time_optimal"`` (opt-in; default ``"nested"``, the nested law everywhere): while the band rule sets the law's
bandwidth from the estimate's noise (the estimate asks more jerk than the limit, :mod:`.band`), the nominal jerk of
each integration step is the one that brings the chain's velocity to the estimate's (and its acceleration to 0)
time-optimally within ``J`` and ``A`` (Han's discrete time-optimal synthesis, :func:`._velocity_law_kernel.fhan`),
the velocity target corrected at the slow position rate ``1 / TEWMA`` (the noise statistics' own time). Elsewhere
the nested law, bit for bit. The safety filter decides every step as for the nested law, so every guarantee holds
(``docs/tracker.md``, section 3). It needs the bank (the band rule is the bank's); the C core runs it bit for bit
(``docs/c.md``).
"""

from __future__ import annotations

from typing import Literal, cast

from .predictor import check_bank_option

__all__ = ["Law", "LAWS", "check_law", "law_code"]

Law = Literal["nested", "time_optimal"]
LAWS = ("nested", "time_optimal")


def check_law(law, predictor: str) -> Law:
    """``law`` as given, ``"nested"`` or ``"time_optimal"``; ``"time_optimal"`` needs ``predictor="bank"`` (else a
    one-line :class:`InputError` saying what to do)."""
    return cast(Law, check_bank_option("law", law, LAWS, predictor, "it acts where the bank's band rule binds"))


def law_code(law: str) -> float:
    """The slot ``LAW``: 1 for ``"time_optimal"``, 0 for ``"nested"``."""
    return 1.0 if law == "time_optimal" else 0.0
