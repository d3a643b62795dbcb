#!/usr/bin/env python3
"""Check asep-oracle's golden tables with an independent implementation (standard library only).

Usage: python3 check_golden.py [GOLDEN_DIR]

For every flow table listed in manifest.json, every row is recomputed from the exact
inputs (fractions.Fraction for rho and p) with Python's decimal module at 800 digits, using
the textbook formulas (not the stable forms asep-oracle ships), and compared with the
40-digit decimal column: they must agree to half a unit in the 40th digit (or exactly,
for values printed with fewer digits). Every <column>_f64 hex float must be the double
nearest to the decimal (float(Decimal(...)) is correctly rounded). Exit 0 when all hold.
"""
import csv
import json
import os
import sys
from decimal import Decimal, getcontext
from fractions import Fraction

# The textbook forms cancel: 1 - sqrt(1 - x) loses ~300 digits at rho = 1e-300, and the
# grid goes to 1 - 1e-30; 800 digits leave far more than 40 after the cancellation.
getcontext().prec = 800


def dec(q: Fraction) -> Decimal:
    return Decimal(q.numerator) / Decimal(q.denominator)


def flow(model: str, r: Decimal, p: Decimal) -> Decimal:
    """J(r), textbook forms (DESIGN.md section 2.3); J(0) = J(1) = 0."""
    if r == 0 or r == 1:
        return Decimal(0)
    one = Decimal(1)
    if model == "random-sequential":
        return p * r * (one - r)
    if model == "parallel":
        return (one - (one - 4 * p * r * (one - r)).sqrt()) / 2
    if model == "rule-184":
        return min(r, one - r)
    if model == "backward-ordered":
        return p * r * (one - r) / (one - p * r)
    if model == "forward-ordered":
        return p * r * (one - r) / (one - p * (one - r))
    if model == "sublattice-parallel":
        return (2 - p - ((2 - p) ** 2 - 4 * p * p * r * (one - r)).sqrt()) / p
    raise ValueError(model)


def velocity(model: str, r: Decimal, p: Decimal) -> Decimal:
    """v(r) = J(r)/r, with its limit at r = 0 and v(1) = 0."""
    one = Decimal(1)
    if r == 1:
        return Decimal(0)
    if r == 0:
        free = {"random-sequential": p, "parallel": p, "rule-184": one,
                "backward-ordered": p, "sublattice-parallel": 2 * p / (2 - p)}
        if model == "forward-ordered":
            return Decimal("Infinity") if p == 1 else p / (one - p)
        return free[model]
    return flow(model, r, p) / r


def agrees(printed: str, truth: Decimal) -> bool:
    if printed == "inf":
        return truth == Decimal("Infinity")
    value = Decimal(printed)
    if truth == 0 or value == 0:
        return value == truth
    digits = len(printed.split("e")[0].replace("-", "").replace(".", "").lstrip("0"))
    unit = Decimal(10) ** (truth.adjusted() - 39)
    if digits < 40:  # printed exactly
        return abs(value - truth) <= abs(truth) * Decimal("1e-70")
    return abs(value - truth) <= unit / 2 * (1 + Decimal("1e-30"))


def main() -> int:
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..")
    with open(os.path.join(root, "manifest.json")) as f:
        manifest = json.load(f)
    cells = bad = 0
    for entry in manifest["files"]:
        if not entry["path"].startswith("flow/"):
            continue
        with open(os.path.join(root, entry["path"]), newline="") as f:
            for row in csv.DictReader(f):
                model, p_q, rho_q = row["model"], Fraction(row["p"]), Fraction(row["rho"])
                p, rho = dec(p_q), dec(rho_q)
                r = dec(rho_q * (2 - rho_q))  # rho_ca = rho (2 - rho), exact
                f = 2 - rho
                truth = {
                    "rho_ca": r,
                    "flow_uncal": flow(model, rho, p),
                    "velocity_uncal": velocity(model, rho, p),
                    "flow_cal": flow(model, r, p),
                    "velocity_cal": velocity(model, r, p) * f,
                }
                for column, t in truth.items():
                    cells += 1
                    printed = row[column]
                    hex_ok = (float.fromhex(row[column + "_f64"]) == float(Decimal(printed))
                              if printed != "inf" else row[column + "_f64"] == "inf")
                    if not agrees(printed, t) or not hex_ok:
                        bad += 1
                        print(f"{entry['path']}: rho={row['rho']} {column}: golden {printed} "
                              f"({row[column + '_f64']}), independent {t:.45e}")
    print(f"checked {cells} cells: {cells - bad} passed, {bad} failed")
    return 0 if bad == 0 and cells > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
