"""Optional PDF output through WeasyPrint (extra ``pdf``).

:func:`write_pdf` never raises: when WeasyPrint or its system libraries are missing, or the
rendering fails, it returns a false :class:`PdfResult` whose ``message`` says what to do.
The renderer may read local files and ``data:`` URLs only — no network.
"""
from __future__ import annotations

import logging
import re
import time
from dataclasses import dataclass
from pathlib import Path

INSTALL_HINT = ("install it with: pip install 'f16verify[pdf]'  (WeasyPrint), and on Debian/Ubuntu the system "
                "libraries: apt-get install libpango-1.0-0 libpangoft2-1.0-0 fonts-dejavu-core")
LOCAL_SCHEMES = ("file", "data")
# WeasyPrint draws inline SVG itself but also reads its style attributes as HTML CSS, warning once per
# element about SVG presentation properties (tens of thousands of lines for a full report): drop those
_SVG_PROPERTY_NOISE = re.compile(r"^Ignored `(fill|stroke|clip|marker|stop|paint-order|shape-rendering)[\w-]*:"
                                 r".*unknown property")


def _not_svg_noise(record: logging.LogRecord) -> bool:
    return not _SVG_PROPERTY_NOISE.match(record.getMessage())


@dataclass(frozen=True)
class PdfResult:
    """Outcome of :func:`write_pdf`; true when the PDF was written."""
    ok: bool
    message: str = ""
    seconds: float = 0.0

    def __bool__(self) -> bool:
        return self.ok


def _import_weasyprint():
    """The weasyprint module, or an error message (ImportError: package; OSError: pango/cairo libraries)."""
    try:
        import weasyprint
    except ImportError as exc:
        return None, f"PDF not written: WeasyPrint is not installed ({exc}); {INSTALL_HINT}"
    except OSError as exc:
        return None, f"PDF not written: WeasyPrint cannot load its system libraries ({exc}); {INSTALL_HINT}"
    return weasyprint, ""


def _local_fetcher(weasyprint):
    """A URL fetcher restricted to file: and data: URLs (URLFetcher class of recent WeasyPrint, else the function API)."""
    if hasattr(weasyprint, "URLFetcher"):
        return weasyprint.URLFetcher(allowed_protocols=set(LOCAL_SCHEMES))

    def fetch(url: str, *args, **kwargs):
        if url.split(":", 1)[0].lower() not in LOCAL_SCHEMES:
            raise ValueError(f"refusing to fetch non-local URL {url}")
        return weasyprint.default_url_fetcher(url, *args, **kwargs)
    return fetch


def write_pdf(source: Path | str, pdf_path: Path, base_dir: Path | None = None) -> PdfResult:
    """Render an HTML report to ``pdf_path`` (A4, print media).

    Parameters
    ----------
    source
        The HTML file, or the HTML text itself (``str``; e.g. the compact document of
        :func:`f16verify.report.html.render_pdf_html`).
    pdf_path
        Where the PDF goes.
    base_dir
        The folder relative paths (figures) resolve against; by default the HTML file's folder,
        or the PDF's folder for HTML text.
    """
    weasyprint, message = _import_weasyprint()
    if weasyprint is None:
        return PdfResult(False, message)
    pdf_path = Path(pdf_path)
    if isinstance(source, str):
        base = Path(base_dir) if base_dir is not None else pdf_path.parent
        kwargs = {"string": source}
    else:
        base = Path(base_dir) if base_dir is not None else Path(source).parent
        kwargs = {"filename": str(source)}
    start = time.perf_counter()
    logger = logging.getLogger("weasyprint")
    logger.addFilter(_not_svg_noise)
    try:
        doc = weasyprint.HTML(**kwargs, base_url=str(base.resolve()) + "/",
                              url_fetcher=_local_fetcher(weasyprint), media_type="print")
        doc.write_pdf(str(pdf_path))
    except Exception as exc:  # a report must not crash on its optional PDF
        return PdfResult(False, f"PDF not written: WeasyPrint failed ({type(exc).__name__}: {exc})")
    finally:
        logger.removeFilter(_not_svg_noise)
    elapsed = time.perf_counter() - start
    return PdfResult(True, f"PDF written to {pdf_path} in {elapsed:.2f} s", elapsed)
