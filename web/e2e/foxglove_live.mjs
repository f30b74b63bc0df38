#!/usr/bin/env node
// The live Foxglove endpoint of `skytopia serve` as Foxglove's own client library sees it:
// @foxglove/ws-protocol's FoxgloveClient over `ws`, once with each subprotocol name in use. It
// starts serve on a free port with a fresh database, checks serverInfo and the advertised channels
// (topics and schema names, the MCAP export's), flies the expert as an operator browser would (the
// station's own WebSocket protocol with the operator token), subscribes to /camera and decodes the
// first message as a JSON foxglove.CompressedImage whose base64 data is a JPEG. Malformed JSON and
// an unknown channel must each come back as an error status, with the connection still open.
//
//   node e2e/foxglove_live.mjs --bin ../build/dev/bin/skytopia
//
// Prints one line per check; exits 0 on success, 1 with the first failure.
import wsProtocol from '@foxglove/ws-protocol';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import WebSocket from 'ws';
import { startServer, stopServer } from './serve.mjs';

const { FoxgloveClient } = wsProtocol;  // a CommonJS package: no named exports in Node
const TOKEN = 'foxglove-live-token';
const SCENE = 'indoor-01';
const CHANNELS = {
  '/camera': 'foxglove.CompressedImage',
  '/pose': 'foxglove.PoseInFrame',
  '/tf': 'foxglove.FrameTransform',
  '/telemetry': 'skytopia.Telemetry',
  '/goal': 'foxglove.PoseInFrame',
  '/planned_path': 'foxglove.PosesInFrame',
  '/map': 'foxglove.Grid',
  '/points': 'foxglove.PointCloud',
};

function parseArgs(argv) {
  if (argv.length !== 2 || argv[0] !== '--bin' || !argv[1])
    throw new Error('usage: foxglove_live.mjs --bin SKYTOPIA');
  return { bin: path.resolve(argv[1]) };
}

function check(condition, message) {
  if (!condition) throw new Error(message);
}

/** Resolves with the first value `subscribe(resolve)` produces; rejects after `ms`. */
function within(what, ms, subscribe) {
  return new Promise((resolve, reject) => {
    const timer = setTimeout(() => reject(new Error(`timed out after ${ms / 1000} s waiting for ${what}`)), ms);
    subscribe((value) => {
      clearTimeout(timer);
      resolve(value);
    }, reject);
  });
}

/** The free cell of the map's largest region farthest from any other region's cell or blocked cell. */
function roomiestCell(map) {
  const { nx, ny, cell, origin, region } = map.grid;
  const sizes = new Map();
  for (const r of region) if (r >= 0) sizes.set(r, (sizes.get(r) ?? 0) + 1);
  const largest = [...sizes.entries()].sort((a, b) => b[1] - a[1])[0][0];
  // Clearance in cells: breadth-first from every cell outside the largest region.
  const clearance = new Int32Array(nx * ny).fill(-1);
  let queue = [];
  for (let c = 0; c < nx * ny; ++c) if (region[c] !== largest) (clearance[c] = 0), queue.push(c);
  while (queue.length) {
    const next = [];
    for (const c of queue) {
      const i = c % nx, j = (c - i) / nx;
      for (const [a, b] of [[i - 1, j], [i + 1, j], [i, j - 1], [i, j + 1]]) {
        if (a < 0 || b < 0 || a >= nx || b >= ny || clearance[b * nx + a] >= 0) continue;
        clearance[b * nx + a] = clearance[c] + 1;
        next.push(b * nx + a);
      }
    }
    queue = next;
  }
  let best = 0;
  for (let c = 0; c < nx * ny; ++c) if (clearance[c] > clearance[best]) best = c;
  return [origin[0] + cell * (best % nx), origin[1] + cell * Math.floor(best / nx), map.altitude];
}

