"""Numbers and tables as Markdown text, for the report, the page and a figure's ``numbers``.

Every function accepts what a derived dataset gives (numpy scalars, NaN) and writes "—" for a
missing or non-finite value.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import xarray as xr

MISSING = "—"


def cell(text: str) -> str:
    """Text made safe for one Markdown table cell: one line, pipes escaped."""
    return " ".join(str(text).split()).replace("|", "\\|")


def number(x: float | None, digits: int = 3) -> str:
    """A compact number: ``digits`` significant digits, scientific outside [1e-3, 1e5)."""
    if x is None:
        return "—"
    if not math.isfinite(x):
        return str(x)
    if x == 0:
        return "0"
    if 1e-3 <= abs(x) < 1e5:
        return f"{x:.{digits}g}"
    return f"{x:.{max(digits - 1, 0)}e}"


def finite(x: object) -> bool:
    try:
        return math.isfinite(float(x))  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return False


def num(x: object, digits: int = 4) -> str:
    """A number to ``digits`` significant digits (``report.number``); "—" when not finite."""
    return number(float(x), digits) if finite(x) else MISSING  # type: ignore[arg-type]


def fixed(x: object, decimals: int = 3) -> str:
    return f"{float(x):.{decimals}f}" if finite(x) else MISSING  # type: ignore[arg-type]


def index(i: object) -> str:
    """A contact or grain index; "—" for the -1 sentinel (not found) or a missing value."""
    return str(int(i)) if finite(i) and int(i) >= 0 else MISSING  # type: ignore[arg-type]


def pm(v: object, u: object, unit: str = "") -> str:
    """``value ± uncertainty unit``, the value to the uncertainty's first digit (as the report)."""
    if not finite(v):
        return MISSING
    v, unit_text = float(v), (f" {unit}" if unit else "")  # type: ignore[arg-type]
    if not finite(u) or float(u) <= 0:  # type: ignore[arg-type]
        return f"{number(v, 6)}{unit_text}"
    u = float(u)  # type: ignore[arg-type]
    decimals = max(-math.floor(math.log10(u)), 0)
    if 1e-3 <= abs(v) < 1e5 or v == 0:
        text = f"{v:.{decimals}f}"
    else:
        sig = max(math.floor(math.log10(abs(v))) - math.floor(math.log10(u)) + 1, 1)
        text = f"{v:.{sig - 1}e}"
    return f"{text} ± {number(u, 1)}{unit_text}"


def paren(v: object, u: object, max_decimals: int = 6) -> str:
    """Compact ``value(uncertainty)``: the uncertainty to one digit, in units of the value's last
    digit (``0.8792(1)`` = 0.8792 ± 0.0001).  At most ``max_decimals`` decimals: a value whose
    uncertainty is below half a unit of that digit is shown without brackets."""
    if not finite(v):
        return MISSING
    v = float(v)  # type: ignore[arg-type]
    if not finite(u) or float(u) <= 0:  # type: ignore[arg-type]
        return f"{v:.{max_decimals}f}"
    u = float(u)  # type: ignore[arg-type]
    decimals = max(-math.floor(math.log10(u)), 0)
    if decimals > max_decimals:
        return f"{v:.{max_decimals}f}"
    return f"{v:.{decimals}f}({round(u * 10**decimals)})"


PAREN_NOTE = (
    "Digits in brackets: the uncertainty in units of the last digit shown "
    "(0.8792(1) = 0.8792 ± 0.0001); no brackets: uncertainty below half a unit of the last digit."
)


def table(header: Sequence[str], rows: Sequence[Sequence[str]], align: str | None = None) -> list[str]:
    """A Markdown table; ``align``: one of ``l r c`` per column (default: first left, rest right)."""
    align = align or "l" + "r" * (len(header) - 1)
    marks = {"l": "---", "r": "---:", "c": ":---:"}
    lines = ["| " + " | ".join(cell(h) for h in header) + " |", "|" + "|".join(marks[a] for a in align) + "|"]
    lines += ["| " + " | ".join(cell(x) for x in row) + " |" for row in rows]
    return lines


def yes_no(x: object) -> str:
    return MISSING if not finite(x) else ("yes" if float(x) else "no")  # type: ignore[arg-type]


def value(ds: xr.Dataset, name: str, **sel: object) -> float:
    """One value of a derived variable (``sel``: coordinate labels), NaN when absent."""
    if name not in ds:
        return float("nan")
    da = ds[name]
    if sel:
        da = da.sel(sel)
    return float(np.asarray(da.values).reshape(-1)[0]) if da.size else float("nan")


def attr(ds: xr.Dataset, name: str) -> float:
    x = ds.attrs.get(name)
    return float(x) if finite(x) else float("nan")
