#!/usr/bin/env python3
"""Regenerates datasets/bending_creep_reconstructed.csv: bending creep curves RECONSTRUCTED from Table 2.

The paper (Ye et al. 2020, section 1.1, Table 2) publishes only the Burger's parameters fitted to its
three-point bending creep tests of the asphalt mortar (3 h at 25, 40 and 60 C), not the measured curves.
This script rebuilds curves that those parameters describe, so the `burgers_fit` stage has something to
fit and its result can be checked against Table 2. They are NOT measurements.

  strain(t) = sigma * J(t) * (1 + noise * g),  g ~ N(0, 1) from random.Random(SEED)
  J(t) = 1/E1 + t/eta1 + (1 - exp(-E2 t / eta2)) / E2          (1/MPa; E in MPa, eta in MPa*s)

sigma is an assumed nominal bending stress (the paper does not state it). For a linear viscoelastic body
only J = strain/stress matters, so the choice does not change any fitted parameter.

Standard library only (numpy is not required). Usage, from the repository root:
  python3 scripts/make_reconstructed_datasets.py            # writes datasets/bending_creep_reconstructed.csv
  python3 scripts/make_reconstructed_datasets.py --check    # exits 1 if the committed file differs
"""
import argparse
import math
import os
import random
import sys

SEED = 20200219          # fixed: the paper's acceptance date; any fixed value would do
NOISE = 0.005            # Gaussian, 0.5 % of the strain (1 standard deviation), multiplicative
STRESS_MPA = 0.1         # assumed nominal three-point bending stress, MPa (not given in the paper)
DURATION_S = 3 * 3600.0  # "creep tests were conducted for three hours" (section 1.1)
SAMPLES = 181            # one every 60 s, t = 0 included

# Table 2 of the paper: temperature C -> (E1 MPa, E2 MPa, eta1 MPa*s, eta2 MPa*s)
TABLE2 = {
    25: (1761.43, 1315.283, 4.03e6, 5.61e5),
    40: (1105.924, 705.477, 2.52e6, 4.57e5),
    60: (745.94, 480.807, 1.94e6, 3.24e5),
}

HEADER = "curve,time_s,stress_mpa,temperature_c,strain"


def compliance(t, E1, E2, eta1, eta2):
    return 1.0 / E1 + t / eta1 - math.expm1(-E2 * t / eta2) / E2


def rows():
    rng = random.Random(SEED)
    out = [HEADER]
    for temp in sorted(TABLE2):
        E1, E2, eta1, eta2 = TABLE2[temp]
        name = "reconstructed_bending_%dC" % temp
        for k in range(SAMPLES):
            t = DURATION_S * k / (SAMPLES - 1)
            strain = STRESS_MPA * compliance(t, E1, E2, eta1, eta2) * (1.0 + NOISE * rng.gauss(0.0, 1.0))
            out.append("%s,%g,%g,%g,%.6e" % (name, t, STRESS_MPA, temp, strain))
    return "\n".join(out) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "datasets",
                                                  "bending_creep_reconstructed.csv"))
    ap.add_argument("--check", action="store_true", help="compare with the existing file instead of writing")
    args = ap.parse_args()
    text = rows()
    if args.check:
        with open(args.out) as f:
            same = f.read() == text
        print("up to date" if same else "DIFFERS from a fresh reconstruction: %s" % args.out)
        return 0 if same else 1
    tmp = args.out + ".tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, args.out)  # atomic: readers never see half a file
    print("wrote %s (%d rows)" % (os.path.normpath(args.out), text.count("\n") - 1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
