"""Hosts of their own on one machine (run_mission.sh --hosts netns): every vehicle, the simulator
and the ground (planner and recorder) each in a network namespace of its own, joined by veth links
to a bridge in a hub namespace, so that DDS crosses real UDP between them (no shared memory, no
loopback) as it does when each vehicle has its own onboard computer. Each vehicle's namespace
has an nftables table with one rule per link from another vehicle: it counts that link's packets
and drops a share of them (the link's loss), and `scripts/link_fault.sh RUNDIR` changes a link's
loss while the mission flies. RUNDIR/hosts.json says what was made; everything is removed when
the run ends. Needs root (CAP_NET_ADMIN), iproute2 and nftables.

Addresses: 10.<200 + domain / 250>.<domain % 250>.0/24; the ground .1, the simulator .2,
vehicle i .(10 + i) (at most 240 vehicles).
"""
import json
import os
import shutil
import subprocess
from typing import Dict, List, Optional, Sequence, Tuple

NFT_TABLE = "fleet_links"
MAX_VEHICLES = 240


class HostsError(Exception):
    pass


def _run(cmd: Sequence[str], stdin: Optional[str] = None) -> None:
    r = subprocess.run(list(cmd), input=stdin, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        raise HostsError(f"{' '.join(cmd)}: {r.stdout.strip()}")


def check_available() -> None:
    """Raises HostsError saying what is missing."""
    if os.geteuid() != 0:
        raise HostsError("--hosts netns needs root (network namespaces, veth links, nftables)")
    for tool in ("ip", "nft"):
        if shutil.which(tool) is None:
            raise HostsError(f"--hosts netns needs {tool} (Debian: {'iproute2' if tool == 'ip' else 'nftables'})")


def link_rules(own: str, peers: Dict[str, str], loss: Dict[str, float]) -> str:
    """The nftables table of a vehicle's namespace: per peer vehicle (name -> address), a rule that
    drops `loss[name]` of its UDP packets (numgen: per packet), and one that counts the rest."""
    lines = [f"table inet {NFT_TABLE} {{", "  chain input {", "    type filter hook input priority 0; policy accept;"]
    for name, address in sorted(peers.items()):
        percent = int(round(100 * loss.get(name, 0.0)))
        chance = "" if percent >= 100 else f"numgen random mod 100 < {percent} "  # numgen draws 0..99
        lines.append(f'    ip saddr {address} meta l4proto udp {chance}counter drop comment "{name}->{own} drop"')
        lines.append(f'    ip saddr {address} meta l4proto udp counter comment "{name}->{own} pass"')
    lines += ["  }", "}"]
    return "\n".join(lines) + "\n"


def set_links(description: Dict, vehicle: str, loss: Dict[str, float]) -> None:
    """Replaces the link rules of `vehicle` (a host of `description`, hosts.json): the loss of the
    link from each peer vehicle (missing: 0). The table is replaced at once (nft -f)."""
    hosts = description["hosts"]
    peers = {p: hosts[p]["address"] for p in description["vehicles"] if p != vehicle}
    ns = hosts[vehicle]["netns"]
    rules = link_rules(vehicle, peers, loss)
    _run(["ip", "netns", "exec", ns, "nft", "-f", "-"],
         f"table inet {NFT_TABLE}\ndelete table inet {NFT_TABLE}\n" + rules)


def change_links(run_dir: str, links: Sequence[Tuple[str, str]], loss: float) -> List[str]:
    """Sets the loss of the links (from, to) of the run in `run_dir` (its hosts.json, updated);
    the links changed, as "a->b"."""
    path = os.path.join(run_dir, "hosts.json")
    try:
        with open(path) as f:
            description = json.load(f)
    except (OSError, ValueError) as e:
        raise HostsError(f"{path}: {e} (was the run flown with --hosts netns, and is it flying?)")
    changed = []
    for a, b in links:
        key = f"{a}->{b}"
        if key not in description["links"]:
            raise HostsError(f"no link {key} in {path} (vehicles: {', '.join(description['vehicles'])})")
        description["links"][key] = loss
        changed.append(key)
    for vehicle in sorted({b for _, b in links}):
        set_links(description, vehicle, {k.split("->")[0]: v for k, v in description["links"].items()
                                         if k.endswith("->" + vehicle)})
    with open(path, "w") as f:
        json.dump(description, f, indent=2)
    return changed


class NetnsHosts:
    """The namespaces of one run; make() builds them, remove() takes them down (idempotent)."""

    def __init__(self, tag: str, domain: int, vehicle_ids: Sequence[str], link_loss: float):
        if len(vehicle_ids) > MAX_VEHICLES:
            raise HostsError(f"--hosts netns: at most {MAX_VEHICLES} vehicles, the mission has {len(vehicle_ids)}")
        self.tag = tag
        self.subnet = f"10.{200 + domain // 250}.{domain % 250}"
        self.hub = f"{tag}hub"
        self.hosts: Dict[str, Dict[str, str]] = {"ground": {"netns": f"{tag}g", "address": f"{self.subnet}.1"},
                                                 "sim": {"netns": f"{tag}s", "address": f"{self.subnet}.2"}}
        for i in vehicle_ids:
            self.hosts[f"vehicle{i}"] = {"netns": f"{tag}v{i}", "address": f"{self.subnet}.{10 + int(i)}"}
        self.vehicles = [f"vehicle{i}" for i in vehicle_ids]
        self.link_loss = link_loss
        self.made: List[str] = []

    def netns(self, host: str) -> str:
        return self.hosts[host]["netns"]

    def make(self) -> None:
        _run(["ip", "netns", "add", self.hub])
        self.made.append(self.hub)
        _run(["ip", "-n", self.hub, "link", "add", "br0", "type", "bridge"])
        _run(["ip", "-n", self.hub, "link", "set", "br0", "up"])
        for k, (host, h) in enumerate(self.hosts.items()):
            ns, outer, inner = h["netns"], f"{self.tag}o{k}", f"{self.tag}i{k}"
            _run(["ip", "netns", "add", ns])
            self.made.append(ns)
            _run(["ip", "link", "add", inner, "type", "veth", "peer", "name", outer])
            _run(["ip", "link", "set", inner, "netns", ns])
            _run(["ip", "link", "set", outer, "netns", self.hub])
            _run(["ip", "-n", self.hub, "link", "set", outer, "master", "br0", "up"])
            _run(["ip", "-n", ns, "link", "set", "lo", "up"])
            _run(["ip", "-n", ns, "addr", "add", f"{h['address']}/24", "dev", inner])
            _run(["ip", "-n", ns, "link", "set", inner, "up", "multicast", "on"])
            _run(["ip", "-n", ns, "route", "add", "224.0.0.0/4", "dev", inner])  # DDS discovery is multicast
        for v in self.vehicles:
            self.set_links(v, {p: self.link_loss for p in self.vehicles if p != v})

    def set_links(self, vehicle: str, loss: Dict[str, float]) -> None:
        """Replaces `vehicle`'s link rules: the loss of the link from each peer (missing: 0)."""
        set_links(self.describe(), vehicle, loss)

    def counters(self) -> Dict[str, Dict[str, int]]:
        """Per link "a->b": the packets dropped and passed so far."""
        out: Dict[str, Dict[str, int]] = {}
        for v in self.vehicles:
            r = subprocess.run(["ip", "netns", "exec", self.netns(v), "nft", "-j", "list", "table", "inet", NFT_TABLE],
                               stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
            if r.returncode != 0:
                continue
            for item in json.loads(r.stdout).get("nftables", []):
                rule = item.get("rule")
                if not rule or "comment" not in rule:
                    continue
                link, kind = rule["comment"].rsplit(" ", 1)
                packets = next((e["counter"]["packets"] for e in rule["expr"] if "counter" in e), 0)
                out.setdefault(link, {"drop": 0, "pass": 0})[kind] = packets
        return out

    def describe(self) -> Dict:
        links = {f"{a}->{b}": self.link_loss for a in self.vehicles for b in self.vehicles if a != b}
        return {"hub": self.hub, "subnet": f"{self.subnet}.0/24", "hosts": self.hosts, "vehicles": self.vehicles,
                "links": links, "nft_table": f"inet {NFT_TABLE}"}

    def remove(self) -> None:
        for ns in reversed(self.made):
            subprocess.run(["ip", "netns", "del", ns], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.made = []
