"""The results document ``results.json``: its schema name, verdicts, statuses, JSON form and validation.

The document is written by :mod:`f16verify.verify` and read by :mod:`f16verify.report`; this
module is what both agree on (``docs/results-schema.md`` describes every key).  It imports
nothing of the package, so either side can use it without depending on the other.
"""
from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

SCHEMA = "f16verify-results/1"

#: the comparison holds / does not hold / fails for a documented thesis inconsistency / no claim
PASS, FAIL, DEVIATION, INFO = "PASS", "FAIL", "DEVIATION", "INFO"
VERDICTS = (PASS, FAIL, DEVIATION, INFO)
#: the verdicts from the worst to the least (a case or requirement takes the worst of its checks)
WORST_FIRST = (FAIL, DEVIATION, PASS, INFO)
#: the verdict of a requirement that no check names
NOT_TESTED = "NOT TESTED"
#: how the runs of a case ended
CASE_STATUSES = ("completed", "stopped", "error")

#: the top-level keys every document has
REQUIRED_KEYS = ("schema", "tool", "environment", "started", "wall_time_s", "summary", "requirements", "cases",
                 "findings")
#: the keys of a case record a reader relies on, with their types
CASE_KEYS = {"id": str, "title": str, "kind": str, "purpose": str, "status": str, "verdict": str, "checks": list,
             "figures": list, "tables": list, "setup": dict, "requirements": list, "thesis_refs": list,
             "findings": list}
#: the keys of an entry of a case's ``timeseries_files`` (a key of documents written since it existed)
TIMESERIES_KEYS = {"run": str, "file": str, "rows": int, "samples": int, "decimated": bool, "step": int}
#: the keys of a check record a reader relies on, with their types
CHECK_KEYS = {"requirement": str, "name": str, "verdict": str, "comparator": str, "unit": str}


def status_fails(status: str, n_checks: int) -> bool:
    """A case record's ``run_failed``: does the run status alone fail the case?

    Parameters
    ----------
    status
        How the case's runs ended, one of :data:`CASE_STATUSES`.
    n_checks
        The number of checks the case recorded.

    Returns
    -------
    bool
        True for an ``error``, and for a ``stopped`` case with no check (nothing was verified).
    """
    if status not in CASE_STATUSES:
        raise ValueError(f"unknown case status {status!r}; expected one of {CASE_STATUSES}")
    return status == "error" or (status == "stopped" and n_checks == 0)


def to_json_value(x: Any) -> Any:
    """``x`` as plain JSON values.

    Parameters
    ----------
    x
        A document or any part of it.

    Returns
    -------
    Any
        The same content with NaN and infinities as None, tuples as lists, numpy scalars and
        arrays as Python values, paths as POSIX strings and objects with ``to_dict()`` (a check
        record) as their dict.

    Raises
    ------
    TypeError
        For a value JSON cannot carry.
    """
    if isinstance(x, float):
        return x if math.isfinite(x) else None
    if x is None or isinstance(x, (bool, int, str)):
        return x
    if isinstance(x, Mapping):
        return {str(k): to_json_value(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [to_json_value(v) for v in x]
    if isinstance(x, Path):
        return x.as_posix()
    if hasattr(x, "tolist"):  # numpy scalar or array
        return to_json_value(x.tolist())
    if hasattr(x, "to_dict"):  # a check record that was not converted
        return to_json_value(x.to_dict())
    raise TypeError(f"cannot write {type(x).__name__} to results.json")


def dumps(doc: Mapping[str, Any]) -> str:
    """The strict JSON text of a document: keys sorted, indent 1, no NaN or Infinity, final newline."""
    return json.dumps(to_json_value(doc), sort_keys=True, indent=1, ensure_ascii=False, allow_nan=False) + "\n"


def validate(doc: Mapping[str, Any]) -> None:
    """Check that ``doc`` is a results document of this schema.

    Raises
    ------
    ValueError
        Naming the first problem: not an object, another schema, a missing top-level key, a
        case or check record without a key of :data:`CASE_KEYS` / :data:`CHECK_KEYS`, a
        ``timeseries_files`` entry (where present) without a key of :data:`TIMESERIES_KEYS`, with a
        value of another type or with an unknown verdict or status.
    """
    if not isinstance(doc, Mapping):
        raise ValueError(f"a results document is a JSON object, not {type(doc).__name__}")
    if doc.get("schema") != SCHEMA:
        raise ValueError(f"unsupported results schema {doc.get('schema')!r}; expected {SCHEMA!r}")
    missing = [k for k in REQUIRED_KEYS if k not in doc]
    if missing:
        raise ValueError("results document lacks " + ", ".join(missing))
    if not isinstance(doc["cases"], list):
        raise ValueError("'cases' is not a list")
    for i, case in enumerate(doc["cases"]):
        where = f"cases[{i}]" + (f" ({case.get('id')})" if isinstance(case, Mapping) and "id" in case else "")
        _validate_record(case, CASE_KEYS, where)
        if case["verdict"] not in VERDICTS or case["status"] not in CASE_STATUSES:
            raise ValueError(f"{where}: unknown verdict {case['verdict']!r} or status {case['status']!r}")
        files = case.get("timeseries_files", [])
        if not isinstance(files, list):
            raise ValueError(f"{where}.timeseries_files is not a list")
        for j, entry in enumerate(files):
            _validate_record(entry, TIMESERIES_KEYS, f"{where}.timeseries_files[{j}]")
        for j, check in enumerate(case["checks"]):
            _validate_record(check, CHECK_KEYS, f"{where}.checks[{j}]")
            if check["verdict"] not in VERDICTS:
                raise ValueError(f"{where}.checks[{j}]: unknown verdict {check['verdict']!r}")


def _validate_record(record: Any, keys: Mapping[str, type], where: str) -> None:
    if not isinstance(record, Mapping):
        raise ValueError(f"{where} is not an object")
    for key, typ in keys.items():
        if key not in record:
            raise ValueError(f"{where} lacks {key!r}")
        if not isinstance(record[key], typ):
            raise ValueError(f"{where}.{key} is not a {typ.__name__}")
