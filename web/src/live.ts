/**
 * The Live tab: follows the newest flight the server streams (its own or anyone's) and shows it
 * on the FPV canvas with the HUD, the map (planned path, trail, drone), the 3D view and the
 * velocity plots, then its metrics in the result panel when it ends. Older flights' messages
 * are ignored once a newer one has started.
 */
import * as api from './api';
import { eulerOf } from './geometry';
import { FrameView } from './fpv';
import { Hud } from './hud';
import { MapView } from './map_view';
import { LiveSeries, Plots } from './plots';
import { flightNumber } from './protocol';
import type { EndedDetail, Frame, SceneMap, ServerMessage, Telemetry, Vec2 } from './protocol';
import { addArrival, addDraw, addLatency, stats } from './stats';
import { byId, el, fixed, reportError, setBusy, showMessage } from './ui';
import { View3D } from './view3d';

/** Metres above the flight altitude where the 3D view cuts the point cloud. */
const CLOUD_CUT_ABOVE_ALTITUDE = 1;

export interface LiveDeps {
  /** A followed flight flies in another scene than the one loaded. */
  sceneChanged(scene: string): void;
}

export class LiveView {
  readonly map: MapView;
  private readonly fpv: FrameView;
  private readonly hud = new Hud(byId('hud'));
  private readonly view3d: View3D | null;
  private readonly series: LiveSeries | null;
  private readonly resultPanel = byId('result-panel');
  private scene: string | null = null;
  private flight: string | null = null;
  private flightNo = -1;
  private running = false;
  private trail: Vec2[] = [];

  /** `bench` leaves out the 3D view and the plots, to measure streaming alone. */
  constructor(private readonly deps: LiveDeps, bench: boolean) {
    this.map = new MapView(byId<HTMLCanvasElement>('map-canvas'));
    this.fpv = new FrameView(byId<HTMLCanvasElement>('fpv-canvas'), (renderUs) => {
      ++stats.framesPainted;
      addDraw(renderUs);
      requestAnimationFrame(() => addLatency(renderUs));
    });
    this.view3d = bench ? null : new View3D(byId('view3d'));
    this.series = bench ? null : new LiveSeries(new Plots(byId('live-plots')));
    byId('view3d').hidden = bench;
    byId('live-plots').hidden = bench;
  }

  /** Loads a scene's map (awaited) and point cloud (in the background). */
  async loadScene(scene: string): Promise<SceneMap | null> {
    this.scene = scene;
    const box = byId('live-map-box');
    this.map.setMap(null, null);
    setBusy(box, `Loading map of ${scene}…`);
    const view3d = this.view3d;
    if (view3d) {
      const box3d = byId('view3d');
      setBusy(box3d, 'Loading point cloud…');
      Promise.all([api.points(scene), api.sceneMap(scene)])
        .then(([points, map]) => {
          if (this.scene === scene) view3d.setCloud(points, map.altitude + CLOUD_CUT_ABOVE_ALTITUDE);
        })
        .catch(reportError)
        .finally(() => setBusy(box3d, null));
    }
    try {
      const map = await api.sceneMap(scene);
      const image = await api.mapImage(map);
      if (this.scene === scene) this.map.setMap(map, image);
      return map;
    } catch (e) {
      reportError(e);
      return null;
    } finally {
      setBusy(box, null);
    }
  }

  /** The followed flight while it runs. */
  runningFlight(): string | null {
    return this.running ? this.flight : null;
  }

  handle(m: ServerMessage) {
    switch (m.op) {
      case 'flight':
        if (this.follow(m.flight)) this.running = true;
        break;
      case 'path':
        if (this.follow(m.flight)) {
          this.map.layers.path = m.points.map((p): Vec2 => [p[0], p[1]]);
          this.map.invalidate();
          this.view3d?.setPath(m.points);
        }
        break;
      case 'telemetry':
        ++stats.telemetryReceived;
        if (this.follow(m.flight)) this.telemetry(m);
        break;
      case 'event':
        if (m.kind === 'ended') stats.lastEnded = m.detail;
        if (!this.follow(m.flight)) break;
        if (m.kind === 'started') {
          this.running = true;
          if (m.detail.scene !== this.scene) this.deps.sceneChanged(m.detail.scene);
        } else if (m.kind === 'ended') {
          this.running = false;
          this.showResult(m.flight, m.detail);
        } else {
          this.running = false;
          showMessage(`flight ${m.flight} failed: ${m.detail.message}`);
        }
        break;
      case 'stopping':
        showMessage(`stopping ${m.flight}`, 'info');
        break;
      default:
        break;
    }
  }

  frame(f: Frame) {
    if (!this.follow(`f${f.flight}`)) return;
    addArrival(f.renderUs);
    this.fpv.show(f.jpeg, f.renderUs);
  }

  /** True if `flight` is the followed flight, switching to it when it is newer. */
  private follow(flight: string): boolean {
    const n = flightNumber(flight);
    if (n < this.flightNo) return false;
    if (n === this.flightNo) return true;
    this.flight = flight;
    this.flightNo = n;
    this.running = false;
    this.trail = [];
    Object.assign(this.map.layers, { path: [], trail: this.trail, drone: null });
    this.map.invalidate();
    this.hud.clear();
    this.fpv.clear();
    this.series?.clear();
    this.view3d?.setPath([]);
    this.view3d?.clearTrail();
    this.resultPanel.hidden = true;
    stats.lastFlight = flight;
    stats.trailLength = 0;
    return true;
  }

  private telemetry(t: Telemetry) {
    const yaw = eulerOf(t.q).yaw;
    this.trail.push([t.p[0], t.p[1]]);
    stats.trailLength = this.trail.length;
    this.map.layers.drone = { x: t.p[0], y: t.p[1], yaw };
    this.map.invalidate();
    this.hud.update(t);
    this.series?.push(t.t, t.cmd, t.vb);
    this.view3d?.addPose(t.p, yaw);
  }

  private showResult(flight: string, r: EndedDetail) {
    const row = (label: string, value: string) =>
      el('tr', {}, el('th', {}, label), el('td', {}, value));
    this.resultPanel.replaceChildren(
      el('h2', {}, `Result · ${flight}`),
      el('div', { class: `termination ${r.termination}`, testid: 'termination' }, r.termination),
      el('table', { class: 'metrics' },
         row('agent', r.agent),
         row('SPL', fixed(r.metrics.spl, 3)),
         row('NE', `${fixed(r.metrics.ne)} m`),
         row('path length', `${fixed(r.metrics.path_length)} m`),
         row('steps', String(r.steps)),
         ...(r.record === undefined ? [] : [row('record', `#${r.record}`)])),
    );
    this.resultPanel.hidden = false;
  }
}
