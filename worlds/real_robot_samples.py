#!/usr/bin/env python3
"""Writes real-robot-samples.csv: the recorded walks the target world's motion model is built from.

They stand for a second dog on another carpet, recorded as the paper recorded its own: one-second walks of each
walking command, the body-frame displacement of each measured. Against the nominal model this dog turns slower on
the spot (45 and 55 deg/s, not 60) and drifts to the right: walking forward veers 10 deg/s and slides 10 mm/s to
the right, walking forward to the left hardly turns (0 deg/s, not 30) and walking forward to the right turns
50 deg/s. It also spreads more (about 15 %, not 10 %). Fixed seed: the file is the
same every time.

    python3 worlds/real_robot_samples.py > worlds/real-robot-samples.csv

Two more dogs, made the same way, for checking that a method tuned on one target world is not tuned to it
(`python3 worlds/real_robot_samples.py NAME > worlds/NAME-samples.csv`):

- `left-dog`: drifts to the left instead, walks faster (160 mm/s) and turns unevenly (70 deg/s left, 50 right);
  walking forward to the left turns 45 deg/s, to the right 15; it spreads about 20 %.
- `slow-dog`: a tired dog: 100 mm/s forward, 40 deg/s turns, walking forward veers 6 deg/s to the left, forward to
  the left turns 25 deg/s and to the right 20; it spreads about 25 %.
"""

import math
import random
import sys

# command: (forward mm/s, std), (sideways mm/s, std), (turning deg/s, std)
COMMANDS = {
    "move_forward": ((140.0, 20.0), (-10.0, 8.0), (-10.0, 4.0)),
    "left_forward": ((115.0, 18.0), (-5.0, 8.0), (0.0, 6.0)),
    "right_forward": ((115.0, 18.0), (-10.0, 8.0), (-50.0, 6.0)),
    "left_turn": ((5.0, 8.0), (-5.0, 6.0), (45.0, 8.0)),
    "right_turn": ((5.0, 8.0), (-5.0, 6.0), (-55.0, 8.0)),
    "stop": ((0.0, 1.0), (0.0, 1.0), (0.0, 0.2)),
}
DOGS = {
    "real-robot": (COMMANDS, 14),
    "left-dog": (
        {
            "move_forward": ((160.0, 30.0), (8.0, 8.0), (8.0, 5.0)),
            "left_forward": ((130.0, 25.0), (5.0, 8.0), (45.0, 8.0)),
            "right_forward": ((125.0, 25.0), (5.0, 8.0), (-15.0, 6.0)),
            "left_turn": ((-5.0, 8.0), (6.0, 6.0), (70.0, 12.0)),
            "right_turn": ((-5.0, 8.0), (6.0, 6.0), (-50.0, 10.0)),
            "stop": ((0.0, 1.0), (0.0, 1.0), (0.0, 0.2)),
        },
        15,
    ),
    "slow-dog": (
        {
            "move_forward": ((100.0, 25.0), (4.0, 8.0), (6.0, 5.0)),
            "left_forward": ((85.0, 20.0), (4.0, 8.0), (25.0, 7.0)),
            "right_forward": ((85.0, 20.0), (0.0, 8.0), (-20.0, 7.0)),
            "left_turn": ((0.0, 8.0), (0.0, 6.0), (40.0, 10.0)),
            "right_turn": ((0.0, 8.0), (0.0, 6.0), (-40.0, 10.0)),
            "stop": ((0.0, 1.0), (0.0, 1.0), (0.0, 0.2)),
        },
        16,
    ),
}
WALKS_PER_COMMAND = 25
DURATION_S = 1.0


def main() -> None:
    name = sys.argv[1] if len(sys.argv) > 1 else "real-robot"
    if name not in DOGS:
        sys.exit(f"unknown dog {name!r}: one of {', '.join(DOGS)}")
    commands, seed = DOGS[name]
    rng = random.Random(seed)
    print("command,duration_s,dx_mm,dy_mm,dtheta_rad")
    for command, ((fm, fs), (sm, ss), (tm, ts)) in commands.items():
        for _ in range(WALKS_PER_COMMAND):
            dx = rng.gauss(fm, fs) * DURATION_S
            dy = rng.gauss(sm, ss) * DURATION_S
            dtheta = math.radians(rng.gauss(tm, ts)) * DURATION_S
            print(f"{command},{DURATION_S},{dx:.1f},{dy:.1f},{dtheta:.5f}")


if __name__ == "__main__":
    main()
