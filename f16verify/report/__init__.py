"""Report writers: results document → results.json, junit.xml, index.html and report.pdf.

The report reads the results document (schema :mod:`f16verify.schema`, written by
:mod:`f16verify.verify`) and the registers (:mod:`f16verify.registers`) and nothing else of
the package: what it shows is what the document says.

* :mod:`.writer` — :func:`write_report` and :func:`rerender`
* :mod:`.html`, :mod:`.junit`, :mod:`.pdf` — the individual writers
* :mod:`.fmt`, :mod:`.svg` — text formatting of values, inlining of figures
"""
from .writer import rerender, write_report

__all__ = ["rerender", "write_report"]
