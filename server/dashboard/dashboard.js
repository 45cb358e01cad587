// The dashboard's page: polls the JSON API (docs/dashboard.md) every few seconds and redraws what
// changed. Text from the server goes in through textContent, never as markup; the figures are
// images of the server's SVG files.
"use strict";

// Seconds between updates: 2, or the page's ?poll=S (0.25 to 60).
const kPollMs = (() => {
  const asked = Number(new URLSearchParams(location.search).get("poll"));
  return asked >= 0.25 && asked <= 60 ? 1000 * asked : 2000;
})();
const kJobsPerPage = 50;
const kFitRefreshMs = 10000;
const kStates = ["SUCCEEDED", "RUNNING", "QUEUED", "HELD", "FAILED", "DEAD", "CANCELLED", "SKIPPED"];
const kSymbols = {
  "liquid.bond_number": "Bo", "liquid.content": "V/Vp", "liquid.surface_tension_n_m": "γ",
  "hopper.outlet_width_m": "W_o", "hopper.half_angle_deg": "θ", "seed": "seed",
};

// What is shown. `generation` counts the selections: a refresh that started under another
// selection drops what it fetched.
const view = { sweep: null, job: null, page: 0, succeeded: -1, fitDrawnAt: 0, jobEvents: [],
               jobCursor: 0, generation: 0 };

function element(tag, text, className) {
  const e = document.createElement(tag);
  if (text !== undefined) e.textContent = text;
  if (className) e.className = className;
  return e;
}

// A run status, end reason or phase as text: the enum value's name without its prefix, in lower
// case ("RUN_STATUS_JAMMED": "jammed"), as the CLI writes it (wire/enum_text.hpp).
function enumText(name) {
  return String(name || "").replace(/^(RUN_STATUS|END_REASON|PHASE)_/, "").toLowerCase();
}

function significant(value, digits = 4) {
  if (value === undefined || value === null || value === "") return "";
  const number = Number(value);
  return Number.isFinite(number) ? String(Number(number.toPrecision(digits))) : String(value);
}

class Superseded extends Error {}

async function api(path) {
  const response = await fetch(path, { credentials: "same-origin" });
  if (response.status === 401) {
    location.reload();  // the server answers the login form
    throw new Error("logged out");
  }
  const text = await response.text();
  let body = null;
  try { body = JSON.parse(text); } catch { body = null; }
  if (!response.ok) throw new Error(`${path}: ${(body && body.error) || `HTTP ${response.status}`}`);
  if (body === null) throw new Error(`${path}: not JSON`);
  return body;
}

// api() for a refresh begun under selection `generation`: throws Superseded once it changed.
async function current(generation, path) {
  const body = await api(path);
  if (generation !== view.generation) throw new Superseded();
  return body;
}

function countsOf(sweep) {
  const counts = {};
  for (const c of sweep.counts || []) counts[c.state] = c.jobs;
  return counts;
}

function progressBar(bar, sweep) {
  bar.replaceChildren();
  const counts = countsOf(sweep);
  let left = 0;
  for (const state of kStates) {
    const n = counts[state] || 0;
    if (!n) continue;
    const span = element("span", undefined, state.toLowerCase());
    span.style.left = `${(100 * left) / sweep.jobs}%`;
    span.style.width = `${(100 * n) / sweep.jobs}%`;
    span.title = `${n} ${state.toLowerCase()}`;
    bar.append(span);
    left += n;
  }
}

function countsText(sweep) {
  const counts = countsOf(sweep);
  const parts = kStates.filter((s) => counts[s]).map((s) => `${counts[s]} ${s.toLowerCase()}`);
  return `${sweep.jobs} jobs: ${parts.join(", ")}${sweep.finished ? " — finished" : ""}`;
}

function parametersText(job) {
  return (job.parameters || [])
    .map((p) => `${kSymbols[p.key] || p.key} ${significant(p.value)}`)
    .join(", ");
}

function select(sweep, job) {
  const id = (text) => (/^\d{1,18}$/.test(text || "") ? text : null);
  sweep = id(sweep);
  job = sweep ? id(job) : null;
  const hash = sweep ? `#sweep=${sweep}` + (job ? `&job=${job}` : "") : "";
  if (location.hash !== hash) history.replaceState(null, "", location.pathname + location.search + hash);
  if (sweep !== view.sweep) {
    view.page = 0;
    view.succeeded = -1;
    view.fitDrawnAt = 0;
  }
  if (job !== view.job) {
    view.jobEvents = [];
    view.jobCursor = 0;
  }
  view.sweep = sweep;
  view.job = job;
  view.generation += 1;
  document.getElementById("sweep").classList.toggle("hidden", !sweep);
  document.getElementById("job").classList.toggle("hidden", !job);
  refresh();
}

