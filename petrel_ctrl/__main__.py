"""``python -m petrel_ctrl``: the ``petrel-ctrl`` command line."""

from .cli import main

main(prog_name="petrel-ctrl")
