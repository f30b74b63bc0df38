/**
 * The first-person view: paints JPEG frames on a canvas. Decoding is asynchronous, so one frame
 * decodes at a time and only the newest frame that arrived meanwhile waits; older ones are
 * dropped, and the view never falls behind the stream.
 */

export class FrameView {
  private decoding = false;
  private waiting: { jpeg: Blob; tag: number } | null = null;
  /** Bumped by clear(), so a frame still decoding for the previous content is not painted. */
  private generation = 0;

  /** `painted(tag)` runs right after a frame is drawn, with the tag it was shown with. */
  constructor(readonly canvas: HTMLCanvasElement, private readonly painted?: (tag: number) => void) {}

  show(jpeg: Blob, tag = 0) {
    this.waiting = { jpeg, tag };
    if (!this.decoding) void this.next();
  }

  clear() {
    this.waiting = null;
    ++this.generation;
    this.canvas.getContext('2d')?.clearRect(0, 0, this.canvas.width, this.canvas.height);
  }

  private async next() {
    const item = this.waiting;
    if (!item) return;
    this.waiting = null;
    this.decoding = true;
    const generation = this.generation;
    try {
      // No colour-space conversion: the frames are plain sRGB, and skipping it decodes about a
      // quarter faster in Chromium.
      const bitmap = await createImageBitmap(item.jpeg, {
        colorSpaceConversion: 'none',
        premultiplyAlpha: 'none',
      });
      const ctx = this.canvas.getContext('2d');
      if (ctx && generation === this.generation) {
        if (this.canvas.width !== bitmap.width || this.canvas.height !== bitmap.height) {
          this.canvas.width = bitmap.width;
          this.canvas.height = bitmap.height;
        }
        ctx.drawImage(bitmap, 0, 0);
        this.painted?.(item.tag);
      }
      bitmap.close();
    } catch {
      // A truncated or corrupt JPEG: skip it, the next frame replaces it anyway.
    } finally {
      this.decoding = false;
    }
    void this.next();
  }
}
