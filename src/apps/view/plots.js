// Strip charts on a 2D canvas beside the 3D view: a few panels of time series over a sliding window.
// No library: lines from a ring of samples, redrawn on demand.

export class StripCharts {
  /// panels: [{ title, unit, scale, series: [{ key, color, dash }] }]; a sample is { t, key: value }.
  constructor(canvas, panels, windowSeconds = 10) {
    this.canvas = canvas;
    this.ctx = canvas.getContext('2d');
    this.panels = panels;
    this.window = windowSeconds;
    this.samples = [];
    this.drawn = 0;
  }

  clear() { this.samples = []; }

  push(sample) {
    const last = this.samples[this.samples.length - 1];
    if (last && sample.t < last.t) this.samples = [];  // time went back (a replay scrubbed or looped)
    this.samples.push(sample);
    const t0 = sample.t - this.window;
    let drop = 0;
    while (drop < this.samples.length && this.samples[drop].t < t0) drop += 1;
    if (drop > 0) this.samples.splice(0, drop);
  }

  draw() {
    const { canvas, ctx, panels, samples } = this;
    const w = canvas.width, h = canvas.height;
    ctx.fillStyle = 'rgba(20, 24, 30, 0.92)';
    ctx.fillRect(0, 0, w, h);
    if (samples.length < 2) return;
    const t1 = samples[samples.length - 1].t, t0 = t1 - this.window;
    const ph = h / panels.length;
    panels.forEach((p, i) => {
      const y0 = i * ph + 16, y1 = (i + 1) * ph - 6;
      let lo = Infinity, hi = -Infinity;
      for (const s of samples) for (const se of p.series) {
        const v = s[se.key];
        if (v !== null && v !== undefined && Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
      }
      if (!Number.isFinite(lo)) return;
      if (p.zero) lo = Math.min(lo, 0);
      if (hi - lo < 1e-6) { hi += 0.5e-3; lo -= 0.5e-3; }
      const pad = 0.05 * (hi - lo);
      lo -= pad; hi += pad;
      const X = (t) => 40 + (w - 46) * (t - t0) / this.window;
      const Y = (v) => y1 - (y1 - y0) * (v - lo) / (hi - lo);
      ctx.strokeStyle = '#555';
      ctx.setLineDash([]);
      ctx.strokeRect(40, y0, w - 46, y1 - y0);
      ctx.fillStyle = '#ccc';
      ctx.font = '11px sans-serif';
      ctx.fillText(p.title, 44, y0 - 4);
      const sc = p.scale || 1;
      ctx.fillText((hi * sc).toFixed(p.digits ?? 2), 2, y0 + 10);
      ctx.fillText((lo * sc).toFixed(p.digits ?? 2), 2, y1);
      let lx = w - 6;
      for (const se of [...p.series].reverse()) {
        ctx.fillStyle = se.color;
        const label = se.label || se.key;
        lx -= ctx.measureText(label).width + 8;
        ctx.fillText(label, lx, y0 - 4);
      }
      for (const se of p.series) {
        ctx.strokeStyle = se.color;
        ctx.setLineDash(se.dash ? [4, 3] : []);
        ctx.beginPath();
        let pen = false;
        for (const s of samples) {
          const v = s[se.key];
          if (v === null || v === undefined || !Number.isFinite(v)) { pen = false; continue; }
          if (pen) ctx.lineTo(X(s.t), Y(v)); else ctx.moveTo(X(s.t), Y(v));
          pen = true;
        }
        ctx.stroke();
      }
      if (p.line !== undefined && p.line >= lo && p.line <= hi) {  // a reference level (e.g. the period)
        ctx.strokeStyle = '#888';
        ctx.setLineDash([2, 4]);
        ctx.beginPath(); ctx.moveTo(40, Y(p.line)); ctx.lineTo(w - 6, Y(p.line)); ctx.stroke();
      }
    });
    ctx.setLineDash([]);
    this.drawn += 1;
  }
}

/// One strip-chart sample from a view frame: CoM / DCM / ZMP x and y (measured, desired), QP time.
export function sampleOf(f) {
  const g = (v, i) => (v && v[i] !== null && v[i] !== undefined ? v[i] : null);
  return {
    t: f.t,
    com_x: g(f.com, 0), com_des_x: g(f.com_des, 0), dcm_x: g(f.dcm, 0), dcm_des_x: g(f.dcm_des, 0), zmp_x: g(f.zmp, 0), zmp_des_x: g(f.zmp_des, 0),
    com_y: g(f.com, 1), com_des_y: g(f.com_des, 1), dcm_y: g(f.dcm, 1), dcm_des_y: g(f.dcm_des, 1), zmp_y: g(f.zmp, 1), zmp_des_y: g(f.zmp_des, 1),
    qp_us: f.qp_solve_time_s * 1e6,
  };
}

export function centroidalPanels() {
  const axis = (a) => ({
    title: `${a} [m]`,
    series: [
      { key: `com_${a}`, label: 'CoM', color: '#3b82f6' }, { key: `com_des_${a}`, label: 'des', color: '#3b82f6', dash: true },
      { key: `dcm_${a}`, label: 'DCM', color: '#f59e0b' }, { key: `dcm_des_${a}`, label: 'des', color: '#f59e0b', dash: true },
      { key: `zmp_${a}`, label: 'ZMP', color: '#22c55e' }, { key: `zmp_des_${a}`, label: 'des', color: '#22c55e', dash: true },
    ],
  });
  return [axis('x'), axis('y'), { title: 'QP solve [us]', zero: true, digits: 0, series: [{ key: 'qp_us', label: 'QP', color: '#e5e7eb' }] }];
}
