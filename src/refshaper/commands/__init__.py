"""Sub-commands of the ``refshaper`` CLI, one module each, registered by :func:`refshaper.cli.build_parser`."""
