#!/usr/bin/python3
"""The launcher's pure parts (scripts/launch.py), with no DDS and no build products: the DDS domain
lease (two leases never share a domain; a lease ends with its process, even killed), the
planner-death policy, the process table of a mission, events.csv followed as it grows, and the
command-line errors of scripts/run_mission.sh with their exit statuses. About a second.

Usage: launcher_test.py --root SRC
"""
import argparse
import os
import signal
import subprocess
import sys
import tempfile
import unittest

ROOT = None
launch = None


def load(root):
    global ROOT, launch
    ROOT = root
    sys.path.insert(0, os.path.join(root, "scripts"))
    import launch as module  # noqa: E402
    launch = module


# A process that holds the lease of the lowest free domain of DIR and says which, until killed.
HOLDER = """
import sys, time
sys.path.insert(0, sys.argv[1])
import launch
lease = launch.lease_free_domain(sys.argv[2])
print(lease.domain, flush=True)
time.sleep(60)
"""


class DomainLeaseTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory(prefix="launcher_lease_")
        self.dir = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def holder(self):
        proc = subprocess.Popen([sys.executable, "-c", HOLDER, os.path.join(ROOT, "scripts"), self.dir],
                                stdout=subprocess.PIPE, text=True)
        self.addCleanup(lambda: (proc.kill(), proc.wait(), proc.stdout.close()))
        return proc, int(proc.stdout.readline())

    def test_two_leases_never_share_a_domain(self):
        a = launch.lease_free_domain(self.dir)
        b = launch.lease_free_domain(self.dir)  # the same process: flock is per open file
        self.assertEqual((a.domain, b.domain), (0, 1))
        _, c = self.holder()                    # another process
        self.assertEqual(c, 2)
        self.assertIsNone(launch.try_lease(2, self.dir))
        a.release()
        self.assertEqual(launch.lease_free_domain(self.dir).domain, 0)  # released: leased again
        b.release()

    def test_a_lease_ends_with_its_process_even_killed(self):
        proc, held = self.holder()
        self.assertEqual(held, 0)
        self.assertIsNone(launch.try_lease(0, self.dir))
        self.assertEqual(launch.lease_holder(0, self.dir), str(proc.pid))
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        lease = launch.try_lease(0, self.dir)
        self.assertIsNotNone(lease)
        lease.release()

    def test_many_processes_at_once_get_distinct_domains(self):
        holders = [self.holder() for _ in range(6)]
        self.assertEqual(sorted(d for _, d in holders), list(range(6)))

    def test_the_children_do_not_inherit_the_lease(self):
        lease = launch.lease_free_domain(self.dir)
        # Even a child that keeps every inheritable descriptor: the lease's is close-on-exec.
        child = subprocess.Popen(["sleep", "30"], close_fds=False)
        try:
            lease.release()
            again = launch.try_lease(lease.domain, self.dir)
            self.assertIsNotNone(again)
            again.release()
        finally:
            child.kill()
            child.wait()

    def test_every_domain_taken(self):
        leases = [launch.lease_free_domain(self.dir, range(3)) for _ in range(3)]
        with self.assertRaises(launch.Fatal) as e:
            launch.lease_free_domain(self.dir, range(3))
        self.assertIn("--domain", str(e.exception))
        for lease in leases:
            lease.release()


class PlannerDeathPolicyTest(unittest.TestCase):
    def test_decisions(self):
        p = launch.PlannerDeathPolicy()
        started = {("planner", "plan_published"), ("sim", "run_start")}
        published = {("planner", "plan_published")}
        self.assertEqual(p.decide(0, set()), p.OK)
        self.assertEqual(p.decide(-9, started), p.TOLERATED)       # killed once the run started
        self.assertEqual(p.decide(1, started, 0.0), p.TOLERATED)
        self.assertEqual(p.decide(2, published), p.FAILED)          # published is not "every vehicle holds it"
        self.assertEqual(p.decide(2, set()), p.FAILED)               # e.g. infeasible
        self.assertEqual(p.decide(-9, set(), 0.2), p.UNDECIDED)      # events.csv may lag: wait the grace
        self.assertEqual(p.decide(-9, set(), p.grace_s), p.FAILED)
        self.assertEqual(p.decide(1, {("vehicle1", "run_start")}), p.FAILED)  # the simulator's, nobody else's


