"""Build hooks (the metadata lives in pyproject.toml): record the git revision of the checkout.

``build_py`` (wheels, ``pip install .``) and ``sdist`` write ``f16verify/_build_info.json`` into
the build (see :mod:`f16verify.buildinfo`), so an installed copy can name the commit it was
built from.  The module is loaded by file path: nothing of the package's dependencies is
needed at build time.
"""
import importlib.util
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.command.sdist import sdist

ROOT = Path(__file__).resolve().parent
_spec = importlib.util.spec_from_file_location("_f16verify_buildinfo", ROOT / "f16verify" / "buildinfo.py")
buildinfo = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(buildinfo)


class BuildPyWithRevision(build_py):
    """``build_py`` that also writes the build-info file into the built package."""

    def run(self):
        super().run()
        if not self.editable_mode:  # an editable install asks its live checkout instead
            buildinfo.write_build_info(ROOT, Path(self.build_lib) / "f16verify")


class SdistWithRevision(sdist):
    """``sdist`` whose package folder carries the build-info file of the checkout."""

    def make_release_tree(self, base_dir, files):
        super().make_release_tree(base_dir, files)
        buildinfo.write_build_info(ROOT, Path(base_dir) / "f16verify")


setup(cmdclass={"build_py": BuildPyWithRevision, "sdist": SdistWithRevision})
