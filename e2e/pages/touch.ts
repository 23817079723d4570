// What the page objects share: fingers through the DevTools protocol (touch events as a
// touchscreen sends them, several fingers in one event), the pace of a gesture, and the page's
// errors.
import type { CDPSession, Page } from '@playwright/test';

export interface TouchPoint {
  x: number;
  y: number;
}

export class Fingers {
  private cdp: CDPSession | null = null;

  constructor(private readonly page: Page) {}

  /** One touch event with `points` down (finger k has id k); `touchEnd` with none lifts them all. */
  async send(type: 'touchStart' | 'touchMove' | 'touchEnd', points: TouchPoint[]): Promise<void> {
    this.cdp ??= await this.page.context().newCDPSession(this.page);
    await this.cdp.send('Input.dispatchTouchEvent', { type, touchPoints: points.map((p, id) => ({ x: p.x, y: p.y, id, radiusX: 4, radiusY: 4, force: 1 })) });
  }
}

/**
 * The time between two events of one gesture, as a finger takes it: a step of a drag or pinch
 * (16 ms: one touch move per 60 Hz frame), the gap between the taps of a double tap, the time a
 * finger rests for a long-press. Part of the input the page is given (its gestures read the
 * events' time stamps: velocity, tap and long-press durations), never a wait for the page to
 * settle: those wait for a condition of its state.
 */
export function gesturePace(page: Page, ms: number): Promise<void> {
  return page.waitForTimeout(ms);
}

/** The page's uncaught errors and console errors, as they come. */
export function collectErrors(page: Page): string[] {
  const errors: string[] = [];
  page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(`console: ${m.text()}`);
  });
  return errors;
}
