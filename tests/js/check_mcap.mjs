#!/usr/bin/env node
// Reads MCAP files with readers we did not write, for tests/host/record:
//   node check_mcap.mjs --out RESULT.json FILE...          @mcap/core's McapIndexedReader
//   node check_mcap.mjs --linear --out RESULT.json FILE...  @mcap/core's McapStreamReader
// The indexed way checks the summary CRC (on open), every chunk's CRC (validateCrcs) and the
// data section's CRC (with node's own zlib), parses every channel's schema with
// @foxglove/rosmsg (ros2msg) and decodes every message with @foxglove/rosmsg2-serialization.
// Any channel it cannot decode, any CRC that does not match, fails the file (exit 1). The
// result is JSON: per file, the channels with their schema, count and first message decoded.
import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import * as zstd from "@foxglove/wasm-zstd";
import lz4 from "@foxglove/wasm-lz4";
import { open, readFile, writeFile } from "node:fs/promises";
import zlib from "node:zlib";

const decompressHandlers = {
  zstd: (buffer, size) => zstd.decompress(buffer, Number(size)),
  lz4: (buffer, size) => lz4(buffer, Number(size)),
};

// JSON has no bigint, typed array, NaN or infinity: say them in ways a C++ test can compare.
function plain(value) {
  if (typeof value === "bigint") return value.toString();
  if (typeof value === "number" && !Number.isFinite(value)) return String(value);
  if (ArrayBuffer.isView(value)) {
    const all = Array.from(value, plain);
    return all.length <= 64 ? all : { length: all.length, head: all.slice(0, 8) };
  }
  if (Array.isArray(value)) return value.map(plain);
  if (value && typeof value === "object") {
    return Object.fromEntries(Object.entries(value).map(([k, v]) => [k, plain(v)]));
  }
  return value;
}

class FileReadable {
  constructor(handle, size) {
    this.handle = handle;
    this.bytes = size;
  }
  async size() {
    return BigInt(this.bytes);
  }
  async read(offset, length) {
    const out = Buffer.alloc(Number(length));
    const { bytesRead } = await this.handle.read(out, 0, out.length, Number(offset));
    if (bytesRead !== out.length) throw new Error(`short read at ${offset}`);
    return out;
  }
}

async function indexed(file) {
  const handle = await open(file, "r");
  try {
    const { size } = await handle.stat();
    const reader = await McapIndexedReader.Initialize({
      readable: new FileReadable(handle, size),
      decompressHandlers,
    });
    if (reader.dataSectionCrc) {
      const data = Buffer.alloc(Number(reader.dataEndOffset));
      await handle.read(data, 0, data.length, 0);
      const crc = zlib.crc32(data);
      if (crc !== reader.dataSectionCrc)
        throw new Error(`data section CRC ${crc} != ${reader.dataSectionCrc}`);
    }
    const decoders = new Map();
    const channels = {};
    for (const [id, channel] of reader.channelsById) {
      const schema = reader.schemasById.get(channel.schemaId);
      if (!schema) throw new Error(`${channel.topic}: no schema ${channel.schemaId}`);
      if (schema.encoding !== "ros2msg" || channel.messageEncoding !== "cdr")
        throw new Error(`${channel.topic}: ${schema.encoding}/${channel.messageEncoding}`);
      const definitions = parse(new TextDecoder().decode(schema.data), { ros2: true });
      decoders.set(id, new MessageReader(definitions));
      channels[channel.topic] = { schema: schema.name, count: 0, first: null };
    }
    let messages = 0;
    let lastTime = -1n;
    for await (const message of reader.readMessages({ validateCrcs: true })) {
      const channel = reader.channelsById.get(message.channelId);
      if (message.logTime < lastTime) throw new Error(`log time goes back at ${message.logTime}`);
      lastTime = message.logTime;
      let decoded;
      try {
        decoded = decoders.get(message.channelId).readMessage(message.data);
      } catch (e) {
        throw new Error(`${channel.topic}: cannot decode message ${message.sequence}: ${e.message}`);
      }
      const entry = channels[channel.topic];
      if (entry.count === 0) entry.first = plain(decoded);
      entry.count += 1;
      messages += 1;
    }
    const metadata = [];
    for await (const m of reader.readMetadata())
      metadata.push({ name: m.name, metadata: Object.fromEntries(m.metadata) });
    return {
      file,
      profile: reader.header.profile,
      library: reader.header.library,
      messages,
      statistics_messages: reader.statistics ? Number(reader.statistics.messageCount) : null,
      chunks: reader.chunkIndexes.length,
      channels,
      metadata,
    };
  } finally {
    await handle.close();
  }
}

// What a linear reader sees: every record up to where the bytes end or a record is bad.
async function linear(file) {
  const reader = new McapStreamReader({ validateCrcs: true, decompressHandlers });
  reader.append(await readFile(file));
  let messages = 0;
  let error = null;
  let done = false;
  try {
    for (let record; (record = reader.nextRecord()); ) {
      if (record.type === "Message") messages += 1;
      if (record.type === "DataEnd") done = true;
    }
  } catch (e) {
    error = e.message;
  }
  return { file, messages, complete: done, error, unread_bytes: reader.bytesRemaining() };
}

const args = process.argv.slice(2);
const mode = args[0] === "--linear" ? (args.shift(), "linear") : "indexed";
if (args[0] !== "--out" || args.length < 3) {
  console.error("usage: check_mcap.mjs [--linear] --out RESULT.json FILE...");
  process.exit(2);
}
const out = args[1];
await zstd.isLoaded;
await lz4.isLoaded;
const results = [];
let failed = false;
for (const file of args.slice(2)) {
  try {
    results.push(mode === "linear" ? await linear(file) : await indexed(file));
  } catch (e) {
    failed = true;
    results.push({ file, error: e.message });
    console.error(`${file}: ${e.message}`);
  }
}
await writeFile(out, JSON.stringify(results, null, 1));
process.exit(failed ? 1 : 0);
