name: verify
on:
  push:
  pull_request:
env:
  # the compiled kernels live in $XDG_CACHE_HOME/f16verify/numba-<hash of the kernel sources>
  # (f16verify/_jit.py); a fixed folder so that actions/cache can keep them between runs
  XDG_CACHE_HOME: ${{ github.workspace }}/.cache
jobs:
  verify:
    runs-on: ubuntu-latest
    timeout-minutes: 30
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        id: python
        with:
          python-version: "3.11"
      - name: System packages for the PDF report
        run: sudo apt-get update && sudo apt-get install -y libpango-1.0-0 libpangoft2-1.0-0 fonts-dejavu-core
      - name: Install
        run: python -m pip install -e ".[test,pdf]"
      - name: Numba version (part of the kernel cache key)
        id: numba
        run: echo "version=$(python -c 'import numba; print(numba.__version__)')" >> "$GITHUB_OUTPUT"
      - name: Pin the source files' modification times
        # numba accepts a cached kernel only when its source file's mtime and size are the ones it
        # was compiled from; a fresh checkout has new mtimes, so without this every run would
        # recompile despite a cache hit (a content change still gets a new folder: the hash above)
        run: find f16verify -name '*.py' -exec touch -d '2000-01-01 00:00:00 UTC' {} +
      - name: Compiled kernels
        uses: actions/cache@v4
        with:
          path: ${{ env.XDG_CACHE_HOME }}/f16verify/numba-*
          # what the kernel folder is named after (every source file of plant/, fcs/, sim/ and
          # _jit.py), plus what numba's compiled code depends on besides: its version, the
          # Python version and the machine
          key: kernels-${{ runner.os }}-${{ runner.arch }}-py${{ steps.python.outputs.python-version }}-numba${{ steps.numba.outputs.version }}-${{ hashFiles('f16verify/plant/*.py', 'f16verify/fcs/*.py', 'f16verify/sim/*.py', 'f16verify/_jit.py') }}
      - name: Tests
        run: python -m pytest
      - name: Verification report
        run: |
          set +e
          f16verify run-all --out reports/latest --pdf
          rc=$?
          # exit 1 = a requirement FAILs (shown in the report); 2 or a crash = the job failed
          if [ "$rc" -gt 1 ]; then exit "$rc"; fi
          test -s reports/latest/index.html
      - name: Upload report
        if: always()
        uses: actions/upload-artifact@v4
        with:
          # the compact report; the per-case figures and time series stay out of the artifact
          name: verification-report
          path: |
            reports/latest/index.html
            reports/latest/report.pdf
            reports/latest/results.json
            reports/latest/junit.xml
          if-no-files-found: warn
