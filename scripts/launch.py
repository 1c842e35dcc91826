#!/usr/bin/python3
"""The mission launcher behind scripts/run_mission.sh (its usage text is that script's header).

A run is a table of processes declared as data (process_table: name, argv, environment, network
namespace, start delay, role, what its exit means), started and supervised here:

- readiness and progress come from the processes' own events, RUNDIR/events.csv, which the
  recorder writes from every DDS fleet/event and flushes on every event (EventFollower), and from
  exit statuses; the Discovery Server is ready when its own UDP socket is bound (the kernel's
  socket table). The logs are only echoed for a person (the functions under "Display only").
- the planner-death policy is data (PlannerDeathPolicy): the planner may stop, even be killed,
  once the plans are out (the simulator's run_start); before that its death fails the run.
- with neither --domain nor FLEET_DOMAIN, a free DDS domain is leased (DomainLease): an exclusive
  fcntl.flock on one lock file per domain, held for the run's life, so that two runs launched on
  one host never share a domain.

Exit: 0 mission ok; 1 failed; 3 completed, but a vehicle was lost; 130 interrupted; 2 usage.
Standard library only (Debian's /usr/bin/python3); scripts/print_summary.py and scripts/plot_run.py
do the summary and the plots.
"""
import csv
import dataclasses
import enum
import errno
import fcntl
import glob
import json
import os
import re
import secrets
import shutil
import signal
import subprocess
import sys
import time
from typing import Dict, List, Optional, Sequence, Tuple

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import netns_hosts  # noqa: E402  (scripts/netns_hosts.py)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ENTRY_POINT = os.path.join(ROOT, "scripts", "run_mission.sh")  # its header is the usage text


def default_bin():
    """Where the programs are: build/bin of a source tree, else (installed: ROOT is
    PREFIX/share/fleet) PREFIX/bin."""
    built = os.path.join(ROOT, "build", "bin")
    installed = os.path.normpath(os.path.join(ROOT, "..", "..", "bin"))
    if not os.path.exists(os.path.join(built, "fleet_sim")) and os.path.exists(os.path.join(installed, "fleet_sim")):
        return installed
    return built
PYTHON = "/usr/bin/python3"
EXECUTABLES = ("fleet_planner", "fleet_sim", "fleet_vehicle", "fleet_recorder")
MAX_DOMAIN = 232                      # Fast DDS's UDP port mapping ends there (as the processes check)
DOMAIN_LOCK_DIR = "/tmp/fleet-domains"  # host-wide: a DDS domain is shared by every user of the host
POLL_S = 0.1                          # the supervisor's period
STOP_DEADLINE_S = 5.0                 # TERM, then KILL after this long (every process, the discovery server)
SIM_STOP_DEADLINE_S = 10.0            # the simulator told to stop (wall timeout, planner failure)
RECORDER_END_S = 20.0                 # the recorder ends by itself after the simulator's run_end
RECORDER_STOP_DEADLINE_S = 30.0       # then told to stop: it still writes summary.json
DISCOVERY_READY_S = 5.0               # the discovery server's socket bound, at most this long
# The Discovery Server's port without FLEET_DISCOVERY_PORT: this + domain (the tools that join a
# run look there too: idl/transport/run_identity.hpp, JoinDiscoveryServer).
DISCOVERY_PORT_BASE = 5100
# From this many vehicles on a run discovers through a Discovery Server unless told otherwise:
# with simple discovery every participant meets every other (N^2 endpoint announcements), and on
# this 2-core host a lockstep start took 0.9 s at 10 vehicles, 5.0 s at 25 and 13 s at 50; with the
# server 1.6, 2.3 and 3.6 s (tests/bench/fleet_starts.py, 2026-12-24).
DISCOVERY_SERVER_FROM = 16


class UsageError(Exception):
    """A command-line error: exit `code` (2 usage, 1 a bad value), with the usage text if asked."""

    def __init__(self, message: str = "", code: int = 2, show_usage: bool = True):
        super().__init__(message)
        self.code = code
        self.show_usage = show_usage


class Fatal(Exception):
    """The run cannot go on: `run_mission: MESSAGE` on stderr, exit 1."""


class Interrupted(Exception):
    """SIGINT or SIGTERM: every process is stopped, exit 130."""


# ----- the command line -----------------------------------------------------------------------

@dataclasses.dataclass
class Options:
    mission: str = ""
    out: str = ""
    mode_args: List[str] = dataclasses.field(default_factory=list)      # the simulator's --mode
    vehicle_args: List[str] = dataclasses.field(default_factory=list)   # the vehicles' --realtime / --lockstep
    radio_args: List[str] = dataclasses.field(default_factory=list)
    stall_id: str = ""
    stall_args: List[str] = dataclasses.field(default_factory=list)
    late_id: str = ""
    late_s: float = 0.0
    sim_fault_args: List[str] = dataclasses.field(default_factory=list)
    plot: bool = True
    log_level: str = "info"
    wall_timeout: float = 0.0
    domain: Optional[int] = None        # None: lease a free one
    domain_source: str = ""             # "--domain" or "FLEET_DOMAIN" when given
    ground_ns: str = ""
    vehicle_ns: str = ""
    sim_ns: str = ""                    # --hosts netns: the simulator's own (else ground_ns)
    hosts: str = ""                     # "netns": every process on a host of its own (netns_hosts.py)
    link_loss: float = 0.0              # --hosts netns: the loss of every vehicle-to-vehicle link
    dds_profile: Optional[str] = None
    discovery: str = "auto"                      # auto | server (--discovery-server) | simple (--simple-discovery)
    secure: str = ""


