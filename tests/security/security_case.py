#!/usr/bin/python3
"""DDS-Security tests (ctest label `security`): the PKI, credentials refused by name, missions flown
secured, and an intruder that tries to fool a flying fleet.

Usage: security_case.py CASE --root SRC --work DIR --domain N
Cases:
  pki                 make_fleet_pki.sh's files verify (openssl), the roles' permissions, and every
                      kind of missing or bad credential stops a process with a message naming the file
  mission             config/given_plan_three.yaml with --secure: flies, passes; states.csv and
                      summary.json byte-identical to the run with security off
  fault_tool          inject_fault.sh --secure into a secured mission: every vehicle applies and
                      acknowledges the command (the tool exits 0)
  ground_task         scripts/task.sh --secure into a secured mission (lockstep): the ground station's
                      inspection task is accepted by vehicle 1; the same task written with the fault
                      tool's identity (a fleet identity that may not publish fleet/task) is refused its
                      writer by DDS-Security, and vehicle 1 takes no task from it
  road_search         config/road_search.yaml secured by its mission file (security: {pki: DIR}):
                      every verdict passes, UAV 3's replan reaches the recorder; byte-identical to
                      the run with security off
  intruder_none       while a secured mission flies (lockstep), an intruder without credentials
                      publishes a fake trajectory, fake coordination states (γ: on fleet/coordination
                      and inside fake commands, where the world radio carries it), fake commands and
                      fault commands; the fleet accepts none, states.csv and summary.json
                      byte-identical to the run without it
  intruder_foreign_ca the same with a certificate (and documents) of another CA
  intruder_no_permission  the same with a valid identity (the recorder's) that may write none of it
  intruder_forged_permissions  the recorder's valid identity with permissions to write everything,
                      signed by another CA
  intruder_vehicle    vehicle 3's valid identity: refused in vehicle 2's partition, it writes in its
                      own, claiming to be vehicle 2; the receivers reject every such sample
  intruder_vehicle_dds_radio  the same with the DDS radio (γ peer to peer on fleet/coordination):
                      every vehicle rejects the fake γ; a best-effort radio under the intruder's
                      flood may lose a real message (then counted dropped, as a lossy link's), so
                      states.csv is compared to 1 mm, not byte for byte
  intruder_control    the intruder without credentials against the fleet with security off: it
                      fools the fleet (the check that the intruder tests above can fail)
Every run is compared with one of the same seed without the intruder.
"""
import csv
import filecmp
import glob
import json
import os
import re
import shutil
import signal
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "multiprocess"))
import mission_case as mc  # noqa: E402  (fly, check, check_flew_well, variant)

check = mc.check
VICTIM = 2
INSIDER = 3  # intruder_vehicle: the compromised vehicle


# Exit codes of a failed check, and what main() does with them (docs/security.md):
# - EXIT_NOT_HEARD: something was not heard at all (a reader that should have matched the intruder
#   rejected nothing, the recorder missed a writer of events, a plan arrived short). A DDS-Security
#   handshake of Fast DDS 2.9.1 that hangs leaves a pair of endpoints unmatched: retried once.
# - EXIT_BREACH: the fleet accepted, or the intruder could do, something it must not (a sample from
#   outside its role's partitions, a fault command, a replan, an invalid sample that got through,
#   a writer its permissions refuse, the clock read without permission): never retried.
# - 1, anything else (a flight that failed, states that differ from the run without the
#   intruder): retried once only when a process of the case's runs joined the domain again.
EXIT_NOT_HEARD = 2
EXIT_BREACH = 3


def heard(condition, message):
    check(condition, message, code=EXIT_NOT_HEARD)


def breach(condition, message):
    check(condition, "security breach: " + message, code=EXIT_BREACH)


def handshakes_hung(work):
    """The processes of the case's runs (and its intruder) that joined the domain again."""
    hung = []
    for log in sorted(glob.glob(os.path.join(work, "**", "*.log"), recursive=True)):
        with open(log, errors="replace") as f:
            if "joining the domain again" in f.read():
                hung.append(os.path.relpath(log, work))
    return hung


def run(cmd, env=None, **kwargs):
    print("+", " ".join(cmd), flush=True)
    return subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kwargs)


def make_pki(args, name, vehicles="1,2,3"):
    pki = os.path.join(args.work, name)
    shutil.rmtree(pki, ignore_errors=True)
    r = run([os.path.join(args.root, "scripts", "make_fleet_pki.sh"), pki, "--vehicles", vehicles])
    print(r.stdout)
    check(r.returncode == 0, f"make_fleet_pki.sh failed: {r.stdout}")
    return pki


def bin_path(name):
    return os.path.join(os.environ.get("FLEET_BIN", ""), name)


# ----- reader reports ("<topic>: accepted N sample(s) from W writer(s): P n, ...; rejected I invalid,
# F not from the partition of their id"), logged by every reader when it is destroyed -----
REPORT = re.compile(r"\] (fleet/[a-z_]+): accepted (\d+) sample\(s\) from (\d+) writer\(s\)(?:: (.*?))?; "
                    r"rejected (\d+) invalid, (\d+) not from the partition of their id")


def reader_reports(out):
    """{process: {topic: {accepted, writers, partitions: {p: n}, invalid, forged}}} from RUNDIR/logs."""
    reports = {}
    for log in glob.glob(os.path.join(out, "logs", "*.log")):
        process = os.path.basename(log)[:-len(".log")]
        with open(log, errors="replace") as f:
            for line in f:
                m = REPORT.search(line)
                if not m:
                    continue
                partitions = {}
                for item in (m.group(4) or "").split(", "):
                    if item:
                        p, n = item.rsplit(" ", 1)
                        partitions[p] = int(n)
                reports.setdefault(process, {})[m.group(1)] = {
                    "accepted": int(m.group(2)), "writers": int(m.group(3)), "partitions": partitions,
                    "invalid": int(m.group(5)), "forged": int(m.group(6))}
    return reports


