// A Foxglove WebSocket client we did not write (@foxglove/ws-protocol's FoxgloveClient over the
// `ws` package), for tests/host/live: connects to URL, subscribes to every channel the server
// advertises, decodes each message with @foxglove/rosmsg2-serialization from the schema the
// server advertised, and after SECONDS writes what it saw as JSON to OUT:
//   {"serverInfo": {...}, "channels": {topic: {schemaName, count, decoded, first, errors,
//    firstTimestampNs, lastTimestampNs (the stamps of the first and last message)}},
//    "statuses": [...], "closed": bool, "times": N, "firstTimeNs", "lastTimeNs", "timeWentBack"}
// It waits up to 30 s for the server to listen (a run started beside it). SECONDS count from
// the connection; with --until-close the client ends when the server closes the connection (the
// run ended), or after SECONDS at the latest.
// usage: node live_client.mjs URL SECONDS OUT [--until-close]
import wsProtocol from "@foxglove/ws-protocol";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import { WebSocket } from "ws";
import { writeFile } from "node:fs/promises";
import net from "node:net";

const [url, seconds, out, mode] = process.argv.slice(2);
if (!url || !seconds || !out) {
  console.error("usage: node live_client.mjs URL SECONDS OUT");
  process.exit(2);
}

const result = { serverInfo: null, channels: {}, statuses: [], closed: false, error: null,
                 times: 0, firstTimeNs: null, lastTimeNs: null, timeWentBack: false };
const bySubscription = new Map();
const { FoxgloveClient } = wsProtocol;

// BigInt (int64 fields, the message timestamps) as numbers in the JSON.
const plain = (v) => JSON.parse(JSON.stringify(v, (_, x) => (typeof x === "bigint" ? Number(x) : x)));

// The server's port, once it accepts a connection.
const listening = (port, host) =>
  new Promise((resolve) => {
    const s = net.createConnection({ port, host }, () => {
      s.destroy();
      resolve(true);
    });
    s.on("error", () => resolve(false));
  });
const target = new URL(url);
const deadline = Date.now() + 30000;
while (!(await listening(Number(target.port), target.hostname))) {
  if (Date.now() > deadline) {
    result.error = `nothing listens on ${url} after 30 s`;
    await writeFile(out, JSON.stringify(result, null, 1));
    process.exit(1);
  }
  await new Promise((r) => setTimeout(r, 100));
}

const client = new FoxgloveClient({
  ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]),
});
client.on("serverInfo", (info) => {
  result.serverInfo = info;
});
client.on("status", (s) => result.statuses.push(s));
client.on("time", ({ timestamp }) => {
  const t = Number(timestamp);
  if (result.lastTimeNs !== null && t < result.lastTimeNs) result.timeWentBack = true;
  if (result.firstTimeNs === null) result.firstTimeNs = t;
  result.lastTimeNs = t;
  result.times += 1;
});
client.on("error", (e) => {
  result.error = String(e?.message ?? e);
});
client.on("close", () => {
  result.closed = true;
});
client.on("advertise", (channels) => {
  for (const c of channels) {
    const entry = { schemaName: c.schemaName, encoding: c.encoding, count: 0, decoded: 0, errors: [],
                    first: null, firstTimestampNs: null, lastTimestampNs: 0 };
    result.channels[c.topic] = entry;
    let reader = null;
    try {
      reader = new MessageReader(parse(c.schema, { ros2: true }));
    } catch (e) {
      entry.errors.push(`schema: ${e.message}`);
    }
    bySubscription.set(client.subscribe(c.id), { entry, reader });
  }
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const s = bySubscription.get(subscriptionId);
  if (!s) return;
  s.entry.count += 1;
  if (s.entry.firstTimestampNs === null) s.entry.firstTimestampNs = Number(timestamp);
  s.entry.lastTimestampNs = Number(timestamp);
  if (!s.reader) return;
  try {
    const m = s.reader.readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
    s.entry.decoded += 1;
    if (s.entry.first === null) s.entry.first = plain(m);
  } catch (e) {
    if (s.entry.errors.length < 5) s.entry.errors.push(e.message);
  }
});

const finish = async () => {
  client.close();
  await writeFile(out, JSON.stringify(result, null, 1));
  process.exit(0);
};
if (mode === "--until-close") client.on("close", finish);
setTimeout(finish, Number(seconds) * 1000);
