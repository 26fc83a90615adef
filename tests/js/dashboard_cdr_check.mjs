// The dashboard's own decoder (host/live/www/ros2cdr.mjs) against the reference decoder we did
// not write (@foxglove/rosmsg2-serialization, with @foxglove/rosmsg's parse of the schema), on
// the messages a running server sends: connects to URL with @foxglove/ws-protocol's
// FoxgloveClient, subscribes to every channel, decodes each message both ways and compares the
// results field by field (typed arrays of the same type, 64-bit integers as BigInt, NaN equal
// to NaN). Each channel's first message is also cut short at many lengths: the dashboard's decoder
// must refuse each with its DecodeError, never another exception.
// After SECONDS it writes to OUT:
//   {"channels": {topic: {schemaName, count, compared, mismatches: [..], truncations,
//    truncationErrors: [..], schemaError}}, "error": null | text}
// usage: node dashboard_cdr_check.mjs URL SECONDS OUT
import wsProtocol from "@foxglove/ws-protocol";
import { parse } from "@foxglove/rosmsg";
import { MessageReader } from "@foxglove/rosmsg2-serialization";
import { WebSocket } from "ws";
import { writeFile } from "node:fs/promises";
import net from "node:net";
import path from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";

const here = path.dirname(fileURLToPath(import.meta.url));
const { makeDecoder, DecodeError } = await import(
  pathToFileURL(path.join(here, "../../host/live/www/ros2cdr.mjs")).href
);

const [url, seconds, out] = process.argv.slice(2);
if (!url || !seconds || !out) {
  console.error("usage: node dashboard_cdr_check.mjs URL SECONDS OUT");
  process.exit(2);
}
const result = { channels: {}, error: null };

const show = (v) => (typeof v === "bigint" ? `${v}n` : JSON.stringify(v));
const sameNumber = (x, y) => x === y || (Number.isNaN(x) && Number.isNaN(y));

// The first place where a (the reference's) and b (ours) differ, or null: the same kinds
// (a typed array of the same type, BigInt for 64-bit integers), the same values (NaN equal to
// NaN), the same fields. The path is built only on the way out of a difference, so that an
// image's pixels are compared at the speed of a loop.
function difference(a, b) {
  if (ArrayBuffer.isView(a) || ArrayBuffer.isView(b)) {
    if (!ArrayBuffer.isView(a) || !ArrayBuffer.isView(b) || a.constructor !== b.constructor)
      return `: ${a?.constructor?.name} vs ${b?.constructor?.name}`;
    if (a.length !== b.length) return `: length ${a.length} vs ${b.length}`;
    for (let i = 0; i < a.length; ++i)
      if (!sameNumber(a[i], b[i])) return `[${i}]: ${show(a[i])} vs ${show(b[i])}`;
    return null;
  }
  if (typeof a !== typeof b) return `: ${typeof a} ${show(a)} vs ${typeof b} ${show(b)}`;
  if (typeof a === "number") return sameNumber(a, b) ? null : `: ${a} vs ${b}`;
  if (a === null || typeof a !== "object") return a === b ? null : `: ${show(a)} vs ${show(b)}`;
  if (Array.isArray(a) !== Array.isArray(b)) return ": an array vs not";
  if (Array.isArray(a)) {
    if (a.length !== b.length) return `: length ${a.length} vs ${b.length}`;
    for (let i = 0; i < a.length; ++i) {
      const d = difference(a[i], b[i]);
      if (d) return `[${i}]${d}`;
    }
    return null;
  }
  const ka = Object.keys(a).sort();
  const kb = Object.keys(b).sort();
  if (ka.join() !== kb.join()) return `: fields ${ka.join(",")} vs ${kb.join(",")}`;
  for (const k of ka) {
    const d = difference(a[k], b[k]);
    if (d) return `.${k}${d}`;
  }
  return null;
}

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

const { FoxgloveClient } = wsProtocol;
const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
const bySubscription = new Map();
client.on("error", (e) => {
  result.error = String(e?.message ?? e);
});
client.on("advertise", (channels) => {
  for (const c of channels) {
    const entry = { schemaName: c.schemaName, count: 0, compared: 0, mismatches: [], truncations: 0,
                    truncationErrors: [], schemaError: null };
    result.channels[c.topic] = entry;
    let reference = null;
    let ours = null;
    try {
      reference = new MessageReader(parse(c.schema, { ros2: true }));
      ours = makeDecoder(c.schemaName, c.schema);
    } catch (e) {
      entry.schemaError = e.message;
    }
    bySubscription.set(client.subscribe(c.id), { entry, reference, ours });
  }
});

// Cuts of the message at up to 48 lengths (every one for a short message), each of which must
// be refused with a DecodeError.
function checkTruncations(s, bytes) {
  const n = bytes.byteLength;
  const lengths = new Set();
  for (let k = 0; k < Math.min(n, 24); ++k) lengths.add(k);
  for (let k = 1; k <= 24; ++k) lengths.add(Math.floor((n * k) / 25));
  for (const length of lengths) {
    if (length >= n) continue;
    s.entry.truncations += 1;
    try {
      s.ours(bytes.subarray(0, length));
      // A cut that leaves a whole message is possible only at the very end (trailing padding).
      if (n - length > 3 && s.entry.truncationErrors.length < 5)
        s.entry.truncationErrors.push(`${length} of ${n} bytes decoded without an error`);
    } catch (e) {
      if (!(e instanceof DecodeError) && s.entry.truncationErrors.length < 5)
        s.entry.truncationErrors.push(`${length} of ${n} bytes: ${e.constructor.name}: ${e.message}`);
    }
  }
}

client.on("message", ({ subscriptionId, data }) => {
  const s = bySubscription.get(subscriptionId);
  if (!s) return;
  s.entry.count += 1;
  if (!s.reference || !s.ours) return;
  const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  let expected;
  let actual;
  try {
    expected = s.reference.readMessage(bytes);
  } catch (e) {
    s.entry.mismatches.push(`the reference cannot decode it: ${e.message}`);
    return;
  }
  try {
    actual = s.ours(bytes);
  } catch (e) {
    if (s.entry.mismatches.length < 5) s.entry.mismatches.push(`ours: ${e.message}`);
    return;
  }
  const d = difference(expected, actual);
  if (d) {
    if (s.entry.mismatches.length < 5) s.entry.mismatches.push(d);
    return;
  }
  s.entry.compared += 1;
  if (s.entry.compared === 1) checkTruncations(s, bytes);
});

setTimeout(async () => {
  client.close();
  await writeFile(out, JSON.stringify(result, null, 1));
  process.exit(0);
}, Number(seconds) * 1000);