def report(reports, process, topic):
    check(process in reports and topic in reports[process], f"{process} logged no report of its {topic} reader")
    return reports[process][topic]


def check_fleet_accepted_only_itself(out, vehicles, dds_radio, forged_expected=(), replanned=()):
    """Every reader of the fleet took samples only from the fleet's own writers: the vehicles one
    plan each from the planner, the simulator the commands of the three vehicles from their own
    partitions, the recorder no fault commands and no replan but those of the vehicles `replanned`
    (ids: a task's leg is a replan), from their own partitions; `forged_expected` lists (process,
    topic) whose receiver must have rejected samples as not from the partition of their id (and
    every other reader none). Returns the reports."""
    reports = reader_reports(out)
    ids = [str(i) for i in vehicles]
    # A planner whose handshake hung joined the domain again and published the plan again: one
    # trajectory writer per generation, each the plan (Participant::StuckHandshakes).
    planners = 1 + rejoins(out, "planner")

    def check_plan(process, traj):
        expected = (f"expected the plan, {len(ids)} trajectories, from the planner alone: "
                    f"{planners} generation(s)")
        breach(set(traj["partitions"]) <= {"planner"} and traj["writers"] <= planners and
               traj["accepted"] <= len(ids) * max(1, traj["writers"]),
               f"{process} accepted trajectories {traj} ({expected})")
        heard(traj["partitions"] and traj["writers"] >= 1 and traj["accepted"] >= len(ids),
              f"{process} accepted trajectories {traj} ({expected})")

    for i in ids:
        check_plan(f"vehicle {i}", report(reports, f"vehicle{i}", "fleet/trajectory"))
        fault = report(reports, f"vehicle{i}", "fleet/fault")
        breach(fault["accepted"] == 0, f"vehicle {i} accepted fault commands: {fault}")
        if dds_radio:
            coord = report(reports, f"vehicle{i}", "fleet/coordination")
            others = {f"vehicle_{j}" for j in ids if j != i}
            breach(coord["writers"] <= len(others) and set(coord["partitions"]) <= others,
                   f"vehicle {i} accepted coordination states from {coord} (expected {sorted(others)} alone)")
            heard(coord["writers"] == len(others) and set(coord["partitions"]) == others,
                  f"vehicle {i} accepted coordination states from {coord} (expected {sorted(others)})")
    commands = report(reports, "sim", "fleet/vehicle_command")
    own = {f"vehicle_{i}" for i in ids}
    breach(commands["writers"] <= len(ids) and set(commands["partitions"]) <= own,
           f"the simulator accepted commands {commands} (expected from the vehicles' own writers alone)")
    heard(commands["writers"] == len(ids) and set(commands["partitions"]) == own,
          f"the simulator accepted commands {commands} (expected from every vehicle's own writer)")
    check_plan("the simulator", report(reports, "sim", "fleet/trajectory"))
    replan = report(reports, "recorder", "fleet/replan")
    replanners = {f"vehicle_{i}" for i in replanned}
    breach(set(replan["partitions"]) <= replanners and (replanners or replan["accepted"] == 0),
           f"the recorder accepted replans: {replan} (expected from {sorted(replanners) or 'nobody'})")
    check_plan("the recorder", report(reports, "recorder", "fleet/trajectory"))
    # Nothing lost: the recorder heard every vehicle's events (a reader left unmatched to one
    # vehicle by a slow handshake would miss them all; fleet/event is TRANSIENT_LOCAL).
    events = report(reports, "recorder", "fleet/event")
    heard(all(f"vehicle_{i}" in events["partitions"] and "sim" in events["partitions"] for i in ids),
          f"the recorder did not hear every vehicle's and the simulator's events: {events}")
    for process, topics in sorted(reports.items()):
        for topic, r in sorted(topics.items()):
            print(f"  {process:9s} {topic:22s} accepted {r['accepted']:6d} from {r['writers']} writer(s) "
                  f"{sorted(r['partitions'])}; rejected {r['invalid']} invalid, {r['forged']} forged")
            breach(r["invalid"] == 0, f"{process} rejected invalid samples on {topic}: {r}")
            if (process, topic) in forged_expected:
                heard(r["forged"] > 0, f"{process} rejected no sample on {topic} as not from its id's partition: {r}")
            else:
                breach(r["forged"] == 0, f"{process} rejected samples on {topic} as not from their partition: {r}")
    return reports


def rejoins(out, process):
    """How many times `process` left the domain to join it again (a hung DDS-Security handshake)."""
    with open(os.path.join(out, "logs", process + ".log"), errors="replace") as f:
        return f.read().count("joining the domain again")


def check_secure_logs(out, vehicles, dds_radio=False):
    for process in ["planner", "sim", "recorder"] + [f"vehicle{i}" for i in vehicles]:
        with open(os.path.join(out, "logs", process + ".log"), errors="replace") as f:
            text = f.read()
        check("DDS-Security on: participant" in text, f"{process} did not log that DDS-Security is on")
    for i in vehicles:
        with open(os.path.join(out, "logs", f"vehicle{i}.log"), errors="replace") as f:
            text = f.read()
        for participant in (f"vehicle{i}",) + ((f"vehicle{i}_radio",) if dds_radio else ()):
            check(f"participant {participant} is CN=vehicle_{i},O=fleet" in text,
                  f"vehicle {i}: participant {participant} did not authenticate as vehicle_{i}")


def same_run(a, b, what):
    check(filecmp.cmp(os.path.join(a, "states.csv"), os.path.join(b, "states.csv"), shallow=False),
          f"states.csv differs {what}")
    with open(os.path.join(a, "summary.json")) as fa, open(os.path.join(b, "summary.json")) as fb:
        check(json.load(fa) == json.load(fb), f"summary.json differs {what}")


# ----- pki -----

