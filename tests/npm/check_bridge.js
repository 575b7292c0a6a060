#!/usr/bin/env node
// Connects to a firefleet bridge with Foxglove's own client (@foxglove/ws-protocol over the ws
// package), subscribes to every advertised channel, decodes every message it receives as a viewer
// decodes it with the channel's advertised schema (decoders.js: ros2msg over CDR, and again with
// the OMG IDL reader of IDL_DIR's types, field for field; JSON against Foxglove's JSON Schemas),
// and prints one JSON report. It also sends the server a malformed request and a subscription to
// a channel that does not exist, and reports the status messages that come back.
// Usage: check_bridge.js ws://HOST:PORT SECONDS [IDL_DIR]
"use strict";
const WebSocket = require("ws");
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { channelDecoder, loadIdl } = require("./decoders.js");

function fail(message) {
  process.stderr.write(`check_bridge: ${message}\n`);
  process.exit(1);
}

const [url, secondsText, idlDir] = process.argv.slice(2);
if (!url || !secondsText) fail("usage: check_bridge.js ws://HOST:PORT SECONDS [IDL_DIR]");
const seconds = Number(secondsText);
const idlTypes = idlDir ? loadIdl(idlDir) : null;

const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const report = { server: null, subprotocol: null, channels: {}, encodings: {}, statuses: [], messages: 0, last: {} };
const bySubscription = new Map();

client.on("error", (e) => fail(`connection: ${e.message ?? e}`));
client.on("open", () => { report.subprotocol = ws.protocol; });
client.on("serverInfo", (info) => { report.server = info.name; });
client.on("status", (s) => report.statuses.push({ level: s.level, message: s.message }));
client.on("advertise", (channels) => {
  for (const c of channels) {
    let reader;
    try {
      // A ros2msg channel's IDL type: firefleet_msgs/msg/X is firefleet::msg::X.
      const ddsType = c.schemaName.replace(/^firefleet_msgs\/msg\//, "firefleet::msg::");
      const decode = channelDecoder({ ...c, ddsType }, idlTypes);
      reader = { readMessage: decode };
    } catch (e) {
      fail(e.message);
    }
    const kind = `${c.encoding}/${c.schemaEncoding}`;
    report.encodings[kind] = (report.encodings[kind] ?? 0) + 1;
    report.channels[c.topic] = { schema: c.schemaName, messages: 0 };
    bySubscription.set(client.subscribe(c.id), { topic: c.topic, reader });
  }
  // Untrusted input the server must refuse without harm.
  ws.send("this is not JSON");
  ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 999999, channelId: 424242 }] }));
  ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: -1, channelId: 0 }] }));
  ws.send(new Uint8Array([1, 2, 3, 4]));
});
client.on("message", ({ subscriptionId, data }) => {
  const sub = bySubscription.get(subscriptionId);
  if (!sub) fail(`message for unknown subscription ${subscriptionId}`);
  let value;
  try {
    value = sub.reader.readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
  } catch (e) {
    fail(`a message on ${sub.topic} does not decode: ${e.message.split("\n").join(" ")}`);
  }
  report.channels[sub.topic].messages++;
  report.messages++;
  report.last[sub.topic] = value;
});

setTimeout(() => {
  const plain = (v) => JSON.parse(JSON.stringify(v, (_k, x) =>
    typeof x === "bigint" ? Number(x) : ArrayBuffer.isView(x) ? x.length : x));
  report.last = plain(report.last);
  if (report.last["firefleet/foxglove/scene"]) {
    report.scene_ids = report.last["firefleet/foxglove/scene"].entities.map((e) => e.id);
  }
  process.stdout.write(JSON.stringify(report, null, 1) + "\n");
  client.close();
  process.exit(0);
}, seconds * 1000);
