// Browser tests of the web player (web/) in Debian's headless chromium, driven by puppeteer-core:
//  - weights: for every frame, window.facedrive.weightsAt(k) equals `facedrive play --dump-weights`
//    (weights and rotations within 1e-5), on the synthetic head (every mapping rule) and the ICT head,
//    and the mesh's morph influences after showing a frame are those weights;
//  - render: the ICT head is drawn (not blank), and jaw-open / jaw-closed frames differ at the mouth and
//    not at the forehead (screenshots in WORK/screens/);
//  - live: `facedrive serve --stream` pushes a known sequence; the page gets every frame in order with
//    the right values, and after a server restart it reconnects and resumes;
//  - errors: a malformed .glb, .fap and stream message each give a visible error and a console error.
// Usage: node web_player_test.mjs --facedrive BIN --source REPO --work DIR. Exit 77: skipped.
import { createRequire } from 'node:module';
import { spawn, execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const args = {};
for (let i = 2; i + 1 < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
const facedrive = path.resolve(args.facedrive);
const source = path.resolve(args.source);
const work = path.resolve(args.work);
const skip = (why) => {
  console.log(`SKIP: ${why}`);
  process.exit(77);
};
const chromium = process.env.FACEDRIVE_CHROMIUM || '/usr/bin/chromium';
if (!fs.existsSync(chromium)) skip(`no chromium at ${chromium} (apt-get install chromium)`);
const toolsRequire = createRequire(path.join(source, 'tools', 'package.json'));
let puppeteer, WebSocketServer;
try {
  puppeteer = (await import(pathToFileURL(toolsRequire.resolve('puppeteer-core')).href)).default;
  const ws = await import(pathToFileURL(toolsRequire.resolve('ws')).href);
  WebSocketServer = ws.WebSocketServer || ws.default.WebSocketServer || ws.default.Server;
} catch (e) {
  skip(`puppeteer-core / ws not installed in tools/node_modules (${e.message})`);
}
if (!fs.existsSync(path.join(source, 'web/node_modules/three/build/three.module.js'))) skip('three.js not installed in web/node_modules');
const { parseFapFile } = await import(pathToFileURL(path.join(source, 'web/js/fap_file.js')).href);

// The served folder: the heads made by make_test_heads.cmake and the test FAP files.
const data = path.join(source, 'tests/data/web');
for (const f of fs.readdirSync(data)) fs.copyFileSync(path.join(data, f), path.join(work, f));
const assets = process.env.FACEDRIVE_ASSETS || path.join(source, '..', 'shared', 'assets');
const joy = path.join(assets, 'fap/joy.fap');
if (fs.existsSync(joy)) fs.copyFileSync(joy, path.join(work, 'joy.fap'));
const screens = path.join(work, 'screens');
fs.mkdirSync(screens, { recursive: true });

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function startServer(extra, port = 0) {
  const proc = spawn(facedrive, ['serve', '--port', String(port), ...extra], { stdio: ['ignore', 'pipe', 'inherit'] });
  return new Promise((resolve, reject) => {
    let out = '';
    proc.stdout.on('data', (chunk) => {
      out += chunk;
      const m = out.match(/http:\/\/127\.0\.0\.1:(\d+)\//);
      if (m) resolve({ proc, port: Number(m[1]), url: `http://127.0.0.1:${m[1]}` });
    });
    proc.on('exit', (code) => reject(new Error(`facedrive serve exited (${code}) before serving: ${out}`)));
  });
}

function stopServer(server) {
  return new Promise((resolve) => {
    if (server.proc.exitCode !== null) return resolve();
    server.proc.removeAllListeners('exit');
    server.proc.on('exit', () => resolve());
    server.proc.kill('SIGTERM');
  });
}

async function waitFor(page, fn, arg, what, timeout = 20000) {
  try {
    await page.waitForFunction(fn, { timeout, polling: 50 }, arg);
  } catch (e) {
    throw new Error(`timed out waiting for ${what}`);
  }
}

const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--autoplay-policy=no-user-gesture-required'],
});

async function openPage(url) {
  const page = await browser.newPage();
  await page.setViewport({ width: 1000, height: 640 });
  page.consoleErrors = [];
  page.on('console', (m) => {
    if (m.type() === 'error') page.consoleErrors.push(m.text());
  });
  page.on('pageerror', (e) => page.consoleErrors.push(`uncaught: ${e.message}`));
  await page.goto(url);
  await page.waitForFunction(() => Boolean(window.facedrive && window.facedrive.ready), { timeout: 20000 });
  await page.evaluate(() => window.facedrive.ready);
  return page;
}

const results = [];
async function test(name, body) {
  const start = Date.now();
  try {
    await body();
    results.push({ name, ok: true });
    console.log(`PASS ${name} (${((Date.now() - start) / 1000).toFixed(1)} s)`);
  } catch (e) {
    results.push({ name, ok: false });
    console.log(`FAIL ${name}: ${e.stack || e.message}`);
  }
}
function check(condition, message) {
  if (!condition) throw new Error(message);
}

const files = await startServer(['--root', work]);

async function compareWeights(head, fap) {
  const dump = path.join(work, `${path.basename(head, '.afm.glb')}_${path.basename(fap, '.fap')}.jsonl`);
  execFileSync(facedrive, ['play', '--head', path.join(work, head), '--fap', path.join(work, fap), '--dump-weights', dump], { stdio: 'ignore' });
  const expected = fs.readFileSync(dump, 'utf8').trim().split('\n').map((l) => JSON.parse(l));
  const page = await openPage(`${files.url}/web/index.html?head=/${head}&fap=/${fap}`);
  const errors = await page.evaluate(() => window.facedrive.errors);
  check(errors.length === 0, `page errors: ${errors.join('; ')}`);
  const actual = await page.evaluate((n) => Array.from({ length: n }, (_, k) => window.facedrive.weightsAt(k)), expected.length);
  let worst = 0;
  let nonzero = 0;
  for (let k = 0; k < expected.length; ++k) {
    const e = expected[k];
    const a = actual[k];
    check(a.weights.length === e.weights.length, `frame ${k}: ${a.weights.length} weights in the page, ${e.weights.length} in C++`);
    e.weights.forEach((w, t) => {
      worst = Math.max(worst, Math.abs(w - a.weights[t]));
      if (w !== 0) ++nonzero;
    });
    for (const key of ['head_rotation', 'left_eye_rotation', 'right_eye_rotation']) {
      e[key].forEach((q, i) => (worst = Math.max(worst, Math.abs(q - a[key][i]))));
    }
    check(worst <= 1e-5, `frame ${k}: the page's pose differs from the C++ player's by ${worst}`);
  }
  check(nonzero > 0, 'no frame has a nonzero weight: the comparison proves nothing');
  for (const k of [0, Math.floor(expected.length / 2), expected.length - 1]) {
    await page.evaluate((i) => window.facedrive.showFrame(i), k);
    const applied = await page.evaluate(() => window.facedrive.appliedWeights());
    const d = Math.max(...expected[k].weights.map((w, t) => Math.abs(w - applied[t])));
    check(d <= 1e-5, `frame ${k}: the mesh's morph influences differ from the C++ weights by ${d}`);
  }
  console.log(`  ${head} + ${fap}: ${expected.length} frames, ${nonzero} nonzero weights, largest difference ${worst.toExponential(2)}`);
  await page.close();
}

await test('weights equal the C++ player (synthetic head, every mapping rule)', () => compareWeights('synthetic.afm.glb', 'mapping.fap'));
await test('weights equal the C++ player (ICT head)', async () => {
  // A real stream (Xface's joy.fap from the shared assets) when present, else the jaw sequence.
  await compareWeights('ict.afm.glb', fs.existsSync(path.join(work, 'joy.fap')) ? 'joy.fap' : 'jaw.fap');
});

await test('the ICT head renders, and the jaw opens where the mouth is', async () => {
  const page = await openPage(`${files.url}/web/index.html?head=/ict.afm.glb&fap=/jaw.fap`);
  const grab = async (k) => {
    await page.evaluate((i) => window.facedrive.showFrame(i), k);
    await page.screenshot({ path: path.join(screens, `ict_jaw_frame${k}.png`) });
    return page.evaluate((i) => {
      const gl = document.querySelector('#view canvas');
      const c = document.createElement('canvas');
      c.width = gl.width;
      c.height = gl.height;
      const ctx = c.getContext('2d');
      ctx.drawImage(gl, 0, 0);
      window[`pixels${i}`] = ctx.getImageData(0, 0, c.width, c.height);
      const d = window[`pixels${i}`].data;
      let head = 0;
      for (let p = 0; p < d.length; p += 4) if (Math.abs(d[p] - 232) + Math.abs(d[p + 1] - 232) + Math.abs(d[p + 2] - 232) > 24) ++head;
      return { head: head / (d.length / 4), scale: gl.width / gl.clientWidth };
    }, k);
  };
  const closed = await grab(0);
  await grab(1);
  check(closed.head > 0.05, `the screenshot is nearly blank (${(100 * closed.head).toFixed(1)}% head pixels)`);
  const region = await page.evaluate((scale) => {
    const a = window.pixels0;
    const b = window.pixels1;
    const meanDiff = (cx, cy, r) => {
      let sum = 0;
      let n = 0;
      for (let y = Math.round(cy - r); y <= cy + r; ++y)
        for (let x = Math.round(cx - r); x <= cx + r; ++x) {
          if (x < 0 || y < 0 || x >= a.width || y >= a.height) continue;
          const p = 4 * (y * a.width + x);
          sum += Math.abs(a.data[p] - b.data[p]) + Math.abs(a.data[p + 1] - b.data[p + 1]) + Math.abs(a.data[p + 2] - b.data[p + 2]);
          ++n;
        }
      return sum / Math.max(n, 1) / 3;
    };
    const f = (name) => window.facedrive.projectFdp(name);
    const upper = f('8.1'), chin = f('2.1'), brow = f('4.1') || f('4.2'), top = f('11.1');
    const r = Math.abs(chin.y - upper.y) * scale * 0.5;
    const mouth = meanDiff(((upper.x + chin.x) / 2) * scale, ((upper.y + chin.y) / 2) * scale, r);
    const forehead = top ? { x: (top.x + brow.x) / 2, y: (top.y + brow.y) / 2 } : { x: brow.x, y: brow.y - 2 * (chin.y - upper.y) };
    return { mouth, forehead: meanDiff(forehead.x * scale, forehead.y * scale, r) };
  }, closed.scale);
  console.log(`  head covers ${(100 * closed.head).toFixed(1)}% of the view; mean change jaw closed -> open: mouth ${region.mouth.toFixed(1)}, forehead ${region.forehead.toFixed(1)} (of 255)`);
  check(region.mouth > 8, `jaw open and closed hardly differ at the mouth (${region.mouth.toFixed(1)})`);
  check(region.forehead < 1, `jaw open changes the forehead (${region.forehead.toFixed(1)})`);
  await page.close();
});

await test('live: every streamed frame arrives in order, and a restarted server is rejoined', async () => {
  const sequence = parseFapFile(fs.readFileSync(path.join(work, 'stream.fap'), 'utf8'), 'stream.fap');
  const sums = new Map(sequence.frames.map((f) => [f.frameNumber, f.values.reduce((a, b) => a + b, 0)]));
  const order = sequence.frames.map((f) => f.frameNumber);
  const serveArgs = ['--head', path.join(work, 'synthetic.afm.glb'), '--fap', path.join(work, 'stream.fap'), '--stream'];
  let server = await startServer(serveArgs);
  const page = await openPage(`${server.url}/web/index.html`);
  const received = () => page.evaluate(() => window.facedrive.stats().live.received);
  await waitFor(page, () => window.facedrive.stats().live && window.facedrive.stats().live.received.length >= 50, null, '50 live frames');
  const verify = (frames, what) => {
    check(frames.length > 0, `${what}: no frames`);
    for (let i = 1; i < frames.length; ++i) {
      check(frames[i].sequence === frames[i - 1].sequence + 1, `${what}: frame ${frames[i - 1].sequence} followed by ${frames[i].sequence}`);
      const next = order[(order.indexOf(frames[i - 1].frame) + 1) % order.length];
      check(frames[i].frame === next, `${what}: FAP frame ${frames[i - 1].frame} followed by ${frames[i].frame}, expected ${next}`);
    }
    for (const f of frames) check(Math.abs(f.sum - sums.get(f.frame)) < 1e-9, `${what}: frame ${f.frame} has other values than the file's`);
  };
  const first = await received();
  verify(first, 'first server');
  const firstSession = first[0].session;
  await stopServer(server);
  await waitFor(page, () => /not connected/.test(document.getElementById('status').textContent), null, 'the page to notice the server is gone');
  server = await startServer(serveArgs, server.port);
  await waitFor(page, (s) => window.facedrive.stats().live.received.filter((r) => r.session !== s).length >= 30, firstSession, '30 frames from the restarted server');
  const second = (await received()).filter((r) => r.session !== firstSession);
  verify(second, 'restarted server');
  const stats = await page.evaluate(() => window.facedrive.stats());
  const ours = page.consoleErrors.filter((e) => e.startsWith('facedrive:'));
  check(stats.live.errors === 0 && ours.length === 0, `errors: ${ours.join('; ')}`);
  const lat = stats.live.latencies_ms.slice().sort((a, b) => a - b);
  console.log(`  ${first.length} + ${second.length} frames in order over ${stats.live.connections} connections; page ${stats.fps.toFixed(0)} frames/s; send -> applied median ${lat[Math.floor(lat.length / 2)].toFixed(1)} ms`);
  await page.close();
  await stopServer(server);
});

async function expectError(url, pattern, what) {
  const page = await openPage(url);
  const shown = await page.evaluate(() => {
    const box = document.getElementById('error');
    return box.hidden ? '' : box.textContent;
  });
  check(pattern.test(shown), `${what}: the page shows '${shown}', expected ${pattern}`);
  check(page.consoleErrors.some((e) => pattern.test(e)), `${what}: no console error matching ${pattern} (${page.consoleErrors.join('; ')})`);
  await page.screenshot({ path: path.join(screens, `error_${what}.png`) });
  await page.close();
  return shown;
}

await test('a malformed .glb, .fap or stream message shows an error', async () => {
  console.log('  ' + (await expectError(`${files.url}/web/index.html?head=/malformed.glb&fap=/jaw.fap`, /malformed\.glb: /, 'glb')));
  console.log('  ' + (await expectError(`${files.url}/web/index.html?head=/synthetic.afm.glb&fap=/malformed.fap`, /malformed\.fap:2: expected a mask line/, 'fap')));
  const wss = new WebSocketServer({ host: '127.0.0.1', port: 0 });
  await new Promise((r) => wss.on('listening', r));
  wss.on('connection', (socket) => {
    socket.send(JSON.stringify({ type: 'hello', protocol: 1, session: 'bad', frame_rate: 25, source: 'live', head: '', next_sequence: 0 }));
    socket.send(Buffer.from('FAP\x01 this message is far too short for its mask........'));
  });
  const url = `${files.url}/web/index.html?head=/synthetic.afm.glb&live=ws://127.0.0.1:${wss.address().port}/stream`;
  const page = await openPage(url);
  await waitFor(page, () => !document.getElementById('error').hidden, null, 'the stream error');
  const shown = await page.evaluate(() => document.getElementById('error').textContent);
  check(/FAP stream message: /.test(shown), `stream: the page shows '${shown}'`);
  check(page.consoleErrors.some((e) => /FAP stream message/.test(e)), 'stream: no console error');
  console.log(`  ${shown}`);
  await page.screenshot({ path: path.join(screens, 'error_stream.png') });
  await page.close();
  wss.close();
});

await stopServer(files);
await browser.close();
const failed = results.filter((r) => !r.ok);
console.log(`${results.length - failed.length} of ${results.length} browser tests passed`);
process.exit(failed.length ? 1 : 0);