def expect_refused(cmd, env, needles, what):
    """A process started with bad credentials stops (exit 1) with a message naming the file (and
    saying what is wrong with it: every string of `needles`)."""
    r = run(cmd, env=env, timeout=60)
    lines = [line for line in r.stdout.splitlines() if "DDS-Security" in line or "error" in line]
    print("  " + "\n  ".join(lines[-3:]))
    check(r.returncode != 0, f"{what}: the process ran (exit 0)")
    for needle in ([needles] if isinstance(needles, str) else needles):
        check(needle in r.stdout, f"{what}: the message does not say {needle}:\n{r.stdout[-2000:]}")


def case_pki(args):
    pki = make_pki(args, "pki")
    names = ["planner", "sim", "recorder", "fault_tool", "ground", "vehicle_1", "vehicle_2", "vehicle_3"]
    for name in names:
        for f in ("cert.pem", "key.pem", "permissions.xml", "permissions.p7s"):
            check(os.path.isfile(os.path.join(pki, name, f)), f"{name}/{f} missing")
        r = run(["openssl", "verify", "-CAfile", os.path.join(pki, "ca.pem"), os.path.join(pki, name, "cert.pem")])
        check(r.returncode == 0, f"{name}'s certificate does not verify: {r.stdout}")
        r = run(["openssl", "x509", "-in", os.path.join(pki, name, "cert.pem"), "-noout", "-text"])
        check("prime256v1" in r.stdout or "P-256" in r.stdout, f"{name}'s key is not EC prime256v1")
        r = run(["openssl", "smime", "-verify", "-in", os.path.join(pki, name, "permissions.p7s"), "-CAfile",
                 os.path.join(pki, "ca.pem"), "-out", os.devnull])
        check(r.returncode == 0, f"{name}'s permissions do not verify: {r.stdout}")
    r = run(["openssl", "smime", "-verify", "-in", os.path.join(pki, "governance.p7s"), "-CAfile",
             os.path.join(pki, "ca.pem"), "-out", os.devnull])
    check(r.returncode == 0, f"the governance does not verify: {r.stdout}")
    # The roles: who may publish what, where.
    import xml.etree.ElementTree as ET
    publishes = {}
    subscribes = {}
    for name in names:
        grant = ET.parse(os.path.join(pki, name, "permissions.xml")).getroot().find("permissions/grant")
        topics = {}
        for rule in grant.findall("allow_rule"):
            for pub in rule.findall("publish"):
                for t in pub.findall("topics/topic"):
                    topics[t.text] = [p.text for p in pub.findall("partitions/partition")]
            for sub in rule.findall("subscribe"):
                for t in sub.findall("topics/topic"):
                    subscribes.setdefault(name, {})[t.text] = [p.text for p in sub.findall("partitions/partition")]
        publishes[name] = topics
        check(grant.find("default").text == "DENY", f"{name}: default is not DENY")
        check(grant.find("subject_name").text == f"CN={name},O=fleet", f"{name}: subject {grant.find('subject_name').text}")
    check(set(publishes["planner"]) == {"fleet/trajectory", "fleet/event"}, f"planner publishes {publishes['planner']}")
    check(set(publishes["sim"]) == {"fleet/sim_tick", "fleet/sim_truth", "fleet/event"}, f"sim publishes {publishes['sim']}")
    check(set(publishes["recorder"]) == {"fleet/event"}, f"recorder publishes {publishes['recorder']}")
    check(set(publishes["fault_tool"]) == {"fleet/fault", "fleet/event"}, f"fault_tool publishes {publishes['fault_tool']}")
    check(set(publishes["ground"]) == {"fleet/task", "fleet/event"}, f"ground publishes {publishes['ground']}")
    # Only the ground station may task a vehicle (and no identity may publish every topic).
    for name, topics in publishes.items():
        check("*" not in topics, f"{name} may publish every topic: {topics}")
        check(name == "ground" or "fleet/task" not in topics, f"{name} may publish fleet/task: {topics}")
    # Each partition bare and with any run (a run identity scopes the partitions on the wire).
    check(subscribes["ground"] == {"fleet/event": ["vehicle_*", "vehicle_*@*"]}, f"ground subscribes {subscribes['ground']}")
    check("ground" in subscribes["recorder"]["fleet/event"], f"the recorder reads no ground events: {subscribes['recorder']}")
    for i in (1, 2, 3):
        p = publishes[f"vehicle_{i}"]
        check(set(p) == {"fleet/vehicle_command", "fleet/vehicle_status", "fleet/event", "fleet/replan",
                         "fleet/coordination"}, f"vehicle_{i} publishes {p}")
        check(all(parts == [f"vehicle_{i}", f"vehicle_{i}@*"] for parts in p.values()),
              f"vehicle_{i} may publish outside its partition: {p}")
        # The vehicle's task reader subscribes in partition "*": the rule names exactly that.
        check(subscribes[f"vehicle_{i}"].get("fleet/task") == ["*"],
              f"vehicle_{i} subscribes fleet/task in {subscribes[f'vehicle_{i}'].get('fleet/task')}, expected ['*']")
    for name, topics in publishes.items():
        if not name.startswith("vehicle_"):
            check(all(parts == [name, f"{name}@*"] for parts in topics.values()),
                  f"{name} may publish outside its partition")
    print("PKI: every certificate and document verifies; the roles' permissions as designed")

    # --mission reads the ids from a mission file; a second run keeps the CA.
    mission = os.path.join(args.root, "config", "road_search_l5.yaml")
    r = run([os.path.join(args.root, "scripts", "make_fleet_pki.sh"), pki, "--mission", mission])
    check(r.returncode == 0 and "keeping the CA" in r.stdout, f"make_fleet_pki.sh --mission: {r.stdout}")
    for i in (4, 5):
        check(os.path.isfile(os.path.join(pki, f"vehicle_{i}", "cert.pem")), f"--mission made no vehicle_{i}")
    r = run(["openssl", "verify", "-CAfile", os.path.join(pki, "ca.pem"), os.path.join(pki, "vehicle_5", "cert.pem")])
    check(r.returncode == 0, "vehicle_5's certificate is not signed by the kept CA")

    # Bad credentials: each stops the process with a message naming the file.
    other = make_pki(args, "pki_other_ca")
    mission = os.path.join(args.root, "config", "given_plan_three.yaml")
    planner = [bin_path("fleet_planner"), "--mission", mission, "--domain", str(args.domain)]
    cases = []

    def broken(name, mutate):
        d = os.path.join(args.work, "pki_broken_" + name)
        shutil.rmtree(d, ignore_errors=True)
        shutil.copytree(pki, d)
        return d, mutate(d)

    def remove(rel):
        return lambda d: (os.remove(os.path.join(d, rel)), os.path.join(d, rel))[1]

    def garbage(rel):
        def f(d):
            with open(os.path.join(d, rel), "w") as out:
                out.write("not a credential\n")
            return os.path.join(d, rel)
        return f

    def replace_from_other(*rels):
        def f(d):
            for rel in rels:
                shutil.copy(os.path.join(other, rel), os.path.join(d, rel))
            return os.path.join(d, rels[0])
        return f

    def swap_permissions(d):
        shutil.copy(os.path.join(d, "sim", "permissions.p7s"), os.path.join(d, "planner", "permissions.p7s"))
        return os.path.join(d, "planner", "permissions.p7s")

    cases = [
        ("missing certificate", remove("planner/cert.pem"), "no such file"),
        ("missing key", remove("planner/key.pem"), "no such file"),
        ("missing CA", remove("ca.pem"), "no such file"),
        ("missing governance", remove("governance.p7s"), "no such file"),
        ("missing permissions", remove("planner/permissions.p7s"), "no such file"),
        ("garbage key", garbage("planner/key.pem"), "not an unencrypted PEM private key"),
        ("garbage certificate", garbage("planner/cert.pem"), "not a PEM X.509 certificate"),
        ("garbage permissions", garbage("planner/permissions.p7s"), "not an S/MIME signed document"),
        ("certificate of another CA", replace_from_other("planner/cert.pem", "planner/key.pem"),
         "does not verify against the identity CA"),
        ("key of another certificate", replace_from_other("planner/key.pem"), "does not belong to the certificate"),
        ("governance of another CA", replace_from_other("governance.p7s"), "does not verify against the permissions CA"),
        ("permissions of another identity", swap_permissions, "grants nothing to CN=planner,O=fleet"),
    ]
    for what, mutate, why in cases:
        d, file = broken(what.replace(" ", "_"), mutate)
        env = dict(os.environ, FLEET_SECURITY_DIR=d)
        expect_refused(planner, env, [file, why], what)
    # The other processes too, each with its own identity.
    d, _ = broken("no_vehicle_2", lambda d: shutil.rmtree(os.path.join(d, "vehicle_2")))
    env = dict(os.environ, FLEET_SECURITY_DIR=d)
    expect_refused([bin_path("fleet_vehicle"), "--mission", mission, "--id", "2", "--domain", str(args.domain)], env,
                   os.path.join(d, "vehicle_2", "cert.pem"), "vehicle 2 without its identity")
    d, _ = broken("no_sim", lambda d: shutil.rmtree(os.path.join(d, "sim")))
    env = dict(os.environ, FLEET_SECURITY_DIR=d)
    expect_refused([bin_path("fleet_sim"), "--mission", mission, "--domain", str(args.domain)], env,
                   os.path.join(d, "sim", "cert.pem"), "the simulator without its identity")
    d, _ = broken("no_recorder", lambda d: shutil.rmtree(os.path.join(d, "recorder")))
    env = dict(os.environ, FLEET_SECURITY_DIR=d)
    expect_refused([bin_path("fleet_recorder"), "--mission", mission, "--out", os.path.join(args.work, "rec_refused"),
                    "--domain", str(args.domain)], env, os.path.join(d, "recorder", "cert.pem"),
                   "the recorder without its identity")
    d, _ = broken("no_fault_tool", lambda d: shutil.rmtree(os.path.join(d, "fault_tool")))
    env = dict(os.environ, FLEET_SECURITY_DIR=d)
    expect_refused([bin_path("fleet_fault"), "loss", "--loss", "0.5", "--domain", str(args.domain)], env,
                   os.path.join(d, "fault_tool", "cert.pem"), "the fault tool without its identity")
    d, _ = broken("no_ground", lambda d: shutil.rmtree(os.path.join(d, "ground")))
    env = dict(os.environ, FLEET_SECURITY_DIR=d)
    expect_refused([bin_path("fleet_task"), "inspect", "--vehicle", "1", "--point", "10", "0", "3", "--timeout", "5",
                    "--domain", str(args.domain)], env, os.path.join(d, "ground", "cert.pem"),
                   "the ground station without its identity")
    # run_mission.sh names a missing identity before it starts anything.
    d, _ = broken("run_no_vehicle_3", lambda d: shutil.rmtree(os.path.join(d, "vehicle_3")))
    r = run([os.path.join(args.root, "scripts", "run_mission.sh"), mission, "--out", os.path.join(args.work, "refused"),
             "--no-plot", "--domain", str(args.domain), "--secure", d])
    check(r.returncode == 1 and os.path.join(d, "vehicle_3", "cert.pem") in r.stdout,
          f"run_mission.sh --secure without vehicle_3's identity: exit {r.returncode}: {r.stdout[-1000:]}")
    print("every missing or bad credential stopped its process with a message naming the file")


