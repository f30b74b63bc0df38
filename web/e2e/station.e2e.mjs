#!/usr/bin/env node
// End-to-end test of the ground station: the real server and the built client in headless
// Chromium. It starts `skytopia serve` on a free port with a fresh episode database, then as an
// operator sets a start and goal on the map, flies the expert, replays the recorded episode and
// downloads it as MCAP, compares the expert with the goal follower on it and exports the figure;
// a viewer page checks that control is refused; stopping the server checks the connection-lost
// banner.
//
//   npm run build && node e2e/station.e2e.mjs --bin ../build/bin/skytopia --out /tmp/e2e-shots
//
// Prints one line per step; exits 0 on success, 1 with the failing step's message. Screenshots
// (01-loaded.png ...) and the exported figure go to --out.
import { spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';
import { startServer, stopServer } from './serve.mjs';

const TOKEN = 'e2etoken';
const SCENE = 'indoor-01';
const CHROMIUM = '/usr/bin/chromium';

function parseArgs(argv) {
  const args = {};
  for (let k = 0; k < argv.length; k += 2) {
    if (!['--bin', '--out'].includes(argv[k]) || argv[k + 1] === undefined)
      throw new Error(`usage: station.e2e.mjs --bin SKYTOPIA --out DIR (bad argument '${argv[k]}')`);
    args[argv[k].slice(2)] = argv[k + 1];
  }
  if (!args.bin || !args.out) throw new Error('usage: station.e2e.mjs --bin SKYTOPIA --out DIR');
  return args;
}

const started = Date.now();
const seconds = (since) => ((Date.now() - since) / 1000).toFixed(1);

/** Runs one named step; a failure names the step. */
async function step(name, fn) {
  const t0 = Date.now();
  try {
    const note = await fn();
    console.log(`ok   ${name} (${seconds(t0)} s)${note ? `: ${note}` : ''}`);
  } catch (e) {
    throw new Error(`${name}: ${e.message}`);
  }
}

/** Polls fn until it returns a truthy value; throws `what` after timeoutMs. */
async function until(what, fn, timeoutMs = 10000, everyMs = 100) {
  const end = Date.now() + timeoutMs;
  for (;;) {
    const value = await fn();
    if (value) return value;
    if (Date.now() > end) throw new Error(`timed out after ${timeoutMs / 1000} s waiting for ${what}`);
    await new Promise((r) => setTimeout(r, everyMs));
  }
}

/**
 * A start and a goal 6–10 m apart (3–10 m if need be) in one free region, both far from
 * obstacles: the start is the free cell farthest from any blocked cell, the goal the roomiest
 * cell at that distance. Far enough that a 4× flight lasts over the 1.2 s sampling window.
 */
function chooseStartGoal(map) {
  const { nx, ny, cell, origin, region } = map.grid;
  // Clearance in cells: multi-source BFS from the blocked cells (8-neighbour, Chebyshev metric).
  const clearance = new Int32Array(nx * ny).fill(-1);
  let queue = [];
  for (let c = 0; c < nx * ny; ++c) if (region[c] < 0) (clearance[c] = 0), queue.push(c);
  while (queue.length) {
    const next = [];
    for (const c of queue) {
      const i = c % nx, j = (c - i) / nx;
      for (let dj = -1; dj <= 1; ++dj) for (let di = -1; di <= 1; ++di) {
        const a = i + di, b = j + dj;
        if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
        const n = b * nx + a;
        if (clearance[n] < 0) (clearance[n] = clearance[c] + 1), next.push(n);
      }
    }
    queue = next;
  }
  // Cells at the grid's edge count as near an obstacle.
  for (let c = 0; c < nx * ny; ++c) {
    const i = c % nx, j = (c - i) / nx;
    clearance[c] = Math.min(clearance[c], i + 1, j + 1, nx - i, ny - j);
  }
  let start = 0;
  for (let c = 0; c < nx * ny; ++c) if (clearance[c] > clearance[start]) start = c;
  const centre = (c) => [origin[0] + cell * (c % nx), origin[1] + cell * Math.floor(c / nx)];
  const s = centre(start);
  let goal = -1;
  for (const [near, far] of [[6, 10], [3, 10]]) {
    for (let c = 0; c < nx * ny; ++c) {
      const g = centre(c);
      const d = Math.hypot(g[0] - s[0], g[1] - s[1]);
      if (region[c] === region[start] && d >= near && d <= far && (goal < 0 || clearance[c] > clearance[goal])) goal = c;
    }
    if (goal >= 0) break;
  }
  if (goal < 0) throw new Error('no free goal 3–10 m from the start');
  // The blocked cell nearest to the start, for the refusal check.
  let obstacle = -1;
  for (let c = 0; c < nx * ny; ++c) {
    if (region[c] >= 0) continue;
    const d = Math.hypot(centre(c)[0] - s[0], centre(c)[1] - s[1]);
    if (obstacle < 0 || d < Math.hypot(centre(obstacle)[0] - s[0], centre(obstacle)[1] - s[1])) obstacle = c;
  }
  return {
    start: s, goal: centre(goal), obstacle: centre(obstacle),
  };
}

async function main() {
  const args = parseArgs(process.argv.slice(2));
  const bin = path.resolve(args.bin);
  const out = path.resolve(args.out);
  mkdirSync(out, { recursive: true });
  const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
  const dist = path.join(repo, 'web', 'dist');
  if (!existsSync(path.join(dist, 'index.html')))
    throw new Error(`${dist}/index.html is missing: run 'npm run build' in web/ first`);
  const tmp = mkdtempSync(path.join(tmpdir(), 'skytopia-e2e-'));
  let server = null;
  let context = null;
  try {
    await step(`scene generate ${SCENE}`, () => {
      const r = spawnSync(bin, ['scene', 'generate', SCENE], { encoding: 'utf8' });
      if (r.status !== 0) throw new Error(`exit ${r.status}: ${r.stderr || r.error}`);
    });

    let url = '';
    await step('serve', async () => {
      server = startServer(bin, ['serve', '--port', '0', '--db', path.join(tmp, 'episodes.db'),
                                 '--token', TOKEN, '--web', dist]);
      url = await server.url;
      return url;
    });

    context = await chromium.launchPersistentContext(path.join(tmp, 'chromium'), {
      executablePath: CHROMIUM,
      headless: true,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--no-first-run',
             '--disable-background-networking', '--disable-component-update', '--disable-sync',
             '--disable-quic'],
      viewport: { width: 1400, height: 900 },
      acceptDownloads: true,
    });
    const page = context.pages()[0] ?? await context.newPage();
    const pageErrors = [];
    page.on('pageerror', (e) => pageErrors.push(e.message));
    const shot = (name) => page.screenshot({ path: path.join(out, name) });
    const text = (testid) => page.locator(`[data-testid="${testid}"]`).first().innerText();
    const stats = () => page.evaluate(() => ({ ...window.skyStats, latencies: window.skyStats.latencies.length }));
    const mapReady = () => page.evaluate(() =>
      window.skyWorldToMap?.(0, 0) != null && !document.querySelector('#live-map-box > .busy'));

    await step('load as operator', async () => {
      await page.goto(`${url}/?token=${TOKEN}`);
      await until('role "operator"', async () => (await text('role')) === 'operator', 15000);
      await until('the map to load', mapReady, 60000);
      await shot('01-loaded.png');
    });

    await step(`select scene ${SCENE}`, async () => {
      await page.selectOption('[data-testid="scene-select"]', SCENE);
      await until('the map to load', mapReady, 60000);
      const scene = await page.inputValue('[data-testid="scene-select"]');
      if (scene !== SCENE) throw new Error(`scene select shows ${scene}`);
    });

    let plan;
    const canvasPoint = async (x, y) => {
      const p = await page.evaluate(([a, b]) => window.skyWorldToMap(a, b), [x, y]);
      const box = await page.locator('[data-testid="map-canvas"]').boundingBox();
      if (p[0] < 0 || p[1] < 0 || p[0] > box.width || p[1] > box.height)
        throw new Error(`world (${x}, ${y}) is off the map canvas`);
      return [box.x + p[0], box.y + p[1]];
    };
    const clickWorld = async (x, y, shift) => {
      const [cx, cy] = await canvasPoint(x, y);
      if (shift) await page.keyboard.down('Shift');
      await page.mouse.click(cx, cy);
      if (shift) await page.keyboard.up('Shift');
    };
    await step('set start and goal on the map', async () => {
      const map = await (await fetch(`${url}/api/scenes/${SCENE}/map`)).json();
      plan = chooseStartGoal(map);
      // Zoom in around the middle of the two, so the picks go through a transformed view.
      const [mx, my] = await canvasPoint((plan.start[0] + plan.goal[0]) / 2, (plan.start[1] + plan.goal[1]) / 2);
      await page.mouse.move(mx, my);
      await page.mouse.wheel(0, -150);
      await page.waitForTimeout(200);
      await clickWorld(plan.obstacle[0], plan.obstacle[1], false);
      const refusal = await text('message');
      if (!refusal.includes('inside an obstacle'))
        throw new Error(`a goal in an obstacle was not refused (message: "${refusal}")`);
      await clickWorld(plan.start[0], plan.start[1], true);
      // The goal is dragged towards +y: its heading (goal_yaw) is 90°.
      const [gx, gy] = await canvasPoint(plan.goal[0], plan.goal[1]);
      await page.mouse.move(gx, gy);
      await page.mouse.down();
      await page.mouse.move(gx, gy - 20, { steps: 4 });
      await page.mouse.move(gx, gy - 40, { steps: 4 });
      await page.mouse.up();
      const planText = await page.locator('#plan').innerText();
      if (planText.includes('not set')) throw new Error(`plan incomplete: ${planText}`);
      if (!/goal \([^)]*\) 90°/.test(planText)) throw new Error(`the dragged goal heading is not 90°: ${planText}`);
      await until('the map to say whether the straight line is blocked', async () =>
        /straight line (blocked|clear)/.test(await page.locator('#plan').innerText()), 10000);
      await page.click('[data-testid="mode-image"]');
      await until('the goal view image', () => page.evaluate(() => {
        const img = document.querySelector('[data-testid="goal-view"]');
        return img.complete && img.naturalWidth > 0 && img.offsetParent !== null;
      }), 30000);
      await shot('02-goal.png');
      await page.click('[data-testid="mode-point"]');
      const f = (p) => `(${p[0].toFixed(2)}, ${p[1].toFixed(2)})`;
      return `start ${f(plan.start)} goal ${f(plan.goal)}, ${Math.hypot(plan.goal[0] - plan.start[0],
        plan.goal[1] - plan.start[1]).toFixed(1)} m apart`;
    });

    let ended;
    await step('fly the expert', async () => {
      await page.selectOption('[data-testid="agent-select"]', 'expert');
      await page.selectOption('[data-testid="speed-select"]', '4');
      await page.click('[data-testid="fly-button"]');
      await until('telemetry of the new flight',
        async () => { const s = await stats(); return s.lastFlight && s.trailLength > 0; }, 30000);
      const a = await stats();
      await page.waitForTimeout(1200);
      const b = await stats();
      if (b.lastEnded) throw new Error('the flight ended before the second sample: fly a longer episode');
      if (!(b.framesPainted > a.framesPainted))
        throw new Error(`no frames painted in 1.2 s (${a.framesPainted} → ${b.framesPainted})`);
      if (!(b.trailLength > a.trailLength))
        throw new Error(`the trail did not grow in 1.2 s (${a.trailLength} → ${b.trailLength})`);
      await shot('03-flying.png');
      ended = await until('the flight to end',
        () => page.evaluate(() => window.skyStats.lastEnded), 120000, 250);
      if (ended.termination !== 'success')
        throw new Error(`termination ${ended.termination}, not success`);
      if (!(await page.locator('[data-testid="result-panel"]').isVisible()))
        throw new Error('the result panel is hidden');
      await shot('04-success.png');
      const s = await page.evaluate(() => window.skyStats);
      const lat = [...s.latencies].sort((x, y) => x - y);
      return `${ended.steps} steps, SPL ${ended.metrics.spl.toFixed(3)}, ${s.framesPainted} frames ` +
             `painted, ${s.telemetryReceived} telemetry, median latency ${lat[lat.length >> 1]?.toFixed(0)} ms`;
    });

    await step('replay the episode', async () => {
      if (ended.record === undefined) throw new Error('the ended event has no record id');
      await page.click('[data-testid="tab-replay"]');
      const row = page.locator(`[data-testid="episode-row"][data-id="${ended.record}"]`);
      await row.waitFor({ timeout: 10000 });
      const first = await page.locator('[data-testid="episode-row"]').first().getAttribute('data-id');
      if (first !== String(ended.record)) throw new Error(`newest row is #${first}, not #${ended.record}`);
      await row.click();
      await until('the timeline', () => page.locator('[data-testid="timeline-slider"]').isEnabled(), 15000);
      const fpv = () => page.evaluate(() =>
        document.querySelector('[data-testid="replay-fpv"]').toDataURL());
      const image0 = await until('the first replay frame', async () => {
        const u = await fpv();
        return u.length > 3000 && u;
      }, 10000);
      const step0 = (await stats()).replayStep;
      const max = Number(await page.getAttribute('[data-testid="timeline-slider"]', 'max'));
      await page.locator('[data-testid="timeline-slider"]').fill(String(Math.round(max / 2)));
      const step1 = await until('replayStep to change',
        async () => { const s = (await stats()).replayStep; return s !== step0 && s; }, 5000);
      await until('the replay frame to change', async () => (await fpv()) !== image0, 10000);
      await shot('05-replay.png');
      const [download] = await Promise.all([page.waitForEvent('download', { timeout: 30000 }),
                                            page.click('[data-testid="download-mcap"]')]);
      const mcapFile = path.join(out, download.suggestedFilename());
      await download.saveAs(mcapFile);
      const mcap = readFileSync(mcapFile);
      const magic = Buffer.from([0x89, 0x4d, 0x43, 0x41, 0x50, 0x30, 0x0d, 0x0a]);
      if (!mcap.subarray(0, 8).equals(magic) || !mcap.subarray(mcap.length - 8).equals(magic))
        throw new Error(`${download.suggestedFilename()} is not an MCAP file`);
      await page.click('[data-testid="use-frame-goal"]');
      await until('the Live tab in image mode', async () =>
        (await page.locator('#page-live').isVisible()) &&
        (await page.locator('[data-testid="mode-image"]').getAttribute('class'))?.includes('active'), 10000);
      await until('the goal view of the frame', () => page.evaluate(() => {
        const img = document.querySelector('[data-testid="goal-view"]');
        return img.complete && img.naturalWidth > 0 && img.dataset.view?.includes('/view?');
      }), 30000);
      return `episode #${ended.record}, step ${step0} → ${step1}, ${download.suggestedFilename()} ` +
             `${(mcap.length / 1e6).toFixed(1)} MB, frame used as image goal`;
    });

    await step('stop an image-goal flight', async () => {
      await page.selectOption('[data-testid="speed-select"]', '1');
      const before = await stats();
      await page.click('[data-testid="fly-button"]');
      await until('the new flight to stream', async () => {
        const s = await stats();
        return s.lastFlight !== before.lastFlight && s.trailLength > 5;
      }, 30000);
      await page.click('[data-testid="stop-button"]');
      const stopped = await until('the flight to end', () => page.evaluate(
        (record) => { const e = window.skyStats.lastEnded; return e && e.record !== record && e; },
        ended.record), 30000);
      if (stopped.termination !== 'stopped') throw new Error(`termination ${stopped.termination}, not stopped`);
      return `${stopped.mode} flight stopped after ${stopped.steps} steps`;
    });

    await step('compare expert and goal-follower', async () => {
      await page.click('[data-testid="tab-compare"]');
      await page.check('[data-testid="compare-agent-expert"]');
      await page.check('[data-testid="compare-agent-goal-follower"]');
      await until('the recorded episode in the source list', () => page.locator(
        `[data-testid="compare-source"] option[value="${ended.record}"]`).count(), 10000);
      await page.selectOption('[data-testid="compare-source"]', String(ended.record));
      await page.click('[data-testid="compare-run"]');
      await until('2 finished runs in the table and on the map', () => page.evaluate(() => {
        const rows = [...document.querySelectorAll('[data-testid="compare-row"]')];
        return rows.length === 2 && window.skyStats.compareTrails === 2 &&
               document.querySelector('#compare-status').textContent.includes('runs done') &&
               !document.querySelector('#compare-status').textContent.includes(' of ');
      }), 150000, 500);
      await shot('06-compare.png');
      const rows = await page.locator('[data-testid="compare-row"]').allInnerTexts();
      return rows.map((r) => r.split('\t').slice(0, 2).join(' ')).join('; ');
    });

    await step('export the figure', async () => {
      const save = async (testid, file) => {
        const [download] = await Promise.all([page.waitForEvent('download', { timeout: 15000 }),
                                              page.click(`[data-testid="${testid}"]`)]);
        const target = path.join(out, file);
        await download.saveAs(target);
        return readFileSync(target);
      };
      const svg = (await save('export-svg', 'figure.svg')).toString('utf8');
      if (!svg.startsWith('<svg') || (svg.match(/<polyline/g) ?? []).length !== 2)
        throw new Error('the SVG is not a figure with 2 trajectories');
      const png = await save('export-png', 'figure.png');
      if (png.readUInt32BE(0) !== 0x89504e47) throw new Error('the PNG download is not a PNG');
      await shot('07-export.png');
      return `figure.svg ${svg.length} B, figure.png ${png.length} B`;
    });

    await step('viewer cannot fly', async () => {
      const viewer = await context.newPage();
      await viewer.goto(`${url}/`);
      await until('role "viewer"', async () =>
        (await viewer.locator('[data-testid="role"]').innerText()) === 'viewer', 15000);
      const fly = viewer.locator('[data-testid="fly-button"]');
      if (!(await fly.isDisabled())) throw new Error('the Fly button is enabled for a viewer');
      const title = await fly.getAttribute('title');
      if (!/operator token/.test(title ?? '')) throw new Error(`tooltip "${title}" does not explain`);
      await viewer.screenshot({ path: path.join(out, '08-viewer.png') });
      await viewer.close();
    });

    await step('a second operator page takes control', async () => {
      const second = await context.newPage();
      await second.goto(`${url}/?token=${TOKEN}`);
      const control = (p) => p.locator('[data-testid="control"]').innerText();
      // The first page flew, so it holds control: the second says who does, and offers Take control.
      await until('the holder on the second page', async () => /operator page \d+ in control/.test(await control(second)), 15000);
      const fly2 = second.locator('[data-testid="fly-button"]');
      if (!(await fly2.isDisabled())) throw new Error('Fly is enabled on a page that is not in control');
      if (!/Take control/.test((await fly2.getAttribute('title')) ?? '')) throw new Error('the Fly tooltip does not say why');
      if (await second.locator('[data-testid="stop-button"]').isDisabled()) throw new Error('Stop is disabled');
      await second.click('[data-testid="take-control"]');
      await until('the second page in control', async () => (await control(second)) === '· in control', 10000);
      if (await fly2.isDisabled()) throw new Error('Fly is still disabled after taking control');
      await until('the first page to offer Take control', () => page.locator('[data-testid="take-control"]').isVisible(), 10000);
      if (!(await page.locator('[data-testid="fly-button"]').isDisabled())) throw new Error('the first page can still fly');
      await second.screenshot({ path: path.join(out, '09-take-control.png') });
      await second.close();
      await until('control free again on the first page', async () => (await control(page)) === '', 10000);
      return `${await control(page) || 'nobody'} in control after the second page closed`;
    });

    await step('connection lost banner', async () => {
      await page.click('[data-testid="tab-live"]');
      await stopServer(server);
      await until('the banner', () => page.locator('[data-testid="conn-banner"]').isVisible(), 10000);
      await shot('10-connection-lost.png');
    });

    if (pageErrors.length) throw new Error(`page errors: ${pageErrors.join('; ')}`);
  } finally {
    if (context) await context.close().catch(() => {});
    if (server) await stopServer(server);
    rmSync(tmp, { recursive: true, force: true });
  }
  console.log(`passed in ${seconds(started)} s; screenshots in ${out}`);
}

main().catch((e) => {
  console.error(`FAILED ${e.message}`);
  process.exit(1);
});
