// Checks a capture written by decode.mjs against what the daemon was configured
// to send. Prints every failed check and exits 1 if there is one.
//   node check.mjs CAPTURE --rate R --heartbeat-rate H --sysid S --compid C --version V
//   node check.mjs CAPTURE --integrity-only    (CRC / framing counts only)
import fs from 'node:fs';

const args = process.argv.slice(2);
const opt = (name) => {
  const i = args.indexOf(name);
  return i >= 0 ? Number(args[i + 1]) : NaN;
};
const lines = fs.readFileSync(args[0], 'utf8').split('\n').filter((l) => l.trim() !== '');
const rows = lines.map((l) => JSON.parse(l));
const summary = rows.find((r) => r.summary);
const msgs = rows.filter((r) => !r.summary);
const failures = [];
const expect = (ok, what) => { if (!ok) failures.push(what); };

function report() {
  const hb = msgs.filter((m) => m.msgid === 0).length;
  const att = msgs.filter((m) => m.msgid === 31).length;
  const states = msgs.filter((m) => m.msgid === 0).map((m) => m.fields.systemStatus).join(' ');
  console.log(`capture: ${msgs.length} messages (${hb} HEARTBEAT, ${att} ATTITUDE_QUATERNION); ` +
              `HEARTBEAT system_status: ${states}; summary ${JSON.stringify(summary)}`);
  for (const f of failures) console.log(`FAIL: ${f}`);
  process.exit(failures.length ? 1 : 0);
}

// Integrity: every byte received is in a CRC-valid packet of a known message.
expect(summary !== undefined, 'no summary line: the decoder did not finish');
if (!summary) report();
expect(summary.crc_errors === 0, `${summary.crc_errors} CRC failures reported by node-mavlink`);
expect(summary.invalid === 0, `${summary.invalid} invalid packets (bad CRC / framing)`);
expect(summary.unknown === 0, `${summary.unknown} packets of ids node-mavlink does not know`);
expect(summary.undecoded === 0, `${summary.undecoded} packets without a registry class`);
expect(summary.packet_bytes === summary.bytes,
       `${summary.bytes - summary.packet_bytes} received bytes in no valid packet`);
expect(summary.packets === summary.datagrams,
       `${summary.packets} packets in ${summary.datagrams} datagrams (want one frame each)`);
if (args.includes('--integrity-only')) report();

const rate = opt('--rate');
const hbRate = opt('--heartbeat-rate');
const [sysid, compid, version] = [opt('--sysid'), opt('--compid'), opt('--version')];
const heartbeats = msgs.filter((m) => m.msgid === 0);
const attitudes = msgs.filter((m) => m.msgid === 31);
expect(msgs.every((m) => m.msgid === 0 || m.msgid === 31),
       `unexpected message ids ${[...new Set(msgs.map((m) => m.msgid))]}`);
expect(msgs.every((m) => m.sysid === sysid && m.compid === compid),
       `sysid/compid other than ${sysid}/${compid}`);
expect(msgs.every((m) => m.version === version), `frames other than MAVLink ${version}`);
expect(summary.native_datagrams > 0, 'no native datagram arrived beside the MAVLink output');

// One sender, one link: seq advances by one per frame, modulo 256.
let gaps = 0;
for (let i = 1; i < msgs.length; ++i) if (msgs[i].seq !== ((msgs[i - 1].seq + 1) & 0xff)) ++gaps;
expect(gaps === 0, `${gaps} breaks in the sequence numbers`);

// Mean rate over the capture; `span` from the first to the last message.
const meanRate = (n, spanS) => (n - 1) / spanS;
const within = (v, want, tol) => Math.abs(v - want) <= tol * want;
expect(heartbeats.length >= 3, `only ${heartbeats.length} HEARTBEATs`);
if (heartbeats.length >= 3) {
  const r = meanRate(heartbeats.length, (heartbeats.at(-1).t_ms - heartbeats[0].t_ms) / 1000);
  expect(within(r, hbRate, 0.25), `HEARTBEAT at ${r.toFixed(2)} Hz, configured ${hbRate}`);
}
for (const h of heartbeats) {
  const f = h.fields;
  expect(f.type === 0 && f.autopilot === 8 && f.mavlinkVersion === 3,
         `HEARTBEAT type/autopilot/mavlink_version ${f.type}/${f.autopilot}/${f.mavlinkVersion}`);
  expect([4, 5, 6].includes(f.systemStatus), `HEARTBEAT system_status ${f.systemStatus}`);
}
expect(heartbeats.some((h) => h.fields.systemStatus === 4), 'no HEARTBEAT with MAV_STATE_ACTIVE');

expect(attitudes.length >= 10, `only ${attitudes.length} ATTITUDE_QUATERNIONs`);
if (attitudes.length >= 10) {
  // By the sample time the daemon stamps (time_boot_ms), which the rate follows,
  // and by arrival, which must agree roughly (nothing queued up or burst out).
  const bySample = meanRate(attitudes.length,
                            (attitudes.at(-1).fields.timeBootMs - attitudes[0].fields.timeBootMs) / 1000);
  const byArrival = meanRate(attitudes.length, (attitudes.at(-1).t_ms - attitudes[0].t_ms) / 1000);
  expect(within(bySample, rate, 0.1), `ATTITUDE_QUATERNION at ${bySample.toFixed(2)} Hz by time_boot_ms, configured ${rate}`);
  expect(within(byArrival, rate, 0.25), `ATTITUDE_QUATERNION at ${byArrival.toFixed(2)} Hz by arrival, configured ${rate}`);
}
let worstNorm = 0, backwards = 0, badRates = 0, offsets = 0;
for (let i = 0; i < attitudes.length; ++i) {
  const f = attitudes[i].fields;
  worstNorm = Math.max(worstNorm, Math.abs(Math.hypot(f.q1, f.q2, f.q3, f.q4) - 1));
  if (i > 0 && f.timeBootMs < attitudes[i - 1].fields.timeBootMs) ++backwards;
  if (![f.rollspeed, f.pitchspeed, f.yawspeed].every((v) => Number.isFinite(v) && Math.abs(v) < 35)) ++badRates;
  if (!(f.reprOffsetQ ?? [0, 0, 0, 0]).every((v) => v === 0)) ++offsets;
}
expect(worstNorm < 1e-5, `quaternion norm off by ${worstNorm}`);
expect(backwards === 0, `${backwards} ATTITUDE_QUATERNIONs with time_boot_ms going back`);
expect(badRates === 0, `${badRates} ATTITUDE_QUATERNIONs with non-finite or absurd rates`);
expect(offsets === 0, `${offsets} ATTITUDE_QUATERNIONs with a non-zero repr_offset_q`);
report();
