/**
 * Counters the views update and tests read: `window.skyStats`, plus `window.skyWorldToMap`, the
 * live map's world → canvas-pixel transform, so a test can click a chosen world point.
 */
import type { EndedDetail } from './protocol';

export interface SkyStats {
  framesPainted: number;
  telemetryReceived: number;
  /** Points in the live trail. */
  trailLength: number;
  lastFlight: string | null;
  lastEnded: EndedDetail | null;
  /** Render-to-screen latency in ms, one per painted live frame (the last 10000), taken in the
   * first animation frame after the canvas was drawn. */
  latencies: number[];
  /** Render-to-canvas latency in ms, taken right after drawImage (the last 10000). */
  draws: number[];
  /** Render-to-arrival latency in ms, one per live frame received (the last 10000): the part of
   * `latencies` spent before the page decodes and paints. */
  arrivals: number[];
  /** Trajectories drawn on the compare map. */
  compareTrails: number;
  replayStep: number;
}

declare global {
  interface Window {
    skyStats: SkyStats;
    skyWorldToMap: (x: number, y: number) => [number, number] | null;
  }
}

export const stats: SkyStats = {
  framesPainted: 0,
  telemetryReceived: 0,
  trailLength: 0,
  lastFlight: null,
  lastEnded: null,
  latencies: [],
  draws: [],
  arrivals: [],
  compareTrails: 0,
  replayStep: 0,
};
window.skyStats = stats;

const MAX_LATENCIES = 10000;

function push(list: number[], ms: number) {
  if (list.length >= MAX_LATENCIES) list.shift();
  list.push(ms);
}

/** Milliseconds from a frame's render time (µs since the epoch, from its header) to now. */
function since(renderUs: number): number {
  return performance.timeOrigin + performance.now() - renderUs / 1000;
}

export function addLatency(renderUs: number) {
  push(stats.latencies, since(renderUs));
}

export function addDraw(renderUs: number) {
  push(stats.draws, since(renderUs));
}

export function addArrival(renderUs: number) {
  push(stats.arrivals, since(renderUs));
}
