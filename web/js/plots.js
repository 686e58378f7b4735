// Plots on canvas, of data the server sends: the joints along the trajectory (colliding
// stretches red, a cursor at the current point), the TCP's trace projected on XY, XZ and YZ,
// and the colliding intervals of a whole-trajectory check as a timeline. Each plot is drawn
// once into a cache; moving the cursor only redraws the cursor.

import { t } from './i18n.js';

const COLOURS = ['#1f77b4', '#ff7f0e', '#2ca02c', '#9467bd', '#8c564b', '#17becf'];
const RED = '#e02020';

function prepare(canvas) {
  const ratio = window.devicePixelRatio || 1;
  const { width, height } = canvas.getBoundingClientRect();
  canvas.width = Math.max(1, Math.round(width * ratio));
  canvas.height = Math.max(1, Math.round(height * ratio));
  const g = canvas.getContext('2d');
  g.setTransform(ratio, 0, 0, ratio, 0, 0);
  return { g, width, height };
}

class Plot {
  constructor(canvas) {
    this.canvas = canvas;
    this.cache = null;
  }

  /// Draws the static part with `paint(g, width, height)` and keeps it, as a canvas the
  /// cursor's redraws copy from (a copy between canvases, not a round trip through memory).
  build(paint) {
    const { g, width, height } = prepare(this.canvas);
    g.clearRect(0, 0, width, height);
    paint(g, width, height);
    this.cache ||= document.createElement('canvas');
    this.cache.width = this.canvas.width;
    this.cache.height = this.canvas.height;
    this.cache.getContext('2d').drawImage(this.canvas, 0, 0);
    this.size = { width, height };
  }

  /// The cache, then `overlay(g)`.
  show(overlay) {
    if (!this.cache) return;
    const g = this.canvas.getContext('2d');
    g.clearRect(0, 0, this.size.width, this.size.height);
    g.drawImage(this.cache, 0, 0, this.size.width, this.size.height);
    overlay(g, this.size.width, this.size.height);
  }
}

const MARGIN = { left: 36, right: 6, top: 6, bottom: 14 };

/// Joint evolution: one line per joint, in degrees, against the point number.
export class JointPlot extends Plot {
  set(pointsDeg, colliding) {
    this.count = pointsDeg.length;
    this.build((g, width, height) => {
      const w = width - MARGIN.left - MARGIN.right;
      const h = height - MARGIN.top - MARGIN.bottom;
      let lo = Infinity;
      let hi = -Infinity;
      for (const p of pointsDeg) for (const v of p) (lo = Math.min(lo, v)), (hi = Math.max(hi, v));
      if (!Number.isFinite(lo)) [lo, hi] = [-180, 180];
      if (hi - lo < 1) [lo, hi] = [lo - 1, hi + 1];
      const x = (i) => MARGIN.left + (this.count > 1 ? (i / (this.count - 1)) * w : 0);
      const y = (v) => MARGIN.top + (1 - (v - lo) / (hi - lo)) * h;
      this.x = x;
      g.font = '10px sans-serif';
      g.fillStyle = '#555';
      g.strokeStyle = '#ddd';
      for (const v of [lo, (lo + hi) / 2, hi]) {
        g.beginPath();
        g.moveTo(MARGIN.left, y(v));
        g.lineTo(MARGIN.left + w, y(v));
        g.stroke();
        g.fillText(`${v.toFixed(0)}°`, 2, y(v) + 3);
      }
      // Colliding stretches as red bands behind the lines.
      g.fillStyle = 'rgba(224, 32, 32, 0.18)';
      colliding.forEach((c, i) => c && g.fillRect(x(i) - 0.5, MARGIN.top, Math.max(1, w / this.count), h));
      const step = Math.max(1, Math.floor(this.count / (w * 2)));
      for (let j = 0; j < 6; j++) {
        g.strokeStyle = COLOURS[j];
        g.lineWidth = 1.2;
        g.beginPath();
        for (let i = 0; i < this.count; i += step) {
          const px = x(i);
          const py = y(pointsDeg[i][j]);
          if (i === 0) g.moveTo(px, py);
          else g.lineTo(px, py);
        }
        g.stroke();
        // Colliding points of each line in red.
        g.strokeStyle = RED;
        g.lineWidth = 2;
        g.beginPath();
        for (let i = 1; i < this.count; i += 1) {
          if (!colliding[i]) continue;
          g.moveTo(x(i - 1), y(pointsDeg[i - 1][j]));
          g.lineTo(x(i), y(pointsDeg[i][j]));
        }
        g.stroke();
      }
      g.fillStyle = '#555';
      g.fillText('1', MARGIN.left, height - 2);
      g.fillText(String(this.count), MARGIN.left + w - 24, height - 2);
      COLOURS.forEach((c, j) => {
        g.fillStyle = c;
        g.fillText(`q${j + 1}`, MARGIN.left + 6 + j * 26, MARGIN.top + 10);
      });
    });
  }