def parse_args(argv: Sequence[str], environ: Dict[str, str]) -> Options:
    """The options of run_mission.sh, as it always took them; raises UsageError."""
    o = Options()
    args = list(argv)
    domain_text = environ.get("FLEET_DOMAIN", "")
    o.domain_source = "FLEET_DOMAIN" if domain_text else ""

    def values(option: str, n: int, what: str) -> List[str]:
        if len(args) < n:
            raise UsageError(f"{option} needs {what}", code=1, show_usage=False)
        taken = args[:n]
        del args[:n]
        return taken

    while args:
        a = args.pop(0)
        if a == "--out":
            o.out = values(a, 1, "a run directory")[0]
        elif a == "--realtime":
            o.mode_args, o.vehicle_args = ["--mode", "realtime"], ["--realtime"]
        elif a == "--lockstep":
            o.mode_args, o.vehicle_args = ["--mode", "lockstep"], ["--lockstep"]
        elif a == "--radio":
            o.radio_args = ["--radio", values(a, 1, "world or dds")[0]]
        elif a == "--stall":
            o.stall_id, at, seconds = values(a, 3, "ID AT SECONDS")
            o.stall_args = ["--stall", at, seconds]
        elif a == "--late-vehicle":
            o.late_id, late = values(a, 2, "ID SECONDS")
            try:
                o.late_s = float(late)
                if not o.late_s >= 0.0 or o.late_s == float("inf"):
                    raise ValueError
            except ValueError:
                raise UsageError(f"--late-vehicle {o.late_id} {late}: SECONDS must be a number >= 0", 1, False)
        elif a in ("--drop-tick", "--drop-command"):
            o.sim_fault_args += [a, values(a, 1, "a tick number")[0]]
        elif a == "--no-plot":
            o.plot = False
        elif a == "--domain":
            domain_text = values(a, 1, "a domain id")[0]
            o.domain_source = "--domain"
        elif a == "--log-level":
            o.log_level = values(a, 1, "a level")[0]
        elif a == "--wall-timeout":
            text = values(a, 1, "SECONDS")[0]
            try:
                o.wall_timeout = float(text)
                if not o.wall_timeout >= 0.0:
                    raise ValueError
            except ValueError:
                raise UsageError(f"--wall-timeout {text}: must be a number of seconds >= 0", 1, False)
        elif a == "--ground-netns":
            o.ground_ns = values(a, 1, "a network namespace")[0]
        elif a == "--vehicle-netns":
            o.vehicle_ns = values(a, 1, "a namespace prefix")[0]
        elif a == "--hosts":
            o.hosts = values(a, 1, "netns")[0]
            if o.hosts not in ("netns", "local"):
                raise UsageError(f"--hosts {o.hosts}: must be netns (or local, the default)", 1, False)
            o.hosts = "" if o.hosts == "local" else o.hosts
        elif a == "--link-loss":
            text = values(a, 1, "a probability")[0]
            try:
                o.link_loss = float(text)
                if not 0.0 <= o.link_loss <= 1.0:
                    raise ValueError
            except ValueError:
                raise UsageError(f"--link-loss {text}: must be a probability in [0, 1]", 1, False)
        elif a == "--dds-profile":
            o.dds_profile = args.pop(0) if args else ""
            if not o.dds_profile:
                raise UsageError("--dds-profile needs a profile set name", 1, False)
        elif a == "--discovery-server":
            o.discovery = "server"
        elif a == "--simple-discovery":
            o.discovery = "simple"
        elif a == "--secure":
            o.secure = args.pop(0) if args else ""
            if not o.secure:
                raise UsageError("--secure needs a PKI directory (scripts/make_fleet_pki.sh)", 1, False)
        elif a in ("-h", "--help"):
            raise UsageError()
        elif a.startswith("-"):
            raise UsageError(f"unknown option {a}")
        elif o.mission:
            raise UsageError(f"one mission file only (got {o.mission} and {a})", 1, False)
        else:
            o.mission = a
    if not o.mission:
        raise UsageError()
    if not o.out:
        raise UsageError("--out RUNDIR is required", 1, False)
    if domain_text:
        if not re.fullmatch(r"[0-9]+", domain_text) or int(domain_text) > MAX_DOMAIN:
            raise UsageError(f"--domain / FLEET_DOMAIN = '{domain_text}' (must be an integer in [0, {MAX_DOMAIN}])",
                             1, False)
        o.domain = int(domain_text)
    else:
        o.domain_source = ""
    return o


def usage_text() -> str:
    """The header comment of scripts/run_mission.sh (the one usage text), without the '# '."""
    lines = []
    try:
        with open(ENTRY_POINT) as f:
            for n, line in enumerate(f):
                if n == 0 and line.startswith("#!"):
                    continue
                if not line.startswith("#"):
                    break
                lines.append(re.sub(r"^# ?", "", line.rstrip("\n")))
    except OSError:
        lines = ["Usage: scripts/run_mission.sh MISSION.yaml --out RUNDIR [options] (see docs/running.md)"]
    return "\n".join(lines)


# ----- the DDS domain lease -------------------------------------------------------------------

@dataclasses.dataclass
class DomainLease:
    """Domain `domain` held by this process: an exclusive flock on `path`, released by release()
    or when the process ends (even by SIGKILL: the kernel drops the lock with the last descriptor,
    which no child inherits)."""
    domain: int
    path: str
    fd: Optional[int]

    def release(self) -> None:
        if self.fd is not None:
            os.close(self.fd)
            self.fd = None


def lock_dir(environ: Dict[str, str]) -> str:
    """FLEET_DOMAIN_LOCK_DIR, else /tmp/fleet-domains (created sticky and world-writable, as /tmp)."""
    path = environ.get("FLEET_DOMAIN_LOCK_DIR") or DOMAIN_LOCK_DIR
    if not os.path.isdir(path):
        try:
            os.makedirs(path)
            if path == DOMAIN_LOCK_DIR:
                os.chmod(path, 0o1777)
        except FileExistsError:
            pass
    return path


def lock_path(directory: str, domain: int) -> str:
    return os.path.join(directory, f"domain-{domain}.lock")


def try_lease(domain: int, directory: str) -> Optional[DomainLease]:
    """The lease of `domain`, or None when another process holds it."""
    path = lock_path(directory, domain)
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
        writable = True
    except PermissionError:  # another user's lock file: flock needs only a descriptor
        fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
        writable = False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError as e:
        os.close(fd)
        if e.errno in (errno.EWOULDBLOCK, errno.EAGAIN):
            return None
        raise
    if writable:  # who holds it, for the message of a run that finds it taken
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
    return DomainLease(domain, path, fd)


def lease_free_domain(directory: str, domains: Sequence[int] = range(MAX_DOMAIN + 1)) -> DomainLease:
    """The lowest domain of `domains` that no other run on this host holds (0 when alone, as before)."""
    for domain in domains:
        lease = try_lease(domain, directory)
        if lease is not None:
            return lease
    raise Fatal(f"every DDS domain in [{domains[0]}, {domains[-1]}] is leased by a run on this host "
                f"(locks in {directory}); give one with --domain N")


