"""The results document ``results.json``: its schema name, verdicts, statuses, JSON form and validation.

The document is written by :mod:`f16verify.verify` and read by :mod:`f16verify.report`; this
module is what both agree on (``docs/results-schema.md`` describes every key).  It imports
nothing of the package but the errors, so either side can use it without depending on the other.
"""
from __future__ import annotations

import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from .errors import F16VerifyError

SCHEMA = "f16verify-results/1"
#: the report folder's sub-folder of the case outputs: ``cases/<id>/`` (time series, print figures)
CASE_FOLDER = "cases"

#: the comparison holds / does not hold / fails for a documented thesis inconsistency / no claim
PASS, FAIL, DEVIATION, INFO = "PASS", "FAIL", "DEVIATION", "INFO"
VERDICTS = (PASS, FAIL, DEVIATION, INFO)
#: the verdicts from the worst to the least (a case or requirement takes the worst of its checks)
WORST_FIRST = (FAIL, DEVIATION, PASS, INFO)
#: the verdict of a requirement that no check names
NOT_TESTED = "NOT TESTED"
#: how the runs of a case ended
CASE_STATUSES = ("completed", "stopped", "error")

class ResultsError(F16VerifyError, ValueError):
    """A results document (results.json) that cannot be read or is not of this schema (one line)."""


#: the JSON Schema of the document (a subset of draft 2020-12 that :func:`validate` implements)
SCHEMA_FILE = Path(__file__).with_name("data") / "results.schema.json"
#: the keywords of JSON Schema that :func:`validate` implements (a schema file using another is refused)
KEYWORDS = frozenset({"$schema", "$id", "$defs", "$ref", "title", "description", "type", "required", "properties",
                      "additionalProperties", "items", "enum", "const", "minimum", "minLength"})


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


def expected_stop(case: Mapping[str, Any]) -> bool:
    """Did the case stop as it should (a divergence the case sets out to show)?

    A run that stops although no check of the case judges its stop makes the runner add a
    FAIL check (``run … completed``); a ``stopped`` case whose verdict is not FAIL therefore
    had every stop judged by its checks, and the verdict says the stop was the expected result.
    """
    return case.get("status") == "stopped" and not case.get("run_failed") and case.get("verdict") != FAIL


def printed_with_key_figure(case: Mapping[str, Any]) -> bool:
    """Does report.pdf show the case's first (key) figure?  For every case that does not simply
    PASS: a FAIL, a DEVIATION, an INFO-only case, or one that stopped as expected (the PDF stays
    short; every figure is in index.html)."""
    return case.get("verdict") != PASS or expected_stop(case)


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


def json_schema() -> dict:
    """The JSON Schema of the results document (:data:`SCHEMA_FILE`), read once."""
    global _SCHEMA_CACHE
    if _SCHEMA_CACHE is None:
        schema = json.loads(SCHEMA_FILE.read_text(encoding="utf-8"))
        unknown = sorted(_keywords(schema) - KEYWORDS)
        if unknown:
            raise RuntimeError(f"{SCHEMA_FILE}: keywords {', '.join(unknown)} are not implemented by schema.validate")
        _SCHEMA_CACHE = schema
    return _SCHEMA_CACHE


_SCHEMA_CACHE: dict | None = None


def _keywords(schema: Any) -> set[str]:
    """Every keyword a schema uses (the names under properties and $defs are no keywords)."""
    if not isinstance(schema, dict):
        return set()
    out = set(schema)
    for key, sub in schema.items():
        if key in ("properties", "$defs"):
            for s in sub.values():
                out |= _keywords(s)
        elif key in ("items", "additionalProperties"):
            out |= _keywords(sub)
    return out


_JSON_TYPES = {"object": lambda v: isinstance(v, dict), "array": lambda v: isinstance(v, list),
               "string": lambda v: isinstance(v, str), "boolean": lambda v: isinstance(v, bool),
               "null": lambda v: v is None,
               "integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
               "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool)}


def _shown(value: Any) -> str:
    text = json.dumps(value, ensure_ascii=False) if isinstance(value, (str, int, float, bool, type(None))) \
        else type(value).__name__ if not isinstance(value, (dict, list)) else ("an object" if isinstance(value, dict)
                                                                              else "an array")
    return text if len(text) <= 60 else text[:57] + "..."


def _check(schema: dict, value: Any, where: str, root: dict) -> str | None:
    """The first violation of ``schema`` by ``value`` (a JSON value) as ``where: problem``, or None."""
    if "$ref" in schema:
        ref = schema["$ref"]
        if not ref.startswith("#/$defs/"):
            raise RuntimeError(f"unsupported $ref {ref!r}")
        schema = root["$defs"][ref.removeprefix("#/$defs/")]
    here = where or "results document"
    if "const" in schema and value != schema["const"]:
        return f"{here}: {_shown(value)}, expected {_shown(schema['const'])}"
    if "enum" in schema and not any(value == e and type(value) is type(e) for e in schema["enum"]):
        return f"{here}: {_shown(value)} is not one of {', '.join(map(str, schema['enum']))}"
    if "type" in schema:
        types = [schema["type"]] if isinstance(schema["type"], str) else schema["type"]
        if not any(_JSON_TYPES[t](value) for t in types):
            return f"{here}: {_shown(value)}, expected {' or '.join(types)}"
    if "minimum" in schema and _JSON_TYPES["number"](value) and value < schema["minimum"]:
        return f"{here}: {value!r} is below the minimum {schema['minimum']}"
    if "minLength" in schema and isinstance(value, str) and len(value) < schema["minLength"]:
        return f"{here}: shorter than {schema['minLength']} character(s)"
    if isinstance(value, dict):
        for key in schema.get("required", ()):
            if key not in value:
                return f"{here} lacks {key!r}"
        props = schema.get("properties", {})
        extra = schema.get("additionalProperties", True)
        for key, sub in value.items():
            inner = f"{where}.{key}" if where else str(key)
            if key in props:
                problem = _check(props[key], sub, inner, root)
            elif isinstance(extra, dict):
                problem = _check(extra, sub, inner, root)
            elif extra is False:
                problem = f"{inner}: unknown key"
            else:
                problem = None
            if problem:
                return problem
    if isinstance(value, list) and "items" in schema:
        for i, item in enumerate(value):
            label = f"{where}[{i}]"
            if isinstance(item, dict) and isinstance(item.get("id"), str):
                label += f" ({item['id'][:40]})"
            problem = _check(schema["items"], item, label, root)
            if problem:
                return problem
    return None


def validate(doc: Any) -> None:
    """Check that ``doc`` (plain JSON values, e.g. from :func:`json.loads`) is a results document of this
    schema: the JSON Schema :data:`SCHEMA_FILE`.

    Raises
    ------
    ValueError
        One line naming the first problem and where it is: not an object, another schema, a missing key, a
        value of another type, an unknown verdict, status, kind or comparator.
    """
    if not isinstance(doc, dict):
        raise ValueError(f"a results document is a JSON object, not {_shown(doc)}")
    if doc.get("schema") != SCHEMA:
        raise ValueError(f"unsupported results schema {doc.get('schema')!r:.60}; expected {SCHEMA!r}")
    schema = json_schema()
    problem = _check(schema, doc, "", schema)
    if problem:
        raise ValueError(problem)
