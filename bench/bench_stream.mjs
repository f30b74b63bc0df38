// bench_stream: latency from frame render to browser paint, and the server's CPU per viewer.
//
//   node bench/bench_stream.mjs --bin build/bin/skytopia [--viewers 1,10] [--painters 1|all]
//                               [--seconds 20] [--frame-every 2] [--renderer cpu]
//
// Starts `skytopia serve` and has the expert fly long episodes of indoor-01 at 1x real time
// while N viewers watch. `--painters` of them are pages of the built web client (?bench=1: no 3D
// view or plots) in Debian's Chromium that decode and paint every frame they can; the others are
// bare WebSockets in one Node.js process that read every frame and telemetry message and drop
// them: they load the server as far-away browsers would, without their decoding and painting
// taking this machine's 2 cores from the server. Each frame carries its render time (µs since the epoch,
// PROTOCOL.md), and each page records paint time minus render time in a requestAnimationFrame
// callback after drawing it, on this machine's one clock; apart, it also records render time to
// the canvas draw and to the frame's arrival in the page. Each viewer has a browser context (a
// window) of its own, and Chromium's background throttling is off, so every page paints as a
// visible one does. Prints per viewer count: the paint latency p50/p95/max, the arrival
// and draw latency p50/p95, frames painted per second per page, telemetry per second per page, the
// control loop's rate (recorded steps per wall second, from /api/episodes: 50 when it keeps real
// time) and the server's CPU (user + system, from /proc) as a share of one core; then the extra
// server CPU per additional viewer.
import { spawn, execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const require = createRequire(new URL('../web/package.json', import.meta.url));
const { chromium } = require('playwright-core');

function parseArgs(argv) {
  const a = { bin: 'build/bin/skytopia', viewers: '1,10', painters: '1', seconds: 20,
              frameEvery: 2, renderer: 'cpu' };
  for (let i = 2; i < argv.length; i += 2) {
    const [k, v] = [argv[i], argv[i + 1]];
    if (k === '--help' || k === '-h') {
      console.log('usage: node bench/bench_stream.mjs --bin BIN [--viewers 1,10] ' +
                  '[--painters 1|all] [--seconds 20] [--frame-every 2] [--renderer cpu|gl|auto]');
      process.exit(0);
    }
    if (v === undefined) throw new Error(`${k}: missing value`);
    if (k === '--bin') a.bin = v;
    else if (k === '--viewers') a.viewers = v;
    else if (k === '--painters') a.painters = v;
    else if (k === '--seconds') a.seconds = Number(v);
    else if (k === '--frame-every') a.frameEvery = Number(v);
    else if (k === '--renderer') a.renderer = v;
    else throw new Error(`${k}: unknown option`);
  }
  a.viewerCounts = a.viewers.split(',').map(Number);
  if (a.viewerCounts.some((n) => !(n >= 1 && n <= 50))) throw new Error('--viewers: 1..50 each');
  if (!(a.seconds >= 2 && a.seconds <= 600)) throw new Error('--seconds: 2..600');
  if (!(a.frameEvery >= 1 && a.frameEvery <= 50)) throw new Error('--frame-every: 1..50');
  if (a.painters !== 'all' && !(Number(a.painters) >= 1)) throw new Error('--painters: N >= 1 or all');
  return a;
}

// user + system CPU seconds of a process so far.
function cpuSeconds(pid) {
  const stat = fs.readFileSync(`/proc/${pid}/stat`, 'utf8');
  const fields = stat.slice(stat.lastIndexOf(')') + 2).split(' ');
  const ticks = Number(fields[11]) + Number(fields[12]);  // utime, stime
  return ticks / Number(execFileSync('getconf', ['CLK_TCK']).toString().trim());
}

function percentile(sorted, p) {
  if (sorted.length === 0) return NaN;
  return sorted[Math.min(sorted.length - 1, Math.floor(p * sorted.length))];
}

async function startServer(a, dir) {
  const server = spawn(a.bin, ['serve', '--port', '0', '--db', path.join(dir, 'episodes.db'),
                               '--token', 'bench', '--renderer', a.renderer,
                               '--frame-every', String(a.frameEvery)],
                       { stdio: ['ignore', 'pipe', 'inherit'] });
  const url = await new Promise((resolve, reject) => {
    let out = '';
    server.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/skytopia serve: (http:\/\/[0-9.]+:\d+)/);
      if (m) resolve(m[1]);
    });
    server.on('exit', (code) => reject(new Error(`skytopia serve exited with ${code}`)));
  });
  return { server, url };
}

