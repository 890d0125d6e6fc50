// Foxglove's own protocol client (@foxglove/ws-protocol, from npm) against
// the station's bridge (issue #13): it must receive serverInfo and
// advertise, subscribe to TOPIC and decode SAMPLES messages with the schema
// the bridge advertised (protobufjs reading the FileDescriptorSet).
//
// usage: node foxglove_client.mjs ws://127.0.0.1:8765 rt/holdfast/vehicle_state_telemetry [SAMPLES] [TIMEOUT_S]
// Prints one JSON object; exit 0 when SAMPLES were decoded, 1 otherwise.
import wsProtocol from "@foxglove/ws-protocol";
import protobuf from "protobufjs";
import descriptor from "protobufjs/ext/descriptor/index.js";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;

const [url, topic, samplesArg, timeoutArg] = process.argv.slice(2);
const wanted = Number(samplesArg || 5);
const timeout_s = Number(timeoutArg || 20);
const out = { url, topic, server_info: null, subprotocol: null, channels: [], schema_name: null, samples: [], errors: [] };

function finish(code) {
  console.log(JSON.stringify(out));
  process.exit(code);
}
setTimeout(() => { out.errors.push("timeout after " + timeout_s + " s"); finish(1); }, timeout_s * 1000);

const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
ws.on("upgrade", (res) => { out.subprotocol = res.headers["sec-websocket-protocol"] || null; });
const client = new FoxgloveClient({ ws });
let type = null, subscription = null;
client.on("error", (e) => out.errors.push(String(e && e.message ? e.message : e)));
client.on("serverInfo", (info) => { out.server_info = info; });
client.on("advertise", (channels) => {
  for (const c of channels) out.channels.push({ id: c.id, topic: c.topic, encoding: c.encoding, schemaName: c.schemaName });
  const ch = channels.find((c) => c.topic === topic);
  if (!ch || subscription !== null) return;
  if (ch.encoding !== "protobuf") {
    out.errors.push("channel " + topic + " has encoding " + ch.encoding);
    finish(1);
  }
  const set = descriptor.FileDescriptorSet.decode(Buffer.from(ch.schema, "base64"));
  const root = protobuf.Root.fromDescriptor(set);
  type = root.lookupType(ch.schemaName);
  out.schema_name = ch.schemaName;
  subscription = client.subscribe(ch.id);
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  if (subscriptionId !== subscription || !type) return;
  const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  const m = type.toObject(type.decode(bytes), { longs: Number, defaults: true });
  out.samples.push({ receive_ns: Number(timestamp), message: m });
  if (out.samples.length >= wanted) {
    client.close();
    finish(0);
  }
});
client.on("close", () => { if (out.samples.length < wanted) { out.errors.push("closed by the server"); finish(1); } });
