/**
 * Pure geometry of the client: world ↔ map-image pixels, quaternion angles, and the lookup in a
 * scene map's grid that decides whether a start or goal may be set. The server labels the grid's
 * connected regions with its planner's own moves; the client only reads the labels: a free cell,
 * and a goal in the start's region.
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

/** The grid of a scene map with its regions, as the server labelled them. */
export class FreeGrid {
  constructor(private readonly map: SceneMap) {}

  /** The cell index of a world point (its nearest cell), or -1 outside the bounds or the grid. */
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
    const region = this.map.grid.region;
    if (region[cell] < 0) return 'inside an obstacle';
    if (from) {
      const other = this.cellAt(from[0], from[1]);
      if (other < 0 || region[other] !== region[cell]) return 'unreachable from the start';
    }
    return null;
  }
}
