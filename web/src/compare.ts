/**
 * The Compare tab: flies 2+ agents on one episode (the start and goal set on the live map, or a
 * recorded episode flown again), then overlays their trajectories on the scene map with a
 * metrics table, and exports the figure as PNG or SVG. The server queues the runs; the tab polls
 * /api/comparisons/{cid} until every run is recorded. Past comparisons can be reopened.
 */
import * as api from './api';
import { drawFigure, exportPng, exportSvg, RUN_COLOURS } from './figure_export';
import type { Figure } from './figure_export';
import { protocol } from './protocol';
import type {
  AgentInfo, ClientMessage, ComparisonDetail, ComparisonSummary, FlySpec, Role, ServerMessage, Vec2,
} from './protocol';
import { stats } from './stats';
import { byId, el, fillSelect, fixed, gate, reportError, setBusy, showMessage } from './ui';

const POLL_MS = 1000;
const FROM_MAP = 'map';

export interface CompareDeps {
  send(m: ClientMessage): boolean;
  /** The flight set on the live map, or why there is none. */
  mapSpec(): FlySpec | string;
  speed(): number;
}

export class CompareView {
  private readonly source = byId<HTMLSelectElement>('compare-source');
  private readonly agentsBox = byId('compare-agents');
  private readonly run = byId<HTMLButtonElement>('compare-run');
  private readonly status = byId('compare-status');
  private readonly table = byId('compare-table');
  private readonly past = byId('comparison-list');
  private readonly canvas = byId<HTMLCanvasElement>('compare-map');
  private readonly pngButton = byId<HTMLButtonElement>('export-png');
  private readonly svgButton = byId<HTMLButtonElement>('export-svg');
  private figure: Figure | null = null;
  private shown: string | null = null;
  /** The comparison this page started, and its flights that have not ended yet. */
  private watching: string | null = null;
  private watchedFlights = new Set<string>();
  private pollTimer = 0;
  /** Bumped by every open(), so only the newest request shows its answer and polls on. */
  private request = 0;

  constructor(private readonly deps: CompareDeps) {
    this.run.onclick = () => this.start();
    this.pngButton.onclick = () => {
      if (this.figure) exportPng(this.canvas, `${this.shown}.png`).catch(reportError);
    };
    this.svgButton.onclick = () => {
      const fig = this.figure;
      if (!fig) return;
      api.dataUrl(fig.map.image.url)
        .then((href) => exportSvg(fig, href, `${this.shown}.svg`))
        .catch(reportError);
    };
    this.setRole(null);
  }

  setAgents(agents: AgentInfo[]) {
    this.agentsBox.replaceChildren(...agents.map((a) => el('label', { class: 'check', title: a.description },
      el('input', { type: 'checkbox', value: a.name, testid: `compare-agent-${a.name}` }), a.name)));
  }

  setRole(role: Role | null, busy = '') {
    gate(this.run, role, busy);
  }

  /** Reloads the episode choices and the past comparisons. */
  async refresh() {
    try {
      const [episodes, comparisons] = await Promise.all([api.episodes(), api.comparisons()]);
      const keep = this.source.value;
      fillSelect(this.source, [
        [FROM_MAP, 'the current start/goal on the map'],
        ...episodes.filter((e) => e.state === 'complete').map((e): [string, string] =>
          [String(e.id), `#${e.id} · ${e.scene} · ${e.agent} · ${e.mode} · ${e.termination}`]),
      ], keep || FROM_MAP);
      this.showPast(comparisons);
    } catch (e) {
      reportError(e);
    }
  }

  handle(m: ServerMessage) {
    if (m.op === 'comparison') {
      this.watching = m.comparison;
      this.watchedFlights = new Set(m.flights.map((f) => f.flight));
      this.status.textContent = `${m.comparison}: ${m.flights.length} runs queued`;
      void this.open(m.comparison);
    } else if (m.op === 'event' && m.kind !== 'started' && this.watchedFlights.delete(m.flight)) {
      if (this.watching && this.shown === this.watching) void this.open(this.watching);
    }
  }

