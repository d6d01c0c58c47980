#!/usr/bin/env python3
"""Checks that fuzzylite computes the same crisp outputs as the `fuzzy` crate for an exported FLL file.

Usage: check_fll.py CONTROLLER.fll CASES.json

CASES.json is what `cargo run -p fuzzy --example export_fll -- OUT_DIR` writes:
{"inputs": [input names], "outputs": [output names],
 "cases": [{"inputs": [numbers], "expected": [numbers] or null}]}
`expected` is null where no rule fires; fuzzylite must then give NaN. Exits 1 on any difference
greater than 1e-9 (absolute), 2 on bad usage. Needs `pip install pyfuzzylite`.
"""

import json
import math
import sys

import fuzzylite as fl
import numpy as np

TOLERANCE = 1e-9


def main(argv: list[str]) -> int:
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    with open(argv[1], encoding="utf-8") as f:
        engine = fl.FllImporter().from_string(f.read())
    with open(argv[2], encoding="utf-8") as f:
        document = json.load(f)

    inputs = [engine.input_variable(name) for name in document["inputs"]]
    outputs = [engine.output_variable(name) for name in document["outputs"]]
    mismatches = 0
    checked = 0
    for number, case in enumerate(document["cases"]):
        for variable, value in zip(inputs, case["inputs"], strict=True):
            variable.value = value
        engine.process()
        actual = [float(np.ravel(variable.value)[0]) for variable in outputs]
        expected = case["expected"]
        if expected is None:
            ok = all(math.isnan(a) for a in actual)
        else:
            ok = all(
                not math.isnan(a) and abs(a - e) <= TOLERANCE
                for a, e in zip(actual, expected, strict=True)
            )
        checked += 1
        if not ok:
            mismatches += 1
            if mismatches <= 20:
                print(
                    f"case {number}: inputs {case['inputs']}: fuzzylite {actual}, expected {expected}",
                    file=sys.stderr,
                )
    print(f"{checked} cases checked against fuzzylite {fl.__version__}, {mismatches} mismatches")
    return 1 if mismatches else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