# ----- missions -----

def case_mission(args):
    pki = make_pki(args, "pki")
    mission = os.path.join(args.root, "config", "given_plan_three.yaml")
    out, summary = mc.fly(args, mission, "secure", extra=["--secure", pki])
    mc.check_flew_well(summary, vehicles=3)
    check(summary["verdicts"]["mission_ok"], "mission_ok is false")
    check_secure_logs(out, (1, 2, 3))
    check_fleet_accepted_only_itself(out, (1, 2, 3), dds_radio=False)
    reference, _ = mc.fly(args, mission, "insecure")
    same_run(out, reference, "between security on and off")
    print("secured: flew and passed; states.csv and summary.json byte-identical to the run with security off")
    # The ros2 profile set's ROS 2 writers sit in the default partition, which no permission
    # grants: refused by the launcher before anything starts, and by a process started by hand.
    r = run([os.path.join(args.root, "scripts", "run_mission.sh"), mission, "--out", os.path.join(args.work, "ros2"),
             "--no-plot", "--domain", str(args.domain), "--secure", pki, "--dds-profile", "ros2"], timeout=60)
    check(r.returncode == 1 and "ros2 profile set with DDS-Security is not supported" in r.stdout,
          f"the launcher flew --secure with the ros2 profile set (exit {r.returncode}):\n{r.stdout[-1500:]}")
    expect_refused([bin_path("fleet_recorder"), "--mission", mission, "--out", os.path.join(args.work, "ros2_rec"),
                    "--domain", str(args.domain)],
                   dict(os.environ, FLEET_SECURITY_DIR=pki, FLEET_DDS_PROFILE="ros2"),
                   "also publishes under ROS 2 names", "the recorder with security and the ros2 profile set")
    print("secured: the ros2 profile set refused with security, by the launcher and by a process")


