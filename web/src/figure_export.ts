/**
 * The comparison figure: the scene's map with each run's trajectory in its own colour, a cross
 * where a run collided, the start and goal, and a legend. One description (Figure) is drawn two
 * ways that match: on a canvas (shown, and exported as PNG) and as an SVG document.
 */
import { worldToPixel } from './geometry';
import type { SceneMap, Vec2 } from './protocol';
import { download } from './ui';

export interface FigureRun {
  agent: string;
  colour: string;
  trajectory: Vec2[];
  collided: boolean;
}

export interface Figure {
  map: SceneMap;
  image: HTMLImageElement;
  title: string;
  start: Vec2 | null;
  goal: Vec2 | null;
  runs: FigureRun[];
}

/** Distinct run colours, enough for the protocol's largest comparison. */
export const RUN_COLOURS = ['#4cc9f0', '#ffb703', '#c77dff', '#52d17c', '#ff7b54', '#f15bb5',
                            '#e9ff70', '#ffffff'];

const MIN_WIDTH = 800;  // figure pixels: small maps are scaled up so lines stay crisp
const DESIGN_WIDTH = 500;  // sizes below are for a figure shown this wide; they scale with it

/** Geometry of a figure in its own pixels, shared by both renderings. */
function layout(fig: Figure) {
  const k = Math.max(1, MIN_WIDTH / fig.map.image.width);
  const width = Math.round(fig.map.image.width * k);
  const height = Math.round(fig.map.image.height * k);
  const u = Math.max(1, width / DESIGN_WIDTH);
  const px = (p: Vec2): Vec2 => {
    const [a, b] = worldToPixel(fig.map.image, p[0], p[1]);
    return [a * k, b * k];
  };
  const n = fig.runs.length;
  // Later runs draw thinner on top of earlier ones, so overlapping trajectories stay visible.
  const lineWidth = (i: number) => u * (2 + 2 * (n - 1 - i));
  const font = 12 * u;
  const row = 18 * u;
  const longest = Math.max(fig.title.length * 0.55, ...fig.runs.map((r) => r.agent.length));
  const legend = { x: 8 * u, y: 8 * u, row, font, width: 44 * u + 0.6 * font * longest,
                   height: row * (n + 1) + 6 * u };
  return { width, height, u, px, lineWidth, legend, cross: 7 * u, dot: 8 * u };
}

/** Draws the figure on a canvas (resized to the figure); returns the trajectories drawn. */
export function drawFigure(canvas: HTMLCanvasElement, fig: Figure): number {
  const { width, height, u, px, lineWidth, legend, cross, dot } = layout(fig);
  canvas.width = width;
  canvas.height = height;
  const ctx = canvas.getContext('2d')!;
  ctx.drawImage(fig.image, 0, 0, width, height);
  ctx.lineJoin = 'round';
  ctx.lineCap = 'round';
  let drawn = 0;
  fig.runs.forEach((run, i) => {
    if (run.trajectory.length < 2) return;
    ctx.beginPath();
    run.trajectory.forEach((p, k) => (k === 0 ? ctx.moveTo(...px(p)) : ctx.lineTo(...px(p))));
    ctx.strokeStyle = run.colour;
    ctx.lineWidth = lineWidth(i);
    ctx.stroke();
    ++drawn;
    if (run.collided) {
      const [x, y] = px(run.trajectory[run.trajectory.length - 1]);
      ctx.beginPath();
      ctx.moveTo(x - cross, y - cross);
      ctx.lineTo(x + cross, y + cross);
      ctx.moveTo(x + cross, y - cross);
      ctx.lineTo(x - cross, y + cross);
      ctx.lineWidth = 3 * u;
      ctx.stroke();
    }
  });
  const marker = (p: Vec2 | null, colour: string, letter: string) => {
    if (!p) return;
    const [x, y] = px(p);
    ctx.beginPath();
    ctx.arc(x, y, dot, 0, 2 * Math.PI);
    ctx.fillStyle = colour;
    ctx.fill();
    ctx.fillStyle = '#11151c';
    ctx.font = `bold ${legend.font * 0.85}px sans-serif`;
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    ctx.fillText(letter, x, y + 0.5 * u);
  };
  marker(fig.start, '#52d17c', 'S');
  marker(fig.goal, '#ff5d8f', 'G');
  ctx.fillStyle = 'rgba(17, 21, 28, 0.8)';
  ctx.fillRect(legend.x, legend.y, legend.width, legend.height);
  ctx.font = `${legend.font}px sans-serif`;
  ctx.textAlign = 'left';
  ctx.textBaseline = 'middle';
  ctx.fillStyle = '#e6edf3';
  ctx.fillText(fig.title, legend.x + 8 * u, legend.y + legend.row * 0.5 + 3 * u);
  fig.runs.forEach((run, i) => {
    const y = legend.y + legend.row * (i + 1.5) + 3 * u;
    ctx.fillStyle = run.colour;
    ctx.fillRect(legend.x + 8 * u, y - 2 * u, 22 * u, 4 * u);
    ctx.fillStyle = '#e6edf3';
    ctx.fillText(run.agent, legend.x + 38 * u, y);
  });
  return drawn;
}

