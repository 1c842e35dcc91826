#!/usr/bin/python3
"""The command line of every executable (idl/transport/process.hpp, ParseCommandLine): --version
prints "<name> <project version>" and exits 0; --help exits 0 and states the exit status; every
command-line error (an unknown option, a missing required one, a value that does not convert, a
--mission file that does not exist) names the problem on stderr with the hint to run with --help
and exits with the program's documented bad-input status. None of these may get as far as
logging, let alone DDS: the test needs no domain and takes about a second.

Usage: cli_test.py --bin BUILD/bin --expect-version VERSION
"""
import argparse
import os
import re
import subprocess
import sys
import tempfile
import unittest

BIN = None
VERSION = None

# name: (documented bad-input exit status, the other arguments a run needs besides --mission,
# whether it requires --mission)
PROGRAMS = {
    "fleet_planner": (1, [], True),
    "fleet_sim": (1, [], True),
    "fleet_recorder": (1, ["--out", "OUT"], True),
    "fleet_vehicle": (1, ["--id", "1"], True),
    "fleet_fault": (2, ["loss"], False),
    "fleet_task": (64, ["inspect", "--vehicle", "1", "--point", "1", "2", "3"], False),
    "fleet_intruder": (1, [], True),
    "fleet_view": (1, [], True),
}
HINT = "Run with --help"
# The processes' log lines (InitLogging's pattern): a run that prints one went past its command line.
LOG_LINE = re.compile(r"^\[\d\d:\d\d:\d\d\.\d{3}\] \[", re.MULTILINE)


class CommandLineTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory(prefix="cli_test_")
        cls.mission = os.path.join(cls.tmp.name, "mission.yaml")  # exists: ExistingFile passes
        with open(cls.mission, "w") as f:
            f.write("# never loaded: the command line fails first\n")
        cls.missing = os.path.join(cls.tmp.name, "no_such_dir", "missing_mission.yaml")

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def run_program(self, name, args):
        env = dict(os.environ)
        # Were a process to go on to DDS, it would fail on the profile file instead of joining a
        # domain (and say so in a log line, which the checks refuse).
        env["FLEET_DDS_PROFILES_FILE"] = os.path.join(self.tmp.name, "no_profiles.xml")
        env.pop("FLEET_SECURITY_DIR", None)
        path = os.path.join(BIN, name)
        self.assertTrue(os.access(path, os.X_OK), f"{path} is not built")
        r = subprocess.run([path] + args, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=20,
                           env=env)
        where = f"{name} {' '.join(args)}: exit {r.returncode}\nstdout: {r.stdout!r}\nstderr: {r.stderr!r}"
        self.assertIsNone(LOG_LINE.search(r.stdout + r.stderr), f"went past its command line: {where}")
        return r, where

    def others(self, name):
        _, extra, _ = PROGRAMS[name]
        return [os.path.join(self.tmp.name, a) if a == "OUT" else a for a in extra]

    def check_error(self, name, args, *named):
        code = PROGRAMS[name][0]
        r, where = self.run_program(name, args)
        self.assertEqual(r.returncode, code, where)
        for text in named:
            self.assertIn(text, r.stderr, where)
        self.assertIn(HINT, r.stderr, where)
        self.assertEqual(r.stdout, "", where)

    def test_version(self):
        for name in PROGRAMS:
            with self.subTest(name):
                r, where = self.run_program(name, ["--version"])
                self.assertEqual(r.returncode, 0, where)
                self.assertEqual(r.stdout, f"{name} {VERSION}\n", where)
                self.assertEqual(r.stderr, "", where)

    def test_help(self):
        for name in PROGRAMS:
            with self.subTest(name):
                r, where = self.run_program(name, ["--help"])
                self.assertEqual(r.returncode, 0, where)
                self.assertIn(f"Usage: {name} ", r.stdout, where)
                self.assertIn("--version", r.stdout, where)
                code = PROGRAMS[name][0]
                self.assertRegex(r.stdout, rf"Exit status: 0 .*\b{code} bad (input|arguments)", where)

    def test_unknown_option(self):
        for name in PROGRAMS:
            with self.subTest(name):
                self.check_error(name, ["--mission", self.mission] + self.others(name) + ["--no-such-flag"],
                                 "--no-such-flag")

    def test_missing_mission_file(self):
        for name in PROGRAMS:
            with self.subTest(name):
                self.check_error(name, ["--mission", self.missing] + self.others(name), "--mission", self.missing)

    def test_missing_required(self):
        for name, (_, _, requires_mission) in PROGRAMS.items():
            with self.subTest(name):
                if requires_mission:
                    self.check_error(name, self.others(name), "--mission", "required")
                else:
                    self.check_error(name, [], "required")

    def test_bad_number(self):
        for name in PROGRAMS:
            with self.subTest(name):
                self.check_error(name, ["--mission", self.mission] + self.others(name) + ["--domain", "seven"],
                                 "--domain", "seven")


def main():
    global BIN, VERSION
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bin", required=True, help="the build's bin/ directory")
    parser.add_argument("--expect-version", required=True, help="the project's version (CMake PROJECT_VERSION)")
    args, rest = parser.parse_known_args()
    BIN = os.path.abspath(args.bin)
    VERSION = args.expect_version
    unittest.main(argv=[sys.argv[0], "-v"] + rest)


if __name__ == "__main__":
    main()