/** A FoxgloveClient on `subprotocol`, resolved with its serverInfo and advertised channels. */
async function connectFoxglove(wsUrl, subprotocol) {
  const ws = new WebSocket(wsUrl, [subprotocol]);
  const client = new FoxgloveClient({ ws });
  const statuses = [];
  client.on('status', (s) => statuses.push(s));
  const info = within('serverInfo', 10000, (resolve, reject) => {
    client.on('serverInfo', resolve);
    client.on('error', reject);
  });
  const channels = within('advertise', 10000, (resolve) => client.on('advertise', resolve));
  return { ws, client, statuses, info: await info, channels: await channels };
}

/** The first message of subscription `id` (one of an earlier subscription may still come). */
function firstMessage(fox, id, what) {
  return within(what, 30000, (resolve) => {
    const listener = (m) => {
      if (m.subscriptionId !== id) return;
      fox.client.off('message', listener);
      resolve(m);
    };
    fox.client.on('message', listener);
  });
}

function checkAdvertised(subprotocol, fox) {
  check(fox.ws.protocol === subprotocol, `server chose '${fox.ws.protocol}', not '${subprotocol}'`);
  check(fox.info.name.startsWith('skytopia'), `serverInfo name '${fox.info.name}'`);
  check(Array.isArray(fox.info.capabilities) && fox.info.capabilities.length === 0,
        `capabilities ${JSON.stringify(fox.info.capabilities)}: a Foxglove client only watches`);
  const got = Object.fromEntries(fox.channels.map((c) => [c.topic, c.schemaName]));
  check(JSON.stringify(got, Object.keys(CHANNELS).sort()) === JSON.stringify(CHANNELS, Object.keys(CHANNELS).sort()) &&
        fox.channels.length === Object.keys(CHANNELS).length,
        `advertised ${JSON.stringify(got)}, expected ${JSON.stringify(CHANNELS)}`);
  for (const c of fox.channels) {
    check(c.encoding === 'json' && c.schemaEncoding === 'jsonschema', `${c.topic}: ${c.encoding}/${c.schemaEncoding}`);
    check(JSON.parse(c.schema).title === c.schemaName, `${c.topic}: its schema is not ${c.schemaName}'s`);
  }
}

/** Hello with the operator token, then a fly; resolves with the flight id. */
async function fly(wsUrl, goal) {
  const ws = new WebSocket(wsUrl);
  const replies = [];
  let wake = () => {};
  ws.on('message', (data, binary) => {
    if (binary) return;
    replies.push(JSON.parse(data.toString()));
    wake();
  });
  await within('the browser socket to open', 10000, (resolve, reject) => {
    ws.on('open', resolve);
    ws.on('error', reject);
  });
  const reply = (op) => within(`'${op}'`, 30000, (resolve) => {
    const look = () => {
      const i = replies.findIndex((r) => r.op === op || r.op === 'error');
      if (i < 0) return;
      const [r] = replies.splice(i, 1);
      if (r.op === 'error') throw new Error(`the station refused: ${r.message}`);
      resolve(r);
    };
    wake = look;
    look();
  });
  ws.send(JSON.stringify({ op: 'hello', token: TOKEN }));
  const welcome = await reply('welcome');
  check(welcome.role === 'operator', `role ${welcome.role}`);
  ws.send(JSON.stringify({ op: 'fly', scene: SCENE, agent: 'expert', mode: 'point', goal, speed: 1 }));
  const flight = await reply('flight');
  return { ws, flight: flight.flight };
}

