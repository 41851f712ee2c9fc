"""Render a results document (schema ``f16verify-results/1``) as one self-contained HTML page.

The Jinja template and its style sheet live in the repository's top-level ``templates/``
folder; an installed package finds them in ``f16verify/report/_templates/`` (see
:func:`template_dir`). Figures are inlined as SVG, CSS is inlined, nothing is fetched.
The output depends on the document and the figure files only, so the same input gives
the same bytes.
"""
from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import jinja2
from markupsafe import Markup

from .. import registers
from ..schema import DEVIATION, FAIL, INFO, NOT_TESTED, PASS, WORST_FIRST, validate
from . import fmt
from .svg import FigureError, clean_svg, figure_key, load_svg, mark

TEMPLATE = "report.html.j2"
STYLESHEET = "report.css"
# the order verdicts are listed in, worst first
VERDICT_ORDER = WORST_FIRST + (NOT_TESTED,)
# label shown next to the colour, so that a verdict never depends on colour alone
VERDICT_SYMBOL = {PASS: "✓", FAIL: "✗", DEVIATION: "▲", INFO: "●", NOT_TESTED: "○"}
PAGE = "index.html"  # the report page, which holds the figures of the current documents
_REGISTER_ID = re.compile(r"\b([AIR]-\d{2})\b")


def template_dir() -> Path:
    """The folder holding ``report.html.j2``: ``<repo>/templates`` in a source checkout
    (recognised by the ``pyproject.toml`` beside it), else the packaged ``_templates``."""
    pkg = Path(__file__).resolve().parent
    repo = pkg.parents[1]
    candidates = []
    if (repo / "pyproject.toml").is_file():
        candidates.append(repo / "templates")
    candidates.append(pkg / "_templates")
    for d in candidates:
        if (d / TEMPLATE).is_file():
            return d
    raise FileNotFoundError(f"report template {TEMPLATE} not found in " + " or ".join(map(str, candidates)))


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", text).strip("-") or "x"


def _anchors(ids: list[str], prefix: str) -> dict[str, str]:
    """Unique, HTML-safe anchors for ids (deterministic: duplicates get -2, -3 …)."""
    out: dict[str, str] = {}
    used: set[str] = set()
    for i in ids:
        base = f"{prefix}-{_slug(i)}"
        a, n = base, 1
        while a in used:
            n += 1
            a = f"{base}-{n}"
        used.add(a)
        out.setdefault(i, a)
    return out


def _figures(case: Mapping[str, Any], base_dir: Path, anchor: str,
             svgs: Mapping[str, str]) -> list[dict[str, Any]]:
    """The case's figures for the template: SVG text from ``svgs`` (by :func:`.svg.figure_key`), or,
    in a document written before the figures lived in the page, from the SVG file it names."""
    figs = []
    for k, f in enumerate(case.get("figures", []), start=1):
        item = {"file": "" if f["file"] == PAGE else f["file"], "caption": f.get("caption", ""), "number": k,
                "svg": None, "error": ""}
        key = figure_key(case["id"], f["name"]) if "name" in f else None
        try:
            if key is not None and key in svgs:
                svg = clean_svg(svgs[key], f"{anchor}-f{k}")
            elif f["file"].lower().endswith(".svg"):
                svg = load_svg(base_dir, f["file"], f"{anchor}-f{k}")
            else:
                raise FigureError(f"figure {key} not found (it is kept inside the report's {f['file']})")
            item["svg"] = Markup(mark(svg, key) if key is not None else svg)
        except FigureError as exc:
            item["error"] = str(exc)
        figs.append(item)
    return figs


