#!/usr/bin/env python3
"""Strain of one run's creep curve against a reference run's, at the reference's sample times.

Usage: bench/compare_curves.py REFERENCE/curves.csv OTHER/curves.csv [T0 ...]
The other curve is interpolated linearly to each sample time of the reference (curve "simulated"); prints the
largest relative difference from each T0 (s) on, and at the end. Used for the explicit-against-quasi-static
comparison in bench/README.md (the quasi-static run is the reference: it has no inertia).
"""
import bisect
import csv
import sys


def load(path):
    # A run's curves.csv holds the curve "simulated" among others; a dataset (datasets/*.csv) holds one curve.
    rows = list(csv.DictReader(open(path)))
    if any(r["curve"] == "simulated" for r in rows):
        rows = [r for r in rows if r["curve"] == "simulated"]
    elif len({r["curve"] for r in rows}) != 1:
        raise SystemExit(f"{path}: no curve 'simulated' and more than one curve: which to compare is unclear")
    return [float(r["time_s"]) for r in rows], [float(r["strain"]) for r in rows]


def at(times, values, t):
    k = bisect.bisect_left(times, t)
    if k < len(times) and times[k] == t:
        return values[k]
    if k == 0 or k == len(times):
        raise SystemExit(f"t = {t} s is outside the other curve ({times[0]} to {times[-1]} s)")
    a = (t - times[k - 1]) / (times[k] - times[k - 1])
    return values[k - 1] + a * (values[k] - values[k - 1])


def main():
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    tr, er = load(sys.argv[1])
    to, eo = load(sys.argv[2])
    rel = [(t, (at(to, eo, t) - e) / e) for t, e in zip(tr, er) if t > 0 and e != 0]
    for t0 in [float(x) for x in sys.argv[3:]] or [0.0]:
        worst = max((r for r in rel if r[0] >= t0), key=lambda r: abs(r[1]))
        print(f"from t >= {t0:.0f} s: largest difference {100 * worst[1]:+.2f}% at t = {worst[0]:.0f} s")
    print(f"at the end (t = {rel[-1][0]:.0f} s): {100 * rel[-1][1]:+.2f}% ({len(rel)} reference samples)")


if __name__ == "__main__":
    main()
