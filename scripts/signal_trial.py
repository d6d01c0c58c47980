"""SIGINT and SIGTERM at random moments of a learning, each stopped learning then resumed: the trial behind
docs/reliability.md's promise that a signal ends a learning cleanly.

Each trial starts the same learning over TCP against a lockstep monitor-server of its own, sends SIGINT (even
trials) or SIGTERM (odd ones) at a moment drawn uniformly from the uninterrupted learning's wall time (but not
before the learning has begun: its first checkpoint is written; a signal before the program has installed its
handlers ends it as the signal's default does, before anything is written), and checks:
the exit status (130 for SIGINT, 143 for SIGTERM; 0 if the learning had finished first), every log of the run
directory read indexed by crates/robot-log/tools/check_mcap.py (the official Python `mcap` reader), no
learner.lock left, and `--resume` against the same monitor finishing with exactly the runs an uninterrupted
learning scores (every /learning/run message of its logs, in order) and the same checkpoint, summary, controllers
and histories. With --embedded the learnings run on the embedded monitor instead, whose world a resume starts
afresh: then each run must be scored exactly once (the same behaviour, generation, individual and trial, in order),
none lost or doubled.

Usage: python3 scripts/signal_trial.py [--trials 20] [--seed 1] [--embedded] [--client target/debug/robot-client]
       [--server target/debug/monitor-server]
Needs `pip install 'mcap>=1.2,<2'`; prints one line per trial and the totals, and exits 1 if any trial failed.
"""

import argparse
import filecmp
import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from mcap.reader import make_reader

ROOT = Path(__file__).resolve().parent.parent
CHECK_MCAP = ROOT / "crates" / "robot-log" / "tools" / "check_mcap.py"
LEARNING = ["--quiet", "--method", "ga", "--test-starts", "0", "--seed", "7", "--population", "4",
            "--generations", "6", "--max-run-time", "5"]
STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}


