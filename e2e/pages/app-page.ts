// Page object of the Pharos app: navigation, the `window.pharos` test API, and canvas pixels.
import { expect, type Page } from '@playwright/test';
import { PNG } from 'pngjs';

/** Must match web/src/render/colors.ts (BACKGROUND). */
export const BACKGROUND = { r: 0x0b, g: 0x0f, b: 0x14 };

/** The subset of the app state (web/src/app/state.ts) the tests read. */
export interface AppStateSnapshot {
  route: string;
  engine: { status: string; version: string | null; error: string | null };
  clouds: { id: string; source: string; dim: number; count: number }[];
  frames: number;
}

export class AppPage {
  readonly errors: string[] = [];

  constructor(readonly page: Page) {
    page.on('pageerror', (e) => this.errors.push(`pageerror: ${e.message}`));
    page.on('console', (m) => {
      if (m.type() === 'error') this.errors.push(`console: ${m.text()}`);
    });
  }

  async goto(path: string): Promise<void> {
    await this.page.goto(path);
    await this.page.waitForFunction(() => typeof window.pharos?.ready === 'function');
  }

  /** Waits for `window.pharos.ready()` (engine loaded, first frame drawn). */
  async ready(): Promise<void> {
    await this.page.evaluate(() => window.pharos.ready());
  }

  async state(): Promise<AppStateSnapshot> {
    return this.page.evaluate(() => window.pharos.state() as unknown as AppStateSnapshot);
  }

  canvas() {
    return this.page.locator('canvas#view');
  }

  /** Pixels of a screenshot of the view canvas that differ from the background colour. */
  async canvasCoverage(): Promise<{ nonBackground: number; total: number }> {
    await expect(this.canvas()).toBeVisible();
    const png = PNG.sync.read(await this.canvas().screenshot());
    let nonBackground = 0;
    for (let i = 0; i < png.data.length; i += 4) {
      const d =
        Math.abs(png.data[i] - BACKGROUND.r) + Math.abs(png.data[i + 1] - BACKGROUND.g) + Math.abs(png.data[i + 2] - BACKGROUND.b);
      if (d > 24) nonBackground++;
    }
    return { nonBackground, total: png.width * png.height };
  }
}

declare global {
  interface Window {
    pharos: { ready(): Promise<void>; state(): unknown };
  }
}