  private start() {
    const agents = [...this.agentsBox.querySelectorAll<HTMLInputElement>('input:checked')]
      .map((i) => i.value);
    if (agents.length < 2 || agents.length > protocol.max_compare_agents) {
      showMessage(`choose 2 to ${protocol.max_compare_agents} agents to compare`);
      return;
    }
    let message: ClientMessage;
    if (this.source.value === FROM_MAP || !this.source.value) {
      const spec = this.deps.mapSpec();
      if (typeof spec === 'string') {
        showMessage(`cannot compare: ${spec}`);
        return;
      }
      message = { op: 'compare', agents, ...spec };
    } else {
      message = { op: 'compare', from: Number(this.source.value), agents, speed: this.deps.speed() };
    }
    if (!this.deps.send(message)) showMessage('not connected to the server');
  }

  /** Shows a comparison and keeps polling it until every run is recorded. */
  private async open(cid: string) {
    window.clearTimeout(this.pollTimer);
    const request = ++this.request;
    this.shown = cid;
    const box = byId('compare-figure-box');
    if (!this.figure) setBusy(box, `Loading ${cid}…`);
    let detail: ComparisonDetail;
    try {
      detail = await api.comparison(cid);
    } catch (e) {
      if (request !== this.request) return;
      // A comparison just started may not be readable until its runs are recorded.
      if (cid === this.watching && this.watchedFlights.size > 0) {
        this.pollTimer = window.setTimeout(() => void this.open(cid), POLL_MS);
      } else {
        setBusy(box, null);
        reportError(e);
      }
      return;
    }
    if (request !== this.request) return;
    try {
      await this.show(detail);
    } catch (e) {
      reportError(e);
    } finally {
      setBusy(box, null);
    }
    if (request !== this.request) return;
    const done = detail.runs.filter((r) => r.state !== 'in_flight' && r.result).length;
    const all = detail.runs.length;
    const finished = all > 0 && detail.runs.every((r) => r.state === 'complete' || r.state === 'incomplete');
    this.status.textContent = finished ? `${cid}: ${all} runs done` : `${cid}: ${done} of ${all} runs done…`;
    if (finished) void this.refresh();
    else this.pollTimer = window.setTimeout(() => void this.open(cid), POLL_MS);
  }

  private async show(d: ComparisonDetail) {
    const map = await api.sceneMap(d.scene);
    const image = await api.mapImage(map);
    const goal = d.episode.goals[0];
    const runs = d.runs.map((r, i) => ({
      agent: r.agent,
      colour: RUN_COLOURS[i % RUN_COLOURS.length],
      trajectory: (r.result?.trajectory ?? []).map((p): Vec2 => [p[0], p[1]]),
      collided: r.result?.termination === 'collision',
    }));
    this.figure = {
      map, image, runs,
      title: `${d.comparison} · ${d.scene} · ${d.mode}`,
      start: [d.episode.start_position[0], d.episode.start_position[1]],
      goal: goal ? [goal.position[0], goal.position[1]] : null,
    };
    stats.compareTrails = drawFigure(this.canvas, this.figure);
    this.pngButton.disabled = this.svgButton.disabled = false;
    this.table.replaceChildren(...d.runs.map((r, i) => {
      const m = r.result?.metrics;
      return el('tr', { testid: 'compare-row', 'data-agent': r.agent },
        el('td', {}, el('span', { class: 'swatch', style: `background:${runs[i].colour}` }), r.agent),
        el('td', { class: `termination ${r.termination}` }, r.termination || r.state.replace('_', ' ')),
        el('td', {}, m ? (m.success ? 'yes' : 'no') : '—'),
        el('td', {}, fixed(m?.spl, 3)),
        el('td', {}, fixed(m?.ne)),
        el('td', {}, fixed(m?.path_length)),
        el('td', {}, r.result ? String(r.result.steps) : '—'));
    }));
  }

  private showPast(rows: ComparisonSummary[]) {
    this.past.replaceChildren(...rows.map((c) => {
      const tr = el('tr', { testid: 'comparison-row', 'data-id': c.comparison },
        el('td', {}, c.comparison), el('td', {}, c.scene), el('td', {}, c.mode),
        el('td', {}, c.agents.join(', ')));
      tr.onclick = () => void this.open(c.comparison);
      return tr;
    }));
    if (rows.length === 0) this.past.append(el('tr', {}, el('td', { class: 'empty' }, 'none yet')));
  }
}
