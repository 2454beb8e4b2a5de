"""``python -m skillspec.cli``: same as the ``skillspec`` console script."""

from skillspec.cli import main

main()
