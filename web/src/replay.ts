/**
 * The Replay tab: the recorded episodes (filtered by scene, agent, mode and termination) and,
 * for the one opened, a timeline over its 50 Hz steps with play/pause and a speed. The FPV shows
 * the recorded frame at or before the step, the map the trail up to it over the planned path,
 * the plots the whole episode with a cursor; all follow the timeline. "Download MCAP" saves the
 * recording for Foxglove or Lichtblick.
 */
import * as api from './api';
import { FrameView } from './fpv';
import { MapView } from './map_view';
import { Plots } from './plots';
import type { PlotSeries } from './plots';
import { protocol, STEP } from './protocol';
import type { AgentInfo, EpisodeDetail, EpisodeSummary, SceneEntry, StepRow, Vec2 } from './protocol';
import { stats } from './stats';
import { byId, download, el, fillSelect, fixed, reportError, setBusy } from './ui';

const SPEEDS = [0.25, 0.5, 1, 2, 4, 8];

export interface ReplayDeps {
  /** "Use this frame as goal": an image goal at this pose of this scene. */
  useAsGoal(scene: string, x: number, y: number, yaw: number): void;
}

/** The last index i with sorted[i] <= value, or -1. */
export function lastAtOrBefore(sorted: number[], value: number): number {
  let lo = 0;
  let hi = sorted.length - 1;
  let found = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (sorted[mid] <= value) {
      found = mid;
      lo = mid + 1;
    } else {
      hi = mid - 1;
    }
  }
  return found;
}

export class ReplayView {
  private readonly filters = {
    scene: byId<HTMLSelectElement>('filter-scene'),
    agent: byId<HTMLSelectElement>('filter-agent'),
    mode: byId<HTMLSelectElement>('filter-mode'),
    termination: byId<HTMLSelectElement>('filter-termination'),
  };
  private readonly list = byId('episode-list');
  private readonly slider = byId<HTMLInputElement>('timeline-slider');
  private readonly playButton = byId<HTMLButtonElement>('play-button');
  private readonly speed = byId<HTMLSelectElement>('replay-speed');
  private readonly stepLabel = byId('timeline-step');
  private readonly info = byId('replay-info');
  private readonly useFrame = byId<HTMLButtonElement>('use-frame-goal');
  private readonly downloadMcap = byId<HTMLButtonElement>('download-mcap');
  private readonly map = new MapView(byId<HTMLCanvasElement>('replay-map'));
  private readonly fpv = new FrameView(byId<HTMLCanvasElement>('replay-fpv'));
  private readonly plots = new Plots(byId('replay-plots'));
  private detail: EpisodeDetail | null = null;
  private frames = new Map<number, Promise<Blob>>();
  private shownFrame = -1;
  private index = 0;
  private playing = false;
  private listRequest = 0;

  constructor(private readonly deps: ReplayDeps) {
    fillSelect(this.speed, SPEEDS.map((s): [string, string] => [String(s), `${s}×`]), '1');
    for (const f of Object.values(this.filters)) f.onchange = () => this.refresh();
    byId('episodes-refresh').onclick = () => this.refresh();
    this.slider.oninput = () => {
      this.pause();
      this.setIndex(Number(this.slider.value));
    };
    this.playButton.onclick = () => (this.playing ? this.pause() : this.play());
    this.downloadMcap.onclick = () => void this.saveMcap();
    this.useFrame.onclick = () => {
      const row = this.detail?.steps[this.index];
      if (this.detail && row)
        this.deps.useAsGoal(this.detail.episode.scene_id, row[STEP.x], row[STEP.y], row[STEP.yaw]);
    };
  }

  setChoices(scenes: SceneEntry[], agents: AgentInfo[]) {
    const all = (label: string, values: string[]): [string, string][] =>
      [['', `all ${label}`], ...values.map((v): [string, string] => [v, v])];
    fillSelect(this.filters.scene, all('scenes', scenes.map((s) => s.id)));
    fillSelect(this.filters.agent, all('agents', agents.map((a) => a.name)));
    fillSelect(this.filters.mode, all('modes', protocol.modes));
    fillSelect(this.filters.termination, all('results', protocol.terminations));
  }

  /** Reloads the episode list with the filters. */
  async refresh() {
    const request = ++this.listRequest;
    const box = byId('episode-list-box');
    setBusy(box, 'Loading episodes…');
    try {
      const rows = await api.episodes({
        scene: this.filters.scene.value, agent: this.filters.agent.value,
        mode: this.filters.mode.value, termination: this.filters.termination.value,
      });
      if (request === this.listRequest) this.showList(rows);
    } catch (e) {
      reportError(e);
    } finally {
      if (request === this.listRequest) setBusy(box, null);
    }
  }

