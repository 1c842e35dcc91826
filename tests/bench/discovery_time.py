#!/usr/bin/python3
"""Discovery time at scale: the wall time from launching scripts/run_mission.sh to the
simulator's run_start (every vehicle discovered, holding its trajectory, and answering), for N
vehicles in lockstep, with Fast DDS's simple discovery (multicast announcements, every
participant talks to every other) and with a Discovery Server (run_mission.sh
--discovery-server: every process is its client).

The moment of run_start is the simulator's log line "run starts" (millisecond wall-clock stamp;
events.csv has the run_start row too, but in simulation time and flushed every 0.5 s). The run
is stopped (SIGTERM) as soon as that line appears, and events.csv is checked for run_start.

Usage: discovery_time.py [--vehicles 10,25,50] [--repeat 3] [--coordination on|off] [--work DIR]
"""
import argparse
import datetime
import os
import re
import signal
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from lockstep_rtf import ROOT, make_mission  # noqa: E402

STAMP = re.compile(r"^\[(\d\d):(\d\d):(\d\d)\.(\d\d\d)\] \[sim\] \[info\] run starts")
TIMEOUT_S = 180.0


def run_start_stamp(log_path, launched):
    """The wall time of the 'run starts' line, or None."""
    try:
        with open(log_path) as f:
            for line in f:
                m = STAMP.match(line)
                if m:
                    h, mi, s, ms = (int(x) for x in m.groups())
                    t = launched.replace(hour=h, minute=mi, second=s, microsecond=ms * 1000)
                    if t < launched - datetime.timedelta(hours=12):
                        t += datetime.timedelta(days=1)  # past midnight
                    return t
    except OSError:
        pass
    return None


DISCOVERY_OPTIONS = {"auto": [], "simple": ["--simple-discovery"], "server": ["--discovery-server"]}


def fly_until_start(mission, out, domain, discovery, extra=()):
    """Launch to the simulator's run_start [s] and None, or None and why not; `discovery`: auto
    (the launcher's choice by fleet size), simple or server; `extra`: more run_mission.sh options
    (--realtime, --secure PKI)."""
    cmd = [os.path.join(ROOT, "scripts", "run_mission.sh"), mission, "--out", out, "--no-plot", "--domain", str(domain),
           "--log-level", "info", *DISCOVERY_OPTIONS[discovery], *extra]
    launched = datetime.datetime.now()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    stamp = None
    deadline = time.monotonic() + TIMEOUT_S
    while stamp is None and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
        stamp = run_start_stamp(os.path.join(out, "logs", "sim.log"), launched)
    if proc.poll() is None:
        proc.send_signal(signal.SIGTERM)
    try:
        proc.wait(timeout=60)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
    if stamp is None:
        return None, f"no run start (exit {proc.returncode}); see {out}/logs"
    with open(os.path.join(out, "events.csv")) as f:
        if not any(",run_start," in line for line in f):
            return None, f"no run_start in {out}/events.csv"
    return (stamp - launched).total_seconds(), None


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--vehicles", default="10,25,50")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--coordination", choices=["on", "off"], default="on",
                        help="on: every vehicle also has the fault reader and the coordination endpoints "
                             "(on its one participant: the world radio)")
    parser.add_argument("--work", default=None)
    parser.add_argument("--domain", type=int, default=205)
    args = parser.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="fleet_discovery_")
    print(f"launch to run_start [s], lockstep, coordination {args.coordination}, median of {args.repeat} "
          f"(min-max); simple discovery vs Discovery Server")
    print(f"{'vehicles':>8}  {'simple':>20}  {'discovery server':>20}")
    for n in [int(x) for x in args.vehicles.split(",")]:
        directory = os.path.join(work, f"n{n}")
        os.makedirs(directory, exist_ok=True)
        mission = make_mission(directory, n, 5.0, args.coordination == "on")
        cells = []
        for ds in (False, True):
            times = []
            for r in range(args.repeat):
                out = os.path.join(directory, f"{'ds' if ds else 'simple'}_run{r}")
                t, why = fly_until_start(mission, out, args.domain, "server" if ds else "simple")
                if t is None:
                    print(f"{n:>8}  {'ds' if ds else 'simple'} run {r} failed: {why}", file=sys.stderr)
                else:
                    times.append(t)
            cells.append(f"{statistics.median(times):.2f} ({min(times):.2f}-{max(times):.2f})" if times else "failed")
        print(f"{n:>8}  {cells[0]:>20}  {cells[1]:>20}", flush=True)


if __name__ == "__main__":
    main()