class ProcessTableTest(unittest.TestCase):
    def table(self, extra=(), ids=("1", "2", "3"), **kwargs):
        o = launch.parse_args(["m.yaml", "--out", "RUN", *extra], {})
        env = launch.fleet_environment(o, 7, "", "", False)
        return o, launch.process_table(o, list(ids), "/bin", "RUN", env, **kwargs)

    def test_default_mission(self):
        _, t = self.table()
        self.assertEqual([s.name for s in t], ["recorder", "vehicle1", "vehicle2", "vehicle3", "planner", "sim"])
        by = {s.name: s for s in t}
        self.assertEqual(by["recorder"].argv, ["/bin/fleet_recorder", "--mission", "m.yaml", "--out", "RUN",
                                               "--log-level", "info"])
        self.assertEqual(by["vehicle2"].argv, ["/bin/fleet_vehicle", "--mission", "m.yaml", "--id", "2",
                                               "--log-level", "info"])
        self.assertEqual(by["planner"].argv, ["/bin/fleet_planner", "--mission", "m.yaml", "--export",
                                              os.path.join("RUN", "plan.json"), "--log-level", "info"])
        self.assertEqual(by["sim"].argv, ["/bin/fleet_sim", "--mission", "m.yaml", "--wait-for-recorder", "--stats",
                                          os.path.join("RUN", "sim_stats.json"), "--log-level", "info"])
        self.assertEqual(by["sim"].on_exit, launch.OnExit.ENDS_RUN)
        self.assertEqual(by["planner"].on_exit, launch.OnExit.PLANNER_POLICY)
        self.assertEqual(by["recorder"].on_exit, launch.OnExit.ENDS_AFTER_RUN)
        # A participant id per process, fixed per role: the ports are opened at the first try.
        self.assertEqual({s.name: s.env["FLEET_PARTICIPANT_ID"] for s in t},
                         {"sim": "1", "planner": "2", "recorder": "3", "vehicle1": "4", "vehicle2": "5", "vehicle3": "6"})
        self.assertEqual(launch.max_vehicles_per_host(), 116)
        for s in t:
            self.assertEqual(s.env["FLEET_DOMAIN"], "7")
            self.assertIsNone(s.env["FLEET_SECURITY_DIR"])  # unset: security off
            self.assertEqual((s.netns, s.start_delay, s.new_session), ("", 0.0, False))
            self.assertEqual(s.command(), s.argv)

    def test_faults_modes_and_namespaces(self):
        _, t = self.table(["--realtime", "--radio", "dds", "--stall", "2", "5.0", "0.5", "--late-vehicle", "3", "4",
                           "--drop-tick", "0", "--drop-command", "7", "--drop-tick", "350", "--log-level", "debug",
                           "--ground-netns", "g", "--vehicle-netns", "v"])
        by = {s.name: s for s in t}
        self.assertEqual(by["vehicle2"].argv[5:], ["--realtime", "--radio", "dds", "--stall", "5.0", "0.5",
                                                   "--log-level", "debug"])
        self.assertEqual(by["vehicle1"].argv[5:], ["--realtime", "--radio", "dds", "--log-level", "debug"])
        self.assertEqual(by["vehicle3"].start_delay, 4.0)
        self.assertEqual(by["vehicle1"].start_delay, 0.0)
        self.assertEqual(by["sim"].argv[6:], ["--mode", "realtime", "--drop-tick", "0", "--drop-command", "7",
                                              "--drop-tick", "350", "--log-level", "debug"])
        self.assertEqual(by["vehicle3"].command()[:4], ["ip", "netns", "exec", "v3"])
        for name in ("recorder", "planner", "sim"):
            self.assertEqual(by[name].command()[:4], ["ip", "netns", "exec", "g"])

    def test_discovery_server_and_environment(self):
        o = launch.parse_args(["m.yaml", "--out", "RUN", "--discovery-server", "--dds-profile", "shm"], {})
        env = launch.fleet_environment(o, 12, "/pki", "127.0.0.1:5112", True)
        t = launch.process_table(o, ["1"], "/bin", "RUN", env, "/usr/bin/fast-discovery-server", 5112)
        ds = t[0]
        self.assertEqual(ds.name, "discovery_server")
        self.assertEqual(ds.argv, ["setpriv", "--pdeathsig", "TERM", "/usr/bin/fast-discovery-server", "-i", "0",
                                   "-l", "127.0.0.1", "-p", "5112"])
        self.assertTrue(ds.new_session)
        self.assertEqual(ds.role, "discovery")
        for s in t[1:]:
            self.assertEqual({k: v for k, v in s.env.items() if k not in ("FLEET_PARTICIPANT_ID", "FLEET_DISCOVERY_PEERS")},
                             {"FLEET_DOMAIN": "12", "FLEET_SECURITY_DIR": "/pki", "FLEET_DDS_PROFILE": "shm",
                              "ROS_DISCOVERY_SERVER": "127.0.0.1:5112", "FLEET_RT_PRIORITY": "0"})


    def test_secured_vehicles_announce_to_the_ground(self):
        def peers(extra, secure):
            o = launch.parse_args(["m.yaml", "--out", "RUN", *extra], {})
            env = launch.fleet_environment(o, 12, secure, "", False)
            return {s.name: s.env.get("FLEET_DISCOVERY_PEERS") for s in launch.process_table(o, ["1", "2"], "/bin", "RUN", env)}
        self.assertEqual(peers([], "/pki"), {"recorder": None, "vehicle1": "1,2,3", "vehicle2": "1,2,3", "planner": None,
                                             "sim": None})
        self.assertEqual(set(peers([], "").values()), {None})                                   # security off
        self.assertEqual(set(peers(["--vehicle-netns", "v", "--ground-netns", "g"], "/pki").values()), {None})


