name: verify
on:
  push:
  pull_request:
jobs:
  verify:
    runs-on: ubuntu-latest
    timeout-minutes: 30
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: System packages for the PDF report
        run: sudo apt-get update && sudo apt-get install -y libpango-1.0-0 libpangoft2-1.0-0 fonts-dejavu-core
      - name: Install
        run: python -m pip install -e ".[test,pdf]"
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
          name: verification-report
          path: reports/latest/
