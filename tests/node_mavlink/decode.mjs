// Receives ftimud's MAVLink output on UDP and decodes it with node-mavlink (an
// implementation independent of ours: its own framing, CRC_EXTRA table and field
// layouts from the MAVLink XML). Prints one JSON line per message and, at the
// end, a summary with every count a silent loss would hide: CRC failures,
// unknown ids, bytes no valid packet accounted for.
//
//   node decode.mjs --port-file F [--count N] [--timeout S]
// Binds two loopback UDP ports (chosen by the kernel, so always free) and writes
// "MAVLINK_PORT NATIVE_PORT" to F: MAVLink is decoded, the native datagrams are
// only counted (they show the native output runs beside MAVLink). Stops after N
// messages, S seconds (default 30) or SIGTERM/SIGINT.
import dgram from 'node:dgram';
import fs from 'node:fs';
import { MavLinkPacketSplitter, MavLinkPacketParser, minimal, common } from 'node-mavlink';

const args = process.argv.slice(2);
const opt = (name, dflt) => {
  const i = args.indexOf(name);
  return i >= 0 && i + 1 < args.length ? args[i + 1] : dflt;
};
const portFile = opt('--port-file', null);
const count = Number(opt('--count', 0));
const timeout = Number(opt('--timeout', 30));
if (!portFile) {
  console.error('usage: node decode.mjs --port-file F [--count N] [--timeout S]');
  process.exit(64);
}

const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const summary = {
  summary: true, datagrams: 0, bytes: 0, packets: 0, packet_bytes: 0, crc_errors: 0,
  invalid: 0, unknown: 0, undecoded: 0, native_datagrams: 0,
};
// node-mavlink's onCrcError is how a bad frame becomes visible; without it the
// splitter only skips one byte and goes on.
const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => { summary.crc_errors++; } });
const parser = splitter.pipe(new MavLinkPacketParser());

const plain = (v) => (typeof v === 'bigint' ? v.toString() : Array.isArray(v) ? v.map(plain) : v);
parser.on('data', (packet) => {
  summary.packets++;
  summary.packet_bytes += packet.buffer.length;
  const h = packet.header;
  const clazz = REGISTRY[h.msgid];
  const line = {
    msgid: h.msgid, name: clazz ? clazz.MSG_NAME : null, version: h.magic === 0xfd ? 2 : 1,
    sysid: h.sysid, compid: h.compid, seq: h.seq, len: h.payloadLength, t_ms: Date.now(),
    fields: {},
  };
  if (clazz) {
    const data = packet.protocol.data(packet.payload, clazz);
    for (const f of clazz.FIELDS) line.fields[f.name] = plain(data[f.name]);
  } else {
    summary.undecoded++;
  }
  process.stdout.write(JSON.stringify(line) + '\n');
  if (count > 0 && summary.packets >= count) finish();
});

const mav = dgram.createSocket('udp4');
const native = dgram.createSocket('udp4');
mav.on('message', (msg) => {
  summary.datagrams++;
  summary.bytes += msg.length;
  splitter.write(msg);
});
native.on('message', () => { summary.native_datagrams++; });

let done = false;
function finish() {
  if (done) return;
  done = true;
  // Let the stream hand on what it holds before counting.
  setImmediate(() => {
    summary.invalid = splitter.invalidPackages;
    summary.unknown = splitter.unknownPackagesCount;
    process.stdout.write(JSON.stringify(summary) + '\n');
    mav.close();
    native.close();
    process.exit(0);
  });
}
process.on('SIGTERM', finish);
process.on('SIGINT', finish);
setTimeout(finish, timeout * 1000).unref();

let bound = 0;
const onBound = () => {
  if (++bound < 2) return;
  const tmp = portFile + '.tmp';
  fs.writeFileSync(tmp, `${mav.address().port} ${native.address().port}\n`);
  fs.renameSync(tmp, portFile);  // the reader never sees a half-written file
};
mav.bind(0, '127.0.0.1', onBound);
native.bind(0, '127.0.0.1', onBound);
