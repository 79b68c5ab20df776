"""``python -m camlie``: the same as the ``camlie`` command."""

from camlie.cli import main

main()
