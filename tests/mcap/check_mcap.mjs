// An independent reader of a run's run.mcap, built from Foxglove's own npm packages (pinned in
// package-lock.json): @mcap/core reads the file through its summary and chunk indexes (CRCs
// checked), fzstd decompresses the chunks, @foxglove/omgidl-parser and
// @foxglove/omgidl-serialization decode every CDR message with the IDL the file carries as its
// schema. The figures are then compared with the run's CSVs, written by the recorder's other path.
//
// Usage: node check_mcap.mjs RUNDIR     exit 0 when everything matches, 1 otherwise (it says what)
import { readFileSync } from "node:fs";
import { join } from "node:path";
import { McapIndexedReader } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";
import { decompress } from "fzstd";

const run = process.argv[2];
const fail = (message) => {
  console.error(`check_mcap: FAIL: ${message}`);
  process.exit(1);
};
if (!run) fail("usage: node check_mcap.mjs RUNDIR");

const bytes = readFileSync(join(run, "run.mcap"));
const readable = {
  size: async () => BigInt(bytes.length),
  read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
};
const reader = await McapIndexedReader.Initialize({
  readable,
  decompressHandlers: { zstd: (data, size) => decompress(data, new Uint8Array(Number(size))) },
});

const csv = (name) => {
  const [header, ...rows] = readFileSync(join(run, name), "utf8").trim().split("\n");
  const keys = header.split(",");
  return rows.map((line) => Object.fromEntries(line.split(",").map((v, i) => [keys[i], v])));
};

// A decoder per channel, from its schema.
const decoders = new Map();
for (const [id, channel] of reader.channelsById) {
  const schema = reader.schemasById.get(channel.schemaId);
  if (!schema) fail(`channel ${channel.topic} has no schema`);
  const text = new TextDecoder().decode(schema.data);
  if (schema.encoding === "omgidl") {
    if (channel.messageEncoding !== "cdr") fail(`${channel.topic}: omgidl with ${channel.messageEncoding}`);
    const decoder = new MessageReader(schema.name, parseIDL(text));
    decoders.set(id, (data) => decoder.readMessage(data));
  } else if (schema.encoding === "jsonschema") {
    JSON.parse(text);  // a schema that parses
    decoders.set(id, (data) => JSON.parse(new TextDecoder().decode(data)));
  } else {
    fail(`${channel.topic}: unknown schema encoding ${schema.encoding}`);
  }
}

const counts = new Map();
let truthStates = 0;
let lastState = null;
const decodedStates = [];
const vehicles = new Set();
const events = [];
let scenes = 0;
let sceneVehicles = 0;
let trajectories = 0;
for await (const message of reader.readMessages({ validateCrcs: true })) {
  const channel = reader.channelsById.get(message.channelId);
  const value = decoders.get(message.channelId)(message.data);
  counts.set(channel.topic, (counts.get(channel.topic) ?? 0) + 1);
  if (channel.topic === "fleet/sim_truth") {
    for (const s of value.states) {
      truthStates += 1;
      vehicles.add(s.vehicle_id);
      lastState = s;
      decodedStates.push([s.t, s.vehicle_id, s.p_W.x, s.p_W.y, s.p_W.z, s.v_W.x, s.alive]);
    }
  } else if (channel.topic === "fleet/event") {
    events.push(value);
  } else if (channel.topic === "fleet/trajectory" || channel.topic === "fleet/replan") {
    trajectories += 1;
    if (!(value.segments.length > 0)) fail(`${channel.topic}: a trajectory without segments`);
  } else if (channel.topic === "/scene") {
    scenes += 1;
    sceneVehicles = Math.max(sceneVehicles, value.entities.filter((e) => e.id.startsWith("vehicle")).length);
  }
}

const states = csv("states.csv");
const eventRows = csv("events.csv");
const statistics = reader.statistics;
const summary = [...counts].map(([t, n]) => `${t} ${n}`).join(", ");
console.log(`check_mcap: ${bytes.length} bytes, ${reader.chunkIndexes.length} chunks, messages: ${summary}`);
if (statistics && Number(statistics.messageCount) !== [...counts.values()].reduce((a, b) => a + b, 0)) {
  fail(`the statistics say ${statistics.messageCount} messages, the chunks hold another number`);
}
if (truthStates !== states.length) fail(`${truthStates} true states in the MCAP, ${states.length} rows in states.csv`);
// Every state, value by value and in order (states.csv rounds t to 1 ms, positions and
// velocities to 1e-6).
states.forEach((row, i) => {
  const [t, id, x, y, z, vx, alive] = decodedStates[i];
  const off = Math.max(Math.abs(Number(row.px) - x), Math.abs(Number(row.py) - y), Math.abs(Number(row.pz) - z),
                       Math.abs(Number(row.vx) - vx));
  if (Number(row.id) !== id || Math.abs(Number(row.t) - t) > 5e-4 || off > 1e-5 || (row.alive === "1") !== alive) {
    fail(`state ${i} differs: states.csv ${JSON.stringify(row)}, MCAP t ${t} id ${id} p (${x}, ${y}, ${z})`);
  }
});
// The last state, value by value (states.csv rounds positions to 1e-6 m).
const last = states[states.length - 1];
if (Number(last.id) !== lastState.vehicle_id || Math.abs(Number(last.t) - lastState.t) > 5e-4 ||
    Math.abs(Number(last.px) - lastState.p_W.x) > 1e-5 || Math.abs(Number(last.pz) - lastState.p_W.z) > 1e-5) {
  fail(`the last state differs: states.csv ${JSON.stringify(last)}, MCAP ${JSON.stringify(lastState.p_W)} at ${lastState.t}`);
}
const csvVehicles = new Set(states.map((r) => Number(r.id)));
if (vehicles.size !== csvVehicles.size) fail(`vehicles ${[...vehicles]} in the MCAP, ${[...csvVehicles]} in states.csv`);
// Every row of events.csv that came over DDS is an event of the MCAP (the recorder's own last
// words go to the CSV only).
const key = (e) => `${e.source}|${e.event}`;
const inMcap = new Map();
for (const e of events) inMcap.set(key(e), (inMcap.get(key(e)) ?? 0) + 1);
for (const row of eventRows) {
  if (row.source === "recorder" && row.event !== "recorder_ready") continue;
  const k = key(row);
  if (!inMcap.get(k)) fail(`events.csv has ${k} (t = ${row.t}) that the MCAP lacks`);
  inMcap.set(k, inMcap.get(k) - 1);
}
if (trajectories < vehicles.size) fail(`${trajectories} trajectories for ${vehicles.size} vehicles`);
if (scenes === 0 || sceneVehicles !== vehicles.size) fail(`${scenes} scene updates, with ${sceneVehicles} vehicles at most`);
console.log(`check_mcap: OK: ${truthStates} true states of ${vehicles.size} vehicles = states.csv, value by value; ${events.length} events ` +
            `cover events.csv; ${trajectories} trajectories; ${scenes} scene updates`);
