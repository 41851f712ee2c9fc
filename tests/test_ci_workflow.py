"""The GitHub workflow keeps the compiled kernels between runs, keyed on what their folder is
named after (issue 13 item 5), and uploads the compact report."""
import re
from pathlib import Path

import pytest

from f16verify import _jit

ROOT = Path(__file__).resolve().parents[1]
WORKFLOW = ROOT / ".github" / "workflows" / "verify.yml"
yaml = pytest.importorskip("yaml")


def test_kernel_cache_key_hashes_exactly_the_kernel_sources():
    steps = yaml.safe_load(WORKFLOW.read_text())["jobs"]["verify"]["steps"]
    cache = next(s for s in steps if str(s.get("uses", "")).startswith("actions/cache"))
    assert cache["with"]["path"].endswith("/f16verify/numba-*")
    globs = re.findall(r"'([^']+)'", re.search(r"hashFiles\(([^)]*)\)", cache["with"]["key"]).group(1))
    hashed = sorted({p.resolve() for g in globs for p in ROOT.glob(g)})
    assert hashed == sorted(p.resolve() for p in _jit.kernel_sources())
    names = [s.get("name", "") for s in steps]
    assert names.index("Pin the source files' modification times") < names.index("Compiled kernels") \
        < names.index("Tests")


def test_artifact_is_the_compact_report():
    steps = yaml.safe_load(WORKFLOW.read_text())["jobs"]["verify"]["steps"]
    upload = next(s for s in steps if str(s.get("uses", "")).startswith("actions/upload-artifact"))
    files = {Path(p).name for p in upload["with"]["path"].split()}
    assert files == {"index.html", "report.pdf", "results.json", "junit.xml"}
