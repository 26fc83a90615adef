// A Foxglove WebSocket client we did not write (@foxglove/ws-protocol's FoxgloveClient over `ws`)
// for tests/bench/bench_live.cpp: subscribes to the channels whose topic is in TOPICS (comma-
// separated), decodes each message with @foxglove/rosmsg2-serialization, and takes, for each,
// the time from its header's stamp — the steady clock (CLOCK_MONOTONIC) when the frame was
// captured — to its decoding here (process.hrtime: the same clock). When the server closes the
// connection, or after SECONDS, it writes to OUT:
//   {"count": N, "median_ms", "p95_ms", "max_ms", "topics": {topic: count}, "error"}
// usage: node live_latency.mjs URL TOPICS SECONDS OUT
import wsProtocol from "@foxglove/ws-protocol";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import { WebSocket } from "ws";
import { writeFileSync } from "node:fs";

const [url, topicList, seconds, out] = process.argv.slice(2);
if (!url || !topicList || !seconds || !out) {
  console.error("usage: node live_latency.mjs URL TOPICS SECONDS OUT");
  process.exit(2);
}
const wanted = new Set(topicList.split(","));
const { FoxgloveClient } = wsProtocol;
const latencies = [];
const topics = {};
let error = null;
const bySubscription = new Map();

const finish = () => {
  const sorted = latencies.slice().sort((a, b) => a - b);
  const at = (q) => (sorted.length ? sorted[Math.min(sorted.length - 1, Math.floor(q * sorted.length))] : null);
  writeFileSync(out, JSON.stringify({ count: sorted.length, median_ms: at(0.5), p95_ms: at(0.95),
                                      max_ms: sorted.length ? sorted[sorted.length - 1] : null,
                                      topics, error }, null, 1));
  process.exit(0);
};

const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
client.on("error", (e) => { error = String(e?.message ?? e); });
client.on("close", finish);
client.on("advertise", (channels) => {
  for (const c of channels) {
    if (!wanted.has(c.topic)) continue;
    topics[c.topic] = 0;
    const reader = new MessageReader(parse(c.schema, { ros2: true }));
    bySubscription.set(client.subscribe(c.id), { topic: c.topic, reader });
  }
});
client.on("message", ({ subscriptionId, data }) => {
  const s = bySubscription.get(subscriptionId);
  if (!s) return;
  const m = s.reader.readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
  const now = process.hrtime.bigint();
  const stamp = BigInt(m.header.stamp.sec) * 1000000000n + BigInt(m.header.stamp.nanosec);
  latencies.push(Number(now - stamp) / 1e6);
  topics[s.topic] += 1;
});
setTimeout(finish, Number(seconds) * 1000);
