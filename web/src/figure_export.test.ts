// The comparison figure as SVG: one polyline per run, a cross at the end of every run that
// collided and none for the others, the start and goal markers, and a legend naming each agent.
import { describe, expect, it } from 'vitest';

import { figureSvg } from './figure_export';
import type { Figure } from './figure_export';
import type { SceneMap } from './protocol';

const map: SceneMap = {
  scene: 'test',
  bounds: { min: [0, 0, 0], max: [10, 10, 3] },
  altitude: 1.4,
  image: { url: '', width: 200, height: 200, north_west: [0, 10], metres_per_pixel: 0.05 },
  grid: { origin: [0.05, 0.05], cell: 0.1, nx: 100, ny: 100, region: [] },
};

function figure(collided: boolean[]): Figure {
  return {
    map,
    image: {} as HTMLImageElement,  // only the canvas drawing reads it
    title: 'c1 · test · point',
    start: [1, 1],
    goal: [9, 9],
    runs: collided.map((c, i) => ({
      agent: `agent<${i}>`,
      colour: ['#111111', '#222222', '#333333'][i],
      trajectory: [[1, 1], [5, 5 + i], [8, 8 - i]],
      collided: c,
    })),
  };
}

const count = (svg: string, tag: string) => svg.split(`<${tag} `).length - 1;

describe('figureSvg', () => {
  it('draws every run and crosses only the collisions', () => {
    const svg = figureSvg(figure([false, true, true]), 'data:image/jpeg;base64,AA==');
    expect(count(svg, 'polyline')).toBe(3);
    expect(count(svg, 'path')).toBe(2);
    expect(svg).toContain('stroke="#222222" stroke-width');
    expect(count(svg, 'circle')).toBe(2);  // start and goal
  });
  it('names the agents in the legend, escaped', () => {
    const svg = figureSvg(figure([false, false]), 'x.jpg');
    expect(count(svg, 'path')).toBe(0);
    expect(svg).toContain('agent&lt;0&gt;');
    expect(svg).toContain('agent&lt;1&gt;');
    expect(svg).not.toContain('agent<1>');
  });
  it('places a trajectory point where the map puts it', () => {
    // World (5, 5) is pixel (100.5, 100.5) of the 200-pixel map, drawn 4x (800 wide).
    const svg = figureSvg(figure([false]), 'x.jpg');
    expect(svg).toContain('402.0,402.0');
  });
});