class SocketBufferTest(unittest.TestCase):
    def test_large_buffers_in_lockstep_only(self):
        o = launch.parse_args(["m.yaml", "--out", "RUN"], {})
        self.assertEqual(launch.fleet_environment(o, 7, "", "", False, lockstep=True)["FLEET_SOCKET_BUFFER_BYTES"],
                         str(launch.SOCKET_BUFFER_BYTES))
        self.assertNotIn("FLEET_SOCKET_BUFFER_BYTES", launch.fleet_environment(o, 7, "", "", False, lockstep=False))

    def test_warns_when_the_kernel_caps_the_buffers(self):
        with tempfile.TemporaryDirectory() as d:
            low, high = os.path.join(d, "rmem_max"), os.path.join(d, "wmem_max")
            with open(low, "w") as f:
                f.write("212992\n")
            with open(high, "w") as f:
                f.write(f"{launch.SOCKET_BUFFER_BYTES}\n")
            self.assertTrue(launch.warn_small_socket_buffers(50, (low, high)))
            self.assertFalse(launch.warn_small_socket_buffers(50, (high, high)))
            self.assertFalse(launch.warn_small_socket_buffers(50, (os.path.join(d, "missing"),)))


class DiscoveryChoiceTest(unittest.TestCase):
    def choose(self, extra=(), vehicles=3, secure="", have_server=True):
        o = launch.parse_args(["m.yaml", "--out", "RUN", *extra], {})
        return launch.choose_discovery(o, vehicles, secure, have_server)

    def test_by_fleet_size(self):
        n = launch.DISCOVERY_SERVER_FROM
        self.assertEqual(self.choose(vehicles=n - 1), (False, ""))
        use, why = self.choose(vehicles=n)
        self.assertTrue(use)
        self.assertIn(f"{n} vehicles: discovery through a Discovery Server", why)
        self.assertEqual(self.choose(["--simple-discovery"], vehicles=100), (False, ""))
        self.assertEqual(self.choose(["--discovery-server"], vehicles=1), (True, ""))

    def test_not_where_it_cannot_serve(self):
        self.assertEqual(self.choose(vehicles=50, secure="/pki"), (False, ""))       # the server has no identity
        self.assertEqual(self.choose(["--hosts", "netns"], vehicles=50), (False, ""))  # it listens on 127.0.0.1
        self.assertEqual(self.choose(vehicles=50, have_server=False), (False, ""))    # warned, simple discovery


