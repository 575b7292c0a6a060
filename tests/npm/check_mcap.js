#!/usr/bin/env node
// Reads a firefleet MCAP recording with Foxglove's own libraries and prints one JSON report:
// @mcap/core's streaming reader reads every record in order (every message after its channel),
// its indexed reader reads the summary (chunk indexes, statistics) and every message again
// through it; every channel is decoded as a viewer decodes it (decoders.js): the DDS topics'
// CDR with their ros2msg schema by @foxglove/rosmsg2-serialization and, given --idl DIR, again
// with the OMG IDL reader, field for field equal (or with their omgidl schema), the Foxglove
// channels' JSON against JSON Schemas equal to those of @foxglove/schemas. Exits 1 with one line
// on stderr when any of that fails. Usage: check_mcap.js FILE [--idl DIR] [--partial]
// (--partial: a killed recorder's file, no summary expected; reads up to its last complete
// record).
"use strict";
const fs = require("fs");
const { McapStreamReader, McapIndexedReader } = require("@mcap/core");
const fzstd = require("fzstd");
const lz4 = require("lz4js");
const { channelDecoder, loadIdl, plain } = require("./decoders.js");

const decompressHandlers = {
  zstd: (buffer, size) => fzstd.decompress(buffer, new Uint8Array(Number(size))),
  lz4: (buffer) => Uint8Array.from(lz4.decompress(buffer)),
};

function fail(message) {
  process.stderr.write(`check_mcap: ${message}\n`);
  process.exit(1);
}