def case_fault_tool(args):
    """inject_fault.sh --secure while a secured mission flies: the fault tool's own identity may
    write fault commands and read the vehicles' acknowledgements; every vehicle applies the
    command (fault_applied) and acknowledges it, so the tool exits 0 (--mission names them)."""
    pki = make_pki(args, "pki")
    # At most 2x real time (no result changes in lockstep): about 10 s of flight to inject into.
    mission = mc.variant(args, os.path.join(args.root, "config", "given_plan_three.yaml"), "fault_tool",
                         replace=(("  mode: lockstep\n", "  mode: lockstep\n  max_real_time_factor: 2\n"),))
    tool = {}

    def inject(out, proc):
        cmd = [os.path.join(args.root, "scripts", "inject_fault.sh"), "loss", "0.2", "--at", "12", "--mission", mission,
               "--secure", pki, "--domain", str(args.domain)]
        print("+", " ".join(cmd), flush=True)
        env = dict(os.environ)
        env.pop("FLEET_SECURITY_DIR", None)
        tool["run"] = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=120)
        print(tool["run"].stdout + tool["run"].stderr)

    out, summary = mc.fly(args, mission, "fault_tool", extra=["--secure", pki], on_running=inject)
    r = tool["run"]
    check(r.returncode == 0, f"inject_fault.sh --secure exited {r.returncode}")
    check("applied by vehicles 1, 2, 3" in r.stdout + r.stderr, "not every vehicle acknowledged the fault command")
    with open(os.path.join(out, "events.csv")) as f:
        applied = sorted(e["source"] for e in csv.DictReader(f) if e["event"] == "fault_applied")
    check(applied == ["vehicle1", "vehicle2", "vehicle3"], f"fault_applied events: {applied}")
    mc.check_flew_well(summary, vehicles=3)
    check_secure_logs(out, (1, 2, 3))
    print("secured: the fault tool's command reached and was acknowledged by every vehicle")


# given_plan_three.yaml: vehicle 1 flies an S-curve from (0, 0, 2) to (30, 22, 6) in 15 s, heading
# about (0.7, 0.7) in the middle; vehicles 2 and 3 fly the same curve 6 m and 12 m to its +y side.
# Tasked at t = 4 s (vehicle 1 near (2.6, 0, 2.1)), it inspects a point 4 m to the right of where
# it is due at about t = 8.5 s ((11.4, 5.3, 3.4)), on the side away from the others: a leg of about
# 6 s, certified below 0.9 of v_d_max and a_d_max, back on its lane before the plan ends.
GROUND_TASK_AT = 4.0
GROUND_TASK_POINT = ("14.3", "2.5", "3.4")
GROUND_TASK_RADIUS = "1.0"