  cursor(index) {
    this.show((g, width, height) => {
      if (!this.count || !index) return;
      const px = this.x(index - 1);
      g.strokeStyle = '#000';
      g.lineWidth = 1;
      g.beginPath();
      g.moveTo(px, MARGIN.top);
      g.lineTo(px, height - MARGIN.bottom);
      g.stroke();
    });
  }
}

const PLANES = { xy: [0, 1], xz: [0, 2], yz: [1, 2] };

/// The spatial trace projected on a plane, equal scales.
export class TracePlot extends Plot {
  constructor(canvas, plane) {
    super(canvas);
    this.plane = plane;
  }

  set(trace, colliding) {
    const [a, b] = PLANES[this.plane];
    this.trace = trace;
    this.build((g, width, height) => {
      if (!trace.length) return;
      let [ax0, ax1, bx0, bx1] = [Infinity, -Infinity, Infinity, -Infinity];
      for (const p of trace) {
        ax0 = Math.min(ax0, p[a]);
        ax1 = Math.max(ax1, p[a]);
        bx0 = Math.min(bx0, p[b]);
        bx1 = Math.max(bx1, p[b]);
      }
      const span = Math.max(ax1 - ax0, bx1 - bx0, 1);
      const scale = Math.min((width - 16) / span, (height - 22) / span);
      const cx = (ax0 + ax1) / 2;
      const cy = (bx0 + bx1) / 2;
      this.map = (p) => [width / 2 + (p[a] - cx) * scale, (height + 8) / 2 - (p[b] - cy) * scale];
      g.font = '10px sans-serif';
      g.fillStyle = '#555';
      g.fillText(this.plane.toUpperCase(), 3, 10);
      g.lineWidth = 1;
      for (let i = 1; i < trace.length; i++) {
        g.strokeStyle = colliding[i] ? RED : '#7030a0';
        g.beginPath();
        g.moveTo(...this.map(trace[i - 1]));
        g.lineTo(...this.map(trace[i]));
        g.stroke();
      }
    });
  }

  cursor(index) {
    this.show((g) => {
      if (!this.map || !index || !this.trace[index - 1]) return;
      const [px, py] = this.map(this.trace[index - 1]);
      g.fillStyle = '#000';
      g.beginPath();
      g.arc(px, py, 3, 0, Math.PI * 2);
      g.fill();
    });
  }
}

/// The intervals of a whole-trajectory check, one row per test; a click gives the point.
/// `intervals` is null while no check of the trajectory as it is has run.
export class Timeline extends Plot {
  set(count, intervals) {
    const checked = intervals !== null;
    intervals ||= [];
    this.count = count;
    const tests = [...new Set(intervals.map((i) => i.test))];
    this.build((g, width, height) => {
      g.fillStyle = '#eee';
      g.fillRect(0, 0, width, height);
      const row = tests.length ? (height - 2) / tests.length : height;
      g.font = '10px sans-serif';
      tests.forEach((test, r) => {
        for (const i of intervals.filter((v) => v.test === test)) {
          const x0 = ((i.first - 1) / Math.max(1, count)) * width;
          const x1 = (i.last / Math.max(1, count)) * width;
          g.fillStyle = RED;
          g.fillRect(x0, 1 + r * row, Math.max(2, x1 - x0), row - 1);
        }
        g.fillStyle = '#333';
        g.fillText(test, 3, 1 + r * row + Math.min(row - 2, 11));
      });
      if (!tests.length) {
        g.fillStyle = checked ? '#383' : '#666';
        g.fillText(checked ? t('simula.no_collision') : t('simula.not_checked'), 4, height / 2 + 3);
      }
    });
  }

  cursor(index) {
    this.show((g, width, height) => {
      if (!this.count || !index) return;
      const px = ((index - 0.5) / this.count) * width;
      g.fillStyle = '#000';
      g.fillRect(px - 0.5, 0, 1, height);
    });
  }

  /// The point at `x` pixels from the left.
  pointAt(x) {
    const { width } = this.canvas.getBoundingClientRect();
    return Math.min(this.count, Math.max(1, Math.round((x / width) * this.count + 0.5)));
  }
}
