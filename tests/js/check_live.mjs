// Connects to `singular run --live` with Foxglove's WebSocket client, subscribes to /joint_states
// and /tf, collects what arrives until the server closes at the end of the run, and checks it
// against the MCAP file the same run wrote (run by crates/singular/tests/live_view.rs).
//
// usage: node check_live.mjs WS_URL RUN.mcap [CONNECT_TIMEOUT_S]
//
// For each topic, the messages received must be, byte for byte and in order, the last messages
// of that topic in the file, and at least a quarter of them (the client connects after the run
// has started); the channels' schemas must be the file's. Loopback only. Prints ALL CHECKS PASSED,
// or exits 1 at the first failed check.
import { readFile } from "node:fs/promises";
import wsProtocol from "@foxglove/ws-protocol";
import { McapIndexedReader } from "@mcap/core";
import { loadDecompressHandlers } from "@mcap/support";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol; // a CommonJS package
const [url, mcapPath, timeoutArg] = process.argv.slice(2);
const TOPICS = ["/joint_states", "/tf"];

function check(cond, what) {
  if (!cond) {
    console.log(`CHECK FAILED: ${what}`);
    process.exit(1);
  }
  console.log(`ok: ${what}`);
}
check(/^ws:\/\/(127\.0\.0\.1|localhost|\[::1\]):\d+\/?$/.test(url), `${url} is a loopback address`);

// Connect, retrying while the server starts. The handlers go on before the socket opens: the
// server advertises its channels in the same burst as the handshake.
const deadline = Date.now() + 1000 * Number(timeoutArg ?? 30);
const channels = new Map(); // channel id -> channel
const subscriptions = new Map(); // subscription id -> topic
const received = Object.fromEntries(TOPICS.map((t) => [t, []]));
let firstT = null;
let ws;
for (;;) {
  // The foxglove crate's server speaks the protocol under the name `foxglove.sdk.v1` (inline
  // schemas, the wire format of the client's `foxglove.websocket.v1`).
  ws = new WebSocket(url, ["foxglove.sdk.v1", FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  client.on("advertise", (list) => {
    for (const ch of list) {
      channels.set(ch.id, ch);
      if (TOPICS.includes(ch.topic)) subscriptions.set(client.subscribe(ch.id), ch.topic);
    }
  });
  client.on("message", ({ subscriptionId, data, timestamp }) => {
    firstT ??= [timestamp, Date.now()];
    const topic = subscriptions.get(subscriptionId);
    if (topic) received[topic].push(new Uint8Array(data.buffer, data.byteOffset, data.byteLength).slice());
  });
  const opened = await new Promise((resolve) => {
    client.on("open", () => resolve(true));
    ws.once("error", () => resolve(false));
  });
  if (opened) break;
  if (Date.now() > deadline) check(false, `connected to ${url} in time`);
  await new Promise((r) => setTimeout(r, 100));
}
const connectedAt = Date.now();
console.log(`ok: connected to ${url} (${ws.protocol})`);
await new Promise((resolve) => ws.once("close", resolve));
console.log(`first message: log time ${firstT?.[0]} ns, ${firstT ? firstT[1] - connectedAt : "-"} ms after connecting`);
console.log(`advertised: ${[...channels.values()].map((c) => `${c.topic} (${c.encoding}, ${c.schemaName})`).join(", ")}; received: ${TOPICS.map((t) => `${t} ${received[t].length}`).join(", ")}`);

// The file the run wrote.
const bytes = await readFile(mcapPath);
const reader = await McapIndexedReader.Initialize({
  readable: {
    size: async () => BigInt(bytes.byteLength),
    read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
  },
  decompressHandlers: await loadDecompressHandlers(),
});
const inFile = Object.fromEntries(TOPICS.map((t) => [t, []]));
for await (const m of reader.readMessages()) {
  const topic = reader.channelsById.get(m.channelId).topic;
  if (topic in inFile) inFile[topic].push(m.data);
}
const same = (a, b) => a.length === b.length && a.every((x, i) => x === b[i]);
for (const topic of TOPICS) {
  const fileCh = [...reader.channelsById.values()].find((c) => c.topic === topic);
  const schema = reader.schemasById.get(fileCh.schemaId);
  const live = [...channels.values()].find((c) => c.topic === topic);
  check(
    live && live.encoding === fileCh.messageEncoding && live.schemaName === schema.name,
    `${topic}: served with the file's encoding and schema (${fileCh.messageEncoding}, ${schema.name})`,
  );
  const got = received[topic];
  const all = inFile[topic];
  const start = all.length - got.length;
  check(got.length >= Math.max(50, all.length / 4), `${topic}: received ${got.length} of the file's ${all.length} messages (at least a quarter, and 50)`);
  check(start >= 0 && got.every((m, i) => same(m, all[start + i])), `${topic}: the messages received are the file's last ${got.length}, byte for byte, in order`);
}
console.log("ALL CHECKS PASSED");
