"""Report writers: results document → results.json, junit.xml, index.html and report.pdf.

* :mod:`.aggregate` — case/requirement verdicts and the summary (pure functions over dicts)
* :mod:`.registry` — requirement, assumption, reconstruction and inconsistency registers
* :mod:`.environment` — the tool/environment stamp of a run
* :mod:`.html`, :mod:`.junit`, :mod:`.pdf` — the individual writers
* :mod:`.writer` — :func:`write_report` and :func:`rerender`
"""
from .aggregate import case_verdict, requirement_table, summary
from .environment import environment_stamp
from .writer import rerender, write_report

__all__ = ["case_verdict", "requirement_table", "summary", "environment_stamp", "rerender", "write_report"]
