#!/usr/bin/env python3
"""Writes real-robot-samples.csv: the recorded walks the target world's motion model is built from.

They stand for a second dog on another carpet, recorded as the paper recorded its own: one-second walks of each
walking command, the body-frame displacement of each measured. Against the nominal model this dog turns slower on
the spot (45 and 55 deg/s, not 60) and drifts to the right: walking forward veers 10 deg/s and slides 10 mm/s to
the right, walking forward to the left hardly turns (0 deg/s, not 30) and walking forward to the right turns
50 deg/s. It also spreads more (about 15 %, not 10 %). Fixed seed: the file is the
same every time.

    python3 worlds/real_robot_samples.py > worlds/real-robot-samples.csv
"""

import math
import random

# command: (forward mm/s, std), (sideways mm/s, std), (turning deg/s, std)
COMMANDS = {
    "move_forward": ((140.0, 20.0), (-10.0, 8.0), (-10.0, 4.0)),
    "left_forward": ((115.0, 18.0), (-5.0, 8.0), (0.0, 6.0)),
    "right_forward": ((115.0, 18.0), (-10.0, 8.0), (-50.0, 6.0)),
    "left_turn": ((5.0, 8.0), (-5.0, 6.0), (45.0, 8.0)),
    "right_turn": ((5.0, 8.0), (-5.0, 6.0), (-55.0, 8.0)),
    "stop": ((0.0, 1.0), (0.0, 1.0), (0.0, 0.2)),
}
WALKS_PER_COMMAND = 25
DURATION_S = 1.0


def main() -> None:
    rng = random.Random(14)
    print("command,duration_s,dx_mm,dy_mm,dtheta_rad")
    for command, ((fm, fs), (sm, ss), (tm, ts)) in COMMANDS.items():
        for _ in range(WALKS_PER_COMMAND):
            dx = rng.gauss(fm, fs) * DURATION_S
            dy = rng.gauss(sm, ss) * DURATION_S
            dtheta = math.radians(rng.gauss(tm, ts)) * DURATION_S
            print(f"{command},{DURATION_S},{dx:.1f},{dy:.1f},{dtheta:.5f}")


if __name__ == "__main__":
    main()
