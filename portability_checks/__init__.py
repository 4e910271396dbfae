"""The same numbers and verdicts under emulated CPUs: ``nox -s portability`` (see run.py)."""
