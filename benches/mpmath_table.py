#!/usr/bin/env python3
"""The 40-digit flow table of `asep-oracle table --model parallel --p 0.9 --points 101
--digits 40`, computed with mpmath (https://mpmath.org) from the same stable formulas
(DESIGN.md 2.2, 2.3), for the side-by-side run of benches/mpmath_compare.sh.

Formulas (r = rho_ca, h = 1 - r, linear calibration f = 2 - rho):
  rho_ca = rho (2 - rho), h_ca = (1 - rho)^2
  J(r, h) = 2 p r h / (1 + sqrt((h - r)^2 + 4 (1 - p) r h)),  J = 0 at r = 0 or h = 0
  v(r, h) = 2 p h / (1 + sqrt(...)),                          v = 0 at h = 0
  flow_uncal = J(rho, 1 - rho), velocity_uncal = v(rho, 1 - rho)
  flow_cal = J(rho_ca, h_ca), velocity_cal = v(rho_ca, h_ca) (2 - rho)

mp.dps = 40 digits + 10 guard digits. Unlike the oracle's interval enclosure, nothing
here proves the printed digits: mpmath rounds each operation to nearest.

Usage: mpmath_table.py [--repeat N]  (N > 0: also time N in-process computations of
the table, after the import, and print the median seconds on stderr).
"""
import statistics
import sys
import time

try:
    import mpmath
except ImportError:  # the bench script installs it; this keeps a direct run honest
    sys.exit("mpmath is not installed: python3 -m pip install mpmath")

from mpmath import mp, mpf, sqrt

DIGITS = 40
GUARD = 10
POINTS = 101
COLUMNS = "model,p,rho,rho_ca,flow_uncal,velocity_uncal,flow_cal,velocity_cal"


def fmt(x):
    """40 significant digits, trailing zeros dropped, positional for 1e-5 <= |x| < 1e21
    (the oracle's convention), '0' for zero."""
    if x == 0:
        return "0"
    return mpmath.nstr(x, DIGITS, min_fixed=-5, max_fixed=21)


def table():
    mp.dps = DIGITS + GUARD
    p = mpf(9) / 10
    q = 1 - p

    def parts(r, h):
        return 1 + sqrt((h - r) ** 2 + 4 * q * r * h)

    def flow(r, h):
        if r == 0 or h == 0:
            return mpf(0)
        return 2 * p * r * h / parts(r, h)

    def velocity(r, h):
        if h == 0:
            return mpf(0)
        return 2 * p * h / parts(r, h)

    rows = []
    for i in range(POINTS):
        rho = mpf(i) / (POINTS - 1)
        h = 1 - rho
        r_ca = rho * (2 - rho)
        h_ca = h * h
        rows.append(
            (
                "parallel",
                "0.9",
                rho_text(i),
                fmt(r_ca),
                fmt(flow(rho, h)),
                fmt(velocity(rho, h)),
                fmt(flow(r_ca, h_ca)),
                fmt(velocity(r_ca, h_ca) * (2 - rho)),
            )
        )
    return rows


def rho_text(i):
    """i/100 as the oracle prints exact rationals: 0, 0.01, 0.1, 1."""
    if i == 0:
        return "0"
    if i == POINTS - 1:
        return "1"
    return ("%.2f" % (i / 100)).rstrip("0")


def main():
    repeat = 0
    if len(sys.argv) == 3 and sys.argv[1] == "--repeat":
        repeat = int(sys.argv[2])
    elif len(sys.argv) != 1:
        sys.exit(__doc__)
    rows = table()
    print(COLUMNS)
    for r in rows:
        print(",".join(r))
    if repeat > 0:
        times = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            table()
            times.append(time.perf_counter() - t0)
        print("mpmath in-process median %.6f s over %d runs (mpmath %s)"
              % (statistics.median(times), repeat, mpmath.__version__), file=sys.stderr)


if __name__ == "__main__":
    main()