class ArgumentsTest(unittest.TestCase):
    def error(self, argv, environ=None):
        with self.assertRaises(launch.UsageError) as e:
            launch.parse_args(argv, environ or {})
        return e.exception

    def test_usage_errors(self):
        for argv in ([], ["--no-plot"], ["-h"], ["--help"], ["m.yaml", "--out", "R", "--bogus"]):
            e = self.error(argv)
            self.assertEqual((e.code, e.show_usage), (2, True), argv)
        self.assertIn("--bogus", str(self.error(["m.yaml", "--bogus"])))

    def test_bad_values(self):
        cases = {
            ("m.yaml",): "--out RUNDIR is required",
            ("a.yaml", "b.yaml", "--out", "R"): "one mission file only",
            ("m.yaml", "--out", "R", "--domain", "233"): "must be an integer in [0, 232]",
            ("m.yaml", "--out", "R", "--domain", "x1"): "must be an integer",
            ("m.yaml", "--out", "R", "--dds-profile"): "--dds-profile needs a profile set name",
            ("m.yaml", "--out", "R", "--secure"): "--secure needs a PKI directory",
            ("m.yaml", "--out", "R", "--stall", "2", "5"): "--stall needs ID AT SECONDS",
            ("m.yaml", "--out", "R", "--late-vehicle", "2", "soon"): "SECONDS must be a number",
            ("m.yaml", "--out", "R", "--wall-timeout", "-1"): "--wall-timeout",
            ("m.yaml", "--out"): "--out needs",
        }
        for argv, message in cases.items():
            e = self.error(list(argv))
            self.assertEqual((e.code, e.show_usage), (1, False), argv)
            self.assertIn(message, str(e), argv)
        e = self.error(["m.yaml", "--out", "R"], {"FLEET_DOMAIN": "abc"})
        self.assertIn("FLEET_DOMAIN = 'abc'", str(e))

    def test_domain_sources(self):
        self.assertIsNone(launch.parse_args(["m.yaml", "--out", "R"], {}).domain)           # leased
        self.assertIsNone(launch.parse_args(["m.yaml", "--out", "R"], {"FLEET_DOMAIN": ""}).domain)
        o = launch.parse_args(["m.yaml", "--out", "R"], {"FLEET_DOMAIN": "42"})
        self.assertEqual((o.domain, o.domain_source), (42, "FLEET_DOMAIN"))
        o = launch.parse_args(["m.yaml", "--out", "R", "--domain", "0"], {"FLEET_DOMAIN": "42"})
        self.assertEqual((o.domain, o.domain_source), (0, "--domain"))

    def test_options(self):
        o = launch.parse_args(["--out", "R", "m.yaml", "--lockstep", "--realtime", "--no-plot", "--wall-timeout", "2.5",
                               "--secure", "pki"], {})
        self.assertEqual((o.mission, o.out, o.mode_args, o.vehicle_args, o.plot, o.wall_timeout, o.secure),
                         ("m.yaml", "R", ["--mode", "realtime"], ["--realtime"], False, 2.5, "pki"))

    def test_usage_text_is_run_mission_sh_header(self):
        text = launch.usage_text()
        self.assertTrue(text.startswith("Flies a mission"), text[:80])
        self.assertIn("Usage: scripts/run_mission.sh MISSION.yaml --out RUNDIR", text)
        self.assertIn("130 interrupted", text)
        self.assertNotIn("exec ", text)

    def test_run_mission_sh_exit_statuses(self):
        """Through the entry point users know, none of them getting as far as a process."""
        script = os.path.join(ROOT, "scripts", "run_mission.sh")
        with tempfile.TemporaryDirectory(prefix="launcher_args_") as tmp:
            env = dict(os.environ, FLEET_BIN=os.path.join(tmp, "no_bin"))
            env.pop("FLEET_DOMAIN", None)
            mission = os.path.join(ROOT, "config", "given_plan_three.yaml")
            cases = [
                ([], 2, "Usage: scripts/run_mission.sh"),
                (["--help"], 2, "Usage: scripts/run_mission.sh"),
                ([mission, "--out", tmp, "--frobnicate"], 2, "unknown option --frobnicate"),
                ([mission], 1, "--out RUNDIR is required"),
                ([os.path.join(tmp, "none.yaml"), "--out", tmp], 1, "does not exist"),
                ([mission, "--out", tmp], 1, "is missing: build first"),
                ([mission, "--out", tmp, "--domain", "999"], 1, "must be an integer in [0, 232]"),
            ]
            for argv, code, text in cases:
                r = subprocess.run([script, *argv], env=env, capture_output=True, text=True, timeout=30)
                self.assertEqual(r.returncode, code, (argv, r.stdout, r.stderr))
                self.assertIn(text, r.stdout + r.stderr, argv)
            self.assertFalse(os.path.exists(os.path.join(tmp, "pids.txt")))


