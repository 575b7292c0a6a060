#!/usr/bin/env node
// Checks that the ROS 2 interface package the build wrote (firefleet_msgs: msg/*.msg, generated
// from idl/ by ros2/idl_to_ros2msg.py) agrees with idl/: one .msg per IDL struct, listed in the
// package's CMakeLists.txt, each with the IDL struct's fields in order, of the same types, array
// kinds and bounds (string and sequence bounds), parsed with Foxglove's parsers of both languages
// (@foxglove/rosmsg, @foxglove/omgidl-parser). Prints one line per type; exits 1 with one line on
// stderr at the first disagreement. Usage: check_msgs.js PACKAGE_DIR IDL_DIR
"use strict";
const fs = require("fs");
const path = require("path");
const { parse: parseRosMsg } = require("@foxglove/rosmsg");
const { parseIDL } = require("@foxglove/omgidl-parser");

function fail(message) {
  process.stderr.write(`check_msgs: ${message}\n`);
  process.exit(1);
}

const [pkg, idlDir] = process.argv.slice(2);
if (!pkg || !idlDir) fail("usage: check_msgs.js PACKAGE_DIR IDL_DIR");

// Every IDL struct: short name -> fields.
const idl = new Map();
for (const f of fs.readdirSync(idlDir).filter((n) => n.endsWith(".idl")).sort()) {
  for (const d of parseIDL(fs.readFileSync(path.join(idlDir, f), "utf8"))) {
    if (d.aggregatedKind === "struct") idl.set(d.name.split("::").pop(), d.definitions);
  }
}
const shortName = (t) => t.split(/::|\//).pop();
// What the bytes depend on: name, element type, array or not, array and string bounds.
const shape = (f) => JSON.stringify([f.name, f.isComplex ? shortName(f.type) : f.type, !!f.isArray,
  f.arrayUpperBound ?? f.arrayLength ?? null, f.upperBound ?? null]);

const msgDir = path.join(pkg, "msg");
const msgs = fs.readdirSync(msgDir).filter((n) => n.endsWith(".msg")).map((n) => n.slice(0, -4)).sort();
const idlNames = [...idl.keys()].sort();
if (JSON.stringify(msgs) !== JSON.stringify(idlNames)) fail(`msg/ has ${msgs}, idl/ defines ${idlNames}`);
const listed = [...fs.readFileSync(path.join(pkg, "CMakeLists.txt"), "utf8").matchAll(/msg\/(\w+)\.msg/g)]
  .map((m) => m[1]).sort();
if (JSON.stringify(listed) !== JSON.stringify(idlNames)) fail(`CMakeLists.txt lists ${listed}, idl/ defines ${idlNames}`);
for (const name of msgs) {
  // A .msg file names its nested types only: append the files of those (and of theirs) after
  // it, as a ros2msg schema does.
  const read = (n) => fs.readFileSync(path.join(msgDir, `${n}.msg`), "utf8");
  let text = read(name);
  const added = new Set([name]);
  for (let grew = true; grew;) {
    grew = false;
    for (const other of msgs) {
      if (!added.has(other) && new RegExp(`^(firefleet_msgs/)?${other}\\b`, "m").test(text)) {
        text += `${"=".repeat(80)}\nMSG: firefleet_msgs/${other}\n${read(other)}`;
        added.add(other);
        grew = true;
      }
    }
  }
  let fields;
  try {
    fields = parseRosMsg(text, { ros2: true })[0].definitions.filter((f) => !f.isConstant);
  } catch (e) {
    fail(`${name}.msg does not parse: ${e.message}`);
  }
  const ours = fields.map(shape);
  const theirs = idl.get(name).filter((f) => !f.isConstant).map(shape);
  if (JSON.stringify(ours) !== JSON.stringify(theirs)) fail(`${name}: .msg ${ours} != IDL ${theirs}`);
  process.stdout.write(`${name}: ${ours.length} fields agree\n`);
}