// The longest of a few sampled episodes of indoor-01, so one flight lasts a while.
function longEpisode(a, dir) {
  const file = path.join(dir, 'episodes.json');
  execFileSync(a.bin, ['episodes', 'sample', '--scene', 'indoor-01', '--count', '20', '--seed', '7',
                       '--out', file], { stdio: 'ignore' });
  const episodes = JSON.parse(fs.readFileSync(file, 'utf8')).episodes;
  episodes.sort((x, y) => y.info.geodesic_distance - x.info.geodesic_distance);
  return episodes[0];
}

// Control steps recorded so far, over every episode of the database.
async function recordedSteps(url) {
  const rows = await (await fetch(`${url}/api/episodes`)).json();
  return rows.reduce((sum, r) => sum + r.steps, 0);
}

async function measure(a, browser, url, server, episode, viewers) {
  const painters = a.painters === 'all' ? viewers : Math.min(viewers, Number(a.painters));
  const contexts = [];
  const pages = [];
  for (let i = 0; i < painters; ++i) {
    const context = await browser.newContext({ viewport: { width: 900, height: 700 } });
    contexts.push(context);
    const page = await context.newPage();
    await page.goto(`${url}/?bench=1`);
    await page.waitForFunction(() => window.skyStats !== undefined);
    pages.push(page);
  }
  // The bare viewers: sockets that say hello and read everything.
  let bare = null;
  if (viewers > painters) {
    const script = `
      let open = 0;
      for (let i = 0; i < ${viewers - painters}; ++i) {
        const ws = new WebSocket('${url.replace('http', 'ws')}/ws');
        ws.binaryType = 'arraybuffer';
        ws.onopen = () => { ws.send(JSON.stringify({ op: 'hello' })); ++open; };
        ws.onmessage = () => {};
        ws.onerror = (e) => { console.error('bare viewer: ' + e.message); process.exit(1); };
      }`;
    bare = spawn(process.execPath, ['--experimental-websocket', '--no-warnings', '-e', script],
                 { stdio: ['ignore', 'inherit', 'inherit'] });
  }
  // The operator's own socket, opened inside the first page: it keeps flying the episode there
  // and back until the window closes.
  await pages[0].evaluate(({ ep }) => {
    const ws = new WebSocket(location.origin.replace('http', 'ws') + '/ws');
    const legs = [[ep.start_position, ep.goals[0].position], [ep.goals[0].position, ep.start_position]];
    let leg = 0;
    const fly = () => {
      const [start, goal] = legs[leg++ % 2];
      ws.send(JSON.stringify({ op: 'fly', scene: 'indoor-01', agent: 'expert', mode: 'point',
                               start, goal, speed: 1 }));
    };
    ws.onopen = () => ws.send(JSON.stringify({ op: 'hello', token: 'bench' }));
    ws.onmessage = (m) => {
      if (typeof m.data !== 'string') return;
      const j = JSON.parse(m.data);
      if (j.op === 'welcome') fly();
      if (j.op === 'event' && j.kind !== 'started' && !window.benchDone) fly();
    };
    window.benchSocket = ws;
  }, { ep: episode });
  await new Promise((r) => setTimeout(r, 2000));  // let the first flight start streaming
  const before = await Promise.all(pages.map((p) => p.evaluate(() => ({
    latencies: window.skyStats.latencies.length, arrivals: window.skyStats.arrivals.length,
    draws: window.skyStats.draws.length,
    frames: window.skyStats.framesPainted, telemetry: window.skyStats.telemetryReceived }))));
  const steps0 = await recordedSteps(url);
  const cpu0 = cpuSeconds(server.pid);
  const t0 = Date.now();
  await new Promise((r) => setTimeout(r, a.seconds * 1000));
  const cpu1 = cpuSeconds(server.pid);
  const wall = (Date.now() - t0) / 1000;
  const steps1 = await recordedSteps(url);
  const after = await Promise.all(pages.map((p, i) => p.evaluate((skip) => ({
    latencies: window.skyStats.latencies.slice(skip.latencies),
    arrivals: window.skyStats.arrivals.slice(skip.arrivals),
    draws: window.skyStats.draws.slice(skip.draws),
    frames: window.skyStats.framesPainted, telemetry: window.skyStats.telemetryReceived }),
    before[i])));
  await pages[0].evaluate(() => { window.benchDone = true; window.benchSocket.close(); });
  for (const c of contexts) await c.close();
  if (bare) bare.kill();
  const latencies = after.flatMap((x) => x.latencies).sort((x, y) => x - y);
  const arrivals = after.flatMap((x) => x.arrivals).sort((x, y) => x - y);
  const draws = after.flatMap((x) => x.draws).sort((x, y) => x - y);
  const fps = after.reduce((s, x, i) => s + (x.frames - before[i].frames), 0) / painters / wall;
  const hz = after.reduce((s, x, i) => s + (x.telemetry - before[i].telemetry), 0) / painters / wall;
  return { viewers, painters, n: latencies.length, p50: percentile(latencies, 0.5),
           p95: percentile(latencies, 0.95), max: latencies[latencies.length - 1],
           a50: percentile(arrivals, 0.5), a95: percentile(arrivals, 0.95),
           d50: percentile(draws, 0.5), d95: percentile(draws, 0.95), fps, hz,
           loop: (steps1 - steps0) / wall, cpu: (cpu1 - cpu0) / wall };
}