async function drawSweeps(generation) {
  const list = await current(generation, "/api/sweeps?limit=200");
  const body = document.querySelector("#sweeps tbody");
  body.replaceChildren();
  for (const sweep of list.sweeps || []) {
    const row = element("tr");
    row.dataset.sweep = sweep.sweep_id;
    if (sweep.sweep_id === view.sweep) row.className = "selected";
    row.append(element("td", sweep.sweep_id, "num"), element("td", sweep.name || "(unnamed)"));
    const barCell = element("td");
    const bar = element("div", undefined, "bar");
    progressBar(bar, sweep);
    barCell.append(bar);
    row.append(barCell, element("td", sweep.jobs, "num"));
    row.addEventListener("click", () => select(sweep.sweep_id, null));
    body.append(row);
  }
  document.getElementById("no-sweeps").classList.toggle("hidden", (list.sweeps || []).length > 0);
}

function fitTable(headers, rows) {
  const table = element("table");
  const head = element("tr");
  for (const h of headers) head.append(element("th", h));
  table.append(element("thead"));
  table.tHead.append(head);
  const body = element("tbody");
  for (const r of rows) {
    const tr = element("tr");
    for (const cell of r) tr.append(element("td", cell));
    body.append(tr);
  }
  table.append(body);
  return table;
}

function parameterText(p, digits = 4) {
  if (!p) return "";
  return `${significant(p.value, digits)} [${significant(p.ci95_lower, 3)}, ${significant(p.ci95_upper, 3)}]`;
}

function drawFit(fit) {
  const box = document.getElementById("fit");
  box.replaceChildren();
  box.append(element("p", `${fit.runs} runs fitted` +
    (fit.jammed_runs ? `; ${fit.jammed_runs} jammed runs left out` : ""), "counts"));
  if ((fit.beverloo || []).length) {
    box.append(element("h4", "Beverloo per Bond number (C, k: value [95% CI])"));
    box.append(fitTable(["Bo", "V/Vp", "θ (°)", "widths", "C", "k", "R²", "C at dry k"],
      fit.beverloo.map((s) => [significant(s.bond_number), significant(s.liquid_content),
        significant(s.half_angle_deg), String((s.points || []).length),
        s.beverloo ? parameterText(s.beverloo.discharge_coefficient) : s.beverloo_error,
        s.beverloo ? parameterText(s.beverloo.empty_annulus_coefficient) : "",
        s.beverloo ? significant(s.beverloo.r_squared) : "",
        s.coefficient_at_dry_k ? parameterText(s.coefficient_at_dry_k) : (s.coefficient_at_dry_k_error || "")])));
  }
  const cbo = fit.coefficient_vs_bond;
  if (cbo && cbo.candidates && cbo.candidates.length) {
    box.append(element("h4", "C(Bo)" + (cbo.selected !== undefined
      ? `: ${cbo.candidates[cbo.selected].form}${cbo.selected_by_aic ? " (least AIC)" : ""}` : "")));
    box.append(fitTable(["form", "C0", "parameter", "AIC", "refused"],
      cbo.candidates.map((c) => [c.form, parameterText(c.dry_coefficient),
        c.bond_parameter ? `${c.bond_parameter_name} = ${parameterText(c.bond_parameter)}` : "",
        c.error ? "" : significant(c.aic), c.error || ""])));
  }
  if ((fit.critical_angle || []).length) {
    box.append(element("h4", "Critical half-angle θc (°)"));
    box.append(fitTable(["Bo", "V/Vp", "10% above plateau", "seeds: mean ± 95%", "broken line [95% CI]"],
      fit.critical_angle.map((s) => [significant(s.bond_number), significant(s.liquid_content),
        s.critical_angle_deg !== undefined ? significant(s.critical_angle_deg, 3) : s.error,
        s.critical_angle_per_seed_mean_deg !== undefined
          ? `${significant(s.critical_angle_per_seed_mean_deg, 3)} ± ${significant(s.critical_angle_ci95_half_width_deg, 3)}` : (s.spread_error || ""),
        s.broken_line ? `${significant(s.broken_line.critical_angle_deg, 3)} [${significant(s.broken_line.ci95_lower_deg, 3)}, ${significant(s.broken_line.ci95_upper_deg, 3)}]` : (s.broken_line_error || "")])));
  }
  for (const note of fit.notes || []) box.append(element("p", note, "counts"));
}

