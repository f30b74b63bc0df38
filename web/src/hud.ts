/**
 * The head-up display over the live FPV: speed, altitude, attitude, clearance, goal distance,
 * step and time of the newest telemetry, redrawn at most once per animation frame.
 */
import { degrees, eulerOf } from './geometry';
import type { Telemetry } from './protocol';
import { el, fixed } from './ui';

export class Hud {
  private latest: Telemetry | null = null;
  private frameRequested = false;

  constructor(private readonly element: HTMLElement) {
    this.clear();
  }

  update(t: Telemetry) {
    this.latest = t;
    if (this.frameRequested) return;
    this.frameRequested = true;
    requestAnimationFrame(() => {
      this.frameRequested = false;
      if (this.latest) this.render(this.latest);
    });
  }

  clear() {
    this.latest = null;
    this.element.replaceChildren(el('div', {}, 'no flight'));
  }

  private render(t: Telemetry) {
    const { yaw, pitch, roll } = eulerOf(t.q);
    this.element.replaceChildren(
      this.line('flight', t.flight),
      this.line('step', `${t.step}  ·  ${fixed(t.t, 2)} s`),
      this.line('speed', `${fixed(Math.hypot(t.v[0], t.v[1], t.v[2]))} m/s`),
      this.line('alt', `${fixed(t.p[2])} m`),
      this.line('yaw', `${fixed(degrees(yaw), 1)}°`),
      this.line('roll', `${fixed(degrees(roll), 1)}°`),
      this.line('pitch', `${fixed(degrees(pitch), 1)}°`),
      this.line('clear', `${fixed(t.clearance)} m`),
      this.line('goal', `${fixed(t.goal_distance)} m`),
    );
  }

  private line(label: string, value: string): HTMLElement {
    return el('div', {}, el('span', { class: 'label' }, label), el('span', {}, value));
  }
}