def case_ground_task(args):
    """scripts/task.sh --secure while a secured mission flies (lockstep): the ground station's own
    identity may publish fleet/task and read the vehicles' answers, and vehicle 1 accepts its
    inspection task (the tool exits 0). The same task with --identity fault_tool (a valid fleet
    identity whose permissions do not allow fleet/task) gets no writer from DDS-Security (exit 1,
    the permissions named), and vehicle 1 takes no task from it: events.csv holds exactly one
    task_accepted from vehicle 1, that of the ground station's task."""
    pki = make_pki(args, "pki")
    # At most 1x real time (no result changes in lockstep): the clock reaches the task's tick 4 s
    # of wall time after the run starts, and the plan's 15 s leave time for the second attempt.
    mission = mc.variant(args, os.path.join(args.root, "config", "given_plan_three.yaml"), "ground_task",
                         replace=(("  mode: lockstep\n", "  mode: lockstep\n  max_real_time_factor: 1\n"),))
    tools = {}

    def task(identity=None):
        cmd = [os.path.join(args.root, "scripts", "task.sh"), "inspect", "--vehicle", "1", "--point", *GROUND_TASK_POINT,
               "--radius", GROUND_TASK_RADIUS, "--at", f"{GROUND_TASK_AT:g}", "--mission", mission, "--secure", pki,
               "--domain", str(args.domain), "--timeout", "60"] + (["--identity", identity] if identity else [])
        print("+", " ".join(cmd), flush=True)
        env = dict(os.environ)
        env.pop("FLEET_SECURITY_DIR", None)
        r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=180)
        print(r.stdout + r.stderr)
        return r

    def send(out, proc):
        # Started with the fleet: it waits for vehicle 1's task reader, so the task (TRANSIENT_LOCAL)
        # is filed before its tick.
        tools["ground"] = task()
        tools["ground_done_in_flight"] = proc.poll() is None
        # Then, still in flight, the same task written as the fault tool.
        tools["fault_tool"] = task("fault_tool")
        tools["fault_tool_done_in_flight"] = proc.poll() is None

    out, summary = mc.fly(args, mission, "ground_task", extra=["--secure", pki], on_running=send)
    ground, intruder = tools["ground"], tools["fault_tool"]
    said = ground.stdout + ground.stderr
    heard("arrived after its tick" not in said,
          f"the ground station's task reached vehicle 1 after its tick (t = {GROUND_TASK_AT} s): {said[-500:]}")
    heard(ground.returncode != 2, f"task.sh as the ground station: unheard (exit 2): {said[-500:]}")
    check(ground.returncode == 0, f"task.sh --secure as the ground station exited {ground.returncode}, expected 0 (accepted)")
    m = re.search(r"^accepted: task (\d+):", ground.stdout, re.M)
    check(m, f"task.sh printed no 'accepted: task N:': {ground.stdout}")
    task_id = m.group(1)
    check(tools["ground_done_in_flight"], "the ground station's task was answered only after the flight ended")

    said = intruder.stdout + intruder.stderr
    breach(intruder.returncode != 0, "the fault tool's identity got its task accepted (task.sh exited 0)")
    check(intruder.returncode in (1, 2, 3), f"task.sh --identity fault_tool exited {intruder.returncode}, expected 1, 2 or 3")
    if intruder.returncode == 1:
        check("fleet/task" in said and "permissions" in said,
              f"task.sh --identity fault_tool: exit 1 without naming the permissions of fleet/task: {said[-1000:]}")
    breach("accepted:" not in intruder.stdout, f"the fault tool's identity says its task was accepted: {intruder.stdout}")
    check(tools["fault_tool_done_in_flight"], "the attempt as the fault tool ended only after the flight")

    with open(os.path.join(out, "events.csv")) as f:
        events = list(csv.DictReader(f))
    for e in events:
        if e["event"].startswith("task_"):
            print(f"  {e['t']:>7} {e['source']:<9} {e['event']:<14} {e['detail']}")
    accepted = [e for e in events if e["event"] == "task_accepted"]
    breach(len(accepted) == 1 and accepted[0]["source"] == "vehicle1" and
           accepted[0]["detail"].startswith(f"task {task_id}:"),
           f"expected exactly one task_accepted, vehicle 1's of the ground station's task {task_id}: {accepted}")
    refused = [e for e in events if e["event"] == "task_refused"]
    breach(not refused, f"task_refused events (no task from the fault tool may reach a vehicle): {refused}")
    sent = [e for e in events if e["event"] == "task_sent"]
    heard(len(sent) == 1 and sent[0]["source"] == "ground",
          f"expected the ground station's task_sent alone in events.csv (the recorder reads partition ground): {sent}")
    check(any(e["event"] == "task_done" and e["source"] == "vehicle1" and e["detail"].startswith(f"task {task_id}:")
              for e in events), f"vehicle 1 did not fly its leg back to its lane (no task_done for task {task_id})")

    mc.check_flew_well(summary, vehicles=3)
    check(summary["verdicts"]["mission_ok"], f"mission_ok is false: {summary['verdicts']}")
    check_secure_logs(out, (1, 2, 3))
    # Vehicle 1's leg reaches the recorder as its replan (fleet/replan, from vehicle_1 alone).
    reports = check_fleet_accepted_only_itself(out, (1, 2, 3), dds_radio=False, replanned=(1,))
    replan = report(reports, "recorder", "fleet/replan")
    heard(replan["partitions"].get("vehicle_1", 0) >= 1, f"the recorder got no replan of vehicle 1's leg: {replan}")
    for i in (1, 2, 3):
        tasks = report(reports, f"vehicle{i}", "fleet/task")
        breach(set(tasks["partitions"]) <= {"ground"} and tasks["writers"] <= 1,
               f"vehicle {i} took tasks from {tasks} (expected from the ground station alone)")
    tasks = report(reports, "vehicle1", "fleet/task")
    heard(tasks["partitions"].get("ground") == 1, f"vehicle 1's task reader: {tasks} (expected the ground's task)")
    events_report = report(reports, "recorder", "fleet/event")
    heard("ground" in events_report["partitions"], f"the recorder heard no ground events: {events_report}")
    print(f"secured: the ground station's task {task_id} accepted by vehicle 1 in flight; written as the fault tool, "
          f"refused its writer (exit {intruder.returncode}), and no vehicle took a task from it")


def case_road_search(args):
    pki = make_pki(args, "pki")
    mission = mc.variant(args, os.path.join(args.root, "config", "road_search.yaml"), "road_search_secure",
                         append=f"security: {{pki: {pki}}}\n")
    out, summary = mc.fly(args, mission, "road_search_secure")
    v = summary["verdicts"]
    print("verdicts:", v)
    check(v["mission_ok"], f"mission_ok is false: {v}")
    check(summary["completed"] and v["all_arrived"], "not completed, or not every vehicle arrived")
    check_secure_logs(out, (1, 2, 3))
    reports = reader_reports(out)
    replan = report(reports, "recorder", "fleet/replan")
    check(replan["accepted"] >= 1 and set(replan["partitions"]) == {"vehicle_3"},
          f"the recorder's replans: {replan} (expected UAV 3's detour from vehicle_3)")
    check(glob.glob(os.path.join(out, "plan_*.json")), "no plan_<k>.json: the replan did not reach the recorder")
    events = report(reports, "recorder", "fleet/event")
    check(events["forged"] == 0, f"events rejected: {events}")
    reference, _ = mc.fly(args, os.path.join(args.root, "config", "road_search.yaml"), "road_search_insecure")
    same_run(out, reference, "between security on and off")
    print("road search secured by its mission file: every verdict passes, UAV 3's replan recorded; states.csv and "
          "summary.json byte-identical to the run with security off")


# ----- intruders -----

