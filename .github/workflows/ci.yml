# The README's test command on Linux (x86-64) and macOS (arm64), Python 3.11 and 3.13, on every
# push and pull request; the same numbers and verdicts under emulated CPUs (nox -s portability);
# LAMMPS as a second code, the HTML pages and every figure as an artifact.
name: ci

on:
  push:
  pull_request:

permissions:
  contents: read

jobs:
  tests:
    name: tests (${{ matrix.os }}, Python ${{ matrix.python }})
    strategy:
      fail-fast: false
      matrix:
        os: [ubuntu-latest, macos-latest]
        python: ["3.11", "3.13"]
    runs-on: ${{ matrix.os }}
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: ${{ matrix.python }}
          cache: pip
          cache-dependency-path: requirements/lock.txt
      - name: numba's compilation cache
        uses: actions/cache@v4
        with:
          path: .cache/numba
          key: numba-${{ runner.os }}-${{ runner.arch }}-py${{ matrix.python }}-${{ hashFiles('pipeline/engine/kernels/*.py', 'requirements/lock.txt') }}
          restore-keys: numba-${{ runner.os }}-${{ runner.arch }}-py${{ matrix.python }}-
      - name: the README's test command
        run: python3 -m pip install nox && nox -s tests

  portability:
    runs-on: ubuntu-latest
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.12"
          cache: pip
          cache-dependency-path: requirements/lock.txt
      - name: the figures, paper checks and unit tests under each CPU the runner can emulate
        run: python3 -m pip install nox && nox -s portability

  peers-and-pages:
    runs-on: ubuntu-latest
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.12"
          cache: pip
          cache-dependency-path: requirements/lock.txt
      - name: numba's compilation cache
        uses: actions/cache@v4
        with:
          path: .cache/numba
          key: numba-${{ runner.os }}-${{ runner.arch }}-py3.12-${{ hashFiles('pipeline/engine/kernels/*.py', 'requirements/lock.txt') }}
          restore-keys: numba-${{ runner.os }}-${{ runner.arch }}-py3.12-
      - name: LAMMPS as a second code (pinned wheels; skips with a message where they cannot load)
        run: python3 -m pip install nox && nox -s peers
      - name: the HTML pages in headless Chrome (the runner's google-chrome and chromedriver)
        run: nox -s browser
      - uses: actions/upload-artifact@v4
        if: always()
        with:
          name: browser-screenshot
          path: figures/out/screenshot.png
          if-no-files-found: ignore

  figures:
    runs-on: ubuntu-latest
    timeout-minutes: 60
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.12"
          cache: pip
          cache-dependency-path: requirements/lock.txt
      - name: numba's compilation cache
        uses: actions/cache@v4
        with:
          path: .cache/numba
          key: numba-${{ runner.os }}-${{ runner.arch }}-py3.12-${{ hashFiles('pipeline/engine/kernels/*.py', 'requirements/lock.txt') }}
          restore-keys: numba-${{ runner.os }}-${{ runner.arch }}-py3.12-
      - name: every figure, the report and the page
        run: python3 -m pip install nox && nox -s figures
      - uses: actions/upload-artifact@v4
        with:
          name: figures
          path: figures/out/

  lint:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.12"
      - run: python3 -m pip install nox && nox -s lint
