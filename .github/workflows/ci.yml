# The README's test command on every push and pull request, and every figure as an artifact.
name: ci

on:
  push:
  pull_request:

permissions:
  contents: read

jobs:
  tests:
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
          key: numba-${{ runner.os }}-${{ hashFiles('pipeline/engine/kernels/*.py', 'requirements/lock.txt') }}
          restore-keys: numba-${{ runner.os }}-
      - name: the README's test command
        run: python3 -m pip install nox && nox -s tests
      - name: LAMMPS as a second code (pinned wheels; skips with a message where they cannot load)
        run: nox -s peers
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
          key: numba-${{ runner.os }}-${{ hashFiles('pipeline/engine/kernels/*.py', 'requirements/lock.txt') }}
          restore-keys: numba-${{ runner.os }}-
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
