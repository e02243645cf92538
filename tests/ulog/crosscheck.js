// Cross-check of lyapcert's ULog reader against an independent one, the
// @foxglove/ulog package (npm): reads FILE.ulg with it and compares every
// field of every message with DUMP.json (`lyapcert topics --dump FILE.ulg`).
//   NODE_PATH=<node_modules> node crosscheck.js FILE.ulg DUMP.json
// Exit 0: they agree; 1: a difference (listed); 77: @foxglove/ulog missing.
//
// What @foxglove/ulog 2.3.2 does differently, and how the comparison
// accounts for it: it ends the data section at appended_offsets[0] (it does
// not read appended data), so only our messages of part 0 are compared and
// the appended ones are counted; it yields the data section sorted by
// timestamp, so messages are compared per kind (per msg_id for data) in
// order; it keeps the parameters of the definitions section only, a
// default ('Q') overriding the value; it keys multi-info by the full key; it
// reads the msg_id of a remove-logged ('R') message as one byte, not the
// specification's uint16 (the test files use msg_ids below 256).
"use strict";
const fs = require("fs");

let ULog, FileReader;
try {
  ({ ULog } = require("@foxglove/ulog"));
  ({ FileReader } = require("@foxglove/ulog/node"));
} catch (e) {
  console.log("SKIP: @foxglove/ulog is not installed (npm ci in the build tree's web/)");
  process.exit(77);
}

function norm(v) {
  if (typeof v === "bigint") return v.toString();
  if (typeof v === "number") {
    if (Number.isNaN(v)) return "NaN";
    if (v === Infinity) return "Infinity";
    if (v === -Infinity) return "-Infinity";
  }
  return v;
}

// Nested structs and arrays flattened the way lyapcert names series.
function flatten(value, prefix, out) {
  for (const [key, v] of Object.entries(value)) add(prefix + key, v, out);
  return out;
}
function add(name, v, out) {
  if (Array.isArray(v)) {
    v.forEach((e, i) => add(`${name}[${i}]`, e, out));
  } else if (v !== null && typeof v === "object") {
    flatten(v, name + ".", out);
  } else {
    out[name] = norm(v);
  }
}

function canonical(v) {
  if (Array.isArray(v)) return v.map(canonical);
  if (v !== null && typeof v === "object") {
    const out = {};
    for (const k of Object.keys(v).sort()) out[k] = canonical(v[k]);
    return out;
  }
  return norm(v);
}

const problems = [];
let compared = 0;
function expectEqual(what, ours, theirs) {
  compared++;
  const a = JSON.stringify(canonical(ours));
  const b = JSON.stringify(canonical(theirs));
  if (a !== b && problems.length < 30) problems.push(`${what}:\n    lyapcert:       ${a}\n    @foxglove/ulog: ${b}`);
}

async function main() {
  const [file, dumpFile] = process.argv.slice(2);
  const ours = JSON.parse(fs.readFileSync(dumpFile, "utf8"));
  const ulog = new ULog(new FileReader(file));
  await ulog.open();
  const h = ulog.header;

  expectEqual("version", ours.version, h.version);
  expectEqual("timestamp", ours.timestamp, h.timestamp);
  const flags = h.flagBits
    ? { compat: h.flagBits.compatibleFlags, incompat: h.flagBits.incompatibleFlags,
        appended_offsets: h.flagBits.appendedOffsets }
    : null;
  expectEqual("flag bits", ours.flag_bits, flags);
  const formats = {};
  for (const [name, def] of h.definitions) formats[name] = def.format;
  expectEqual("formats", ours.formats, formats);

  // Info: 'I' by name (the last wins), 'M' by full key (every value).
  const info = {};
  const params = {};
  for (const e of ours.info) {
    if (e.section !== "definitions") continue;
    if (e.type === "I") info[e.name] = e.value;
    if (e.type === "M") (info[e.key] = info[e.key] || []).push(e.value);
    if (e.type === "P" || e.type === "Q") params[e.name] = e.value;
  }
  expectEqual("info", info, Object.fromEntries(h.information));
  const theirParams = {};
  for (const [name, p] of h.parameters) theirParams[name] = p.value;
  expectEqual("parameters", params, theirParams);

  // Data section, per kind, in order.
  const mine = { data: {}, other: {} };
  const theirs = { data: {}, other: {} };
  let appended = 0;
  const push = (side, key, value) => (side[key] = side[key] || []).push(value);
  for (const m of ours.messages) {
    if (m.part !== 0) { appended++; continue; }
    if (m.type === "D") push(mine.data, m.msg_id, m.value);
    else if (m.type === "A") push(mine.other, "A", { msg_id: m.msg_id, multi_id: m.multi_id, name: m.name });
    else if (m.type === "R") push(mine.other, "R", m.msg_id);
    else if (m.type === "L") push(mine.other, "L", { level: m.level, timestamp: m.timestamp, message: m.message });
    else if (m.type === "C") push(mine.other, "C", { level: m.level, tag: m.tag, timestamp: m.timestamp, message: m.message });
    else if (m.type === "S") push(mine.other, "S", 1);
    else if (m.type === "O") push(mine.other, "O", m.duration);
  }
  for (const e of ours.info) {
    if (e.section === "data" && e.type === "P") push(mine.other, "P", { key: e.key });
  }
  for await (const m of ulog.readMessages()) {
    const type = String.fromCharCode(m.type);
    if (type === "D") push(theirs.data, m.msgId, flatten(m.value, "", {}));
    else if (type === "A") push(theirs.other, "A", { msg_id: m.msgId, multi_id: m.multiId, name: m.messageName });
    else if (type === "R") push(theirs.other, "R", m.msgId);
    else if (type === "L") push(theirs.other, "L", { level: m.logLevel, timestamp: m.timestamp, message: m.message });
    else if (type === "C") push(theirs.other, "C", { level: m.logLevel, tag: m.tag, timestamp: m.timestamp, message: m.message });
    else if (type === "S") push(theirs.other, "S", 1);
    else if (type === "O") push(theirs.other, "O", m.duration);
    else if (type === "P") push(theirs.other, "P", { key: m.key });
  }
  let messages = 0;
  const ids = new Set([...Object.keys(mine.data), ...Object.keys(theirs.data)]);
  for (const id of ids) {
    const a = mine.data[id] || [];
    const b = theirs.data[id] || [];
    expectEqual(`msg_id ${id}: message count`, a.length, b.length);
    for (let i = 0; i < Math.min(a.length, b.length); i++) expectEqual(`msg_id ${id}, message ${i}`, a[i], b[i]);
    messages += a.length;
  }
  for (const kind of new Set([...Object.keys(mine.other), ...Object.keys(theirs.other)])) {
    expectEqual(`'${kind}' messages`, mine.other[kind] || [], theirs.other[kind] || []);
    messages += (mine.other[kind] || []).length;
  }
  if (problems.length > 0) {
    console.log(`${file}: lyapcert and @foxglove/ulog differ:\n  ${problems.join("\n  ")}`);
    process.exit(1);
  }
  console.log(`${file}: lyapcert and @foxglove/ulog agree on ${messages} data-section messages ` +
              `(${compared} comparisons, every field), the header, formats, info and parameters; ` +
              `${appended} appended message(s) not read by @foxglove/ulog`);
}

main().catch((e) => {
  console.log(`crosscheck failed: ${e.stack || e}`);
  process.exit(1);
});
