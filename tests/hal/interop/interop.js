'use strict';
// Interop test of the mapfix MAVLink codec against node-mavlink (an independent implementation).
//   node interop.js PEER_PROGRAM NODE_MODULES_PARENT WORK_DIR
// A: the C++ peer encodes every message type mapfix knows; node-mavlink must split them with good
//    CRCs, decode every field to the value the peer reports by name, and re-serialize each frame
//    to the identical bytes (same truncation, same CRC).
// B: node-mavlink encodes every type (v2, and v1 where the id allows) with generated values and
//    garbage in between; the C++ peer must decode every frame, field by field, in order.
const path = require('path');
const fs = require('fs');
const { execFileSync } = require('child_process');
const { once } = require('events');

const [peer, modules, work] = process.argv.slice(2);
const mav = require(path.resolve(modules, 'node_modules', 'node-mavlink'));
const { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV1, MavLinkProtocolV2, minimal, common } = mav;
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const IDS = [0, 30, 31, 105, 24, 32, 111, 102, 331, 253];
const failures = [];
let fieldsCompared = 0;

function fail(msg) { failures.push(msg); }

function sameValue(type, expected, actual) {
  if (type.startsWith('float') || type.startsWith('double')) {
    if (expected === null) return Number.isNaN(actual);
    return Math.fround(expected) === actual;
  }
  if (type.startsWith('int64') || type.startsWith('uint64')) return BigInt(expected) === BigInt(actual);
  if (type.startsWith('char')) return String(expected) === String(actual).replace(/\0+$/, '');
  return Number(expected) === Number(actual);
}

function compareFields(where, clazz, expectedByName, data) {
  const names = new Set(Object.keys(expectedByName));
  for (const f of clazz.FIELDS) {
    if (!names.delete(f.source)) { fail(`${where}: field ${f.source} missing on the mapfix side`); continue; }
    const exp = expectedByName[f.source];
    const act = data[f.name];
    const scalarType = f.type.replace('[]', '');
    const ok = (f.length > 0 && !f.type.startsWith('char'))
      ? exp.length === f.length && exp.every((e, i) => sameValue(scalarType, e, act[i]))
      : sameValue(f.type, exp, act);
    fieldsCompared += 1;
    if (!ok) fail(`${where}: ${f.source} mapfix=${JSON.stringify(exp)} node-mavlink=${String(act)}`);
  }
  for (const n of names) fail(`${where}: mapfix has a field ${n} node-mavlink does not know`);
}

async function split(buffer) {
  let crcErrors = 0;
  const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => { crcErrors += 1; } });
  const parser = new MavLinkPacketParser();
  const packets = [];
  splitter.pipe(parser);
  parser.on('data', (p) => packets.push(p));
  splitter.end(buffer);
  await once(parser, 'end');
  return { packets, crcErrors };
}

async function directionA() {
  const bin = path.join(work, 'mapfix_frames.bin');
  const expect = path.join(work, 'mapfix_expect.json');
  execFileSync(peer, ['emit', bin, expect]);
  const records = JSON.parse(fs.readFileSync(expect, 'utf8'));
  const { packets, crcErrors } = await split(fs.readFileSync(bin));
  if (crcErrors) fail(`A: node-mavlink saw ${crcErrors} CRC errors in mapfix frames`);
  if (packets.length !== records.length) fail(`A: ${records.length} frames emitted, node-mavlink split ${packets.length}`);
  const perType = {};
  packets.forEach((p, i) => {
    const r = records[i];
    if (!r) return;
    const where = `A#${i} msg ${r.id}`;
    const h = p.header;
    if (h.magic !== 0xFD || h.msgid !== r.id || h.seq !== r.seq || h.sysid !== r.sysid || h.compid !== r.compid) {
      fail(`${where}: header ${JSON.stringify({ magic: h.magic, msgid: h.msgid, seq: h.seq, sysid: h.sysid, compid: h.compid })}`);
      return;
    }
    const clazz = REGISTRY[h.msgid];
    const data = p.protocol.data(p.payload, clazz);
    compareFields(where, clazz, r.fields, data);
    const again = new MavLinkProtocolV2(h.sysid, h.compid).serialize(data, h.seq);
    if (!again.equals(p.buffer)) fail(`${where}: node-mavlink re-serializes to different bytes (${again.length} vs ${p.buffer.length})`);
    perType[clazz.MSG_NAME] = (perType[clazz.MSG_NAME] || 0) + 1;
  });
  return { frames: packets.length, perType };
}

