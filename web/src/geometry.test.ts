// The client's pure geometry: map pixels and world points, quaternion angles, and the pick rule
// read from the server's region labels.
import { describe, expect, it } from 'vitest';

import { eulerOf, FreeGrid, pixelToWorld, worldToPixel } from './geometry';
import type { SceneMap } from './protocol';

const image = { url: '', width: 200, height: 100, north_west: [1, 9] as [number, number], metres_per_pixel: 0.05 };

// A 4 × 3 grid of 1 m cells: region 0 on the left, a wall (column 2), region 1 on the right.
const map: SceneMap = {
  scene: 'test',
  bounds: { min: [0, 0, 0], max: [4, 3, 3] },
  altitude: 1.4,
  image,
  grid: {
    origin: [0.5, 0.5], cell: 1, nx: 4, ny: 3,
    region: [0, 0, -1, 1,
             0, 0, -1, 1,
             0, 0, -1, 1],
  },
};

describe('map pixels', () => {
  it('puts a pixel centre at the world point PROTOCOL.md gives', () => {
    const [u, v] = worldToPixel(image, 1 + 3 * 0.05, 9 - 7 * 0.05);
    expect(u).toBeCloseTo(3.5);
    expect(v).toBeCloseTo(7.5);
  });
  it('round-trips', () => {
    const [x, y] = pixelToWorld(image, ...worldToPixel(image, 2.37, 5.11));
    expect(x).toBeCloseTo(2.37);
    expect(y).toBeCloseTo(5.11);
  });
});

describe('eulerOf', () => {
  it('reads a yaw about z', () => {
    const a = 0.7;
    const e = eulerOf([Math.cos(a / 2), 0, 0, Math.sin(a / 2)]);
    expect(e.yaw).toBeCloseTo(a);
    expect(e.pitch).toBeCloseTo(0);
    expect(e.roll).toBeCloseTo(0);
  });
  it('gives positive pitch for a nose-down rotation about y', () => {
    const e = eulerOf([Math.cos(0.1), 0, Math.sin(0.1), 0]);
    expect(e.pitch).toBeCloseTo(0.2);
  });
});

describe('FreeGrid.refuse', () => {
  const grid = new FreeGrid(map);
  it('accepts a free cell, and a goal in the start\'s region', () => {
    expect(grid.refuse(0.5, 0.5, null)).toBeNull();
    expect(grid.refuse(1.5, 2.5, [0.5, 0.5])).toBeNull();
  });
  it('refuses with the reason', () => {
    expect(grid.refuse(-0.1, 1, null)).toBe('out of bounds');
    expect(grid.refuse(2.5, 1.5, null)).toBe('inside an obstacle');
    expect(grid.refuse(3.5, 1.5, [0.5, 0.5])).toBe('unreachable from the start');
  });
});
