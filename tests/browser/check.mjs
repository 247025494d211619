// Drives a headless browser for tests/monitor.rs and prints what it saw as one JSON object on
// stdout; the Rust test makes the assertions.
//
//   node check.mjs monitor URL SCREENSHOT.png [STYLE_REQUEST_JSON]
//     Opens the monitor, samples the likelihood bars every 200 ms until two decided segments
//     are on the timeline, and every action named in MONITOR_UNTIL (comma-separated) is among
//     them and has led the bars in a sample (90 s at most), then counts the figure's poses, optionally submits the re-stylisation
//     form, and saves a screenshot.
//   node check.mjs report INDEX.html SCREENSHOT.png
//     Opens a report from disk and says, for each image, whether it loaded and its size.
//
// BROWSER=chromium (the default) runs Debian's Chromium with Playwright; BROWSER=firefox runs
// Debian's Firefox ESR with Puppeteer over WebDriver BiDi. Neither downloads a browser.

const [mode, target, screenshot, request] = process.argv.slice(2);
const kind = process.env.BROWSER || "chromium";
const until = (process.env.MONITOR_UNTIL || "").split(",").filter((a) => a);
const viewport = { width: 1100, height: 640 };
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

async function open() {
  if (kind === "firefox") {
    const puppeteer = (await import("puppeteer-core")).default;
    const browser = await puppeteer.launch({
      browser: "firefox",
      executablePath: process.env.FIREFOX || "/usr/bin/firefox-esr",
      headless: true,
      extraPrefsFirefox: { "network.proxy.type": 0 },
    });
    const page = await browser.newPage();
    await page.setViewport(viewport);
    return { browser, page };
  }
  const { chromium } = await import("playwright-core");
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
    args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync"],
  });
  return { browser, page: await browser.newPage({ viewport }) };
}

const out = { browser: kind, errors: [] };
const { browser, page } = await open();
try {
  page.on("pageerror", (e) => out.errors.push(String(e)));
  page.on("console", (m) => { if (m.type() === "error") out.errors.push(m.text()); });
  await page.goto(target);
  if (mode === "monitor") {
    await monitor(page);
  } else if (mode === "report") {
    // Every image has loaded or failed.
    for (let i = 0; i < 100; i++) {
      if (await page.$$eval("img", (list) => list.every((img) => img.complete))) break;
      await sleep(100);
    }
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
  // Each query runs in one evaluate: with Puppeteer, $$eval finds the elements in one round
  // trip and reads them in another, and the timeline may have been redrawn in between.
  const bars = () => page.evaluate((sel) => Object.fromEntries([...document.querySelectorAll(sel)]
    .map((b) => [b.dataset.class, Number(b.dataset.value)])), `${performer} .bar`);
  const decided = `${performer} .timeline .segment:not(.open)`;
  out.samples = [];
  const deadline = Date.now() + 90000;
  // Actions whose bar has led (above one half) in some sample: the page may connect at the
  // end of a walk, so its decided walk arrives when the bars already show the run.
  const led = new Set();
  while (Date.now() < deadline) {
    const sample = await bars();
    out.samples.push(sample);
    for (const [action, p] of Object.entries(sample)) if (p > 0.5) led.add(action);
    const actions = await page.evaluate((sel) => [...document.querySelectorAll(sel)]
      .map((s) => s.dataset.action), decided);
    if (actions.length >= 2 && until.every((a) => actions.includes(a) && led.has(a))) break;
    await sleep(200);
  }
  out.segments = await page.evaluate((sel) => [...document.querySelectorAll(sel)].map((s) => ({
    action: s.dataset.action, style: s.dataset.style || null, text: s.textContent,
    style_familiarity: s.dataset.styleFamiliarity === undefined ? null
      : Number(s.dataset.styleFamiliarity),
    unfamiliar: s.classList.contains("unfamiliar"),
    width: s.getBoundingClientRect().width,
  })), decided);
  out.poses = await page.$eval(`${performer} canvas.figure`,
    (c) => Number(c.dataset.poses || 0));
  out.connection = await page.$eval("#connection", (c) => c.dataset.state);
  out.counters = await page.evaluate((sel) => Object.fromEntries([...document.querySelectorAll(sel)]
    .map((d) => [d.dataset.counter, d.textContent])), `${performer} [data-counter]`);
  out.restyle_shown = await page.$eval(`${performer} form.restyle`, (f) => !f.hidden);
  // Turn the figure: drag 100 px to the right across it.
  const figure = `${performer} canvas.figure`;
  const yaw = () => page.$eval(figure, (c) => Number(c.dataset.yaw));
  out.yaw_before = await yaw();
  const box = await page.$eval(figure, (c) => {
    const r = c.getBoundingClientRect();
    return { x: r.x + r.width / 2, y: r.y + r.height / 2 };
  });
  await page.mouse.move(box.x, box.y);
  await page.mouse.down();
  for (let k = 1; k <= 10; k++) await page.mouse.move(box.x + 10 * k, box.y);
  await page.mouse.up();
  await sleep(300);
  out.yaw_after = await yaw();
  if (request) {
    const r = JSON.parse(request);
    const form = `${performer} form.restyle`;
    // Set as a user would: choose, slide, press Apply.
    await page.$eval(form, (f, r) => {
      f.elements.from.value = r.from;
      f.elements.to.value = r.to;
      f.elements.weight.value = String(r.weight);
      f.elements.weight.dispatchEvent(new Event("input"));
    }, r);
    await page.click(`${form} button[type=submit]`);
    const answer = () => page.$eval(`${form} .answer`, (a) => a.textContent);
    for (let i = 0; i < 100 && !(await answer()); i++) await sleep(100);
    out.answer = await answer();
    // Let a few restyled poses arrive for the screenshot.
    await sleep(1500);
    out.restyled_poses = await page.$eval(`${performer} canvas.figure`,
      (c) => Number(c.dataset.restyled || 0));
  }
}
