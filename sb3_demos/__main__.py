"""``python -m sb3_demos ...`` is the ``sb3-demos`` command."""

from sb3_demos.cli.parser import main

main()
