// Bad and slow clients of the live server, for tests/host/live, with the `ws` package:
//   node live_abuse.mjs garbage URL OUT  — on one connection: text that is not JSON, an unknown
//     op, a subscription that is not {id, channelId}, a binary frame; then a 200 kB frame.
//     Writes {"statuses": [...], "closeCode": N} (the server closes on the large frame).
//   node live_abuse.mjs stall URL SECONDS — subscribes to every channel, then reads nothing
//     (the socket paused) for SECONDS and exits.
import { WebSocket } from "ws";
import { writeFile } from "node:fs/promises";

const [mode, url, arg] = process.argv.slice(2);
const ws = new WebSocket(url, ["foxglove.websocket.v1"]);

if (mode === "garbage") {
  const statuses = [];
  let sent = false;
  ws.on("message", (data, isBinary) => {
    if (isBinary) return;
    const m = JSON.parse(data.toString());
    if (m.op === "status") statuses.push(m);
    if (m.op === "serverInfo" && !sent) {
      sent = true;
      ws.send("this is not JSON");
      ws.send(JSON.stringify({ op: "fly" }));
      ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: "x" }] }));
      ws.send(Buffer.from([1, 2, 3, 4]));
      ws.send(JSON.stringify({ op: "unsubscribe", subscriptionIds: [77] }));
    }
    if (statuses.length === 5) ws.send("x".repeat(200 * 1024));
  });
  ws.on("close", async (code) => {
    await writeFile(arg, JSON.stringify({ statuses, closeCode: code }, null, 1));
    process.exit(0);
  });
  setTimeout(async () => {
    await writeFile(arg, JSON.stringify({ statuses, closeCode: null }, null, 1));
    process.exit(0);
  }, 10000);
} else if (mode === "stall") {
  let next = 1;
  ws.on("message", (data, isBinary) => {
    if (isBinary) return;
    const m = JSON.parse(data.toString());
    if (m.op !== "advertise") return;
    const subscriptions = m.channels.map((c) => ({ id: next++, channelId: c.id }));
    ws.send(JSON.stringify({ op: "subscribe", subscriptions }), () => ws._socket.pause());
  });
  setTimeout(() => process.exit(0), Number(arg) * 1000);
} else {
  console.error("usage: node live_abuse.mjs garbage URL OUT | stall URL SECONDS");
  process.exit(2);
}
