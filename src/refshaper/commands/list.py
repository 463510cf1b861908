"""``refshaper list``: the built-in experiments."""

from __future__ import annotations

import argparse


def register(sub) -> None:
    p = sub.add_parser("list", help="list the built-in experiments",
                       description="List the built-in experiments of the paper (run one with 'refshaper run NAME').")
    p.set_defaults(func=_main)


def _main(args: argparse.Namespace) -> int:
    from ..experiments import builtin_names, load_experiment

    for name in builtin_names():
        spec = load_experiment(name)
        figs = f" (Figures {spec.figures})" if spec.figures else ""
        print(f"{name:14s} {spec.title}{figs}")
    return 0
