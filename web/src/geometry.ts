/**
 * Pure geometry of the client: world ↔ map-image pixels, quaternion angles, and the free-space
 * grid of a scene map that decides whether a start or goal may be set (the server's own rule:
 * a free cell, and start and goal in one 8-connected free region).
 */
import type { Quat, SceneMap, Vec2 } from './protocol';

type MapImage = SceneMap['image'];

/**
 * World (x, y) to map-image coordinates as drawn: pixel (u, v) covers [u, u+1) × [v, v+1), and
 * PROTOCOL.md places world (north_west.x + u·mpp, north_west.y − v·mpp) at its centre.
 */
export function worldToPixel(image: MapImage, x: number, y: number): Vec2 {
  const mpp = image.metres_per_pixel;
  return [(x - image.north_west[0]) / mpp + 0.5, (image.north_west[1] - y) / mpp + 0.5];
}

/** Map-image coordinates (as drawn) to world (x, y); the inverse of worldToPixel. */
export function pixelToWorld(image: MapImage, u: number, v: number): Vec2 {
  const mpp = image.metres_per_pixel;
  return [image.north_west[0] + (u - 0.5) * mpp, image.north_west[1] - (v - 0.5) * mpp];
}

/** Yaw, pitch and roll (Z-Y-X, radians) of a quaternion [w, x, y, z]; positive pitch noses down. */
export function eulerOf(q: Quat): { yaw: number; pitch: number; roll: number } {
  const [w, x, y, z] = q;
  return {
    yaw: Math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z)),
    pitch: Math.asin(Math.max(-1, Math.min(1, 2 * (w * y - z * x)))),
    roll: Math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y)),
  };
}

export const degrees = (radians: number) => (radians * 180) / Math.PI;

/** Why a point cannot be a start or goal. */
export type Refusal = 'out of bounds' | 'inside an obstacle' | 'unreachable from the start';

/** The free-space grid of a scene map, with its 8-connected free regions labelled once. */
export class FreeGrid {
  private readonly labels: Int32Array;

  constructor(private readonly map: SceneMap) {
    this.labels = labelRegions(map.grid.free, map.grid.nx, map.grid.ny);
  }

  /** The cell index of a world point, or -1 outside the bounds or the grid. */
  cellAt(x: number, y: number): number {
    const { bounds, grid } = this.map;
    if (x < bounds.min[0] || x > bounds.max[0] || y < bounds.min[1] || y > bounds.max[1]) return -1;
    const i = Math.round((x - grid.origin[0]) / grid.cell);
    const j = Math.round((y - grid.origin[1]) / grid.cell);
    if (i < 0 || j < 0 || i >= grid.nx || j >= grid.ny) return -1;
    return j * grid.nx + i;
  }

  /** Why (x, y) cannot be set, or null if it can; `from` is the start a goal must reach. */
  refuse(x: number, y: number, from: Vec2 | null): Refusal | null {
    const cell = this.cellAt(x, y);
    if (cell < 0) return 'out of bounds';
    if (this.labels[cell] < 0) return 'inside an obstacle';
    if (from) {
      const other = this.cellAt(from[0], from[1]);
      if (other < 0 || this.labels[other] !== this.labels[cell]) return 'unreachable from the start';
    }
    return null;
  }
}

/** Region label per cell (-1 blocked), 8-neighbour connectivity, by breadth-first search. */
export function labelRegions(free: string, nx: number, ny: number): Int32Array {
  const labels = new Int32Array(nx * ny).fill(-1);
  const queue = new Int32Array(nx * ny);
  let region = 0;
  for (let seed = 0; seed < nx * ny; ++seed) {
    if (free.charCodeAt(seed) !== 49 /* '1' */ || labels[seed] >= 0) continue;
    let head = 0;
    let tail = 0;
    queue[tail++] = seed;
    labels[seed] = region;
    while (head < tail) {
      const c = queue[head++];
      const i = c % nx;
      const j = (c - i) / nx;
      for (let dj = -1; dj <= 1; ++dj) {
        for (let di = -1; di <= 1; ++di) {
          const a = i + di;
          const b = j + dj;
          if (a < 0 || b < 0 || a >= nx || b >= ny) continue;
          const n = b * nx + a;
          if (labels[n] < 0 && free.charCodeAt(n) === 49) {
            labels[n] = region;
            queue[tail++] = n;
          }
        }
      }
    }
    ++region;
  }
  return labels;
}
