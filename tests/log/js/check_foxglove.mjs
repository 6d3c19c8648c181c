// Reads a log written by a navgraph run with @mcap/core and checks every message of a
// foxglove.* channel against the shape of Foxglove's well-known JSON schemas (the
// fields Foxglove's panels read, their types, and for packed data that the bytes match
// the declared layout). Prints one JSON object: per topic, the schema, the message
// count and the messages checked; exits 1 on the first message that does not conform.
//
// Usage: node check_foxglove.mjs FILE

import { open } from "node:fs/promises";

import { McapIndexedReader } from "@mcap/core";
import lz4Decompress from "@foxglove/wasm-lz4";
import * as zstd from "@foxglove/wasm-zstd";

const file = process.argv[2];
if (!file) {
  console.error("usage: node check_foxglove.mjs FILE");
  process.exit(2);
}
await zstd.isLoaded;
await lz4Decompress.isLoaded;

function fail(topic, i, what) {
  console.error(`${file}: ${topic} message ${i}: ${what}`);
  process.exit(1);
}
const isNum = (v) => typeof v === "number" && Number.isFinite(v);
function checkTime(t, where) {
  if (!t || !Number.isInteger(t.sec) || !Number.isInteger(t.nsec) || t.nsec < 0 || t.nsec > 999999999)
    return `${where} is not a {sec, nsec} time`;
  return null;
}
function checkPose(p, where) {
  const v = p?.position, q = p?.orientation;
  if (!v || !isNum(v.x) || !isNum(v.y) || !isNum(v.z)) return `${where}.position is not a vector`;
  if (!q || !isNum(q.x) || !isNum(q.y) || !isNum(q.z) || !isNum(q.w)) return `${where}.orientation is not a quaternion`;
  return null;
}
const kSizes = { 1: 1, 2: 1, 3: 2, 4: 2, 5: 4, 6: 4, 7: 4, 8: 8 };
function checkPacked(m, stride, count) {
  if (!Array.isArray(m.fields) || m.fields.length === 0) return "no fields";
  for (const f of m.fields) {
    if (typeof f.name !== "string" || !(f.type in kSizes)) return `bad field ${JSON.stringify(f)}`;
    if (f.offset + kSizes[f.type] > stride) return `field ${f.name} overruns the stride`;
  }
  const bytes = Buffer.from(m.data, "base64");
  if (count !== null && bytes.length !== stride * count) return `data has ${bytes.length} bytes, expected ${stride * count}`;
  if (bytes.length % stride !== 0) return `data of ${bytes.length} bytes is not whole elements of ${stride}`;
  return null;
}

const checks = {
  "foxglove.PointCloud": (m) =>
    checkTime(m.timestamp, "timestamp") ?? (typeof m.frame_id !== "string" ? "frame_id" : null) ??
    checkPose(m.pose, "pose") ?? (Number.isInteger(m.point_stride) ? null : "point_stride") ??
    checkPacked(m, m.point_stride, null),
  "foxglove.Grid": (m) =>
    checkTime(m.timestamp, "timestamp") ?? checkPose(m.pose, "pose") ??
    (Number.isInteger(m.column_count) && isNum(m.cell_size?.x) && isNum(m.cell_size?.y) ? null : "grid size") ??
    checkPacked(m, m.cell_stride, null),
  "foxglove.PoseInFrame": (m) => checkTime(m.timestamp, "timestamp") ?? checkPose(m.pose, "pose"),
  "foxglove.PosesInFrame": (m) =>
    checkTime(m.timestamp, "timestamp") ?? (Array.isArray(m.poses) ? m.poses.map((p, i) => checkPose(p, `poses[${i}]`)).find((e) => e) ?? null : "poses"),
  "foxglove.LocationFix": (m) =>
    checkTime(m.timestamp, "timestamp") ?? (isNum(m.latitude) && isNum(m.longitude) && isNum(m.altitude) ? null : "position") ??
    (Array.isArray(m.position_covariance) && m.position_covariance.length === 9 ? null : "position_covariance"),
  "foxglove.SceneUpdate": (m) =>
    (Array.isArray(m.deletions) && Array.isArray(m.entities) ? null : "deletions/entities") ??
    m.entities.map((e, i) => checkTime(e.timestamp, `entities[${i}].timestamp`) ?? (typeof e.id === "string" ? null : "id")).find((x) => x) ?? null,
};

const handle = await open(file, "r");
const readable = {
  size: async () => BigInt((await handle.stat()).size),
  read: async (offset, size) => {
    const buffer = new Uint8Array(Number(size));
    await handle.read(buffer, 0, Number(size), Number(offset));
    return buffer;
  },
};
const reader = await McapIndexedReader.Initialize({
  readable,
  decompressHandlers: {
    zstd: (b, n) => zstd.decompress(b, Number(n)),
    lz4: (b, n) => lz4Decompress(b, Number(n)),
  },
});
const out = {};
const decoder = new TextDecoder();
for await (const msg of reader.readMessages({ validateCrcs: true })) {
  const channel = reader.channelsById.get(msg.channelId);
  const schema = reader.schemasById.get(channel.schemaId);
  const t = (out[channel.topic] ??= { schema: schema?.name ?? "", count: 0, checked: 0 });
  t.count += 1;
  const check = schema && checks[schema.name];
  if (!check) continue;
  if (channel.messageEncoding !== "json") fail(channel.topic, t.count, `encoding ${channel.messageEncoding}`);
  let m;
  try {
    m = JSON.parse(decoder.decode(msg.data));
  } catch (e) {
    fail(channel.topic, t.count, `not JSON: ${e.message}`);
  }
  const error = check(m);
  if (error) fail(channel.topic, t.count, error);
  if (m.timestamp && BigInt(m.timestamp.sec) * 1000000000n + BigInt(m.timestamp.nsec) !== msg.logTime)
    fail(channel.topic, t.count, "timestamp differs from the log time");
  t.checked += 1;
}
await handle.close();
console.log(JSON.stringify(out));
