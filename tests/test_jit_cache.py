"""The compiled-kernel cache folder: named after the kernel sources, old versions tidied away."""
import os
from pathlib import Path

from f16verify import _jit


def test_cache_folder_follows_the_kernel_sources(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    folder = Path(_jit._cache_dir())
    assert folder.parent == tmp_path / "f16verify"
    assert folder.name == f"numba-{_jit._source_hash()}" and len(_jit._source_hash()) == 16


def test_a_new_version_keeps_only_the_most_recent_other_caches(tmp_path):
    old = []
    for i in range(6):
        d = tmp_path / f"numba-{i:016x}"
        (d / "sub").mkdir(parents=True)
        os.utime(d, (1000.0 + i, 1000.0 + i))
        old.append(d)
    (tmp_path / "stability").mkdir()  # the stability memo is not a kernel cache
    current = tmp_path / "numba-current"
    _jit._prune_old_caches(current)
    kept = sorted(p.name for p in tmp_path.iterdir())
    assert kept == sorted([d.name for d in old[-_jit.KEEP_CACHES:]] + ["stability"])
