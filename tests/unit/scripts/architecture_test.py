#!/usr/bin/python3
"""The dependency rules of docs/architecture.md, checked on the build's own graph.

The configure step writes build/architecture/graph.json: every project target, its kind, the
project targets and packages it links directly, and the folders its include root holds
(fleet_include_root). This test checks that
  1. the graph of project targets has no cycle;
  2. no core (DDS-free by rule) links, even indirectly, the DDS types, the transport or Fast DDS;
  3. no file of a core includes a Fast DDS, Fast CDR or generated-type header;
  4. every repository-relative #include of a target's files names a folder of the target itself
     or of a target it links, directly or not (the compiler enforces this through the include
     roots; the test says it in words and also covers headers no translation unit includes);
  5. the checks catch what they are meant to catch: each is run on a graph with the fault put in.
Usage: architecture_test.py --graph build/architecture/graph.json --root SOURCE_DIR [--print]
"""
import argparse
import copy
import json
import os
import re
import sys

# DDS-free by rule: plain C++ with Eigen (and yaml-cpp / nlohmann-json in the loader).
CORES = {"fleet_parameters", "fleet_trajectory", "fleet_sim_core", "fleet_vehicle_core", "fleet_mission",
         "fleet_planner_solver", "fleet_analysis"}
DDS_TARGETS = {"fleet_idl", "fleet_transport"}
DDS_PACKAGES = ("fastrtps", "fastcdr", "fastdds")
DDS_INCLUDE = re.compile(r'#\s*include\s*[<"](fastdds/|fastrtps/|fastcdr/|fleet/[A-Za-z_]+\.h)')
PROJECT_INCLUDE = re.compile(r'#\s*include\s*"((?:planner|simulator|vehicle|config|idl)/[^"]+)"')
SOURCE_SUFFIXES = (".cpp", ".hpp", ".h", ".cxx")


def load(path):
    with open(path) as f:
        return json.load(f)["targets"]


def project_deps(graph, name):
    return [d for d in graph[name]["links"] if d in graph]


def find_cycle(graph):
    """A cycle of project targets as a list of names, or None (depth-first search)."""
    state = {}
    stack = []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for dep in project_deps(graph, node):
            if state.get(dep) == "open":
                return stack[stack.index(dep):] + [dep]
            if dep not in state:
                found = visit(dep)
                if found:
                    return found
        stack.pop()
        state[node] = "done"
        return None

    for node in sorted(graph):
        if node not in state:
            found = visit(node)
            if found:
                return found
    return None


def closure(graph, name):
    seen, todo = set(), [name]
    while todo:
        node = todo.pop()
        for dep in project_deps(graph, node):
            if dep not in seen:
                seen.add(dep)
                todo.append(dep)
    return seen


def files_of(root, folders):
    for folder in folders:
        base = os.path.join(root, folder)
        for entry in sorted(os.listdir(base)):
            if entry.endswith(SOURCE_SUFFIXES):
                yield os.path.join(folder, entry)


def check(graph, root):
    """Every rule broken, as sentences; empty when the tree keeps them all."""
    problems = []
    cycle = find_cycle(graph)
    if cycle:
        problems.append("dependency cycle: " + " -> ".join(cycle))
    for name in sorted(CORES & set(graph)):
        reach = closure(graph, name) if not cycle else set(project_deps(graph, name))
        bad = sorted(reach & DDS_TARGETS)
        packages = sorted({p for t in reach | {name} for p in graph[t]["links"]
                           if any(p.startswith(d) for d in DDS_PACKAGES)})
        if bad or packages:
            problems.append(f"core {name} links DDS: {', '.join(bad + packages)}")
    for name in sorted(graph):
        own = graph[name]["folders"]
        allowed = set(own)
        for dep in (closure(graph, name) if not cycle else project_deps(graph, name)):
            allowed |= set(graph[dep]["folders"])
        for rel in files_of(root, own):
            with open(os.path.join(root, rel), encoding="utf-8") as f:
                text = f.read()
            if name in CORES and DDS_INCLUDE.search(text):
                problems.append(f"{rel} (core {name}) includes a DDS header: {DDS_INCLUDE.search(text).group(0)}")
            for included in PROJECT_INCLUDE.findall(text):
                folder = os.path.dirname(included)
                if folder not in allowed:
                    problems.append(f"{rel} ({name}) includes {included}, of a target {name} does not link")
    return problems


def self_test(graph, root):
    """Each rule, broken on purpose in a copy of the graph, must be reported."""
    failures = []
    core = "fleet_trajectory" if "fleet_trajectory" in graph else sorted(CORES & set(graph))[0]
    top = next((n for n in graph if core in closure(graph, n)), None)
    if top is not None:
        cyclic = copy.deepcopy(graph)
        cyclic[core]["links"].append(top)
        if not any(p.startswith("dependency cycle") for p in check(cyclic, root)):
            failures.append(f"a cycle {core} -> {top} was not reported")
    dds = copy.deepcopy(graph)
    dds[core]["links"].append("fastrtps")
    if not any("links DDS" in p for p in check(dds, root)):
        failures.append(f"{core} linking fastrtps was not reported")
    # A core that forgot a link: its includes of that target's folders must be reported.
    pruned = copy.deepcopy(graph)
    victim = "fleet_vehicle_core" if "fleet_vehicle_core" in pruned else core
    pruned[victim]["links"] = [d for d in pruned[victim]["links"] if d not in ("fleet_trajectory",)]
    if victim != core and not any(f"({victim}) includes planner/trajectory" in p for p in check(pruned, root)):
        failures.append(f"{victim} including planner/trajectory without linking it was not reported")
    return failures


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--graph", required=True)
    parser.add_argument("--root", required=True)
    parser.add_argument("--print", action="store_true", help="print the graph, bottom up")
    args = parser.parse_args()
    graph = load(args.graph)
    if args.print:
        for name in sorted(graph, key=lambda n: (len(closure(graph, n)), n)):
            deps = sorted(project_deps(graph, name))
            print(f"{name:22} {graph[name]['kind']:16} -> {', '.join(deps) or '(nothing of the project)'}")
    problems = check(graph, args.root)
    for p in problems:
        print("architecture: " + p, file=sys.stderr)
    failures = self_test(graph, args.root)
    for f in failures:
        print("architecture self-test: " + f, file=sys.stderr)
    if problems or failures:
        return 1
    print(f"architecture: {len(graph)} targets, no cycle, the cores DDS-free, every include within the "
          "targets linked")
    return 0


if __name__ == "__main__":
    sys.exit(main())