// Deterministic values covering each type's range (xorshift32).
let state = 0x12345678;
function rnd() { state ^= state << 13; state >>>= 0; state ^= state >>> 17; state ^= state << 5; state >>>= 0; return state; }
function value(type, zero) {
  if (zero) return type.startsWith('int64') || type.startsWith('uint64') ? 0n : 0;
  switch (type) {
    case 'float': return Math.fround((rnd() / 0x100000000) * 200 - 100);
    case 'double': return (rnd() / 0x100000000) * 2e6 - 1e6;
    case 'uint8_t': case 'uint8_t_mavlink_version': return type === 'uint8_t' ? rnd() & 0xFF : 3;
    case 'int8_t': return (rnd() & 0xFF) - 128;
    case 'uint16_t': return rnd() & 0xFFFF;
    case 'int16_t': return (rnd() & 0xFFFF) - 32768;
    case 'uint32_t': return rnd();
    case 'int32_t': return rnd() | 0;
    case 'uint64_t': return (BigInt(rnd()) << 32n) | BigInt(rnd());
    case 'int64_t': return BigInt.asIntN(64, (BigInt(rnd()) << 32n) | BigInt(rnd()));
    default: throw new Error(`no generator for ${type}`);
  }
}
function makeMessage(clazz, zeroExtensions) {
  const m = new clazz();
  for (const f of clazz.FIELDS) {
    const zero = zeroExtensions && f.extension;
    if (f.type.startsWith('char')) m[f.name] = zero ? '' : 'node-mavlink says hello '.repeat(3).slice(0, f.length - (rnd() % 10));
    else if (f.length > 0) m[f.name] = Array.from({ length: f.length }, () => value(f.type.replace('[]', ''), zero));
    else m[f.name] = value(f.type, zero);
  }
  return m;
}

async function directionB() {
  const chunks = [];
  const sent = [];
  let seq = 0;
  const push = (proto, m) => {
    const buf = proto.serialize(m, seq & 0xFF);
    seq += 1;
    // Garbage with false start bytes before every frame.
    chunks.push(Buffer.from([0xFD, rnd() & 0xFF, 0xFE, rnd() & 0xFF, 0x55]), buf);
    sent.push(buf);
  };
  for (const id of IDS) {
    const clazz = REGISTRY[id];
    push(new MavLinkProtocolV2(42, 200), makeMessage(clazz, false));
    push(new MavLinkProtocolV2(42, 200), makeMessage(clazz, true));
    if (id < 256) push(new MavLinkProtocolV1(43, 201), makeMessage(clazz, false));
  }
  const bin = path.join(work, 'node_frames.bin');
  fs.writeFileSync(bin, Buffer.concat(chunks));
  const lines = execFileSync(peer, ['decode', bin], { encoding: 'utf8' }).trim().split('\n').map((l) => JSON.parse(l));
  const stats = lines.pop().stats;
  if (lines.length !== sent.length) fail(`B: node-mavlink sent ${sent.length} frames, mapfix decoded ${lines.length}`);
  // What node-mavlink itself reads back from each frame is the reference (for v1 frames it decides
  // whether extension fields travel).
  const { packets } = await split(Buffer.concat(sent));
  let v1 = 0;
  packets.forEach((p, i) => {
    const r = lines[i];
    if (!r) return;
    const isV1 = p.protocol instanceof MavLinkProtocolV1;
    const where = `B#${i} msg ${p.header.msgid} v${isV1 ? 1 : 2}`;
    if (isV1) v1 += 1;
    if (r.id !== p.header.msgid || r.seq !== p.header.seq || r.sysid !== p.header.sysid || r.compid !== p.header.compid) {
      fail(`${where}: header mismatch ${JSON.stringify(r)}`);
      return;
    }
    const clazz = REGISTRY[p.header.msgid];
    compareFields(where, clazz, r.fields, p.protocol.data(p.payload, clazz));
  });
  return { frames: sent.length, v1, stats };
}

(async () => {
  const a = await directionA();
  const b = await directionB();
  console.log(`A: mapfix -> node-mavlink: ${a.frames} frames, types ${JSON.stringify(a.perType)}`);
  console.log(`B: node-mavlink -> mapfix: ${b.frames} frames (${b.v1} MAVLink 1), parser stats ${JSON.stringify(b.stats)}`);
  console.log(`fields compared: ${fieldsCompared}`);
  if (failures.length) {
    for (const f of failures) console.error(`MISMATCH ${f}`);
    console.error(`${failures.length} mismatches`);
    process.exit(1);
  }
  console.log('interop OK');
})().catch((e) => { console.error(e); process.exit(1); });
