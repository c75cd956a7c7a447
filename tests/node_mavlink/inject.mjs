// Negative control for the checker: sends node-mavlink's own HEARTBEAT twice to
// 127.0.0.1:PORT, the second with one payload byte flipped. A decoder run that
// does not report that CRC failure would let a broken encoder pass.
//   node inject.mjs PORT
import dgram from 'node:dgram';
import { MavLinkProtocolV2, minimal } from 'node-mavlink';

const port = Number(process.argv[2]);
const hb = new minimal.Heartbeat();
hb.type = minimal.MavType.GENERIC;
hb.autopilot = minimal.MavAutopilot.INVALID;
hb.systemStatus = minimal.MavState.ACTIVE;
hb.mavlinkVersion = 3;
const good = new MavLinkProtocolV2(1, 1).serialize(hb, 0);
const bad = Buffer.from(good);
bad[10] ^= 0x01;  // first payload byte
const s = dgram.createSocket('udp4');
s.send(good, port, '127.0.0.1', () => s.send(bad, port, '127.0.0.1', () => s.close()));