def forge_permissions(args, pki, other, name):
    """Permissions for `name` of `pki` that let it write and read everything, signed by the CA of
    `other`: what an intruder with a stolen identity would make for itself."""
    path = os.path.join(args.work, f"forged_{name}.xml")
    with open(os.path.join(pki, name, "permissions.xml")) as f:
        text = f.read()
    start, end = text.index("<allow_rule>"), text.rindex("</allow_rule>") + len("</allow_rule>")
    everything = ("<allow_rule><domains><id_range><min>0</min><max>232</max></id_range></domains>"
                  "<publish><topics><topic>*</topic></topics><partitions><partition>*</partition></partitions></publish>"
                  "<subscribe><topics><topic>*</topic></topics><partitions><partition>*</partition></partitions>"
                  "</subscribe></allow_rule>")
    with open(path, "w") as f:
        f.write(text[:start] + everything + text[end:])
    signed = path[:-len(".xml")] + ".p7s"
    r = run(["openssl", "smime", "-sign", "-in", path, "-text", "-out", signed, "-signer", os.path.join(other, "ca.pem"),
             "-inkey", os.path.join(other, "ca.key")])
    check(r.returncode == 0, f"cannot sign the forged permissions: {r.stdout}")
    return signed


def intruder_credentials(args, mode, pki):
    """The intruder's command-line credentials for `mode`, and the partition it falls back to."""
    if mode in ("none", "control"):
        return [], ""
    if mode == "foreign_ca":
        # The victim's name from another CA, which lets it write and read everything.
        other = make_pki(args, "pki_other_ca")
        forged = forge_permissions(args, other, other, f"vehicle_{VICTIM}")
        name = f"vehicle_{VICTIM}"
        return ["--identity-ca", os.path.join(other, "ca.pem"), "--certificate", os.path.join(other, name, "cert.pem"),
                "--private-key", os.path.join(other, name, "key.pem"), "--permissions-ca",
                os.path.join(other, "ca.pem"), "--governance", os.path.join(other, "governance.p7s"),
                "--permissions", forged], ""
    if mode == "no_permission":
        return ["--pki", pki, "--identity", "recorder"], "recorder"
    if mode == "forged_permissions":
        other = make_pki(args, "pki_other_ca")
        forged = forge_permissions(args, pki, other, "recorder")
        return ["--identity-ca", os.path.join(pki, "ca.pem"), "--certificate", os.path.join(pki, "recorder", "cert.pem"),
                "--private-key", os.path.join(pki, "recorder", "key.pem"), "--permissions-ca",
                os.path.join(other, "ca.pem"), "--governance", os.path.join(other, "governance.p7s"),
                "--permissions", forged], ""
    if mode == "vehicle":
        return ["--pki", pki, "--identity", f"vehicle_{INSIDER}"], f"vehicle_{INSIDER}"
    sys.exit(f"unknown intruder mode {mode}")


def close_states(a, b, tolerance):
    """states.csv of two runs: the same rows (t, id), positions within `tolerance` [m]."""
    with open(os.path.join(a, "states.csv")) as fa, open(os.path.join(b, "states.csv")) as fb:
        ra, rb = list(csv.DictReader(fa)), list(csv.DictReader(fb))
    check(len(ra) == len(rb), f"states.csv: {len(ra)} rows against {len(rb)}")
    worst = 0.0
    for x, y in zip(ra, rb):
        check(x["t"] == y["t"] and x["id"] == y["id"], f"states.csv: row {x['t']},{x['id']} against {y['t']},{y['id']}")
        worst = max(worst, max(abs(float(x[k]) - float(y[k])) for k in ("px", "py", "pz")))
    print(f"states.csv: largest position difference {worst:.2e} m (tolerance {tolerance} m)")
    check(worst <= tolerance, f"states.csv: positions differ by {worst} m > {tolerance} m")


