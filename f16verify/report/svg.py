"""Inline SVG figures into the HTML report.

A figure file (usually written by matplotlib) is reduced to its ``<svg>`` element: the XML
prolog, doctype, comments, ``<metadata>`` (matplotlib puts a creation date there) and any
``<script>`` are dropped, and every ``id`` is replaced by ``<prefix>-<n>`` so that several
figures can share one page without their clip-path ids colliding. Figures that reference anything outside
themselves (``href``/``src`` other than ``#fragment`` or ``data:``) are refused, so the
report stays self-contained.
"""
from __future__ import annotations

import re
from pathlib import Path

_DROP = [
    re.compile(r"<\?xml.*?\?>", re.S),
    re.compile(r"<!DOCTYPE[^>\[]*(\[.*?\])?\s*>", re.S | re.I),
    re.compile(r"<!--.*?-->", re.S),
    re.compile(r"<metadata\b.*?</metadata>", re.S),
    re.compile(r"<script\b.*?</script>", re.S | re.I),
]
_ID = re.compile(r'\bid="([^"]+)"')
_EXTERNAL = re.compile(r'\b(?:href|src)\s*=\s*["\'](?!#|data:)', re.I)


class FigureError(ValueError):
    """A figure file that cannot be inlined (missing, outside the report folder, not SVG)."""


def clean_svg(text: str, prefix: str) -> str:
    """The ``<svg>`` element of ``text`` with ids prefixed by ``prefix`` (see module doc)."""
    for pattern in _DROP:
        text = pattern.sub("", text)
    text = text.strip()
    if not text.startswith("<svg"):
        raise FigureError("not an SVG document (no <svg> root element)")
    if _EXTERNAL.search(text):
        raise FigureError("the SVG references external resources")
    # ids are renumbered in order of definition: unique per figure, and independent of the
    # random salt matplotlib hashes into its clip-path ids
    ids: dict[str, str] = {}
    for i in _ID.findall(text):
        ids.setdefault(i, f"{prefix}-{len(ids) + 1}")
    if ids:
        # one pass over every id definition and reference: id="x", url(#x), href="#x"
        ref = re.compile(r'(\bid="|url\(#|href="#)([^")]+)')
        text = ref.sub(lambda m: m.group(1) + ids.get(m.group(2), m.group(2)), text)
    return text


def load_svg(base_dir: Path, rel_path: str, prefix: str) -> str:
    """Read ``base_dir/rel_path`` (which must stay inside ``base_dir``) and clean it."""
    base = base_dir.resolve()
    path = (base / rel_path).resolve()
    if not path.is_relative_to(base):
        raise FigureError(f"figure path {rel_path!r} leaves the report folder")
    if path.suffix.lower() != ".svg":
        raise FigureError(f"figure {rel_path!r} is not an .svg file")
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise FigureError(f"figure file {rel_path!r} not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise FigureError(f"figure file {rel_path!r} cannot be read: {exc}") from None
    return clean_svg(text, prefix)