class Monitor:
    """A lockstep monitor-server on a free loopback port, stopped with SIGTERM."""

    def __init__(self, server: str):
        self.process = subprocess.Popen([server, "--listen", "127.0.0.1:0", "--seed", "7"],
                                        stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        banner = self.process.stdout.readline()
        self.address = next(word for word in banner.split() if word.count(":") == 1 and word[0].isdigit())

    def stop(self) -> int:
        self.process.send_signal(signal.SIGTERM)
        return self.process.wait(timeout=30)


def logs(out: Path) -> list[Path]:
    """The run directory's logs in order: log.mcap, log-1.mcap, ..."""
    found, part, path = [], 0, out / "log.mcap"
    while path.exists():
        found.append(path)
        part += 1
        path = out / f"log-{part}.mcap"
    return found


def runs(out: Path) -> list[dict]:
    """Every /learning/run message of the run directory's logs, in order."""
    messages = []
    for path in logs(out):
        with open(path, "rb") as stream:
            for _, _, message in make_reader(stream).iter_messages(topics=["/learning/run"]):
                messages.append(json.loads(message.data))
    return messages


def identity(run: dict) -> tuple:
    return (run["behaviour"], run["generation"], run["individual"], run.get("trial", 0))


def results(out: Path) -> list[Path]:
    """The files a finished learning leaves but its logs: checkpoint, summary, controllers, histories."""
    return sorted(p.relative_to(out) for p in out.rglob("*") if p.is_file() and p.suffix != ".mcap")


def same_results(a: Path, b: Path) -> bool:
    files = results(a)
    return files == results(b) and all(filecmp.cmp(a / f, b / f, shallow=False) for f in files)


def learn(client: str, out: Path, monitor: Monitor | None) -> list[str]:
    args = [client, *LEARNING, "--out", str(out)]
    return args + (["--monitor", monitor.address] if monitor else [])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=20)
    parser.add_argument("--seed", type=int, default=1, help="the seed of the moments drawn")
    parser.add_argument("--embedded", action="store_true")
    parser.add_argument("--client", default=str(ROOT / "target" / "debug" / "robot-client"))
    parser.add_argument("--server", default=str(ROOT / "target" / "debug" / "monitor-server"))
    args = parser.parse_args()
    moments = random.Random(args.seed)
    work = Path(tempfile.mkdtemp(prefix="signal-trial-"))

    reference = work / "uninterrupted"
    monitor = None if args.embedded else Monitor(args.server)
    started = time.monotonic()
    subprocess.run(learn(args.client, reference, monitor), check=True, stdout=subprocess.DEVNULL)
    wall = time.monotonic() - started
    if monitor:
        monitor.stop()
    expected = runs(reference)
    print(f"uninterrupted: {len(expected)} runs in {wall:.1f} s of wall time ({'embedded' if args.embedded else 'over TCP'})")

    tally = {"stopped": 0, "finished first": 0, "indexed": 0, "no lock": 0, "resumed exactly": 0, "failed": 0}
    for trial in range(args.trials):
        sent = signal.SIGINT if trial % 2 == 0 else signal.SIGTERM
        moment = moments.uniform(0.0, wall)
        out = work / f"trial-{trial:02}"
        monitor = None if args.embedded else Monitor(args.server)
        child = subprocess.Popen(learn(args.client, out, monitor), stdout=subprocess.DEVNULL,
                                 stderr=subprocess.PIPE, text=True)
        begun = time.monotonic()
        while not (out / "checkpoint.json").exists() and child.poll() is None:
            time.sleep(0.005)
        time.sleep(max(0.0, moment - (time.monotonic() - begun)))
        child.send_signal(sent)
        _, err = child.communicate(timeout=600)
        status = child.returncode
        problems = []
        if status == STATUS[sent]:
            tally["stopped"] += 1
        elif status == 0:
            tally["finished first"] += 1
        else:
            problems.append(f"exit {status}: {err.strip()[-300:]}")
        stopped_at = len(runs(out)) if out.exists() else 0
        checked = [subprocess.run([sys.executable, str(CHECK_MCAP), str(p)], capture_output=True, text=True)
                   for p in logs(out)]
        if checked and all(c.returncode == 0 for c in checked):
            tally["indexed"] += 1
        else:
            problems.append("a log is not indexed: " + "; ".join(c.stderr.strip()[-200:] for c in checked))
        if (out / "learner.lock").exists():
            problems.append("learner.lock left")
        else:
            tally["no lock"] += 1
        resume = [args.client, "--quiet", "--test-starts", "0", "--resume", str(out)]
        resume += ["--monitor", monitor.address] if monitor else []
        resumed = subprocess.run(resume, capture_output=True, text=True)
        if monitor and monitor.stop() != 0:
            problems.append("the monitor did not stop cleanly on SIGTERM")
        got = runs(out)
        if resumed.returncode != 0:
            problems.append(f"--resume exit {resumed.returncode}: {resumed.stderr.strip()[-300:]}")
        elif args.embedded and [identity(r) for r in got] == [identity(r) for r in expected]:
            tally["resumed exactly"] += 1
        elif not args.embedded and got == expected and same_results(out, reference):
            tally["resumed exactly"] += 1
        else:
            problems.append(f"resumed to {len(got)} runs, not the uninterrupted learning's {len(expected)}")
        if problems:
            tally["failed"] += 1
        name = signal.Signals(sent).name
        print(f"trial {trial:2}: {name} at {moment:5.1f} s, exit {status}, stopped after {stopped_at:2} runs, "
              f"{len(logs(out))} logs: {'; '.join(problems) or 'ok'}")
    print(", ".join(f"{key} {value}/{args.trials}" for key, value in tally.items()))
    print(f"files in {work}")
    return 1 if tally["failed"] else 0


if __name__ == "__main__":
    sys.exit(main())