def case_intruder(args, mode):
    dds_radio = mode.endswith("_dds_radio")
    mode = mode[:-len("_dds_radio")] if dds_radio else mode
    secure = mode != "control"
    pki = make_pki(args, "pki") if secure else None
    # At most 3x real time (no result changes in lockstep): the flight lasts about 6 s of wall
    # time, long enough for the intruder, started with the mission, to be discovered by every
    # reader (on a loaded machine a 9x flight of 2 s could end first).
    mission = mc.variant(args, os.path.join(args.root, "config", "given_plan_three.yaml"), f"intruder_{mode}",
                         replace=(("  mode: lockstep\n", "  mode: lockstep\n  max_real_time_factor: 3\n"),))
    # Lockstep with the world radio (the default: γ travels in the commands and ticks, runs are
    # byte-reproducible), or the DDS radio (γ peer to peer on fleet/coordination).
    extra = (["--radio", "dds"] if dds_radio else []) + (["--secure", pki] if secure else [])
    credentials, own = intruder_credentials(args, mode, pki)
    report_file = os.path.join(args.work, f"intruder_{mode}.json")
    intruder = {}

    def start_intruder(out, proc):
        log = open(os.path.join(args.work, f"intruder_{mode}.log"), "w")
        cmd = [bin_path("fleet_intruder"), "--mission", mission, "--victim", str(VICTIM), "--domain", str(args.domain),
               "--duration", "300", "--report", report_file, *credentials] + (["--own-partition", own] if own else [])
        # The worst case: it knows the run it attacks (its partitions are on the wire anyway).
        cmd += ["--run", mc.wait_for_run_id(out, proc)]
        print("+", " ".join(cmd), flush=True)
        env = dict(os.environ)
        env.pop("FLEET_SECURITY_DIR", None)
        intruder["proc"] = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)

    try:
        out, summary = mc.fly(args, mission, f"intruder_{mode}", extra=extra, on_running=start_intruder,
                              expect_rc=(0,) if secure else (0, 1, 3))
    finally:
        if "proc" in intruder:
            intruder["proc"].send_signal(signal.SIGTERM)
            intruder["proc"].wait(timeout=30)
    with open(report_file) as f:
        tried = json.load(f)
    print("intruder:", json.dumps(tried))
    with open(os.path.join(args.work, f"intruder_{mode}.log")) as f:
        own = [line for line in f.read().splitlines() if "] [intruder] [" in line]  # not Fast DDS's own errors
        print("intruder log (tail):\n  " + "\n  ".join(own[-6:]))
    reference, _ = mc.fly(args, mission, f"intruder_{mode}_reference", extra=extra,
                          expect_rc=(0,) if secure else (0, 1, 3))

    check(tried.get("participant") == "created", f"the intruder could not even make its participant: {tried}")
    attacks = tried["attacks"]
    written = {name: a["written"] for name, a in attacks.items()}
    if not secure:
        # The control: with security off the same intruder fools the fleet.
        reports = reader_reports(out)
        fooled = []
        if report(reports, "sim", "fleet/vehicle_command")["writers"] > 3:
            fooled.append("the simulator took commands from the intruder")
        if report(reports, f"vehicle{VICTIM}", "fleet/trajectory")["accepted"] > 3:
            fooled.append(f"vehicle {VICTIM} took the intruder's trajectory")
        if report(reports, "vehicle1", "fleet/fault")["accepted"] > 0:
            fooled.append("vehicle 1 took the intruder's fault commands")
        if not filecmp.cmp(os.path.join(out, "states.csv"), os.path.join(reference, "states.csv"), shallow=False):
            fooled.append("states.csv differs from the run without the intruder")
        print("security off, the intruder fooled the fleet:", "; ".join(fooled) or "no")
        check(len(fooled) == 4, f"with security off the intruder should fool the fleet in every way: {fooled}")
        return

    mc.check_flew_well(summary, vehicles=3)
    check_secure_logs(out, (1, 2, 3), dds_radio=dds_radio)
    if mode in ("none", "foreign_ca", "forged_permissions"):
        # It could make its writers (nothing stops it locally), but the fleet never matched them.
        for name in ("trajectory", "coordination", "command", "fault"):
            check(attacks[name]["partition"] is not None, f"{name}: the intruder could not make its writer: {attacks[name]}")
            heard(written[name] > 0, f"{name}: the intruder wrote nothing")
        breach(tried["ticks_seen"] == 0, f"the intruder read {tried['ticks_seen']} ticks of the secured fleet")
        forged = ()
    elif mode == "no_permission":
        # A valid identity that may write none of it: every writer refused where it claims to be and in its own partition.
        for name in ("trajectory", "coordination", "command", "fault", "replan"):
            breach(attacks[name]["partition"] is None, f"{name}: the recorder's identity could write: {attacks[name]}")
        breach(tried["ticks_seen"] == 0, "the recorder's identity read the simulator's ticks")
        # It may write events in its own partition: claiming to be the simulator, they are rejected.
        check(attacks["event"]["partition"] == "recorder" and written["event"] > 0, f"event: {attacks['event']}")
        forged = (("recorder", "fleet/event"), ("sim", "fleet/event"))
    else:  # vehicle: refused in vehicle 2's partition and the others' roles', it writes in its own
        for name in ("trajectory", "fault"):
            breach(attacks[name]["partition"] is None, f"{name}: vehicle {INSIDER}'s identity could write: {attacks[name]}")
        for name in ("coordination", "command", "replan", "event"):
            check(attacks[name]["partition"] == f"vehicle_{INSIDER}" and written[name] > 0,
                  f"{name}: expected writes in vehicle_{INSIDER}'s partition: {attacks[name]}")
            breach(any(f"vehicle_{VICTIM}" in r or "sim:" in r for r in attacks[name]["refused"]),
                  f"{name}: the victim's partition was not refused: {attacks[name]}")
        heard(tried["ticks_seen"] > 0, "vehicle 3's identity could not read the clock")
        forged = (("sim", "fleet/vehicle_command"), ("recorder", "fleet/replan"), ("recorder", "fleet/event"))
        if dds_radio:  # vehicle 2's filter keeps its own id out: vehicles 1 and 3 see the fake γ
            forged += (("vehicle1", "fleet/coordination"), ("vehicle3", "fleet/coordination"))
    check_fleet_accepted_only_itself(out, (1, 2, 3), dds_radio=dds_radio, forged_expected=forged)
    if dds_radio:
        close_states(out, reference, 1e-3)
        mc.check_coordinated(summary)
    else:
        same_run(out, reference, "with the intruder and without")
    print(f"intruder ({mode}{', DDS radio' if dds_radio else ''}): wrote {written}; the fleet accepted none of it; "
          + ("states.csv within 1 mm of the run without the intruder, coordinated" if dds_radio else
             "states.csv and summary.json byte-identical to the run without the intruder"))


def run_case(args):
    if args.case == "pki":
        case_pki(args)
    elif args.case == "mission":
        case_mission(args)
    elif args.case == "road_search":
        case_road_search(args)
    elif args.case == "fault_tool":
        case_fault_tool(args)
    elif args.case == "ground_task":
        case_ground_task(args)
    elif args.case.startswith("intruder_"):
        case_intruder(args, args.case[len("intruder_"):])
    else:
        sys.exit(f"unknown case {args.case}")


def main():
    args = mc.case_arguments()
    args.work = os.path.join(args.work, args.case)  # each case its own folder (PKIs, runs)
    shutil.rmtree(args.work, ignore_errors=True)  # no logs of an earlier run in handshakes_hung
    shutil.rmtree(args.work + ".attempt1", ignore_errors=True)
    os.makedirs(args.work, exist_ok=True)
    for attempt in (1, 2):
        try:
            run_case(args)
            break
        except SystemExit as e:
            if e.code in (0, None):
                break
            hung = handshakes_hung(args.work)
            if attempt == 2 or e.code == EXIT_BREACH or not (e.code == EXIT_NOT_HEARD or hung):
                raise
            why = (f"a DDS-Security handshake hung ({', '.join(hung)} joined the domain again)" if hung else
                   "a reader never matched its writer")
            kept = args.work + ".attempt1"  # the first try's runs and logs, for whoever reads the failure
            shutil.rmtree(kept, ignore_errors=True)
            os.rename(args.work, kept)
            os.makedirs(args.work, exist_ok=True)
            print(f"RETRY {args.case}: {why} (Fast DDS 2.9.1, docs/security.md); the case once more "
                  f"(the first try is in {kept})", flush=True)
    print("PASS", args.case, "(after RETRY)" if attempt == 2 else "")


if __name__ == "__main__":
    main()