async function drawFigures(generation, sweepId, succeeded) {
  const { figures } = await current(generation, `/api/sweeps/${sweepId}/figures`);
  const box = document.getElementById("figures");
  box.replaceChildren();
  for (const f of figures) {
    const figure = element("figure");
    figure.dataset.figure = f.name;
    const image = element("img");
    image.alt = f.title;
    image.src = `${f.svg}?runs=${succeeded}`;  // a new address once more runs are drawn
    const caption = element("figcaption");
    for (const [label, address] of [["SVG", f.svg], ["CSV", f.csv]]) {
      const link = element("a", label);
      link.href = address;
      caption.append(link, " ");
    }
    figure.append(image, caption);
    box.append(figure);
  }
}

async function drawSweep(generation) {
  const sweepId = view.sweep;
  const sweep = await current(generation, `/api/sweeps/${sweepId}`);
  document.getElementById("sweep-title").textContent = `Sweep ${sweep.sweep_id}: ${sweep.name || "(unnamed)"}`;
  progressBar(document.getElementById("sweep-bar"), sweep);
  document.getElementById("sweep-counts").textContent = countsText(sweep);
  document.getElementById("fit-download").href = `/api/sweeps/${sweepId}/fit.json`;

  const pages = Math.max(1, Math.ceil(sweep.jobs / kJobsPerPage));
  view.page = Math.max(0, Math.min(view.page, pages - 1));
  document.getElementById("page-label").textContent =
    `jobs ${view.page * kJobsPerPage + 1}–${Math.min(sweep.jobs, (view.page + 1) * kJobsPerPage)} of ${sweep.jobs}`;
  document.getElementById("previous-page").disabled = view.page === 0;
  document.getElementById("next-page").disabled = view.page >= pages - 1;
  const page = await current(generation,
    `/api/sweeps/${sweepId}/results?offset=${view.page * kJobsPerPage}&limit=${kJobsPerPage}`);
  const body = document.querySelector("#jobs tbody");
  body.replaceChildren();
  for (const entry of page.results || []) {
    const job = entry.job;
    const row = element("tr");
    row.dataset.job = job.job_id;
    if (job.job_id === view.job) row.className = "selected";
    const summary = entry.result ? entry.result.summary : null;
    const progress = element("td");
    if (job.state === "RUNNING") {
      const phase = job.phase && job.phase !== "PHASE_UNSPECIFIED" ? enumText(job.phase) : "starting";
      progress.textContent = `${phase} ${significant(100 * job.discharged_fraction, 3)}%`;
    } else if (summary) {
      progress.textContent = enumText(summary.status) + (summary.end_reason ? ` (${enumText(summary.end_reason)})` : "");
    }
    const links = element("td");
    const json = element("a", "json");
    json.href = `/api/jobs/${job.job_id}/job.json`;
    links.append(json);
    if (summary) {
      const csv = element("a", "M(t) csv");
      csv.href = `/api/jobs/${job.job_id}/discharge.csv`;
      links.append(" ", csv);
    }
    for (const a of links.querySelectorAll("a")) a.addEventListener("click", (e) => e.stopPropagation());
    row.append(element("td", job.index, "num"), element("td", job.job_id, "num"),
      element("td", parametersText(job)),
      (() => { const td = element("td"); td.append(element("span", job.state.toLowerCase(), `state ${job.state.toLowerCase()}`)); return td; })(),
      progress,
      element("td", summary && summary.discharge_rate_kg_s !== undefined ? significant(summary.discharge_rate_kg_s) : "", "num"),
      element("td", job.attempts, "num"), links);
    row.addEventListener("click", () => select(view.sweep, job.job_id));
    body.append(row);
  }

  // The fit and the figures read every run of the sweep: redrawn when a run succeeded, at most
  // every kFitRefreshMs while the sweep runs, and once more when it is finished.
  const succeeded = countsOf(sweep).SUCCEEDED || 0;
  const due = sweep.finished || Date.now() - view.fitDrawnAt >= kFitRefreshMs;
  if (succeeded !== view.succeeded && due) {
    drawFit(await current(generation, `/api/sweeps/${sweepId}/fit`));
    await drawFigures(generation, sweepId, succeeded);
    view.succeeded = succeeded;  // only once drawn: a failed drawing is tried again
    view.fitDrawnAt = Date.now();
  }
}