const xml = (s: string) =>
  s.replace(/&/g, '&amp;').replace(/</g, '&lt;').replace(/>/g, '&gt;').replace(/"/g, '&quot;');

/** The figure as an SVG document; `imageHref` is the map image (a data URL keeps it standalone). */
export function figureSvg(fig: Figure, imageHref: string): string {
  const { width, height, u, px, lineWidth, legend, cross, dot } = layout(fig);
  const n = (x: number) => x.toFixed(1);
  const pt = (p: Vec2) => px(p).map(n).join(',');
  const parts = [
    `<svg xmlns="http://www.w3.org/2000/svg" width="${width}" height="${height}" viewBox="0 0 ${width} ${height}">`,
    `<image href="${xml(imageHref)}" x="0" y="0" width="${width}" height="${height}" preserveAspectRatio="none"/>`,
    '<g fill="none" stroke-linejoin="round" stroke-linecap="round">',
  ];
  fig.runs.forEach((run, i) => {
    if (run.trajectory.length < 2) return;
    parts.push(`<polyline stroke="${run.colour}" stroke-width="${n(lineWidth(i))}" points="${run.trajectory.map(pt).join(' ')}"/>`);
    if (run.collided) {
      const [x, y] = px(run.trajectory[run.trajectory.length - 1]);
      parts.push(`<path stroke="${run.colour}" stroke-width="${n(3 * u)}" d="M${n(x - cross)},${n(y - cross)}L${n(x + cross)},${n(y + cross)}M${n(x + cross)},${n(y - cross)}L${n(x - cross)},${n(y + cross)}"/>`);
    }
  });
  parts.push('</g>');
  const marker = (p: Vec2 | null, colour: string, letter: string) => {
    if (!p) return;
    const [x, y] = px(p);
    parts.push(`<circle cx="${n(x)}" cy="${n(y)}" r="${n(dot)}" fill="${colour}"/>`,
               `<text x="${n(x)}" y="${n(y)}" dominant-baseline="central" text-anchor="middle" font-family="sans-serif" font-weight="bold" font-size="${n(legend.font * 0.85)}" fill="#11151c">${letter}</text>`);
  };
  marker(fig.start, '#52d17c', 'S');
  marker(fig.goal, '#ff5d8f', 'G');
  parts.push(`<g font-family="sans-serif" font-size="${n(legend.font)}" fill="#e6edf3" dominant-baseline="central">`,
             `<rect x="${n(legend.x)}" y="${n(legend.y)}" width="${n(legend.width)}" height="${n(legend.height)}" fill="rgba(17,21,28,0.8)"/>`,
             `<text x="${n(legend.x + 8 * u)}" y="${n(legend.y + legend.row * 0.5 + 3 * u)}">${xml(fig.title)}</text>`);
  fig.runs.forEach((run, i) => {
    const y = legend.y + legend.row * (i + 1.5) + 3 * u;
    parts.push(`<rect x="${n(legend.x + 8 * u)}" y="${n(y - 2 * u)}" width="${n(22 * u)}" height="${n(4 * u)}" fill="${run.colour}"/>`,
               `<text x="${n(legend.x + 38 * u)}" y="${n(y)}">${xml(run.agent)}</text>`);
  });
  parts.push('</g>', '</svg>');
  return parts.join('\n');
}

export function exportPng(canvas: HTMLCanvasElement, filename: string): Promise<void> {
  return new Promise((resolve, reject) => canvas.toBlob((blob) => {
    if (!blob) {
      reject(new Error('the figure could not be encoded as PNG'));
      return;
    }
    download(blob, filename);
    resolve();
  }, 'image/png'));
}

export function exportSvg(fig: Figure, imageHref: string, filename: string) {
  download(new Blob([figureSvg(fig, imageHref)], { type: 'image/svg+xml' }), filename);
}
