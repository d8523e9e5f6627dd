// A Foxglove viewer under node: Foxglove's own client library (@foxglove/ws-protocol's
// FoxgloveClient, over the `ws` package) connects to a `vbs-bridge ... --live` server as the app
// does, subscribes to every /vbs/* channel it advertises, and prints what it received.
//
// The app asks for the subprotocol `foxglove.websocket.v1`; the SDK's server (foxglove 0.30)
// accepts only `foxglove.sdk.v1`: this client offers both, as the measurement found them
// to talk.
//
// Usage: node live_client.mjs ws://HOST:PORT collect
//          prints, when the server closes the connection, one JSON object:
//          {"channels": {topic: {"schemaName", "encoding", "schema"}},
//           "messages": [[topic, log_time_ns, received_at_ns, json_text], ...]}
//        node live_client.mjs ws://HOST:PORT stall SECONDS
//          subscribes to everything, reads for 1.5 s, then stops reading (its socket
//          paused: the server's sends back up) for SECONDS, then vanishes without a close.
import wsProtocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;

const [url, mode = "collect", stallS = "5"] = process.argv.slice(2);
if (!url) {
  console.error("usage: node live_client.mjs ws://HOST:PORT [collect|stall SECONDS]");
  process.exit(2);
}
const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL, "foxglove.sdk.v1"]);
const client = new FoxgloveClient({ ws });
const channels = {};
const topicOf = new Map();
const messages = [];
const decoder = new TextDecoder();
const nowNs = () => BigInt(Date.now()) * 1000000n + BigInt(Math.floor((performance.now() % 1) * 1e6));

client.on("advertise", (chs) => {
  for (const ch of chs) {
    if (!ch.topic.startsWith("/vbs/")) continue;
    channels[ch.topic] = { schemaName: ch.schemaName, encoding: ch.encoding, schema: ch.schema };
    const sub = client.subscribe(ch.id);
    topicOf.set(sub, ch.topic);
  }
});
client.on("message", (m) => {
  const topic = topicOf.get(m.subscriptionId);
  const text = decoder.decode(new Uint8Array(m.data.buffer, m.data.byteOffset, m.data.byteLength));
  messages.push([topic, m.timestamp.toString(), nowNs().toString(), text]);
});
client.on("error", (e) => console.error(`live_client: ${e?.message ?? e}`));

if (mode === "stall") {
  setTimeout(() => {
    ws._socket.pause();
    console.error(`live_client: stalled after ${messages.length} messages`);
    setTimeout(() => {
      ws._socket.destroy();
      console.log(JSON.stringify({ stalled_after: messages.length }));
      process.exit(0);
    }, Number(stallS) * 1000);
  }, 1500);
} else {
  client.on("close", () => {
    process.stdout.write(JSON.stringify({ channels, messages }) + "\n", () => process.exit(0));
  });
}
