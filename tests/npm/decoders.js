// Decoders of firefleet's channels (MCAP channels and Foxglove WebSocket advertisements), made
// with the libraries Foxglove's viewers use, shared by check_mcap.js and check_bridge.js:
// - schema "ros2msg", messages "cdr": @foxglove/rosmsg parses the .msg text and
//   @foxglove/rosmsg2-serialization decodes (Foxglove Studio 1.x and Lichtblick do the same);
//   with the IDL files at hand every message is decoded a second time with
//   @foxglove/omgidl-serialization from the IDL type, and the two must agree field for field;
// - schema "omgidl", messages "cdr": @foxglove/omgidl-parser + omgidl-serialization;
// - schema "jsonschema", messages "json": the schema must equal the one @foxglove/schemas
//   publishes under that name (descriptions aside), every message must parse and conform to it;
//   base64 fields come back as bytes, as viewers turn them.
// Every failure throws an Error naming the channel.
"use strict";
const fs = require("fs");
const path = require("path");
const { parse: parseRosMsg } = require("@foxglove/rosmsg");
const { MessageReader: Ros2Reader } = require("@foxglove/rosmsg2-serialization");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader: IdlReader } = require("@foxglove/omgidl-serialization");
const publishedJsonSchemas = require("@foxglove/schemas/jsonschema");

// BigInt -> Number (exact below 2^53, which every firefleet value is) and typed arrays -> arrays.
function plain(value) {
  return JSON.parse(
    JSON.stringify(value, (_k, v) => {
      if (typeof v === "bigint") return Number(v);
      if (ArrayBuffer.isView(v)) return Array.from(v);
      return v;
    }),
  );
}

// JSON text with sorted keys and no descriptions: two schemas that say the same compare equal.
function canonical(value) {
  const walk = (v) => {
    if (Array.isArray(v)) return v.map(walk);
    if (v && typeof v === "object") {
      const out = {};
      for (const k of Object.keys(v).sort()) if (k !== "description" && k !== "$comment") out[k] = walk(v[k]);
      return out;
    }
    return v;
  };
  return JSON.stringify(walk(value));
}

// The IDL types of a directory of .idl files: full name -> the parsed definitions of its file.
function loadIdl(dir) {
  const types = new Map();
  for (const f of fs.readdirSync(dir).filter((n) => n.endsWith(".idl")).sort()) {
    const defs = parseIDL(fs.readFileSync(path.join(dir, f), "utf8"));
    for (const d of defs) if (d.aggregatedKind === "struct") types.set(d.name, defs);
  }
  return types;
}

// Checks `value` against JSON Schema `schema` (the subset Foxglove's schemas use); returns the
// value with base64 strings turned into bytes.
function conform(value, schema, where) {
  const bad = (what) => {
    throw new Error(`${where}: ${what}`);
  };
  if (schema.oneOf) {
    if (!schema.oneOf.some((s) => s.const === value)) bad(`${JSON.stringify(value)} is none of ${schema.title}`);
    return value;
  }
  switch (schema.type) {
    case "object": {
      if (value === null || typeof value !== "object" || Array.isArray(value)) bad("not an object");
      for (const k of schema.required ?? []) if (!(k in value)) bad(`lacks ${k}`);
      const out = {};
      for (const [k, v] of Object.entries(value)) {
        if (!(k in schema.properties)) bad(`has ${k}, which ${schema.title} does not`);
        out[k] = conform(v, schema.properties[k], `${where}.${k}`);
      }
      return out;
    }
    case "array":
      if (!Array.isArray(value)) bad("not an array");
      return value.map((v, i) => conform(v, schema.items, `${where}[${i}]`));
    case "integer":
      if (!Number.isInteger(value)) bad(`${value} is not an integer`);
      if (schema.minimum !== undefined && value < schema.minimum) bad(`${value} < ${schema.minimum}`);
      if (schema.maximum !== undefined && value > schema.maximum) bad(`${value} > ${schema.maximum}`);
      return value;
    case "number":
      if (typeof value !== "number" || !Number.isFinite(value)) bad(`${value} is not a number`);
      return value;
    case "boolean":
      if (typeof value !== "boolean") bad(`${value} is not a boolean`);
      return value;
    case "string":
      if (typeof value !== "string") bad("not a string");
      if (schema.contentEncoding === "base64") {
        if (value.length % 4 !== 0 || !/^[A-Za-z0-9+/]*={0,2}$/.test(value)) bad("not base64");
        return new Uint8Array(Buffer.from(value, "base64"));
      }
      return value;
    default:
      return bad(`schema type ${schema.type} not handled`);
  }
}

// A decoder for one channel: {topic, encoding, schemaName, schemaEncoding, schema (text),
// ddsType}; `idlTypes` from loadIdl() or null. Returns (bytes) => value; value has the
// IDL field names. Throws when the channel's schema is not one a viewer decodes.
function channelDecoder(ch, idlTypes) {
  const where = `channel ${ch.topic}`;
  const fail = (what) => {
    throw new Error(`${where}: ${what}`);
  };
  if (ch.schemaEncoding === "ros2msg") {
    if (ch.encoding !== "cdr") fail(`ros2msg schema with ${ch.encoding} messages`);
    if (!/^firefleet_msgs\/msg\/\w+$/.test(ch.schemaName)) fail(`schema name ${ch.schemaName}`);
    let ros2;
    try {
      ros2 = new Ros2Reader(parseRosMsg(ch.schema, { ros2: true }));
    } catch (e) {
      fail(`ros2msg schema ${ch.schemaName} does not parse: ${e.message}`);
    }
    let idl = null;
    if (idlTypes) {
      const defs = idlTypes.get(ch.ddsType);
      if (!defs) fail(`no IDL type ${ch.ddsType}`);
      idl = new IdlReader(ch.ddsType, defs);
    }
    return (bytes) => {
      const value = ros2.readMessage(bytes);
      if (idl) {
        const a = JSON.stringify(plain(value));
        const b = JSON.stringify(plain(idl.readMessage(bytes)));
        if (a !== b) fail(`ros2msg and OMG IDL readers differ:\n ros2msg ${a}\n omgidl  ${b}`);
      }
      return value;
    };
  }
  if (ch.schemaEncoding === "omgidl") {
    if (ch.encoding !== "cdr") fail(`omgidl schema with ${ch.encoding} messages`);
    let reader;
    try {
      reader = new IdlReader(ch.schemaName, parseIDL(ch.schema));
    } catch (e) {
      fail(`schema ${ch.schemaName} does not parse: ${e.message}`);
    }
    return (bytes) => reader.readMessage(bytes);
  }
  if (ch.schemaEncoding === "jsonschema") {
    if (ch.encoding !== "json") fail(`jsonschema schema with ${ch.encoding} messages`);
    const name = ch.schemaName.replace(/^foxglove\./, "");
    const published = publishedJsonSchemas[name];
    if (!ch.schemaName.startsWith("foxglove.") || !published) fail(`${ch.schemaName} is no Foxglove schema`);
    let ours;
    try {
      ours = JSON.parse(ch.schema);
    } catch (e) {
      fail(`schema is not JSON: ${e.message}`);
    }
    if (canonical(ours) !== canonical(published)) {
      fail(`${ch.schemaName} differs from @foxglove/schemas:\n ours   ${canonical(ours)}\n theirs ${canonical(published)}`);
    }
    return (bytes) => conform(JSON.parse(new TextDecoder().decode(bytes)), ours, ch.schemaName);
  }
  return fail(`schema encoding ${ch.schemaEncoding} is not one Foxglove-compatible viewers read`);
}

module.exports = { channelDecoder, loadIdl, plain };
