"""JUnit XML in the common (Jenkins/GitLab/Surefire) schema.

One ``<testsuite>`` per case, one ``<testcase>`` per check. FAIL → ``<failure>``;
PASS, DEVIATION and INFO pass, with the value, criterion and explanation in
``<system-out>`` and the verdict as a testcase property. A case whose run status alone fails
it (the record's ``run_failed``: an ``error``, or ``stopped`` without any check) gets an extra
testcase "case status" with a ``<failure>`` carrying the reason. Attributes are written in a fixed order, so the same
document gives the same bytes.
"""
from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ..schema import FAIL, status_fails
from . import fmt

# characters XML 1.0 cannot carry, even escaped
_ILLEGAL = re.compile("[^\t\n\r\u0020-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


def _text(s: Any) -> str:
    return _ILLEGAL.sub("\ufffd", s if isinstance(s, str) else fmt.value(s))


def _time(t: Any) -> str:
    ok = isinstance(t, (int, float)) and not isinstance(t, bool) and math.isfinite(t) and t >= 0
    return f"{t:.3f}" if ok else "0.000"


def _el(parent: ET.Element | None, tag: str, attrs: Sequence[tuple[str, Any]] = (),
        text: str | None = None) -> ET.Element:
    e = ET.Element(tag) if parent is None else ET.SubElement(parent, tag)
    for k, v in attrs:  # insertion order is the output order
        e.set(k, _text(v))
    if text is not None:
        e.text = _text(text)
    return e


def failure_message(check: Mapping[str, Any]) -> str:
    """``value X vs threshold Y`` for a check, with comparator and unit."""
    return (f"value {fmt.with_unit(check.get('value'), check.get('unit', ''))} vs threshold "
            f"{fmt.criterion(check.get('comparator', 'info'), check.get('threshold'), check.get('unit', ''))}")


def _report(check: Mapping[str, Any]) -> str:
    unit = check.get("unit", "")
    lines = [f"requirement: {check['requirement']}", f"check: {check['name']}",
             f"verdict: {check['verdict']}",
             f"value: {fmt.with_unit(check.get('value'), unit)}",
             f"criterion: {fmt.criterion(check.get('comparator', 'info'), check.get('threshold'), unit)}",
             f"published: {fmt.with_unit(check.get('reference'), unit)}"]
    if check.get("explanation"):
        lines.append(f"explanation: {check['explanation']}")
    for k, v in (check.get("details") or {}).items():
        lines.append(f"{k}: {fmt.value(v)}")
    return "\n".join(lines)


def _testcases(case: Mapping[str, Any]) -> list[dict[str, Any]]:
    """(name, verdict, message, body, property verdict) for each testcase of a case."""
    out = []
    for c in case.get("checks", []):
        body = _report(c)
        out.append({"name": f"{c['requirement']} {c['name']}", "verdict": c["verdict"],
                    "failure": failure_message(c) if c["verdict"] == FAIL else None, "body": body})
    status = case.get("status", "completed")
    # a document written before the key existed: the schema's rule that defines it
    if case.get("run_failed", status_fails(status, len(case.get("checks", [])))):
        reason = case.get("reason") or "no reason given"
        out.append({"name": "case status", "verdict": FAIL, "failure": f"case {status}: {reason}",
                    "body": f"status: {status}\nreason: {reason}", "type": status})
    return out


def junit_xml(doc: Mapping[str, Any]) -> bytes:
    """The JUnit XML document (UTF-8 bytes with an XML declaration) for a results document."""
    suites = [(case, _testcases(case)) for case in doc["cases"]]
    n_tests = sum(len(t) for _, t in suites)
    n_fail = sum(1 for _, ts in suites for t in ts if t["failure"] is not None)
    root = _el(None, "testsuites", [("name", doc["tool"]["name"]), ("tests", n_tests), ("failures", n_fail),
                                    ("errors", 0), ("time", _time(doc.get("wall_time_s")))])
    for case, tests in suites:
        fails = sum(1 for t in tests if t["failure"] is not None)
        suite = _el(root, "testsuite", [("name", case["id"]), ("tests", len(tests)), ("failures", fails),
                                        ("errors", 0), ("skipped", 0), ("time", _time(case.get("wall_time_s"))),
                                        ("timestamp", doc["started"])])
        props = _el(suite, "properties")
        for key in ("title", "kind", "status", "verdict"):
            _el(props, "property", [("name", key), ("value", case.get(key, ""))])
        # checks are not timed one by one: the case's wall time is shared evenly among them
        share = case.get("wall_time_s") / len(tests) if tests and isinstance(case.get("wall_time_s"), (int, float)) \
            else None
        for t in tests:
            tc = _el(suite, "testcase", [("classname", f"{doc['tool']['name']}.{case['id']}"), ("name", t["name"]),
                                         ("time", _time(share))])
            _el(_el(tc, "properties"), "property", [("name", "verdict"), ("value", t["verdict"])])
            if t["failure"] is not None:
                _el(tc, "failure", [("message", t["failure"]), ("type", t.get("type", FAIL))], t["body"])
            else:
                _el(tc, "system-out", text=t["body"])
    ET.indent(root, space=" ")
    return ET.tostring(root, encoding="utf-8", xml_declaration=True) + b"\n"


def write_junit(doc: Mapping[str, Any], path: Path) -> Path:
    """Write :func:`junit_xml` of ``doc`` to ``path``."""
    path = Path(path)
    path.write_bytes(junit_xml(doc))
    return path