async function main() {
  const a = parseArgs(process.argv);
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'bench-stream-'));
  execFileSync(a.bin, ['scene', 'generate', 'indoor-01'], { stdio: 'ignore' });
  const episode = longEpisode(a, dir);
  const { server, url } = await startServer(a, dir);
  // launch() starts Chromium headless with a fresh temporary --user-data-dir of its own.
  const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium', headless: true,
    args: ['--no-sandbox', '--disable-gpu', '--no-first-run', '--disable-background-networking',
           '--disable-component-update', '--disable-sync', '--disable-quic',
           '--disable-renderer-backgrounding', '--disable-background-timer-throttling',
           '--disable-backgrounding-occluded-windows'],
  });
  try {
    console.log(`bench_stream: ${os.cpus().length} cores, ${a.renderer} renderer, a frame every ` +
                `${a.frameEvery} steps (${50 / a.frameEvery} fps at 1x), ${a.seconds} s per run, ` +
                `episode ${episode.episode_id} (${episode.info.geodesic_distance.toFixed(1)} m)`);
    console.log('                   paint latency (ms)      drawn (ms)    arrival (ms)   per page');
    console.log('viewers  painting  frames  p50    p95    max     p50    p95    p50    p95    ' +
                'fps    telemetry Hz  control loop Hz  server CPU');
    const rows = [];
    for (const n of a.viewerCounts) {
      const r = await measure(a, browser, url, server, episode, n);
      rows.push(r);
      const f = (x, w) => x.toFixed(1).padStart(w);
      console.log(`${String(n).padStart(7)}  ${String(r.painters).padStart(8)}  ` +
                  `${String(r.n).padStart(6)}  ${f(r.p50, 5)}  ` +
                  `${f(r.p95, 5)}  ${f(r.max, 6)}  ${f(r.d50, 5)}  ${f(r.d95, 5)}  ` +
                  `${f(r.a50, 5)}  ${f(r.a95, 5)}  ` +
                  `${f(r.fps, 5)}  ${f(r.hz, 12)}  ${f(r.loop, 15)}  ${f(100 * r.cpu, 9)} %`);
    }
    if (rows.length >= 2) {
      const [lo, hi] = [rows[0], rows[rows.length - 1]];
      const per = (hi.cpu - lo.cpu) / (hi.viewers - lo.viewers);
      console.log(`server CPU per extra viewer: ${(100 * per).toFixed(2)} % of one core ` +
                  `(${lo.viewers} -> ${hi.viewers} viewers)`);
    }
  } finally {
    await browser.close();
    server.kill('SIGINT');
  }
}

main().catch((e) => {
  console.error(`bench_stream: ${e.message}`);
  process.exit(1);
});
