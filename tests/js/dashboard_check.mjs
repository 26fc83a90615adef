// The dashboard page (host/live/www) in a real browser: Debian's chromium, headless, driven by
// puppeteer-core (npm, pinned in the lock file). Opens URL at a laptop's size (1366×768), waits
// until the page has drawn from live data (window.vergenceDashboard.rendered), fails on any
// console error, page error, failed request or HTTP error, and saves a screenshot in OUTDIR.
//
//   node dashboard_check.mjs vision URL OUTDIR   images, map, joints, V_S, timeline and the head
//                                                controller's status drawn
//   node dashboard_check.mjs grid URL OUTDIR     a grid vehicle's map drawn
//   node dashboard_check.mjs monitor URL OUTDIR  the head alone (head monitor --live): its
//                                                joints and status drawn
//   node dashboard_check.mjs lost URL OUTDIR     drawn, then (the test kills the run after
//                                                OUTDIR/ready appears) the server banner shows;
//                                                (after OUTDIR/banner, the test starts a run on
//                                                the same port) the page reconnects, banner gone
//   node dashboard_check.mjs head URL OUTDIR     the head controller's status drawn (OUTDIR/ready);
//                                                its link lost: the head banner (OUTDIR/head-lost);
//                                                back: gone (OUTDIR/head-back); a /rosout ERROR:
//                                                the banner again. Decode errors are expected (the
//                                                test sends channels of changed types) and counted.
// Options: --settle S  seconds to wait after the page has drawn before the screenshot (2).
//
// It writes OUTDIR/result.json: {ok, mode, rendered, banners, connections, errors: [..],
// problems: [..], steps: [..]} and exits 0 if ok, 1 if not.
import puppeteer from "puppeteer-core";
import { writeFile, access } from "node:fs/promises";
import path from "node:path";

const [mode, url, outdir, ...rest] = process.argv.slice(2);
if (!["vision", "grid", "lost", "head", "monitor"].includes(mode) || !url || !outdir) {
  console.error("usage: node dashboard_check.mjs vision|grid|lost|head|monitor URL OUTDIR [--settle S]");
  process.exit(2);
}
const settleAt = rest.indexOf("--settle");
const settleS = settleAt >= 0 ? Number(rest[settleAt + 1]) : 2;

const result = { ok: false, mode, url, rendered: null, banners: null, connections: 0, errors: [],
                 problems: [], steps: [] };
const step = (text) => result.steps.push(`${new Date().toISOString()} ${text}`);
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const exists = (p) => access(p).then(() => true, () => false);

// What the page may log once the server is gone on purpose: its reconnection attempts.
let serverGone = false;
const expectedWhileGone = (text) =>
  /WebSocket connection to .* failed/.test(text) || /ERR_CONNECTION_REFUSED/.test(text);

const browser = await puppeteer.launch({
  executablePath: process.env.CHROMIUM ?? "/usr/bin/chromium",
  headless: true,
  // Root in a container: no sandbox. No GPU on a test machine.
  args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1366,768"],
  defaultViewport: { width: 1366, height: 768 },
});

async function finish(ok, why) {
  result.ok = ok && result.errors.length === 0;
  if (why) step(why);
  await writeFile(path.join(outdir, "result.json"), JSON.stringify(result, null, 1));
  await browser.close();
  process.exit(result.ok ? 0 : 1);
}

const page = await browser.newPage();
page.on("console", (m) => {
  if (m.type() !== "error") return;
  if (serverGone && expectedWhileGone(m.text())) return;
  result.errors.push(`console: ${m.text()}`);
});
page.on("pageerror", (e) => result.errors.push(`page error: ${e.message}`));
page.on("requestfailed", (r) => {
  const why = r.failure()?.errorText ?? "";
  if (serverGone && expectedWhileGone(why)) return;
  result.errors.push(`request failed: ${r.url()} ${why}`);
});
page.on("response", (r) => {
  if (r.status() >= 400) result.errors.push(`HTTP ${r.status()}: ${r.url()}`);
});

const dashboardState = () =>
  page.evaluate(() => {
    const d = window.vergenceDashboard;
    const shown = (id) => !document.getElementById(id).hidden;
    return d ? { rendered: { ...d.rendered }, banners: { ...d.banners }, connections: d.connections,
                 sections: { vision: shown("vision"), grid: shown("grid"), waiting: shown("waiting"),
                             headOnly: document.getElementById("vision").classList.contains("head-only") },
                 connected: d.connected, problems: [...d.problems], decodeErrors: d.decodeErrors,
                 handlerErrors: d.handlerErrors } : null;
  });