async function main() {
  const args = process.argv.slice(2);
  const partial = args.includes("--partial");
  const idlAt = args.indexOf("--idl");
  const idlDir = idlAt >= 0 ? args[idlAt + 1] : null;
  const path = args.find((a, i) => !a.startsWith("--") && (idlAt < 0 || i !== idlAt + 1));
  if (!path || (idlAt >= 0 && !idlDir)) fail("usage: check_mcap.js FILE [--idl DIR] [--partial]");
  const idlTypes = idlDir ? loadIdl(idlDir) : null;
  const bytes = new Uint8Array(fs.readFileSync(path));

  // 1. Every record, in order.
  const stream = new McapStreamReader({ includeChunks: true, decompressHandlers, validateCrcs: true });
  stream.append(bytes);
  const counts = {};
  const schemas = new Map();
  const channels = new Map();
  const messages = [];
  let record;
  let first = true;
  let footer = false;
  const chunkCompressions = [];
  try {
    while ((record = stream.nextRecord()) !== undefined) {
      if (first && record.type !== "Header") fail(`first record is ${record.type}, not Header`);
      first = false;
      counts[record.type] = (counts[record.type] ?? 0) + 1;
      if (record.type === "Schema") schemas.set(record.id, record);
      if (record.type === "Channel") channels.set(record.id, record);
      if (record.type === "Message") messages.push(record);
      if (record.type === "Footer") footer = true;
      if (record.type === "Chunk") chunkCompressions.push(record.compression);
    }
  } catch (e) {
    fail(`streaming reader: ${e.message}`);
  }
  if (!partial && !stream.done()) fail("streaming reader did not reach the end of the file");
  if (!partial && !footer) fail("no Footer");

  // 2. The summary: indexes and statistics, and every message again through the index.
  let summary = null;
  if (!partial) {
    const readable = {
      size: async () => BigInt(bytes.length),
      read: async (offset, size) => bytes.subarray(Number(offset), Number(offset + size)),
    };
    let indexed;
    try {
      indexed = await McapIndexedReader.Initialize({ readable, decompressHandlers });
    } catch (e) {
      fail(`indexed reader: ${e.message}`);
    }
    let indexedMessages = 0;
    for await (const _m of indexed.readMessages({ validateCrcs: true })) indexedMessages++;
    const st = indexed.statistics;
    if (!st) fail("the summary has no Statistics record");
    if (Number(st.messageCount) !== messages.length) {
      fail(`Statistics say ${st.messageCount} messages, the file has ${messages.length}`);
    }
    if (indexedMessages !== messages.length) {
      fail(`the index reaches ${indexedMessages} messages, the file has ${messages.length}`);
    }
    if (indexed.chunkIndexes.length !== (counts.Chunk ?? 0)) {
      fail(`${indexed.chunkIndexes.length} chunk indexes for ${counts.Chunk ?? 0} chunks`);
    }
    summary = {
      chunk_indexes: indexed.chunkIndexes.length,
      statistics_messages: Number(st.messageCount),
      statistics_channels: st.channelCount,
      indexed_messages: indexedMessages,
      summary_channels: indexed.channelsById.size,
      summary_schemas: indexed.schemasById.size,
      metadata_indexes: indexed.metadataIndexes.length,
      data_section_crc: indexed.dataSectionCrc ?? 0,
    };
  }

  // 3. Every channel decoded as a viewer decodes it.
  const readers = new Map();
  const report = { file: path, records: counts, summary, channels: {}, encodings: {} };
  for (const [id, ch] of channels) {
    const schema = schemas.get(ch.schemaId);
    if (!schema) fail(`channel ${ch.topic} has no schema`);
    try {
      readers.set(id, channelDecoder({
        topic: ch.topic, encoding: ch.messageEncoding, schemaName: schema.name,
        schemaEncoding: schema.encoding, schema: new TextDecoder().decode(schema.data),
        ddsType: ch.metadata.get("dds_type"),
      }, idlTypes));
    } catch (e) {
      fail(e.message);
    }
    const kind = `${ch.messageEncoding}/${schema.encoding}`;
    report.encodings[kind] = (report.encodings[kind] ?? 0) + 1;
    report.channels[ch.topic] = { schema: schema.name, schema_encoding: schema.encoding, messages: 0 };
  }
  report.compared_with_idl = idlTypes !== null;
  const last = {};
  const results = [];
  const sceneIds = new Set();
  let lastGrid = null;
  for (const m of messages) {
    const ch = channels.get(m.channelId);
    let value;
    try {
      value = readers.get(m.channelId)(m.data);
    } catch (e) {
      fail(`message ${m.sequence} on ${ch.topic} does not decode: ${e.message.split("\n").join(" ")}`);
    }
    report.channels[ch.topic].messages++;
    last[ch.topic] = value;
    if (ch.topic.endsWith("result")) results.push(plain(value));
    if (ch.topic === "firefleet/foxglove/forest") lastGrid = value;
    if (ch.topic === "firefleet/foxglove/scene") for (const e of value.entities) sceneIds.add(e.id);
  }
  report.messages = messages.length;
  report.results = results;
  report.last = {};
  for (const [topic, value] of Object.entries(last)) {
    if (!topic.startsWith("firefleet/foxglove/")) report.last[topic] = plain(value);
  }
  if (lastGrid) {
    // The grid's "state" bytes, counted, and its size.
    const stride = lastGrid.cell_stride;
    const state = lastGrid.fields.find((f) => f.name === "state");
    const counts3 = [0, 0, 0];
    for (let i = state.offset; i < lastGrid.data.length; i += stride) counts3[lastGrid.data[i]]++;
    report.last_grid = {
      columns: lastGrid.column_count,
      rows: lastGrid.data.length / lastGrid.row_stride,
      frame_id: lastGrid.frame_id,
      fields: lastGrid.fields.map((f) => f.name),
      healthy: counts3[0],
      on_fire: counts3[1],
      burnt: counts3[2],
    };
  }
  report.scene_entities = Array.from(sceneIds).sort();
  report.compression = Array.from(new Set(chunkCompressions)).sort();
  process.stdout.write(JSON.stringify(report, null, 1) + "\n");
}

main().catch((e) => fail(e.stack ?? String(e)));