async function main() {
  const { bin } = parseArgs(process.argv.slice(2));
  const tmp = mkdtempSync(path.join(tmpdir(), 'skytopia-foxglove-'));
  let server = null;
  const sockets = [];
  try {
    const generated = spawnSync(bin, ['scene', 'generate', SCENE], { encoding: 'utf8' });
    check(generated.status === 0, `scene generate ${SCENE}: exit ${generated.status}: ${generated.stderr}`);
    server = startServer(bin, ['serve', '--port', '0', '--db', path.join(tmp, 'episodes.db'),
                               '--token', TOKEN, '--web', tmp]);
    const url = await server.url;
    const wsUrl = `${url.replace('http:', 'ws:')}/ws`;

    const clients = {};
    for (const subprotocol of ['foxglove.sdk.v1', FoxgloveClient.SUPPORTED_SUBPROTOCOL]) {
      const fox = await connectFoxglove(wsUrl, subprotocol);
      sockets.push(fox.ws);
      checkAdvertised(subprotocol, fox);
      clients[subprotocol] = fox;
      console.log(`ok   ${subprotocol}: serverInfo '${fox.info.name}', ${fox.channels.length} channels advertised`);
    }

    const map = await (await fetch(`${url}/api/scenes/${SCENE}/map`, {
      headers: { Authorization: `Bearer ${TOKEN}` },
    })).json();
    const operator = await fly(wsUrl, roomiestCell(map));
    sockets.push(operator.ws);
    console.log(`ok   flight ${operator.flight} started`);

    for (const [subprotocol, fox] of Object.entries(clients)) {
      const camera = fox.channels.find((c) => c.topic === '/camera');
      const id = fox.client.subscribe(camera.id);
      const m = await firstMessage(fox, id, `a /camera message on ${subprotocol}`);
      check(m.timestamp > 1600000000n * 1000000000n, `timestamp ${m.timestamp} is not a wall-clock time in ns`);
      const image = JSON.parse(new TextDecoder().decode(m.data));
      check(image.format === 'jpeg' && image.frame_id === 'camera', `image ${image.format} in ${image.frame_id}`);
      check(Number.isInteger(image.timestamp.sec) && Number.isInteger(image.timestamp.nsec), 'image timestamp');
      const jpeg = Buffer.from(image.data, 'base64');
      check(jpeg.length > 100 && jpeg[0] === 0xff && jpeg[1] === 0xd8, `data is not a JPEG (${jpeg.subarray(0, 4).toString('hex')})`);
      fox.client.unsubscribe(id);
      console.log(`ok   ${subprotocol}: first /camera message is a ${jpeg.length}-byte JPEG`);
    }

    const fox = clients['foxglove.sdk.v1'];
    const status = (what) => within(`a status for ${what}`, 10000, (resolve) => {
      const seen = fox.statuses.length;
      const timer = setInterval(() => {
        if (fox.statuses.length > seen) {
          clearInterval(timer);
          resolve(fox.statuses[seen]);
        }
      }, 20);
    });
    let answer = status('malformed JSON');
    fox.ws.send('{"op":"subscribe","subscriptions":[');
    let s = await answer;
    check(s.level === 2 && /malformed JSON/.test(s.message), `malformed JSON: ${JSON.stringify(s)}`);
    answer = status('an unknown channel');
    fox.client.subscribe(4242);
    s = await answer;
    check(s.level === 2 && /unknown channel 4242/.test(s.message), `unknown channel: ${JSON.stringify(s)}`);
    check(fox.ws.readyState === WebSocket.OPEN, 'the connection closed after bad input');
    const poseId = fox.client.subscribe(fox.channels.find((c) => c.topic === '/pose').id);
    const again = await firstMessage(fox, poseId, 'a /pose message after the bad input');
    const pose = JSON.parse(new TextDecoder().decode(again.data));
    check(pose.frame_id === 'world' && 'w' in pose.pose.orientation, `pose ${JSON.stringify(pose)}`);
    console.log('ok   malformed JSON and an unknown channel got error statuses; the connection still serves');
  } finally {
    for (const ws of sockets) ws.terminate();
    if (server) await stopServer(server);
    rmSync(tmp, { recursive: true, force: true });
  }
}

main().then(
  () => process.exit(0),
  (e) => {
    console.error(`FAIL ${e.message}`);
    process.exit(1);
  },
);
