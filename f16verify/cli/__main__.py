"""``python -m f16verify.cli``: the same as the ``f16verify`` console script."""
from . import main

main()
