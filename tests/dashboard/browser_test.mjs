// The dashboard in a real browser (Debian's chromium, driven by playwright-core): a real
// hopper-server with --http and a real worker run a small sweep while the page is watched.
//   node browser_test.mjs BUILD_DIR SOURCE_DIR WORK_DIR [SCREENSHOT.png]
// Checks: the page asks for a login and refuses a wrong token; after the login it shows the
// sweep's progress advancing without a reload, a running job's live M(t), the fit and its
// figures once the sweep is done; a request without the token is refused (401) from the page's
// own origin. Exit 0 passed, 1 failed (saying what).
import { chromium } from "playwright-core";
import { spawn, execFileSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";

const [buildDir, sourceDir, workDir, screenshot] = process.argv.slice(2);
const clientToken = "dashboard-client-token-0123456789";
const workerToken = "dashboard-worker-token-0123456789";
const children = [];

function fail(message) {
  console.error(`FAILED: ${message}`);
  for (const child of children) child.kill("SIGTERM");
  process.exit(1);
}

function check(condition, message) {
  if (!condition) fail(message);
  console.log(`ok: ${message}`);
}

async function until(what, condition, timeoutMs) {
  const end = Date.now() + timeoutMs;
  for (;;) {
    const value = await condition();
    if (value) return value;
    if (Date.now() > end) fail(`timed out after ${timeoutMs / 1000} s waiting for ${what}`);
    await new Promise((resolve) => setTimeout(resolve, 100));
  }
}

function start(program, args, log) {
  const child = spawn(path.join(buildDir, program), args,
    { stdio: ["ignore", fs.openSync(path.join(workDir, log), "w"), fs.openSync(path.join(workDir, log), "a")] });
  children.push(child);
  return child;
}

fs.rmSync(workDir, { recursive: true, force: true });
fs.mkdirSync(workDir, { recursive: true });
const file = (name, text) => {
  fs.writeFileSync(path.join(workDir, name), text, { mode: 0o600 });
  return path.join(workDir, name);
};
const tokens = file("tokens", `client ${clientToken}\nworker ${workerToken}\n`);
const clientTokenFile = file("client.token", `${clientToken}\n`);
const workerTokenFile = file("worker.token", `${workerToken}\n`);
// The small flat hopper at three widths, two seeds each: six runs of a few seconds.
const sweepFile = file("dashboard.sweep.yaml",
  `name: browser-test\nscene: ${path.join(sourceDir, "scenes", "small-flat.yaml")}\n` +
  "combination: grid\naxes:\n  hopper.outlet_width_m: [0.0112, 0.01344, 0.01568]\n  seed: [1, 2]\n");

start("server/hopper-server", ["--db", path.join(workDir, "jobs.db"), "--tokens", tokens,
  "--listen", "127.0.0.1:0", "--port-file", path.join(workDir, "port"),
  "--http", "127.0.0.1:0", "--http-port-file", path.join(workDir, "http-port"),
  "--sample-interval-s", "0.05"], "server.log");
const readPort = (name) => {
  try { return fs.readFileSync(path.join(workDir, name), "utf8").trim(); } catch { return ""; }
};
await until("the server's ports", () => readPort("port") && readPort("http-port"), 20000);
const grpcAddress = `127.0.0.1:${readPort("port")}`;
const origin = `http://127.0.0.1:${readPort("http-port")}`;

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || "/usr/bin/chromium",
  // As root (the test machines) chromium needs --no-sandbox; the rest keep it off a closed
  // network's refused connections.
  args: ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync"],
});
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  const pageErrors = [];
  page.on("pageerror", (error) => pageErrors.push(String(error)));

  // The login form, a wrong token refused, the right one taken.
  let response = await page.goto(origin + "/");
  check(response.status() === 401 && await page.locator("input[name=token]").count() === 1,
    "without a token the page is the login form, answered 401");
  await page.fill("input[name=token]", "not-a-token-of-this-server");
  await Promise.all([page.waitForURL(origin + "/login"), page.click("#login")]);
  check(await page.locator("#message").innerText() !== "" && await page.locator("input[name=token]").count() === 1,
    "a wrong token is refused with a message");
  await page.fill("input[name=token]", clientToken);
  await Promise.all([page.waitForURL(origin + "/"), page.click("#login")]);
  check(await page.locator("#sweeps").count() === 1, "the right token opens the dashboard");
  const cookies = await page.context().cookies();
  check(cookies.length === 1 && cookies[0].httpOnly && cookies[0].sameSite === "Strict" &&
    !cookies[0].value.includes(clientToken), "the session cookie is HttpOnly, SameSite=Strict, and not the token");

  const hopper = path.join(buildDir, "client", "hopper");
  const submitted = JSON.parse(execFileSync(hopper, ["submit", "--json", sweepFile,
    "--server", grpcAddress, "--token-file", clientTokenFile]));
  const sweep = String(submitted.sweep_id);
  start("worker/hopper-worker", ["--server", grpcAddress, "--token-file", workerTokenFile,
    "--idle-poll-s", "0.1", "--sample-interval-s", "0.05"], "worker.log");

  await page.goto(`${origin}/?poll=0.3#sweep=${sweep}`);
  await page.evaluate(() => { window.notReloaded = true; });
  await until("the sweep in the list", () => page.locator(`#sweeps tr[data-sweep="${sweep}"]`).count(), 10000);
  check(await until("the sweep's title", async () =>
    (await page.locator("#sweep-title").innerText()) === `Sweep ${sweep}: browser-test`, 10000),
  "the sweep is shown");

  // Progress advances on the page by itself.
  const succeeded = async () => {
    const text = await page.locator("#sweep-counts").innerText();
    const match = text.match(/(\d+) succeeded/);
    return match ? Number(match[1]) : 0;
  };
  const seen = new Set([await succeeded()]);
  await until("a running job in the table", () => page.locator("#jobs .state.running").count(), 30000);

  // A running job's live M(t): its progress samples drawn while it runs.
  let live = false;
  for (let attempt = 0; attempt < 6 && !live; ++attempt) {
    const row = page.locator("#jobs tr", { has: page.locator(".state.running") }).first();
    if (await row.count() === 0) { await page.waitForTimeout(200); continue; }
    await row.click();
    const job = await row.getAttribute("data-job");
    const end = Date.now() + 15000;
    while (Date.now() < end) {
      const title = await page.locator("#job-chart svg text").first().textContent().catch(() => "");
      const samples = Number(await page.locator("#job-chart").getAttribute("data-samples") || 0);
      if (title.startsWith(`live M(t) of job ${job}`) && samples > 0) { live = true; break; }
      if (title.startsWith(`M(t) of job ${job}, `)) break;  // it ended before a discharge sample
      seen.add(await succeeded());
      await page.waitForTimeout(100);
    }
  }
  check(live, "a running job's live M(t) is drawn from its progress samples");

  await until("the sweep to finish", async () => {
    seen.add(await succeeded());
    return (await page.locator("#sweep-counts").innerText()).includes("finished");
  }, 120000);
  // The last count too: the page may have turned to "finished" after the count was read above.
  seen.add(await succeeded());
  check(seen.size >= 3 && seen.has(6), `progress advanced on the page: succeeded counts seen ${[...seen].sort()}`);
  check(await page.evaluate(() => window.notReloaded === true), "without a reload");

  // The fit and its figures: what the service's fit says, once the page has caught up with the
  // last run (it redraws the fit when the succeeded count changes).
  const fit = await (await page.request.get(`${origin}/api/sweeps/${sweep}/fit`)).json();
  const c = fit.beverloo[0].beverloo.discharge_coefficient.value;
  const fitText = await until("the fit of every run", async () => {
    const text = await page.locator("#fit").innerText();
    return text.includes(`${fit.runs} runs fitted`) ? text : null;
  }, 10000);
  check(fit.runs === 6 && /Beverloo per Bond number/.test(fitText),
    `the fit is shown: ${fit.runs} runs, the Beverloo table`);
  check(fitText.includes(String(Number(c.toPrecision(4)))), `the table shows the service's C = ${c.toPrecision(4)}`);
  const loaded = (name) => page.locator(`#figures figure[data-figure="${name}"] img`)
    .evaluate((image) => image.complete && image.naturalWidth > 0).catch(() => false);
  check(await until("the figures to load", async () =>
    await loaded("rate-vs-outlet-width") && await loaded("discharge-curves"), 10000),
  "the figures are drawn (M(t), rate against outlet width), as images of the server's SVG");

  const finishedRow = page.locator("#jobs tr[data-job]").first();
  const finishedJob = await finishedRow.getAttribute("data-job");
  await finishedRow.click();
  await until("the finished job's curve", async () =>
    ((await page.locator("#job-chart svg text").first().textContent().catch(() => "")) || "")
      .startsWith(`M(t) of job ${finishedJob}, `), 10000);
  const csv = await page.request.get(`${origin}/api/jobs/${finishedJob}/discharge.csv`);
  check(csv.status() === 200 && (await csv.text()).startsWith("time_s,discharged_mass_kg"), "a job's M(t) downloads as CSV");

  // From the page's own origin, a request without the cookie or token is refused.
  const anonymous = await browser.newContext();
  const refused = await anonymous.request.get(`${origin}/api/sweeps/${sweep}`);
  check(refused.status() === 401, "a request without the token is refused with 401");
  const refusedPage = await anonymous.request.get(`${origin}/api/sweeps/${sweep}/fit`);
  check(refusedPage.status() === 401, "the fit too");
  await anonymous.close();

  check(pageErrors.length === 0, `no script errors on the page${pageErrors.length ? ": " + pageErrors.join("; ") : ""}`);
  if (screenshot) {
    await page.goto(`${origin}/#sweep=${sweep}&job=${finishedJob}`);
    await until("the figures", () => loaded("rate-vs-outlet-width"), 10000);
    await page.waitForTimeout(500);
    await page.screenshot({ path: screenshot, fullPage: true });
    console.log(`wrote ${screenshot}`);
  }
} finally {
  await browser.close();
  for (const child of children) child.kill("SIGTERM");
}
console.log("PASSED");