class EventFollowerTest(unittest.TestCase):
    def test_follows_a_growing_file(self):
        with tempfile.TemporaryDirectory(prefix="launcher_events_") as tmp:
            path = os.path.join(tmp, "events.csv")
            follower = launch.EventFollower(path)
            self.assertEqual(follower.poll(), [])  # not there yet
            with open(path, "w") as f:
                f.write("t,source,event,detail\n-1.000,planner,plan_published,\"plan 1, 3 trajectories\"\n0.000,sim,run_")
            rows = follower.poll()
            self.assertEqual(rows, [{"t": "-1.000", "source": "planner", "event": "plan_published",
                                     "detail": "plan 1, 3 trajectories"}])
            self.assertNotIn(("sim", "run_start"), follower.seen)  # half a row is no row
            with open(path, "a") as f:
                f.write("start,\"3 vehicles, lockstep\"\n")
            self.assertEqual([r["event"] for r in follower.poll()], ["run_start"])
            self.assertIn(("sim", "run_start"), follower.seen)
            self.assertEqual(follower.poll(), [])
            os.remove(path)  # a recorder that joined again writes a new file
            with open(path, "w") as f:
                f.write("t,source,event,detail\n-1.000,recorder,recorder_ready,holds\n")
            self.assertEqual([r["event"] for r in follower.poll()], ["recorder_ready"])

    def test_policy_from_followed_events(self):
        with tempfile.TemporaryDirectory(prefix="launcher_events_") as tmp:
            path = os.path.join(tmp, "events.csv")
            follower = launch.EventFollower(path)
            policy = launch.PlannerDeathPolicy()
            with open(path, "w") as f:
                f.write("t,source,event,detail\n-1.000,planner,plan_published,x\n")
            follower.poll()
            self.assertEqual(policy.decide(-9, follower.seen, 0.0), policy.UNDECIDED)
            with open(path, "a") as f:
                f.write("0.000,sim,run_start,\"3 vehicles\"\n")
            follower.poll()
            self.assertEqual(policy.decide(-9, follower.seen, 0.5), policy.TOLERATED)


class HelpersTest(unittest.TestCase):
    def test_exit_status_as_a_shell(self):
        self.assertEqual([launch.exit_status(rc) for rc in (0, 1, 3, -9, -15)], [0, 1, 3, 137, 143])

    def test_socket_of_a_process(self):
        import socket
        s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
        try:
            self.assertTrue(launch.listening_on(os.getpid(), port))
            self.assertTrue(launch.listening_on_any(port))
            child = subprocess.Popen(["sleep", "30"])
            try:
                self.assertFalse(launch.listening_on(child.pid, port))
            finally:
                child.kill()
                child.wait()
        finally:
            s.close()
        self.assertFalse(launch.listening_on(os.getpid(), port))


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("--root", required=True)
    args, rest = parser.parse_known_args()
    load(args.root)
    unittest.main(argv=[sys.argv[0], *rest], verbosity=2)
