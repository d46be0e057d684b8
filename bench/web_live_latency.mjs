// End-to-end latency of the live path in a real browser: `facedrive live --realtime --serve` tracks a
// video at its frame rate and streams the FAPs; headless chromium (puppeteer-core) shows them with the
// web player. Prints the capture -> weights-applied latency (median, 95th percentile, over every frame the
// page applied), the stream's bytes per second (WebSocket payload, as counted by the page and the
// server), and the page's frames per second. Not a test: numbers depend on the machine's load.
// Usage: node bench/web_live_latency.mjs --facedrive BIN --model M.aam --head H.afm.glb --input VIDEO
//        [--seconds 20]
import { createRequire } from 'node:module';
import { spawn } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const args = { seconds: '20' };
for (let i = 2; i + 1 < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const toolsRequire = createRequire(path.join(root, 'tools', 'package.json'));
const puppeteer = (await import(pathToFileURL(toolsRequire.resolve('puppeteer-core')).href)).default;

const live = spawn(args.facedrive, ['live', '--model', args.model, '--head', args.head, '--input', args.input, '--realtime', '--serve', '0'],
  { stdio: ['ignore', 'pipe', 'pipe'] });
let stderr = '';
live.stderr.on('data', (c) => (stderr += c));
const url = await new Promise((resolve, reject) => {
  let out = '';
  live.stdout.on('data', (c) => {
    out += c;
    const m = out.match(/http:\/\/127\.0\.0\.1:(\d+)\//);
    if (m) resolve(m[0]);
  });
  live.on('exit', (code) => reject(new Error(`facedrive live exited (${code}): ${stderr}`)));
});
const browser = await puppeteer.launch({
  executablePath: process.env.FACEDRIVE_CHROMIUM || '/usr/bin/chromium',
  headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
const page = await browser.newPage();
await page.setViewport({ width: 1000, height: 640 });
await page.goto(`${url}web/index.html`);
await page.waitForFunction(() => window.facedrive && window.facedrive.stats().live && window.facedrive.stats().live.received.length > 0, { timeout: 60000, polling: 100 });
const start = await page.evaluate(() => ({ t: performance.now(), ...window.facedrive.stats().live, rendered: window.facedrive.stats().rendered }));
const fpsSamples = [];
for (let s = 0; s < Number(args.seconds) && live.exitCode === null; ++s) {
  await new Promise((r) => setTimeout(r, 1000));
  fpsSamples.push(await page.evaluate(() => window.facedrive.stats().fps));
}
const end = await page.evaluate(() => ({ t: performance.now(), ...window.facedrive.stats().live, rendered: window.facedrive.stats().rendered }));
await page.screenshot({ path: args.screenshot || 'web_live.png' });
await browser.close();
live.kill('SIGINT');
await new Promise((r) => live.on('exit', r));

const seconds = (end.t - start.t) / 1000;
const frames = end.received.length - start.received.length;
const lat = end.latencies_ms.slice(start.latencies_ms.length).sort((a, b) => a - b);
const q = (p) => lat[Math.min(lat.length - 1, Math.floor(p * lat.length))];
const sorted = fpsSamples.slice().sort((a, b) => a - b);
console.log(`frames received ${frames} in ${seconds.toFixed(1)} s (${(frames / seconds).toFixed(1)} frames/s), applied ${lat.length}, skipped ${end.skipped - start.skipped}`);
console.log(`latency capture -> weights applied: median ${q(0.5).toFixed(1)} ms, p95 ${q(0.95).toFixed(1)} ms, max ${lat[lat.length - 1].toFixed(1)} ms`);
console.log(`stream: ${((end.bytes - start.bytes) / seconds).toFixed(0)} payload bytes/s (${((end.bytes - start.bytes) / frames).toFixed(1)} bytes/frame + 2 bytes WebSocket header)`);
console.log(`page: median ${sorted[Math.floor(sorted.length / 2)].toFixed(1)} frames/s (rendered ${end.rendered - start.rendered} in ${seconds.toFixed(1)} s)`);
console.log(stderr.split('\n').filter((l) => /^live: (streamed|\d+ frames)/.test(l)).join('\n'));
