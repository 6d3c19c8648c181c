// Reads an MCAP file with the reference TypeScript reader (@mcap/core) twice — with
// McapIndexedReader (footer, summary, summary CRC, chunk index, chunk CRCs) and with
// McapStreamReader (every record from the start, chunk CRCs) — and prints one JSON
// object describing what each saw, so that a C++ test can compare it with what our
// writer wrote. Exits 1 (message on stderr) when either reader rejects the file.
//
// Usage: node check_mcap.mjs FILE

import { createHash } from "node:crypto";
import { open, readFile } from "node:fs/promises";

import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import lz4Decompress from "@foxglove/wasm-lz4";
import * as zstd from "@foxglove/wasm-zstd";

const file = process.argv[2];
if (!file) {
  console.error("usage: node check_mcap.mjs FILE");
  process.exit(2);
}

await zstd.isLoaded;
await lz4Decompress.isLoaded;
const decompressHandlers = {
  zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
  lz4: (buffer, size) => lz4Decompress(buffer, Number(size)),
};

// Per channel id: count, first/last log time, sha256 over the concatenated data.
class Tally {
  constructor() {
    this.byChannel = new Map();
    this.total = 0;
  }
  add(message) {
    let t = this.byChannel.get(message.channelId);
    if (!t) {
      t = { count: 0, first: message.logTime, last: message.logTime, hash: createHash("sha256") };
      this.byChannel.set(message.channelId, t);
    }
    t.count += 1;
    if (message.logTime < t.first) t.first = message.logTime;
    if (message.logTime > t.last) t.last = message.logTime;
    t.hash.update(message.data);
    this.total += 1;
  }
  json(channels) {
    const out = {};
    for (const [id, t] of [...this.byChannel.entries()].sort((a, b) => a[0] - b[0])) {
      out[channels.get(id)?.topic ?? `#${id}`] = {
        count: t.count,
        first_log_time: t.first.toString(),
        last_log_time: t.last.toString(),
        sha256: t.hash.digest("hex"),
      };
    }
    return { message_count: this.total, messages: out };
  }
}

function describe(schemas, channels) {
  return {
    schemas: [...schemas.values()]
      .sort((a, b) => a.id - b.id)
      .map((s) => ({ id: s.id, name: s.name, encoding: s.encoding, data_length: s.data.length })),
    channels: [...channels.values()]
      .sort((a, b) => a.id - b.id)
      .map((c) => ({
        id: c.id,
        topic: c.topic,
        message_encoding: c.messageEncoding,
        schema_id: c.schemaId,
        metadata: Object.fromEntries(c.metadata),
      })),
  };
}

async function readIndexed() {
  const handle = await open(file, "r");
  try {
    const readable = {
      size: async () => BigInt((await handle.stat()).size),
      read: async (offset, size) => {
        const buffer = new Uint8Array(Number(size));
        const { bytesRead } = await handle.read(buffer, 0, Number(size), Number(offset));
        if (bytesRead !== Number(size)) throw new Error(`short read at byte ${offset}`);
        return buffer;
      },
    };
    const reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
    const tally = new Tally();
    for await (const message of reader.readMessages({ validateCrcs: true })) tally.add(message);
    const stats = reader.statistics;
    return {
      ...describe(reader.schemasById, reader.channelsById),
      ...tally.json(reader.channelsById),
      chunk_count: reader.chunkIndexes.length,
      statistics: stats && {
        message_count: stats.messageCount.toString(),
        schema_count: stats.schemaCount,
        channel_count: stats.channelCount,
        chunk_count: stats.chunkCount,
        metadata_count: stats.metadataCount,
        message_start_time: stats.messageStartTime.toString(),
        message_end_time: stats.messageEndTime.toString(),
      },
      metadata_index_count: reader.metadataIndexes.length,
    };
  } finally {
    await handle.close();
  }
}

async function readStream() {
  const reader = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  reader.append(await readFile(file));
  const schemas = new Map();
  const channels = new Map();
  const tally = new Tally();
  let header;
  let footer = false;
  for (let record; (record = reader.nextRecord()); ) {
    if (record.type === "Header") header = record;
    if (record.type === "Schema") schemas.set(record.id, record);
    if (record.type === "Channel") channels.set(record.id, record);
    if (record.type === "Message") tally.add(record);
    if (record.type === "Footer") footer = true;
  }
  if (!reader.done()) throw new Error("the stream reader did not reach the end of the file");
  return {
    profile: header?.profile,
    library: header?.library,
    footer,
    ...describe(schemas, channels),
    ...tally.json(channels),
  };
}

try {
  const indexed = await readIndexed();
  const stream = await readStream();
  console.log(JSON.stringify({ file, indexed, stream }, null, 2));
} catch (error) {
  console.error(`check_mcap.mjs: ${file}: ${error.message}`);
  process.exit(1);
}