def _timeseries(case: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The case's time-series files for the template: ``{run, file, rows, samples, decimated, step}``
    per run (a document without ``timeseries_files``: its one ``timeseries`` file, sizes unknown)."""
    if case.get("timeseries_files"):
        return [dict(t) for t in case["timeseries_files"]]
    if case.get("timeseries"):
        return [{"run": "", "file": case["timeseries"], "rows": None, "samples": None, "decimated": False,
                 "step": 1}]
    return []


def _cited(texts: list[str]) -> list[str]:
    return sorted({m for t in texts for m in _REGISTER_ID.findall(t or "")})


def build_context(doc: Mapping[str, Any], base_dir: Path,
                  svgs: Mapping[str, str] | None = None) -> dict[str, Any]:
    """Everything the template needs, derived from the document and the figures' SVG text ``svgs``
    (key :func:`.svg.figure_key`; pure apart from reading the figure files of older documents)."""
    validate(doc)
    cases = doc["cases"]
    case_anchor = _anchors([c["id"] for c in cases], "case")
    req_anchor = _anchors([r["id"] for r in doc["requirements"]], "req")
    finding_anchor = _anchors([f["id"] for f in doc["findings"]], "finding")
    finding_title = {f["id"]: f.get("title", "") for f in doc["findings"]}
    # a case's own finding is listed in the Findings section under an id of its own (with its text)
    finding_of = {(cid, f.get("text", "")): f["id"] for f in doc["findings"] for cid in f.get("cases", [])}

    def finding_view(case_id: str, text: str) -> dict[str, Any]:
        if text in finding_anchor:  # the case names a register finding by its id (e.g. "I-12")
            return {"text": text, "anchor": finding_anchor[text], "title": finding_title.get(text, "")}
        fid = finding_of.get((case_id, text))
        return {"text": text, "anchor": finding_anchor.get(fid) if fid else None, "title": ""}

    lookup = registers.lookup()

    groups: dict[str, list[Mapping[str, Any]]] = {}
    for r in doc["requirements"]:
        groups.setdefault(r.get("group") or lookup.get(r["id"], {}).get("group", "Other"), []).append(r)
    req_counts = {v: sum(r["verdict"] == v for r in doc["requirements"]) for v in VERDICT_ORDER}

    case_views = []
    issues = []  # every DEVIATION and FAIL check, worst first (stable within a verdict)
    for case in cases:
        anchor = case_anchor[case["id"]]
        counts = {v: 0 for v in (PASS, FAIL, DEVIATION, INFO)}
        for c in case.get("checks", []):
            counts[c["verdict"]] = counts.get(c["verdict"], 0) + 1
            if c["verdict"] in (FAIL, DEVIATION):
                issues.append({"case": case, "anchor": anchor, "check": c})
        case_views.append({
            "case": case, "anchor": anchor, "counts": counts,
            "figures": _figures(case, base_dir, anchor, svgs or {}),
            "timeseries": _timeseries(case),
            "assumptions": [{"id": a, "text": lookup.get(a, {}).get("text", "not in the spec register")}
                            for a in case.get("assumptions", [])],
            "findings": [finding_view(case["id"], f) for f in case.get("findings", [])],
        })
    issues.sort(key=lambda i: VERDICT_ORDER.index(i["check"]["verdict"]))

    # which cases use each assumption / reconstruction, which texts cite each inconsistency
    used_by: dict[str, list[str]] = {}
    for case in cases:
        for a in case.get("assumptions", []):
            used_by.setdefault(a, []).append(case["id"])
    cited_by: dict[str, list[str]] = {}
    for f in doc["findings"]:
        for i in _cited([f["id"], f.get("title", ""), f.get("text", "")]):
            cited_by.setdefault(i, []).append(f["id"])
    for case in cases:
        for c in case.get("checks", []):
            for i in _cited([c.get("explanation", "")]):
                if case["id"] not in cited_by.setdefault(i, []):
                    cited_by[i].append(case["id"])

    return {
        "doc": doc, "summary": doc["summary"], "tool": doc["tool"], "env": doc["environment"],
        "case_views": case_views, "section_summaries": doc.get("section_summaries") or {},
        "case_anchor": case_anchor, "req_anchor": req_anchor,
        "finding_anchor": finding_anchor, "groups": groups, "req_counts": req_counts,
        "not_completed": [c for c in cases if c.get("status") != "completed"],
        "issues": issues, "lookup": lookup, "used_by": used_by, "cited_by": cited_by,
        "assumptions": registers.assumptions(), "reconstructions": registers.reconstructions(),
        "inconsistencies": registers.inconsistencies(),
        "verdict_order": VERDICT_ORDER, "check_verdicts": (PASS, FAIL, DEVIATION, INFO),
    }


def _verdict_class(verdict: str) -> str:
    return "v-" + verdict.lower().replace(" ", "-")


def _environment(tdir: Path) -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(tdir)), autoescape=True, undefined=jinja2.StrictUndefined,
        trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True)
    env.filters.update(
        val=fmt.value, with_unit=fmt.with_unit, criterion=fmt.criterion, seconds=fmt.seconds,
        vclass=_verdict_class, vsymbol=lambda v: VERDICT_SYMBOL.get(v, "?"))
    return env


def render_html(doc: Mapping[str, Any], base_dir: Path, svgs: Mapping[str, str] | None = None) -> str:
    """The report page for ``doc`` with the figures ``svgs`` inlined (see :func:`build_context`);
    figure files of older documents are resolved against ``base_dir``."""
    tdir = template_dir()
    env = _environment(tdir)
    css = Markup((tdir / STYLESHEET).read_text(encoding="utf-8"))
    return env.get_template(TEMPLATE).render(css=css, **build_context(doc, Path(base_dir), svgs))