def is_ancestor(pid: int) -> bool:
    """`pid` is this process's parent, or its parent's, and so on (a caller that leased for it)."""
    current = os.getppid()
    while current > 1:
        if current == pid:
            return True
        try:
            with open(f"/proc/{current}/stat") as f:
                current = int(f.read().rsplit(")", 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            return False
    return False


def lease_holder(domain: int, directory: str) -> str:
    """The pid written into the lock file of `domain` by its holder ('' if unknown)."""
    try:
        with open(lock_path(directory, domain)) as f:
            return f.read().strip()
    except OSError:
        return ""


# ----- the process table ----------------------------------------------------------------------

class OnExit(enum.Enum):
    """What a process's exit means to the run."""
    ENDS_RUN = "its exit ends the run; a non-zero exit fails it"            # the simulator
    PLANNER_POLICY = "decided by the planner-death policy"                   # the planner
    NOTED = "noted; the simulator declares the vehicle lost, the summary counts it"  # a vehicle
    ENDS_AFTER_RUN = "ends by itself after run_end; summary.json is its product"   # the recorder
    SERVICE = "stopped with the run; an early exit is reported"              # the discovery server


@dataclasses.dataclass
class ProcessSpec:
    name: str                                    # RUNDIR/logs/NAME.log, the name in pids.txt
    argv: List[str]
    role: str                                    # recorder | vehicle | planner | simulator | discovery
    on_exit: OnExit
    env: Dict[str, Optional[str]] = dataclasses.field(default_factory=dict)  # over the launcher's; None unsets
    netns: str = ""                              # run inside `ip netns exec NETNS` (execs: the pid stays)
    start_delay: float = 0.0                     # seconds after the others
    new_session: bool = False                    # its own process group, stopped as a group

    def command(self) -> List[str]:
        return (["ip", "netns", "exec", self.netns] if self.netns else []) + self.argv


def choose_discovery(o: Options, vehicles: int, secure: str, have_server: bool) -> Tuple[bool, str]:
    """Whether the run discovers through a Discovery Server, and why when the launcher chose it."""
    if o.discovery != "auto":
        return o.discovery == "server", ""
    if vehicles < DISCOVERY_SERVER_FROM or secure or o.ground_ns or o.vehicle_ns or o.hosts:
        return False, ""
    if not have_server:
        say(f"warning: {vehicles} vehicles start faster with a Discovery Server, but fast-discovery-server "
            "(Debian fastdds-tools) is not installed: simple discovery")
        return False, ""
    return True, (f"{vehicles} vehicles: discovery through a Discovery Server (from {DISCOVERY_SERVER_FROM} "
                  "vehicles on; --simple-discovery keeps multicast discovery)")


SOCKET_BUFFER_BYTES = 4194304   # a lockstep run's UDP socket buffers (FLEET_SOCKET_BUFFER_BYTES)


def warn_small_socket_buffers(vehicles: int,
                              limits=("/proc/sys/net/core/rmem_max", "/proc/sys/net/core/wmem_max")) -> bool:
    """Warns (and returns True) when the kernel caps a lockstep fleet's socket buffers below
    SOCKET_BUFFER_BYTES."""
    low = []
    for path in limits:
        try:
            with open(path) as f:
                if int(f.read().split()[0]) < SOCKET_BUFFER_BYTES:
                    low.append(os.path.basename(path))
        except (OSError, ValueError, IndexError):
            pass
    if low:
        say(f"warning: {vehicles} vehicles, and net.core.{'/'.join(low)} caps the DDS socket buffers below "
            f"{SOCKET_BUFFER_BYTES} bytes: discovery may lose packets (sysctl -w "
            + " ".join(f"net.core.{n}={SOCKET_BUFFER_BYTES}" for n in low) + ")")
    return bool(low)


def fleet_environment(o: Options, domain: int, secure: str, discovery: str, rt_off: bool,
                      lockstep: bool = False) -> Dict[str, Optional[str]]:
    """What every fleet process reads from its environment."""
    env: Dict[str, Optional[str]] = {"FLEET_DOMAIN": str(domain), "FLEET_SECURITY_DIR": secure or None}
    if lockstep:
        # Everything must arrive in lockstep, so large buffers; in realtime a fresh sample is worth
        # more than a queued one (idl/transport/domain.hpp, ResolveSocketBufferBytes).
        env["FLEET_SOCKET_BUFFER_BYTES"] = str(SOCKET_BUFFER_BYTES)
    if o.dds_profile:
        env["FLEET_DDS_PROFILE"] = o.dds_profile
    if discovery:
        env["ROS_DISCOVERY_SERVER"] = discovery
    if rt_off:
        env["FLEET_RT_PRIORITY"] = "0"
    return env


# Each fleet process's main participant gets an id of its own (FLEET_PARTICIPANT_ID), so that it
# opens its ports at the first try. Without one every participant starts at id 0 and tries the next
# port while its try is taken: on one host the 102nd participant of a domain got no unicast port and
# matched nobody (100 vehicles in lockstep never started). A domain's ports hold ids 0-119
# (idl/transport/domain.hpp). Id 0 is left to the participants made without one (the Discovery
# Server, the tools that join a run), which climb from there past the run's ids.
GROUND_PARTICIPANT_IDS = {"sim": 1, "planner": 2, "recorder": 3}
FIRST_VEHICLE_PARTICIPANT_ID = 4
MAX_PARTICIPANT_ID = 119


def participant_id(name: str, vehicle_index: int = -1) -> str:
    """The participant id of a ground process by name, or of the vehicle_index-th vehicle."""
    if vehicle_index >= 0:
        return str(FIRST_VEHICLE_PARTICIPANT_ID + vehicle_index)
    return str(GROUND_PARTICIPANT_IDS[name])


def max_vehicles_per_host() -> int:
    return MAX_PARTICIPANT_ID + 1 - FIRST_VEHICLE_PARTICIPANT_ID


def process_table(o: Options, ids: Sequence[str], bin_dir: str, out: str, env: Dict[str, Optional[str]],
                  discovery_exe: str = "", discovery_port: int = 0) -> List[ProcessSpec]:
    """The run's processes in start order: [the discovery server], the recorder, one vehicle per
    id, the planner, the simulator."""
    level = ["--log-level", o.log_level]
    with_id = lambda name, index=-1: {**env, "FLEET_PARTICIPANT_ID": participant_id(name, index)}  # noqa: E731
    # Secured and on this host: a vehicle announces itself to the ground's participants only (a
    # vehicle with a DDS radio to all: fleet_vehicle drops it), so that it makes 3 authentication
    # handshakes, not one with every participant; Fast DDS 2.9.1 leaves some hanging for good
    # when hundreds run at once (docs/security.md).
    star = bool(env.get("FLEET_SECURITY_DIR")) and not (o.vehicle_ns or o.ground_ns)
    vehicle_env = lambda index: {**with_id("vehicle", index), **(  # noqa: E731
        {"FLEET_DISCOVERY_PEERS": ",".join(str(i) for i in GROUND_PARTICIPANT_IDS.values())} if star else {})}
    table = []
    if discovery_exe:
        # setpriv --pdeathsig: it also stops when the launcher dies, even by SIGKILL.
        table.append(ProcessSpec("discovery_server", ["setpriv", "--pdeathsig", "TERM", discovery_exe, "-i", "0",
                                                      "-l", "127.0.0.1", "-p", str(discovery_port)],
                                 "discovery", OnExit.SERVICE, new_session=True))
    exe = lambda name: os.path.join(bin_dir, name)  # noqa: E731
    table.append(ProcessSpec("recorder", [exe("fleet_recorder"), "--mission", o.mission, "--out", out, *level],
                             "recorder", OnExit.ENDS_AFTER_RUN, with_id("recorder"), o.ground_ns))
    for index, i in enumerate(ids):
        table.append(ProcessSpec(
            f"vehicle{i}", [exe("fleet_vehicle"), "--mission", o.mission, "--id", i, *o.vehicle_args, *o.radio_args,
                            *(o.stall_args if i == o.stall_id else []), *level],
            "vehicle", OnExit.NOTED, vehicle_env(index), o.vehicle_ns + i if o.vehicle_ns else "",
            start_delay=o.late_s if i == o.late_id else 0.0))
    table.append(ProcessSpec("planner", [exe("fleet_planner"), "--mission", o.mission, "--export",
                                         os.path.join(out, "plan.json"), *level],
                             "planner", OnExit.PLANNER_POLICY, with_id("planner"), o.ground_ns))
    table.append(ProcessSpec("sim", [exe("fleet_sim"), "--mission", o.mission, "--wait-for-recorder", "--stats",
                                     os.path.join(out, "sim_stats.json"), *o.mode_args, *o.sim_fault_args, *level],
                             "simulator", OnExit.ENDS_RUN, with_id("sim"), o.sim_ns or o.ground_ns))
    return table


# ----- the planner-death policy ---------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class PlannerDeathPolicy:
    """The article's hybrid architecture: the planner may stop, even be killed, once the plans are
    out, which the simulator's run_start says (it starts the clock only when every vehicle and the
    recorder hold their plans); a planner that stops with a non-zero status before that fails the
    run. A death is left undecided for `grace_s` while events.csv catches up (the recorder writes
    an event some milliseconds after it was sent)."""
    plans_out: Tuple[Tuple[str, str], ...] = (("sim", "run_start"),)   # (source, event): any one
    grace_s: float = 1.0

    OK = "ok"                  # exited with status 0
    TOLERATED = "tolerated"    # stopped after the plans were out: the mission goes on
    FAILED = "failed"          # stopped before: the run fails
    UNDECIDED = "undecided"    # not yet: ask again

    def decide(self, returncode: int, seen: set, waited_s: float = float("inf")) -> str:
        if returncode == 0:
            return self.OK
        if any(key in seen for key in self.plans_out):
            return self.TOLERATED
        return self.UNDECIDED if waited_s < self.grace_s else self.FAILED


# ----- events.csv -----------------------------------------------------------------------------

class EventFollower:
    """Follows RUNDIR/events.csv (t,source,event,detail) as the recorder appends it: poll() returns
    the rows written since the last call; `seen` holds every (source, event) so far."""

    def __init__(self, path: str):
        self.path = path
        self.offset = 0
        self.inode = None
        self.partial = b""
        self.seen: set = set()

    def poll(self) -> List[Dict[str, str]]:
        try:
            with open(self.path, "rb") as f:
                st = os.fstat(f.fileno())
                if st.st_ino != self.inode or st.st_size < self.offset:  # a new file (a recorder that rejoined)
                    self.inode, self.offset, self.partial = st.st_ino, 0, b""
                f.seek(self.offset)
                data = f.read()
        except FileNotFoundError:
            return []
        self.offset += len(data)
        lines = (self.partial + data).split(b"\n")
        self.partial = lines.pop()  # a row not yet complete
        rows = []
        for row in csv.reader(line.decode("utf-8", "replace") for line in lines if line):
            if len(row) < 3 or row[:3] == ["t", "source", "event"]:
                continue
            event = {"t": row[0], "source": row[1], "event": row[2], "detail": ",".join(row[3:])}
            self.seen.add((event["source"], event["event"]))
            rows.append(event)
        return rows


EVENTS_SHOWN = {"plan_published", "trajectory_rejected", "run_start", "vehicle_late", "vehicle_joined",
                "vehicle_lost", "replan", "replan_failed", "avoidance_stop", "clock_lost", "run_end"}


def event_line(e: Dict[str, str]) -> str:
    when = "before the clock" if e["t"].startswith("-") else f"t = {e['t']} s"
    return f"  {e['source']} {e['event']} ({when}): {e['detail']}"


# ----- the discovery server's readiness (its own socket, not its log) -------------------------

def udp_inodes(port: int, tables: Sequence[str] = ("/proc/net/udp", "/proc/net/udp6")) -> set:
    """The inodes of the UDP sockets bound to local `port` in this network namespace."""
    inodes = set()
    for table in tables:
        try:
            with open(table) as f:
                next(f)
                for line in f:
                    fields = line.split()
                    if len(fields) > 9 and int(fields[1].rsplit(":", 1)[1], 16) == port:
                        inodes.add(fields[9])
        except (OSError, StopIteration, ValueError):
            continue
    return inodes


def socket_inodes(pid: int) -> set:
    inodes = set()
    try:
        for fd in os.listdir(f"/proc/{pid}/fd"):
            try:
                target = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if target.startswith("socket:["):
                inodes.add(target[len("socket:["):-1])
    except OSError:
        pass
    return inodes


def listening_on(pid: int, port: int) -> bool:
    """Process `pid` holds a UDP socket bound to `port`."""
    return bool(udp_inodes(port) & socket_inodes(pid))


# ----- display only: log lines shown to a person (no decision reads them) ---------------------

class SimulatorLogEcho:
    """The simulator's own progress report (mission time, vehicles alive, real-time factor), its
    waiting list at start-up, its warnings and errors, and its closing line: echoed from
    RUNDIR/logs/sim.log as they come. No event carries them; nothing is decided on them."""
    SHOWN = re.compile(r"progress|warn|error|waiting|run ends")

    def __init__(self, path: str):
        self.path, self.offset, self.partial = path, 0, ""

    def show_new(self) -> None:
        try:
            with open(self.path, errors="replace") as f:
                f.seek(self.offset)
                data = f.read()
                self.offset = f.tell()
        except OSError:
            return
        lines = (self.partial + data).split("\n")
        self.partial = lines.pop()
        for line in lines:
            if self.SHOWN.search(line):
                print("  " + line)


def recorder_network_report(out: str) -> Optional[str]:
    """The network's connectivity report (Eq. 23) that the recorder logs at its start: the one
    line of a log the launcher looks for, to show it (no event carries it; it decides nothing)."""
    try:
        with open(os.path.join(out, "logs", "recorder.log"), errors="replace") as f:
            for line in f:
                if "network: PE-like" in line:
                    return line.split("] [info] ", 1)[-1].rstrip("\n")
    except OSError:
        pass
    return None


def planner_errors(out: str) -> List[str]:
    """The planner's last error lines, shown when it fails."""
    try:
        with open(os.path.join(out, "logs", "planner.log"), errors="replace") as f:
            return [line.rstrip("\n") for line in f if "error" in line or "[E]" in line][-20:]
    except OSError:
        return []


def errors_logged(out: str) -> List[str]:
    found = []
    for log in sorted(glob.glob(os.path.join(out, "logs", "*.log"))):
        with open(log, errors="replace") as f:
            found += [line.rstrip("\n") for line in f if "] [error]" in line]
    return found


# ----- the supervisor -------------------------------------------------------------------------

def exit_status(returncode: int) -> int:
    """A status as a shell reports it: 128 + N for a process killed by signal N."""
    return 128 - returncode if returncode < 0 else returncode


def _child_setup() -> None:
    # As a shell's background job: Ctrl-C reaches the launcher alone, which stops everybody.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGQUIT, signal.SIG_IGN)


class Supervisor:
    """Starts processes of the table, each with its log in RUNDIR/logs/NAME.log and a line
    `NAME PID` in RUNDIR/pids.txt, and stops them."""

    def __init__(self, out: str, base_env: Dict[str, str]):
        self.out = out
        self.base_env = base_env
        self.procs: Dict[str, Tuple[ProcessSpec, subprocess.Popen]] = {}
        self.returncodes: Dict[str, int] = {}

    def start(self, spec: ProcessSpec) -> subprocess.Popen:
        env = dict(self.base_env)
        for k, v in spec.env.items():
            if v is None:
                env.pop(k, None)
            else:
                env[k] = v
        with open(os.path.join(self.out, "logs", spec.name + ".log"), "wb") as log:
            proc = subprocess.Popen(spec.command(), stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                    env=env, preexec_fn=_child_setup, start_new_session=spec.new_session)
        self.procs[spec.name] = (spec, proc)
        with open(os.path.join(self.out, "pids.txt"), "a") as f:
            f.write(f"{spec.name} {proc.pid}\n")
        return proc

    def alive(self, name: str) -> bool:
        return name in self.procs and self.procs[name][1].poll() is None

    def exited(self) -> List[Tuple[ProcessSpec, int]]:
        """The processes that ended since the last call, with their return codes."""
        ended = []
        for name, (spec, proc) in self.procs.items():
            if name not in self.returncodes and proc.poll() is not None:
                self.returncodes[name] = proc.returncode
                ended.append((spec, proc.returncode))
        return ended

    def _signal(self, spec: ProcessSpec, proc: subprocess.Popen, sig: int) -> None:
        try:
            if spec.new_session:
                os.killpg(proc.pid, sig)
            elif proc.poll() is None:
                proc.send_signal(sig)
        except (ProcessLookupError, PermissionError):
            pass

    def _gone(self, spec: ProcessSpec, proc: subprocess.Popen) -> bool:
        if proc.poll() is None:
            return False
        if spec.new_session:  # everything it started, too
            try:
                os.killpg(proc.pid, 0)
                return False
            except (ProcessLookupError, PermissionError):
                return True
        return True

    def stop(self, names: Sequence[str], deadline_s: float = STOP_DEADLINE_S) -> None:
        """TERM each of `names` still running (a group for its own session), KILL after deadline_s."""
        targets = [self.procs[n] for n in names if n in self.procs]
        for spec, proc in targets:
            if not self._gone(spec, proc):
                self._signal(spec, proc, signal.SIGTERM)
        deadline = time.monotonic() + deadline_s
        for spec, proc in targets:
            while not self._gone(spec, proc) and time.monotonic() < deadline:
                time.sleep(0.05)
            if not self._gone(spec, proc):
                self._signal(spec, proc, signal.SIGKILL)
            try:
                proc.wait(timeout=deadline_s)
            except subprocess.TimeoutExpired:
                pass

    def stop_all(self) -> None:
        """Every fleet process, then the discovery server (its own deadline), as before."""
        self.stop([n for n, (s, _) in self.procs.items() if s.role != "discovery"])
        self.stop([n for n, (s, _) in self.procs.items() if s.role == "discovery"])


# ----- the run --------------------------------------------------------------------------------

def say(message: str) -> None:
    print(f"run_mission: {message}", file=sys.stderr)


class Launcher:
    def __init__(self, o: Options, environ: Dict[str, str]):
        self.o = o
        self.environ = environ
        self.bin = environ.get("FLEET_BIN") or default_bin()
        self.interrupted = False
        self.lease: Optional[DomainLease] = None
        self.supervisor: Optional[Supervisor] = None
        self.hosts: Optional[netns_hosts.NetnsHosts] = None

    # Signals only set a flag; the launcher looks at it between steps.
    def on_signal(self, signum, frame) -> None:
        self.interrupted = True

    def check_interrupt(self) -> None:
        if self.interrupted:
            raise Interrupted()

    def planner_query(self, *flags: str) -> str:
        r = subprocess.run([os.path.join(self.bin, "fleet_planner"), "--mission", self.o.mission, *flags,
                            "--log-level", "error"], stdout=subprocess.PIPE, text=True, env=self.environ)
        self.check_interrupt()
        if r.returncode != 0:
            raise Fatal(f"invalid mission {self.o.mission}")
        return r.stdout.strip()

    def check_security(self, ids: Sequence[str]) -> str:
        """DDS-Security: --secure DIR, else the mission's security.pki, else $FLEET_SECURITY_DIR
        (each process loads its own identity's credentials and checks them itself)."""
        o = self.o
        secure = o.secure or self.planner_query("--print-security-pki") or self.environ.get("FLEET_SECURITY_DIR", "")
        if not secure:
            return ""
        if not os.path.isdir(secure):
            raise Fatal(f"DDS-Security: PKI directory {secure} does not exist (make one: scripts/make_fleet_pki.sh "
                        f"{secure} --mission {o.mission})")
        secure = os.path.abspath(secure)
        for f in ("ca.pem", "governance.p7s"):
            if not os.path.isfile(os.path.join(secure, f)):
                raise Fatal(f"DDS-Security: {secure}/{f} is missing")
        for name in ["planner", "sim", "recorder"] + [f"vehicle_{i}" for i in ids]:
            for f in ("cert.pem", "key.pem", "permissions.p7s"):
                if not os.path.isfile(os.path.join(secure, name, f)):
                    raise Fatal(f"DDS-Security: {secure}/{name}/{f} is missing (identity {name}; "
                                f"scripts/make_fleet_pki.sh {secure} --mission {o.mission} adds it)")
        if o.discovery == "server":
            raise Fatal("--discovery-server with DDS-Security is not supported (the server has no identity)")
        return secure

    def make_hosts(self, domain: int, ids: Sequence[str]) -> None:
        """--hosts netns: a namespace per vehicle, the simulator and the ground, on one bridge
        (netns_hosts.py); described in RUNDIR/hosts.json, removed when the run ends."""
        o = self.o
        self.hosts = netns_hosts.NetnsHosts(f"fl{os.getpid()}", domain, ids, o.link_loss)
        try:
            self.hosts.make()
        except netns_hosts.HostsError as e:
            raise Fatal(f"--hosts netns: {e}")
        o.ground_ns, o.sim_ns = self.hosts.netns("ground"), self.hosts.netns("sim")
        o.vehicle_ns = self.hosts.tag + "v"
        with open(os.path.join(o.out, "hosts.json"), "w") as f:
            json.dump(self.hosts.describe(), f, indent=2)
        print(f"run_mission: hosts: {len(ids) + 2} network namespaces on the bridge of {self.hosts.hub} "
              f"({self.hosts.describe()['subnet']}), vehicle-to-vehicle link loss {o.link_loss:g} (nftables); "
              f"RUNDIR/hosts.json")

    def remove_hosts(self) -> None:
        """The namespaces, once every process stopped; the links' counters into RUNDIR/links.json."""
        if self.hosts is None:
            return
        try:
            counters = self.hosts.counters()
            with open(os.path.join(self.o.out, "links.json"), "w") as f:
                json.dump(counters, f, indent=2, sort_keys=True)
            dropped = sum(c.get("drop", 0) for c in counters.values())
            passed = sum(c.get("pass", 0) for c in counters.values())
            print(f"run_mission: hosts: vehicle-to-vehicle links passed {passed} and dropped {dropped} UDP packets "
                  "(RUNDIR/links.json)")
        except (OSError, ValueError) as e:
            say(f"cannot read the links' counters: {e}")
        self.hosts.remove()
        self.hosts = None

    def choose_run_id(self) -> str:
        """The run's identity (idl/transport/run_identity.hpp): $FLEET_RUN_ID, else the mission's
        hash and a nonce. Every process's partitions are scoped to it, so that runs sharing a
        domain cannot cross-talk; the tools that join the run find it by the mission's hash."""
        given = self.environ.get("FLEET_RUN_ID", "")
        if given:
            if not re.fullmatch(r"[0-9a-z-]{1,40}", given):
                raise Fatal(f"FLEET_RUN_ID = '{given}' (a run identity is 1 to 40 of 0-9, a-z and '-')")
            return given
        return f"{self.planner_query('--print-mission-hash')}-{secrets.token_hex(4)}"

    def choose_domain(self) -> int:
        """--domain / FLEET_DOMAIN win (held too when free, so that leases skip it); else the
        lowest domain no other run on this host holds."""
        try:
            directory = lock_dir(self.environ)
            if self.o.domain is not None:
                self.lease = try_lease(self.o.domain, directory)
                holder = lease_holder(self.o.domain, directory) if self.lease is None else ""
                # Held by whoever launched this run (a test case leases its domain for all its runs): fine.
                if self.lease is None and not (holder.isdigit() and is_ancestor(int(holder))):
                    raise Fatal(f"domain {self.o.domain} ({self.o.domain_source}) is in use by another run on this "
                                f"host{' (pid ' + holder + ')' if holder else ''}: choose another, or give none and "
                                "the launcher leases a free one")
                return self.o.domain
            self.lease = lease_free_domain(directory)
            return self.lease.domain
        except OSError as e:
            if self.o.domain is not None:
                return self.o.domain
            raise Fatal(f"cannot lease a DDS domain ({e}); give one with --domain N")

    def prepare_out(self) -> None:
        o = self.o
        try:
            os.makedirs(os.path.join(o.out, "logs"), exist_ok=True)
        except OSError:
            raise Fatal(f"cannot create {o.out}")
        for pattern in ("states.csv", "guidance.csv", "events.csv", "obstacles.csv", "summary.json", "plan.json",
                        "plan_*.json", "pids.txt"):
            for path in glob.glob(os.path.join(glob.escape(o.out), pattern)):
                try:
                    os.remove(path)
                except OSError:
                    pass
        # The mission flown, for the tools that read the run (plot_run.py: the road, the points of
        # interest, the vehicles' file order). Paths inside it (mission.plan) stay relative to the
        # original's folder.
        copy = os.path.join(o.out, "mission.yaml")
        if not (os.path.exists(copy) and os.path.samefile(o.mission, copy)):
            try:
                shutil.copyfile(o.mission, copy)
            except OSError:
                raise Fatal(f"cannot copy {o.mission} into {o.out}")

    def start_discovery_server(self, spec: ProcessSpec, port: int) -> None:
        if listening_on_any(port):
            raise Fatal(f"--discovery-server: UDP port {port} is in use on this host (another discovery server?); "
                        "FLEET_DISCOVERY_PORT picks another")
        proc = self.supervisor.start(spec)
        deadline = time.monotonic() + DISCOVERY_READY_S
        while not listening_on(proc.pid, port):
            self.check_interrupt()
            if proc.poll() is not None:
                tail = open(os.path.join(self.o.out, "logs", "discovery_server.log"), errors="replace").read()
                raise Fatal("the discovery server failed: " + "\n".join(tail.splitlines()[-5:]))
            if time.monotonic() > deadline:
                say(f"warning: the discovery server does not listen on 127.0.0.1:{port} after {DISCOVERY_READY_S:g} s; "
                    "starting the fleet anyway")
                break
            time.sleep(0.02)
        print(f"  discovery server on 127.0.0.1:{port} (pid {proc.pid})")

    def run(self) -> int:
        o, env = self.o, self.environ
        if not os.path.isfile(o.mission):
            raise Fatal(f"mission file {o.mission} does not exist")
        for exe in EXECUTABLES:
            if not os.access(os.path.join(self.bin, exe), os.X_OK):
                raise Fatal(f"{self.bin}/{exe} is missing: build first (scripts/setup.sh)")
        # Validate the mission before anything starts; the planner names the bad field.
        ids = self.planner_query("--list-vehicles").split()
        # The profile set: --dds-profile, else $FLEET_DDS_PROFILE, else the mission's dds.profile.
        if not o.dds_profile and not env.get("FLEET_DDS_PROFILE"):
            o.dds_profile = self.planner_query("--print-dds-profile") or None
        if o.dds_profile:
            env["FLEET_DDS_PROFILE"] = o.dds_profile
        if len(ids) > max_vehicles_per_host() and not o.hosts and not o.vehicle_ns:
            raise Fatal(f"{len(ids)} vehicles on one host: a DDS domain's ports hold {MAX_PARTICIPANT_ID + 1} "
                        f"participants per host, {max_vehicles_per_host()} vehicles besides the ground and the tools; "
                        "give the vehicles hosts of their own (--hosts netns) or split the fleet")
        secure = self.check_security(ids)
        if secure and (o.dds_profile or env.get("FLEET_DDS_PROFILE")) == "ros2":
            raise Fatal("the ros2 profile set with DDS-Security is not supported: its ROS 2 writers sit in the "
                        "default partition, which the fleet's permissions do not grant (fly ros2 without --secure)")
        discovery_exe, port = "", 0
        server_exe = shutil.which("fast-discovery-server") or ""
        use_server, why_server = choose_discovery(o, len(ids), secure, bool(server_exe))
        if use_server:
            discovery_exe = server_exe
            if not discovery_exe:
                raise Fatal("--discovery-server: fast-discovery-server (Debian fastdds-tools) is not installed")
            if o.ground_ns or o.vehicle_ns or o.hosts:
                raise Fatal("--discovery-server with network namespaces is not supported (it listens on 127.0.0.1)")
        if o.hosts:
            if o.ground_ns or o.vehicle_ns:
                raise Fatal("--hosts netns makes the namespaces itself: give it without --ground-netns/--vehicle-netns")
            try:
                netns_hosts.check_available()
            except netns_hosts.HostsError as e:
                raise Fatal(str(e))
        elif o.link_loss:
            raise Fatal("--link-loss needs --hosts netns (the links are the veths between the namespaces)")
        domain = self.choose_domain()
        env["FLEET_DOMAIN"] = str(domain)
        run_id = self.choose_run_id()
        env["FLEET_RUN_ID"] = run_id
        if use_server:
            port_text = env.get("FLEET_DISCOVERY_PORT") or str(DISCOVERY_PORT_BASE + domain)
            if not re.fullmatch(r"[0-9]+", port_text) or not 0 < int(port_text) < 65536:
                raise Fatal(f"FLEET_DISCOVERY_PORT = '{port_text}' (must be a UDP port)")
            port = int(port_text)
        self.prepare_out()
        if o.hosts:
            self.make_hosts(domain, ids)

        # Realtime priorities (SCHED_FIFO, realtime mode only) help the latency of a few vehicles
        # per core and starve everything once there are many: FIFO threads do not share a core by
        # time slices. On this 2-core host, 10 vehicles fly cleanly with them, 15 and 20 leave their
        # paths by 4-5 m, 25 fly at 0.35x real time; without them 15 and 20 fly cleanly and 25
        # completes (tests/bench/realtime_fleet.py). So they stay off when more than 5 vehicles per
        # core run here, unless FLEET_RT_PRIORITY says.
        cores = len(os.sched_getaffinity(0)) or 1
        rt_off = "FLEET_RT_PRIORITY" not in env and len(ids) > 5 * cores
        if rt_off:
            print(f"run_mission: {len(ids)} vehicles on {cores} cores: realtime priorities off (more than 5 per core "
                  "starve each other; FLEET_RT_PRIORITY=1 keeps them)")
        chosen = f"domain {domain}" + ("" if o.domain is not None else ", leased: the lowest free on this host")
        print(f"run_mission: {o.mission} -> {o.out} ({chosen}, run {run_id}, vehicles: {' '.join(ids)})"
              + (f", DDS profile set {o.dds_profile}" if o.dds_profile else "")
              + (f", DDS-Security on (PKI {secure})" if secure else ""))
        print(f"  programs: {self.bin}")

        if why_server:
            print(f"run_mission: {why_server}")
        discovery = f"127.0.0.1:{port}" if use_server else ""
        lockstep = (o.mode_args[1] if o.mode_args else self.planner_query("--print-clock-mode")) == "lockstep"
        if lockstep and len(ids) >= DISCOVERY_SERVER_FROM:
            warn_small_socket_buffers(len(ids))
        table = process_table(o, ids, self.bin, o.out, fleet_environment(o, domain, secure, discovery, rt_off, lockstep),
                              discovery_exe, port)
        self.supervisor = Supervisor(o.out, env)
        if discovery_exe:
            self.start_discovery_server(table[0], port)
            table = table[1:]
        # For the tools that join the run (inject_fault.sh, task.sh --run "$(cat RUNDIR/run_id)"):
        # written once the Discovery Server listens, where a tool looks for it when it starts.
        with open(os.path.join(o.out, "run_id"), "w") as f:
            f.write(run_id + "\n")
        return self.supervise(table)

    def supervise(self, table: List[ProcessSpec]) -> int:
        o, sup = self.o, self.supervisor
        pending = []
        for spec in table:
            self.check_interrupt()
            if spec.start_delay > 0:
                pending.append(spec)
            else:
                sup.start(spec)
        launched = time.monotonic()
        events = EventFollower(os.path.join(o.out, "events.csv"))
        sim_log = SimulatorLogEcho(os.path.join(o.out, "logs", "sim.log"))
        policy = PlannerDeathPolicy()
        network_shown = False
        planner_exit: Optional[Tuple[int, float]] = None   # (return code, when) while undecided
        planner_failed = False

        def follow() -> None:
            nonlocal network_shown
            if not network_shown:
                line = recorder_network_report(o.out)
                if line:
                    print("  " + line)
                    network_shown = True
            for e in events.poll():
                if e["event"] in EVENTS_SHOWN:
                    print(event_line(e))
            sim_log.show_new()

        while sup.alive("sim"):
            self.check_interrupt()
            now = time.monotonic()
            for spec in [s for s in pending if now - launched >= s.start_delay]:
                pending.remove(spec)
                sup.start(spec)
            follow()
            for spec, rc in sup.exited():
                if spec.on_exit is OnExit.PLANNER_POLICY:
                    planner_exit = (rc, now)
                elif spec.on_exit is not OnExit.ENDS_RUN and (rc != 0 or ("sim", "run_end") not in events.seen):
                    print(f"run_mission: {spec.name} exited (status {exit_status(rc)}); the run goes on")
            if planner_exit is not None:
                rc, since = planner_exit
                verdict = policy.decide(rc, events.seen, now - since)
                if verdict == policy.TOLERATED:
                    # The hybrid architecture: once every vehicle holds its plan the mission needs no ground.
                    say(f"the planner stopped (exit {exit_status(rc)}) after the plans were out; the mission goes on")
                elif verdict == policy.FAILED:
                    say(f"the planner failed (exit {exit_status(rc)}):")
                    for line in planner_errors(o.out):
                        print("  " + line, file=sys.stderr)
                    planner_failed = True
                    planner_exit = None
                    break
                if verdict != policy.UNDECIDED:
                    planner_exit = None
            if o.wall_timeout > 0 and now - launched > o.wall_timeout:
                say(f"wall-clock timeout of {o.wall_timeout:g} s, stopping")
                break
            time.sleep(POLL_S)

        # The simulator ended, or is told to.
        sup.stop(["sim"], SIM_STOP_DEADLINE_S)
        sim_proc = sup.procs["sim"][1]
        sim_rc = exit_status(sim_proc.returncode if sim_proc.returncode is not None else sim_proc.wait())
        if planner_exit is not None:  # the planner stopped just before the simulator: decide now
            follow()
            rc, _ = planner_exit
            if policy.decide(rc, events.seen) == policy.FAILED:
                say(f"the planner failed (exit {exit_status(rc)}) before the plans were out")
                planner_failed = True
        # The recorder ends by itself after the simulator's run_end; the planner and vehicles are told.
        deadline = time.monotonic() + RECORDER_END_S
        while sup.alive("recorder") and time.monotonic() < deadline:
            self.check_interrupt()
            follow()
            time.sleep(0.2)
        sup.stop(["recorder"], RECORDER_STOP_DEADLINE_S)
        follow()
        sup.stop_all()

        errors = errors_logged(o.out)
        if errors:
            print("run_mission: errors logged:")
            for line in errors[:20]:
                print("  " + line)
        if not os.path.isfile(os.path.join(o.out, "summary.json")):
            raise Fatal(f"no summary.json was written (simulator exit {sim_rc}); see {o.out}/logs/")
        verdict = subprocess.run([PYTHON, os.path.join(ROOT, "scripts", "print_summary.py"),
                                  os.path.join(o.out, "summary.json")]).returncode
        self.check_interrupt()
        if o.plot:
            if subprocess.run([PYTHON, os.path.join(ROOT, "scripts", "plot_run.py"), o.out]).returncode != 0:
                say("plotting failed")
            plan = os.path.join(o.out, "plan.json")
            if os.path.isfile(plan) and subprocess.run([PYTHON, os.path.join(ROOT, "scripts", "plot_plan.py"), plan,
                                                        "--out", os.path.join(o.out, "plots")]).returncode != 0:
                say("plan plotting failed")
            self.check_interrupt()
        if sim_rc != 0 or planner_failed:
            return 1
        return verdict


def listening_on_any(port: int) -> bool:
    return bool(udp_inodes(port))


def main(argv: Sequence[str]) -> int:
    for stream in (sys.stdout, sys.stderr):
        stream.reconfigure(line_buffering=True)
    environ = dict(os.environ)
    try:
        options = parse_args(argv, environ)
    except UsageError as e:
        if str(e):
            say(str(e))
        if e.show_usage:
            print(usage_text())
        return e.code
    launcher = Launcher(options, environ)
    signal.signal(signal.SIGINT, launcher.on_signal)
    signal.signal(signal.SIGTERM, launcher.on_signal)
    try:
        return launcher.run()
    except Fatal as e:
        say(str(e))
        return 1
    except Interrupted:
        say("interrupted, stopping every process")
        return 130
    finally:
        if launcher.supervisor is not None:
            # Signals from here on only set the flag again: the stop is not cut short.
            launcher.supervisor.stop_all()
        launcher.remove_hosts()
        if launcher.lease is not None:
            launcher.lease.release()


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
