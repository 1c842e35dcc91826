// What ros2_probe recorded of a run under ROS 2 names, decoded as a ROS 2 tool would: Foxglove's
// own ROS 2 packages (@foxglove/rosmsg parses the fleet_msgs definitions the MCAP carries,
// @foxglove/rosmsg2-serialization decodes the CDR by them), compared with the run's states.csv and
// events.csv, which the recorder wrote from the fleet's own topics.
//
// Usage: node check_ros2.mjs RUNDIR PROBE.mcap default|adaptive|control
//   default   ROS 2's default QoS: the fleet's topics are seen, and every state received is the
//             state of states.csv, value by value
//   adaptive  rosbag2's QoS: besides, every state and every event of the run, and the plans
//   control   a run without the ros2 profile set: no ROS 2 topic at all
// Exit 0 when everything holds, 1 otherwise (it says what).
import { readFileSync } from "node:fs";
import { join } from "node:path";
import { McapIndexedReader } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import { decompress } from "fzstd";

const [run, file, mode] = process.argv.slice(2);
const fail = (message) => {
  console.error(`check_ros2 (${mode}): FAIL: ${message}`);
  process.exit(1);
};
if (!run || !file || !["default", "adaptive", "control"].includes(mode)) {
  fail("usage: node check_ros2.mjs RUNDIR PROBE.mcap default|adaptive|control");
}

const bytes = readFileSync(file);
const reader = await McapIndexedReader.Initialize({
  readable: {
    size: async () => BigInt(bytes.length),
    read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
  },
  decompressHandlers: { zstd: (data, size) => decompress(data, new Uint8Array(Number(size))) },
});
const csv = (name) => {
  const [header, ...rows] = readFileSync(join(run, name), "utf8").trim().split("\n");
  const keys = header.split(",");
  return rows.map((line) => Object.fromEntries(line.split(",").map((v, i) => [keys[i], v])));
};

const topics = [...reader.channelsById.values()].map((c) => c.topic).sort();
if (mode === "control") {
  if (topics.length !== 0) fail(`a run without the ros2 profile set showed ROS 2 topics: ${topics.join(", ")}`);
  console.log("check_ros2 (control): OK: without the ros2 profile set a ROS 2 reader sees no topic");
  process.exit(0);
}

const decoders = new Map();
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  if (schema.encoding !== "ros2msg" || channel.messageEncoding !== "cdr") {
    fail(`${channel.topic}: ${schema.encoding} / ${channel.messageEncoding}, not ros2msg / cdr`);
  }
  const decoder = new MessageReader(parse(new TextDecoder().decode(schema.data), { ros2: true }));
  decoders.set(id, (data) => decoder.readMessage(data));
}

const expected = ["/fleet/event", "/fleet/sim_tick", "/fleet/sim_truth", "/fleet/trajectory", "/fleet/vehicle_command",
                  "/fleet/vehicle_status"];
const wanted = mode === "adaptive" ? expected : expected.filter((t) => t !== "/fleet/trajectory");
for (const t of wanted) if (!topics.includes(t)) fail(`no ${t} among the ROS 2 topics seen (${topics.join(", ")})`);

const counts = new Map();
const received = new Map();  // "t|id" -> decoded true state
const events = [];
const plans = new Set();
let modes = 0;
for await (const message of reader.readMessages({ validateCrcs: true })) {
  const channel = reader.channelsById.get(message.channelId);
  const value = decoders.get(message.channelId)(message.data);
  counts.set(channel.topic, (counts.get(channel.topic) ?? 0) + 1);
  if (channel.topic === "/fleet/sim_truth") {
    for (const s of value.states) received.set(`${s.t.toFixed(3)}|${s.vehicle_id}`, s);
  } else if (channel.topic === "/fleet/event") {
    events.push(value);
  } else if (channel.topic === "/fleet/trajectory") {
    if (!(value.segments.length > 0) || value.segments[0].spatial.length !== 6) fail("a trajectory without its segments");
    plans.add(value.vehicle_id);
  } else if (channel.topic === "/fleet/vehicle_status") {
    // An enum as ROS 2 sees it: a uint32 among the constants of its message.
    if (!(value.guidance.mode >= 0 && value.guidance.mode <= 4)) fail(`a guidance mode ${value.guidance.mode}`);
    modes += 1;
  }
}
console.log(`check_ros2 (${mode}): ${bytes.length} bytes; ${[...counts].map(([t, n]) => `${t} ${n}`).join(", ")}`);

const states = csv("states.csv");
let matched = 0;
for (const row of states) {
  const s = received.get(`${Number(row.t).toFixed(3)}|${Number(row.id)}`);
  if (!s) continue;
  const off = Math.max(Math.abs(Number(row.px) - s.p_w.x), Math.abs(Number(row.py) - s.p_w.y),
                       Math.abs(Number(row.pz) - s.p_w.z), Math.abs(Number(row.vx) - s.v_w.x),
                       Math.abs(Number(row.qw) - s.q_wb.w), Math.abs(Number(row.wz) - s.w_b.z));
  if (off > 1e-5 || (row.alive === "1") !== s.alive) {
    fail(`the state of vehicle ${row.id} at t ${row.t} differs: states.csv ${JSON.stringify(row)}, ROS 2 ${JSON.stringify(s.p_w)}`);
  }
  matched += 1;
}
if (matched !== received.size) fail(`${received.size - matched} states received that states.csv lacks`);
if (matched === 0) fail("no state received");
if (mode === "adaptive") {
  if (matched !== states.length) fail(`${matched} of the ${states.length} states of states.csv received`);
  const key = (e) => `${e.source}|${e.event}`;
  const seen = new Map();
  for (const e of events) seen.set(key(e), (seen.get(key(e)) ?? 0) + 1);
  for (const row of csv("events.csv")) {
    if (row.source === "recorder" && row.event !== "recorder_ready") continue;  // its last words: the CSV only
    if (!seen.get(key(row))) fail(`events.csv has ${key(row)} (t = ${row.t}) that no ROS 2 reader received`);
    seen.set(key(row), seen.get(key(row)) - 1);
  }
  const vehicles = new Set(states.map((r) => Number(r.id)));
  if (plans.size !== vehicles.size) fail(`the plans of ${plans.size} of ${vehicles.size} vehicles received`);
}
if (modes === 0) fail("no vehicle status received");
console.log(`check_ros2 (${mode}): OK: ${matched} of the ${states.length} states of states.csv received, equal value ` +
            `by value; ${events.length} events; plans of ${plans.size} vehicles; topics ${topics.join(" ")}`);