// M(t) as a polyline with its axes: the live samples of a running job, or the stored curve.
function chart(points, title) {
  const ns = "http://www.w3.org/2000/svg";
  const width = 640, height = 300, left = 80, right = 20, top = 30, bottom = 45;
  const svg = document.createElementNS(ns, "svg");
  svg.setAttribute("viewBox", `0 0 ${width} ${height}`);
  const text = (x, y, content, anchor = "middle") => {
    const t = document.createElementNS(ns, "text");
    t.setAttribute("x", x); t.setAttribute("y", y); t.setAttribute("text-anchor", anchor);
    t.setAttribute("font-size", "12"); t.textContent = content;
    svg.append(t);
  };
  text(width / 2, 18, title);
  text(width / 2, height - 8, "time since the gate opened t (s)");
  text(16, height / 2, "discharged mass M (kg)");
  svg.lastChild.setAttribute("transform", `rotate(-90 16 ${height / 2})`);
  const xMax = Math.max(1e-9, ...points.map((p) => p[0]));
  const yMax = Math.max(1e-12, ...points.map((p) => p[1]));
  const x = (v) => left + ((width - left - right) * v) / xMax;
  const y = (v) => height - bottom - ((height - top - bottom) * v) / yMax;
  const axis = document.createElementNS(ns, "path");
  axis.setAttribute("d", `M${left},${top} V${height - bottom} H${width - right}`);
  axis.setAttribute("stroke", "#1d2733"); axis.setAttribute("fill", "none");
  svg.append(axis);
  for (let i = 0; i <= 4; ++i) {
    text(x((xMax * i) / 4), height - bottom + 16, significant((xMax * i) / 4, 3));
    text(left - 6, y((yMax * i) / 4) + 4, significant((yMax * i) / 4, 3), "end");
  }
  const line = document.createElementNS(ns, "polyline");
  line.setAttribute("points", points.map((p) => `${x(p[0]).toFixed(1)},${y(p[1]).toFixed(1)}`).join(" "));
  line.setAttribute("fill", "none"); line.setAttribute("stroke", "#2f6fb5"); line.setAttribute("stroke-width", "2");
  svg.append(line);
  return svg;
}

async function drawJob(generation) {
  const jobId = view.job;
  const entry = await current(generation, `/api/jobs/${jobId}`);
  const job = entry.job;
  document.getElementById("job-title").textContent = `Job ${job.job_id} (#${job.index}): ${parametersText(job)}`;
  const summary = entry.result ? entry.result.summary : null;
  const facts = [`state ${job.state.toLowerCase()}`, `attempts ${job.attempts}`];
  if (job.worker) facts.push(`worker ${job.worker}`);
  if (job.last_error) facts.push(`last error: ${job.last_error}`);
  if (summary) {
    facts.push(enumText(summary.status), `rate ${significant(summary.discharge_rate_kg_s)} kg/s`,
      `${summary.particles} particles`, `solver ${summary.solver_version} (${summary.source_revision})`);
  }
  document.getElementById("job-facts").textContent = facts.join(" · ");

  let points, title;
  if (summary && (summary.curve || []).length) {
    points = summary.curve.map((p) => [p.time_s, p.discharged_mass_kg]);
    title = `M(t) of job ${job.job_id}, ${summary.curve.length} samples`;
  } else {
    for (;;) {
      const page = await current(generation, `/api/jobs/${jobId}/events?after=${view.jobCursor}&limit=5000`);
      const events = page.events || [];
      for (const e of events) {
        view.jobCursor = e.cursor;
        // A new attempt starts the run again (or from its checkpoint): its samples alone.
        if (e.transition && e.transition.to === "RUNNING") view.jobEvents = [];
        if (e.sample && e.sample.phase === "PHASE_DISCHARGE") view.jobEvents.push([e.sample.time_s, e.sample.discharged_mass_kg]);
      }
      if (events.length < 5000) break;
    }
    points = view.jobEvents;
    title = job.state === "RUNNING"
      ? `live M(t) of job ${job.job_id} (${points.length} progress samples)`
      : `M(t) of job ${job.job_id}: no curve yet`;
  }
  const box = document.getElementById("job-chart");
  box.replaceChildren(chart(points.length ? points : [[0, 0]], title));
  box.dataset.samples = String(points.length);
}

// One refresh at a time; one asked for meanwhile (a click, the timer) runs right after it.
let refreshing = false;
let refreshAgain = false;
async function refresh() {
  if (refreshing) {
    refreshAgain = true;
    return;
  }
  refreshing = true;
  const generation = view.generation;
  const status = document.getElementById("status");
  try {
    await drawSweeps(generation);
    if (view.sweep) await drawSweep(generation);
    if (view.job) await drawJob(generation);
    status.textContent = `updated ${new Date().toLocaleTimeString()}`;
    status.classList.remove("error");
  } catch (error) {
    if (!(error instanceof Superseded)) {
      status.textContent = `not updated: ${error.message}`;
      status.classList.add("error");
    }
  } finally {
    refreshing = false;
    if (refreshAgain) {
      refreshAgain = false;
      refresh();
    }
  }
}

document.getElementById("previous-page").addEventListener("click", () => {
  view.page = Math.max(0, view.page - 1);
  refresh();
});
document.getElementById("next-page").addEventListener("click", () => { view.page += 1; refresh(); });
const fromHash = new URLSearchParams(location.hash.slice(1));
select(fromHash.get("sweep"), fromHash.get("job"));
setInterval(refresh, kPollMs);
