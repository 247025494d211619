// Drives Debian's Chromium headless for tests/monitor.rs and prints what it saw as one JSON
// object on stdout; the Rust test makes the assertions.
//
//   node check.mjs monitor URL SCREENSHOT.png [STYLE_REQUEST_JSON]
//     Opens the monitor, samples the likelihood bars every 200 ms until two decided segments
//     are on the timeline (90 s at most), then counts the figure's poses, optionally submits the
//     re-stylisation form, and saves a screenshot.
//   node check.mjs report INDEX.html SCREENSHOT.png
//     Opens a report from disk and says, for each image, whether it loaded and its size.
import { chromium } from "playwright-core";

const [mode, target, screenshot, request] = process.argv.slice(2);
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
const out = { errors: [] };
try {
  const page = await browser.newPage({ viewport: { width: 1100, height: 640 } });
  page.on("pageerror", (e) => out.errors.push(String(e)));
  page.on("console", (m) => { if (m.type() === "error") out.errors.push(m.text()); });
  await page.goto(target);
  if (mode === "monitor") {
    await monitor(page);
  } else if (mode === "report") {
    await page.waitForLoadState("load");
    out.images = await page.$$eval("img", (images) => images.map((i) => ({
      src: i.getAttribute("src"), complete: i.complete, width: i.naturalWidth,
      height: i.naturalHeight,
    })));
    out.tables = await page.$$eval("table", (t) => t.length);
  } else {
    throw new Error(`unknown mode ${mode}`);
  }
  await page.screenshot({ path: screenshot, fullPage: mode === "report" });
} catch (e) {
  out.errors.push(`check.mjs: ${e}`);
} finally {
  await browser.close();
}
console.log(JSON.stringify(out));

async function monitor(page) {
  const performer = "section.performer";
  await page.waitForSelector(performer, { timeout: 30000 });
  const bars = () => page.$$eval(`${performer} .bar`, (list) =>
    Object.fromEntries(list.map((b) => [b.dataset.class, Number(b.dataset.value)])));
  const decided = `${performer} .timeline .segment:not(.open)`;
  out.samples = [];
  const deadline = Date.now() + 90000;
  while (Date.now() < deadline) {
    out.samples.push(await bars());
    if ((await page.$$(decided)).length >= 2) break;
    await page.waitForTimeout(200);
  }
  out.segments = await page.$$eval(decided, (list) => list.map((s) => ({
    action: s.dataset.action, style: s.dataset.style || null, text: s.textContent,
    width: s.getBoundingClientRect().width,
  })));
  out.poses = await page.$eval(`${performer} canvas.figure`,
    (c) => Number(c.dataset.poses || 0));
  out.connection = await page.$eval("#connection", (c) => c.dataset.state);
  out.counters = await page.$$eval(`${performer} [data-counter]`, (list) =>
    Object.fromEntries(list.map((d) => [d.dataset.counter, d.textContent])));
  out.restyle_shown = await page.$eval(`${performer} form.restyle`, (f) => !f.hidden);
  if (request) {
    const r = JSON.parse(request);
    await page.selectOption(`${performer} form.restyle select[name=from]`, r.from);
    await page.selectOption(`${performer} form.restyle select[name=to]`, r.to);
    await page.fill(`${performer} form.restyle input[name=weight]`, String(r.weight));
    await page.click(`${performer} form.restyle button[type=submit]`);
    await page.waitForFunction((sel) => document.querySelector(sel).textContent.length > 0,
      `${performer} form.restyle .answer`, { timeout: 10000 });
    out.answer = await page.$eval(`${performer} form.restyle .answer`, (a) => a.textContent);
    // Let a few restyled poses arrive for the screenshot.
    await page.waitForTimeout(1500);
    out.restyled_poses = await page.$eval(`${performer} canvas.figure`,
      (c) => Number(c.dataset.restyled || 0));
  }
}
