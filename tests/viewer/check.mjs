// Drives Debian's chromium against a running viewer (tests/viewer.rs starts `ww demo --viewer`):
// the page loads with every camera, the hands update, the features arrive, a plugin switch
// takes effect, and a screenshot is written. Exits non-zero with the reason on any failure.
// Usage: node check.mjs URL SCREENSHOT CAMERA PLUGIN
import { chromium } from 'playwright-core';

const [url, screenshot, camera, plugin] = process.argv.slice(2);
if (!plugin) throw new Error('usage: node check.mjs URL SCREENSHOT CAMERA PLUGIN');
const step = (m) => console.log(`viewer check: ${m}`);
const TIMEOUT = 60_000;

const browser = await chromium.launch({
  executablePath: process.env.WW_CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1500, height: 1000 } });
  page.setDefaultTimeout(TIMEOUT);
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });

  await page.goto(url);
  await page.waitForSelector('.camera-view[data-camera]');
  const cameras = await page.$$eval('.camera-view', (n) => n.map((x) => x.dataset.camera));
  step(`page loaded, cameras ${cameras.join(' ')}`);
  if (!cameras.includes(camera)) throw new Error(`no camera ${camera} on the page`);

  // The hands update: three different frames, each with finite positions.
  const frames = [];
  for (let i = 0; i < 3; i++) {
    const last = frames.at(-1) ?? '';
    await page.waitForFunction((l) => {
      const f = document.querySelector('#hands').dataset.frame;
      return f !== '' && f !== l;
    }, last);
    frames.push(await page.$eval('#hands', (n) => n.dataset.frame));
  }
  const left = await page.$$eval('#hand-left td', (c) => c.slice(0, 3).map((x) => Number(x.textContent)));
  if (!left.every(Number.isFinite)) throw new Error(`left hand not a position: ${left}`);
  step(`hands update: frames ${frames.join(' ')}, left hand ${left.join(' ')} m`);

  await page.waitForFunction(() => document.querySelector('#cameras-in-use').textContent.split(',').length === 3);
  step(`status: ${await page.$eval('#status', (n) => n.innerText.replace(/\s+/g, ' ').trim())}`);
  await page.waitForFunction(() => [...document.querySelectorAll('.camera-view')].every((n) => n.dataset.featureFrame));
  step('feature images arrive from every camera');

  const sel = `#camera-${camera}`;
  await page.waitForFunction((s) => document.querySelector(s).dataset.plugin, sel);
  const before = await page.$eval(sel, (n) => n.dataset.plugin);
  if (before === plugin) throw new Error(`${camera} already runs ${plugin}: nothing to switch`);
  await page.selectOption(`${sel} select`, plugin);
  await page.click(`${sel} button`);
  await page.waitForFunction(
    ([s, p]) => {
      const out = document.querySelector(`${s} output`).textContent;
      return out.startsWith('now ') || out.startsWith('refused') ? out : false;
    },
    [sel, plugin],
  );
  const reply = await page.$eval(`${sel} output`, (n) => n.textContent);
  if (!reply.startsWith(`now ${plugin}`)) throw new Error(`switch to ${plugin}: ${reply}`);
  const shown = await page.$eval(sel, (n) => n.dataset.plugin);
  if (shown !== plugin) throw new Error(`the page shows ${shown} after the switch`);
  // The new plugin's features keep coming.
  const after = Number(await page.$eval(sel, (n) => n.dataset.featureFrame));
  await page.waitForFunction(([s, f]) => Number(document.querySelector(s).dataset.featureFrame) > f + 2, [sel, after]);
  step(`plugin switch: ${camera} ${before} -> ${plugin} (${reply}); features go on`);

  await page.screenshot({ path: screenshot, fullPage: true });
  step(`screenshot ${screenshot}`);
  if (errors.length) throw new Error(`the page reported errors: ${errors.join('; ')}`);
} finally {
  await browser.close();
}
