#!/usr/bin/env bash
# Flies a mission: starts the recorder, the simulator, one process per vehicle and the planner
# (all children of the launcher, scripts/launch.py), shows progress, waits for the end, prints
# the summary and draws the plots.
#
# Usage: scripts/run_mission.sh MISSION.yaml --out RUNDIR [--realtime] [--no-plot]
#                               [--domain N] [--log-level LEVEL] [--wall-timeout SECONDS]
#                               [--ground-netns NAME] [--vehicle-netns PREFIX] [--radio world|dds]
#                               [--dds-profile NAME] [--discovery-server | --simple-discovery]
#                               [--secure PKI_DIR]
#                               [--hosts netns [--link-loss P]]
# --domain N (else FLEET_DOMAIN): the DDS domain id; without either, the lowest domain no other
# run on this host holds is leased for the run (a lock file per domain in /tmp/fleet-domains,
# or FLEET_DOMAIN_LOCK_DIR) and printed. A domain given that another run on this host holds is
# refused. Every run has an identity (printed, RUNDIR/run_id; FLEET_RUN_ID): its partitions are
# its own, so runs sharing a domain never cross-talk; the tools that join it find it by it.
# --hosts netns (root): every vehicle, the simulator and the ground (planner, recorder) in a
# network namespace of its own on a bridge, DDS over real UDP between them; --link-loss P drops
# that share of every vehicle-to-vehicle link's packets (nftables); scripts/link_fault.py RUNDIR
# changes a link while flying. RUNDIR/hosts.json and links.json say what was made and dropped.
# --radio: how coordination messages travel (default: world in lockstep, with the simulator's
# ticks; dds in realtime, peer to peer). --stall ID AT SECONDS (a test fault): vehicle ID's tick
# handler sleeps SECONDS at simulation time AT, as on an overloaded machine. --drop-tick K and
# --drop-command K (test faults, repeatable): the first copy of lockstep tick K, or of every
# vehicle's answer to it, is lost, as a packet on the wire would be.
# --late-vehicle ID SECONDS (a test fault): vehicle ID's process starts SECONDS after the others
# (it gets its plan late from the planner's TRANSIENT_LOCAL writer; the simulator waits for it up
# to simulation.startup_timeout).
# --vehicle-netns runs vehicle I in network namespace PREFIX<I>, --ground-netns the simulator,
# planner and recorder in NAME (needs root; set FLEET_TRANSPORT=udp so traffic crosses them).
# --dds-profile NAME: the Fast DDS profile set of config/dds/fleet.xml every process uses (sets
# FLEET_DDS_PROFILE; e.g. shm); FLEET_DDS_PROFILES_FILE names another profile file.
# --discovery-server: discovery through a Fast DDS Discovery Server (fast-discovery-server, the
# program behind `fastdds discovery`) on 127.0.0.1, UDP port $FLEET_DISCOVERY_PORT or
# 5100 + domain; every process is its client (ROS_DISCOVERY_SERVER), and so are the tools that
# join the run. Stopped with the rest. A fleet of 16 vehicles or more gets one by itself (they
# start several times faster), unless --simple-discovery, DDS-Security or network namespaces.
# --secure PKI_DIR: DDS-Security (authentication, access control, encryption), every process with
# its own identity from PKI_DIR (scripts/make_fleet_pki.sh; sets FLEET_SECURITY_DIR); a mission
# file's security: {pki: DIR} does the same; an identity's missing file stops the run, named.
# The planner may stop, even be killed, once the plans are out (the simulator's run_start in
# RUNDIR/events.csv); a planner that fails before that fails the run.
# Exit: 0 mission ok; 1 failed (a process failed, or a verdict in summary.json is false);
#       3 completed, but a vehicle was lost; 130 interrupted.
# Ctrl-C or SIGTERM stops every process the launcher started. RUNDIR/pids.txt lists them.
exec /usr/bin/python3 "$(dirname "$(readlink -f "$0")")/launch.py" "$@"