const record = (s) => {
  if (!s) return;
  result.rendered = s.rendered;
  result.banners = s.banners;
  result.connections = s.connections;
  result.sections = s.sections;
  result.problems = s.problems;
  result.decodeErrors = s.decodeErrors;
  result.handlerErrors = s.handlerErrors;
};

// Until `done(state)` or `seconds` pass.
async function waitFor(what, done, seconds) {
  const deadline = Date.now() + seconds * 1000;
  for (;;) {
    const s = await dashboardState();
    record(s);
    if (s && done(s)) {
      step(`${what}: yes`);
      return true;
    }
    if (Date.now() > deadline) {
      step(`${what}: not after ${seconds} s`);
      return false;
    }
    await sleep(200);
  }
}

const drawn = {
  // A run publishes the head controller's status too (/head/status, about 10 Hz).
  vision: (s) => s.rendered.images >= 5 && s.rendered.map >= 3 && s.rendered.joints >= 5 &&
                 s.rendered.volumes >= 3 && s.rendered.timeline >= 3 && s.rendered.head >= 3,
  grid: (s) => s.rendered.grid >= 2,
};
drawn.lost = drawn.vision;
drawn.head = (s) => s.rendered.head >= 5 && s.rendered.joints >= 5;
drawn.monitor = drawn.head;

// The head controller's banner as the test changes what the head says.
async function headPhases() {
  const text = (sel) => page.$eval(sel, (e) => (e.hidden ? "" : e.textContent));
  result.headText = await text("#head-status");
  await writeFile(path.join(outdir, "ready"), "");
  if (!(await waitFor("head banner shown", (s) => s.banners.head, 20))) await finish(false);
  result.headLostBanner = await text("#banner-head");
  result.headLostText = await text("#head-status");
  await page.screenshot({ path: path.join(outdir, "dashboard-head-lost.png") });
  await writeFile(path.join(outdir, "head-lost"), "");
  if (!(await waitFor("head banner gone", (s) => !s.banners.head, 20))) await finish(false);
  await writeFile(path.join(outdir, "head-back"), "");
  if (!(await waitFor("error banner shown", (s) => s.banners.head, 20))) await finish(false);
  result.errorBanner = await text("#banner-head");
  result.logText = await text("#log");
  await finish(true);
}

try {
  step(`open ${url}`);
  const response = await page.goto(url, { waitUntil: "load", timeout: 20000 });
  if (!response || !response.ok()) await finish(false, `the page: HTTP ${response?.status()}`);
  if (!(await waitFor("drawn from live data", drawn[mode], 45))) {
    await page.screenshot({ path: path.join(outdir, "dashboard.png") });
    await finish(false);
  }
  await sleep(settleS * 1000);
  record(await dashboardState());
  result.headText = await page.$eval("#head-status", (e) => e.textContent);
  await page.screenshot({ path: path.join(outdir, "dashboard.png") });
  step("screenshot dashboard.png");
  if (mode === "head") await headPhases();
  if (result.decodeErrors > 0 || result.handlerErrors > 0)
    await finish(false, `the page counted ${result.decodeErrors} decode and ${result.handlerErrors} other errors`);
  if (mode !== "lost") await finish(true);

  // The server goes away: the banner shows. Then a server on the same port: it goes.
  serverGone = true;
  await writeFile(path.join(outdir, "ready"), "");
  step("ready: waiting for the server to go");
  const shown = await waitFor("server banner shown", (s) => s.banners.server && !s.connected, 30);
  await page.screenshot({ path: path.join(outdir, "dashboard-lost.png") });
  if (!shown) await finish(false);
  const text = await page.$eval("#banner-server", (e) => (e.hidden ? "" : e.textContent));
  step(`banner: ${text}`);
  await writeFile(path.join(outdir, "banner"), text);
  const back = await waitFor("reconnected, banner gone",
                             (s) => s.connected && !s.banners.server && s.connections >= 2, 40);
  serverGone = false;
  if (back) await page.screenshot({ path: path.join(outdir, "dashboard-back.png") });
  await finish(back && text.includes("lost"));
} catch (e) {
  result.errors.push(`driver: ${e.message}`);
  await finish(false);
}
