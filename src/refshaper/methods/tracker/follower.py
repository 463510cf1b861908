"""The follower (issue 19 item 2): the law follows the estimate made a trajectory, not the estimate itself — the
rule and the parameter (the kernel is :mod:`._follower_kernel`).

``follow="estimate"`` (opt-in; default ``"off"``, the law of before): the bank's estimate corrects its position by
a jump at each sample that its own velocity does not explain; the nested law, fed those jumps, turns them into
velocity (``docs/tracker.md``, section 6 item 2: most of the output's gap on the noisy signals). The follower feeds
the law a reference with the estimate's velocity and acceleration whose position is continuous, the jumps absorbed
into an offset from the estimate that decays at the slowest rate ``w_r`` keeping the offset within the estimate's
own position uncertainty (:func:`position_gain`; at most the law's own position pole ``w / 3``), and it sets the law's bandwidth from that reference's own
increments (the band rule, :mod:`.band`). The law, its limits and the safety filter are unchanged, so every
guarantee holds for any reference (``docs/tracker.md``, section 3). It needs the bank (its posterior ``x_std``);
the C core has no such option (``docs/c.md``).
"""

from __future__ import annotations

from typing import Literal, cast

from ._follower_kernel import position_gain
from .predictor import check_bank_option

__all__ = ["Follow", "FOLLOWS", "check_follow", "follow_code", "position_gain"]

Follow = Literal["off", "estimate"]
FOLLOWS = ("off", "estimate")


def check_follow(follow, predictor: str) -> Follow:
    """``follow`` as given, ``"off"`` or ``"estimate"``; ``"estimate"`` needs ``predictor="bank"`` (else a one-line
    :class:`InputError` saying what to do)."""
    return cast(Follow, check_bank_option("follow", follow, FOLLOWS, predictor, "it reads the bank's position uncertainty"))


def follow_code(follow: str) -> float:
    """The slot ``FOLLOW``: 1 for ``"estimate"``, 0 for ``"off"``."""
    return 1.0 if follow == "estimate" else 0.0
