/**
 * Commanded versus actual velocity over time (uPlot): forward and left (cmd[0] vs vb[0], cmd[1]
 * vs vb[1], heading frame) in one chart and the yaw-rate command in another. Live flights keep a
 * rolling window (LiveSeries); a replay shows the whole episode with a cursor at its step.
 */
import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';

/** Columns of a plot: time (s), cmd forward, forward, cmd left, left, cmd yaw rate. */
export interface PlotSeries {
  t: number[];
  cmdForward: number[];
  forward: number[];
  cmdLeft: number[];
  left: number[];
  cmdYawRate: number[];
}

export const emptySeries = (): PlotSeries =>
  ({ t: [], cmdForward: [], forward: [], cmdLeft: [], left: [], cmdYawRate: [] });

const line = (label: string, stroke: string, dashed: boolean): uPlot.Series =>
  ({ label, stroke, width: 1.5, dash: dashed ? [5, 4] : undefined, points: { show: false } });

const HEIGHT_VELOCITY = 170;
const HEIGHT_YAW = 120;

export class Plots {
  private readonly velocity: uPlot;
  private readonly yawRate: uPlot;
  private cursorT: number | null = null;

  constructor(container: HTMLElement) {
    const width = Math.max(200, container.clientWidth);
    const cursorHook = (u: uPlot) => this.drawCursor(u);
    const common = (title: string, height: number): Omit<uPlot.Options, 'series'> => ({
      title,
      width,
      height,
      scales: { x: { time: false } },
      axes: [
        { stroke: '#9aa4b2', grid: { stroke: '#262d38' }, ticks: { stroke: '#262d38' } },
        { stroke: '#9aa4b2', grid: { stroke: '#262d38' }, ticks: { stroke: '#262d38' }, size: 44 },
      ],
      legend: { live: false },

      cursor: { sync: { key: 'velocity' } },
      hooks: { draw: [cursorHook] },
    });
    const data = [[], [], [], [], []] as uPlot.AlignedData;
    this.velocity = new uPlot({
      ...common('velocity (m/s) vs time (s)', HEIGHT_VELOCITY),
      series: [
        {},
        line('cmd fwd', '#4cc9f0', true),
        line('fwd', '#4cc9f0', false),
        line('cmd left', '#ffb703', true),
        line('left', '#ffb703', false),
      ],
    }, data, container);
    this.yawRate = new uPlot({
      ...common('yaw-rate command (rad/s)', HEIGHT_YAW),
      series: [{}, line('cmd yaw rate', '#c77dff', false)],
    }, [[], []], container);
    new ResizeObserver(() => {
      const w = Math.max(200, container.clientWidth);
      this.velocity.setSize({ width: w, height: HEIGHT_VELOCITY });
      this.yawRate.setSize({ width: w, height: HEIGHT_YAW });
    }).observe(container);
  }

  set(s: PlotSeries) {
    this.velocity.setData([s.t, s.cmdForward, s.forward, s.cmdLeft, s.left]);
    this.yawRate.setData([s.t, s.cmdYawRate]);
  }

  /** A vertical line at time t (s), or none. */
  setCursor(t: number | null) {
    this.cursorT = t;
    this.velocity.redraw(false, false);
    this.yawRate.redraw(false, false);
  }

  private drawCursor(u: uPlot) {
    if (this.cursorT === null) return;
    const x = u.valToPos(this.cursorT, 'x', true);
    const ctx = u.ctx;
    ctx.save();
    ctx.strokeStyle = '#ff5d8f';
    ctx.lineWidth = 2 * (window.devicePixelRatio || 1);
    ctx.beginPath();
    ctx.moveTo(x, u.bbox.top);
    ctx.lineTo(x, u.bbox.top + u.bbox.height);
    ctx.stroke();
    ctx.restore();
  }
}

/** The live plot data: the last `windowS` seconds of telemetry, pushed to the plots at 10 Hz. */
export class LiveSeries {
  private series = emptySeries();
  private timer = 0;

  constructor(private readonly plots: Plots, private readonly windowS = 20) {}

  push(t: number, cmd: [number, number, number], vb: [number, number]) {
    const s = this.series;
    s.t.push(t);
    s.cmdForward.push(cmd[0]);
    s.forward.push(vb[0]);
    s.cmdLeft.push(cmd[1]);
    s.left.push(vb[1]);
    s.cmdYawRate.push(cmd[2]);
    let old = 0;
    while (old < s.t.length && s.t[old] < t - this.windowS) ++old;
    if (old > 0) for (const column of Object.values(s) as number[][]) column.splice(0, old);
    if (!this.timer) this.timer = window.setTimeout(() => this.flush(), 100);
  }

  clear() {
    this.series = emptySeries();
    this.flush();
  }

  private flush() {
    window.clearTimeout(this.timer);
    this.timer = 0;
    this.plots.set(this.series);
  }
}