  async open(id: number) {
    this.pause();
    const box = byId('replay-map-box');
    setBusy(box, `Loading episode #${id}…`);
    try {
      const detail = await api.episode(id);
      const map = await api.sceneMap(detail.episode.scene_id);
      const image = await api.mapImage(map);
      this.detail = detail;
      this.frames = new Map();
      this.shownFrame = -1;
      this.fpv.clear();
      for (const tr of this.list.children)
        tr.classList.toggle('selected', (tr as HTMLElement).dataset.id === String(id));
      this.map.setMap(map, image);
      const e = detail.episode;
      const goal = e.goals[0];
      Object.assign(this.map.layers, {
        path: (e.reference_path ?? []).map((p): Vec2 => [p[0], p[1]]),
        start: { x: e.start_position[0], y: e.start_position[1], yaw: e.start_yaw },
        goal: goal ? { x: goal.position[0], y: goal.position[1], yaw: goal.yaw } : null,
      });
      this.plots.set(episodeSeries(detail.steps));
      this.slider.max = String(Math.max(0, detail.steps.length - 1));
      this.slider.disabled = this.playButton.disabled = this.useFrame.disabled =
        detail.steps.length === 0;
      this.downloadMcap.disabled = false;
      this.setIndex(0);
    } catch (e) {
      reportError(e);
    } finally {
      setBusy(box, null);
    }
  }

  /** Downloads the open episode as MCAP (episode-ID.mcap). */
  private async saveMcap() {
    const id = this.detail?.id;
    if (id === undefined) return;
    this.downloadMcap.disabled = true;
    try {
      download(await api.episodeMcap(id), `episode-${id}.mcap`);
    } catch (e) {
      reportError(e);
    } finally {
      this.downloadMcap.disabled = false;
    }
  }

  private showList(rows: EpisodeSummary[]) {
    this.list.replaceChildren(...rows.map((r) => {
      const tr = el('tr', { testid: 'episode-row', 'data-id': String(r.id) },
        el('td', {}, String(r.id)),
        el('td', {}, r.scene),
        el('td', {}, r.agent),
        el('td', {}, r.mode),
        el('td', { class: `termination ${r.termination}` },
           r.state === 'complete' ? r.termination : r.state.replace('_', ' ')),
        el('td', {}, String(r.steps)),
        el('td', {}, r.started_at.replace('T', ' ').replace(/\.\d+/, '').replace('Z', '')));
      if (r.id === this.detail?.id) tr.classList.add('selected');
      tr.onclick = () => void this.open(r.id);
      return tr;
    }));
    if (rows.length === 0)
      this.list.append(el('tr', {}, el('td', { colspan: '7', class: 'empty' }, 'no episodes')));
  }

  private setIndex(index: number) {
    const d = this.detail;
    if (!d || d.steps.length === 0) return;
    this.index = Math.max(0, Math.min(d.steps.length - 1, Math.round(index)));
    const row = d.steps[this.index];
    const step = row[STEP.step];
    const t = step / protocol.control_rate_hz;
    stats.replayStep = step;
    this.slider.value = String(this.index);
    this.stepLabel.textContent = `step ${step} · ${fixed(t)} s`;
    this.info.replaceChildren(
      el('div', {}, `#${d.id} · ${d.agent} · ${d.mode}`),
      el('div', {}, `${d.termination || d.state}`),
      el('div', {}, `step ${step}/${d.steps[d.steps.length - 1][STEP.step]}`));
    this.map.layers.trail = d.steps.slice(0, this.index + 1).map((r): Vec2 => [r[STEP.x], r[STEP.y]]);
    this.map.layers.drone = { x: row[STEP.x], y: row[STEP.y], yaw: row[STEP.yaw] };
    this.map.invalidate();
    this.plots.setCursor(t);
    this.showFrame(step);
  }

  private showFrame(step: number) {
    const d = this.detail;
    if (!d) return;
    const k = lastAtOrBefore(d.frame_steps, step);
    if (k < 0 || d.frame_steps[k] === this.shownFrame) return;
    const frameStep = d.frame_steps[k];
    this.shownFrame = frameStep;
    let blob = this.frames.get(frameStep);
    if (!blob) {
      blob = api.frame(d.id, frameStep);
      this.frames.set(frameStep, blob);
      blob.catch(() => this.frames.delete(frameStep));
    }
    blob.then((b) => {
      if (this.detail === d && this.shownFrame === frameStep) this.fpv.show(b);
    }).catch(reportError);
  }

  private play() {
    const d = this.detail;
    if (!d || d.steps.length === 0) return;
    if (this.index >= d.steps.length - 1) this.setIndex(0);
    this.playing = true;
    this.playButton.textContent = 'Pause';
    let position = this.index;
    let last = performance.now();
    const tick = (now: number) => {
      if (!this.playing || this.detail !== d) return;
      position += ((now - last) / 1000) * protocol.control_rate_hz * Number(this.speed.value);
      last = now;
      this.setIndex(position);
      if (this.index >= d.steps.length - 1) this.pause();
      else requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }

  private pause() {
    this.playing = false;
    this.playButton.textContent = 'Play';
  }
}

/** The plot columns of recorded step rows. */
export function episodeSeries(steps: StepRow[]): PlotSeries {
  const column = (k: number) => steps.map((r) => r[k]);
  return {
    t: steps.map((r) => r[STEP.step] / protocol.control_rate_hz),
    cmdForward: column(STEP.cmdVx),
    forward: column(STEP.vForward),
    cmdLeft: column(STEP.cmdVy),
    left: column(STEP.vLeft),
    cmdYawRate: column(STEP.cmdYawRate),
  };
}
