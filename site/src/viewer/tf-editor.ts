import type { TransferFunction, ValueDomain } from '../raycaster/transfer-function';
import { evaluate } from '../raycaster/transfer-function';
import {
  addPoint,
  describePoint,
  fromCanvas,
  hexOf,
  hitTest,
  movePoint,
  niceTicks,
  nudge,
  recolour,
  removePoint,
  setPointNumbers,
  toCanvas,
} from './tf-editor-model';

export interface TfEditorOptions {
  canvas: HTMLCanvasElement;
  colour: HTMLInputElement;
  /** The selected point's value (physical units) and opacity (per cent), as editable numbers. */
  value: HTMLInputElement;
  opacity: HTMLInputElement;
  logScale: HTMLInputElement;
  domain: ValueDomain;
  histogram: { min: number; max: number; counts: number[] };
  unit: string;
  onChange: (tf: TransferFunction) => void;
}

/**
 * The transfer-function editor: the volume's histogram behind opacity points joined by lines, each
 * point in its colour. Click adds a point, drag moves it, right-click or Delete removes it, arrow
 * keys move the selected one, Tab/[ ] select, the colour input recolours it.
 */
export function createTfEditor(options: TfEditorOptions): { set(tf: TransferFunction): void; selected(): number } {
  const { canvas, colour, value, opacity, logScale, domain, histogram, unit, onChange } = options;
  const context = canvas.getContext('2d')!;
  // Drawn at the device's resolution for the box it is shown in (the panel's width).
  const ratio = window.devicePixelRatio || 1;
  if (canvas.clientWidth > 0) {
    canvas.width = Math.round(canvas.clientWidth * ratio);
    canvas.height = Math.round(canvas.clientHeight * ratio);
  }
  const px = canvas.clientWidth > 0 ? canvas.width / canvas.clientWidth : 1;
  let tf: TransferFunction = [];
  let selected = 0;
  let dragging = false;
  const size = () => ({ width: canvas.width, height: canvas.height });

  const draw = () => {
    const { width, height } = size();
    context.clearRect(0, 0, width, height);
    const max = Math.max(...histogram.counts.map((c) => (logScale.checked ? Math.log1p(c) : c)), 1);
    context.fillStyle = 'rgba(128, 128, 128, 0.45)';
    histogram.counts.forEach((c, i) => {
      const v = histogram.min + ((histogram.max - histogram.min) * i) / histogram.counts.length;
      const x = toCanvas({ value: v, a: 0 }, domain, size()).x;
      const w = Math.max(1, (width * (histogram.max - histogram.min)) / histogram.counts.length / (domain.max - domain.min));
      const h = ((logScale.checked ? Math.log1p(c) : c) / max) * height;
      context.fillRect(x, height - h, w, h);
    });
    // The colour ramp under the curve (each value's colour at its opacity), then the value axis.
    const ramp = 12 * px;
    for (let x = 0; x < width; x++) {
      const [r, g, b, a] = evaluate(tf, domain.min + ((x + 0.5) / width) * (domain.max - domain.min));
      context.fillStyle = `rgba(${Math.round(r * 255)}, ${Math.round(g * 255)}, ${Math.round(b * 255)}, ${Math.max(0.15, a)})`;
      context.fillRect(x, height - ramp, 1, ramp);
    }
    context.fillStyle = '#e8eaed';
    context.font = `${12 * px}px system-ui, sans-serif`;
    context.textBaseline = 'bottom';
    for (const tick of niceTicks(domain.min, domain.max, Math.max(2, Math.floor(width / (90 * px))))) {
      const x = toCanvas({ value: tick, a: 0 }, domain, size()).x;
      context.fillRect(x, height - ramp - 4 * px, px, 4 * px);
      const label = `${tick}${unit ? ` ${unit}` : ''}`;
      const w = context.measureText(label).width;
      context.fillText(label, Math.min(width - w - 2, Math.max(2, x - w / 2)), height - ramp - 5 * px);
    }
    context.strokeStyle = '#e8eaed';
    context.lineWidth = 1.5;
    context.beginPath();
    tf.forEach((p, i) => {
      const c = toCanvas(p, domain, size());
      if (i === 0) context.moveTo(c.x, c.y);
      else context.lineTo(c.x, c.y);
    });
    context.stroke();
    tf.forEach((p, i) => {
      const c = toCanvas(p, domain, size());
      context.beginPath();
      context.arc(c.x, c.y, i === selected ? 7 : 5, 0, 2 * Math.PI);
      context.fillStyle = hexOf(p);
      context.fill();
      context.strokeStyle = i === selected ? '#6cb4ff' : '#111';
      context.lineWidth = 2;
      context.stroke();
    });
    const p = tf[selected];
    if (p) {
      colour.value = hexOf(p);
      if (document.activeElement !== value) value.value = String(Math.round(p.value * 1000) / 1000);
      if (document.activeElement !== opacity) opacity.value = String(Math.round(p.a * 1000) / 10);
      canvas.setAttribute('aria-valuenow', String(Math.round(p.a * 100)));
      canvas.setAttribute('aria-valuetext', describePoint(p, unit, selected, tf.length));
    }
  };
  const change = (next: TransferFunction) => {
    tf = next;
    selected = Math.min(selected, tf.length - 1);
    draw();
    onChange(tf);
  };
  const local = (e: PointerEvent | MouseEvent) => {
    const r = canvas.getBoundingClientRect();
    return { x: ((e.clientX - r.left) / r.width) * canvas.width, y: ((e.clientY - r.top) / r.height) * canvas.height };
  };

  canvas.addEventListener('pointerdown', (e) => {
    if (e.button !== 0) return;
    const { x, y } = local(e);
    const hit = hitTest(tf, x, y, domain, size());
    if (hit >= 0) {
      selected = hit;
      draw();
    } else {
      const at = fromCanvas(x, y, domain, size());
      const added = addPoint(tf, at.value, at.a);
      if (added.index < 0) return;
      selected = added.index;
      change(added.tf);
    }
    dragging = true;
    try {
      canvas.setPointerCapture(e.pointerId);
    } catch {
      // A synthetic pointer: dragging still works over the canvas.
    }
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!dragging) return;
    const { x, y } = local(e);
    const at = fromCanvas(x, y, domain, size());
    change(movePoint(tf, selected, at.value, at.a, domain));
  });
  const stop = () => (dragging = false);
  canvas.addEventListener('pointerup', stop);
  canvas.addEventListener('pointercancel', stop);
  canvas.addEventListener('contextmenu', (e) => {
    e.preventDefault();
    const { x, y } = local(e);
    const hit = hitTest(tf, x, y, domain, size());
    if (hit >= 0) change(removePoint(tf, hit));
  });
  canvas.addEventListener('keydown', (e) => {
    if (e.key === 'Delete' || e.key === 'Backspace') {
      e.preventDefault();
      change(removePoint(tf, selected));
    } else if (e.key === '[' || e.key === ']') {
      e.preventDefault();
      selected = (selected + (e.key === ']' ? 1 : tf.length - 1)) % tf.length;
      draw();
    } else {
      const next = nudge(tf, selected, e.key, e.shiftKey, domain);
      if (next) {
        e.preventDefault();
        change(next);
      }
    }
  });
  colour.addEventListener('input', () => change(recolour(tf, selected, colour.value)));
  const typed = () => change(setPointNumbers(tf, selected, Number(value.value), Number(opacity.value), domain));
  value.addEventListener('change', typed);
  opacity.addEventListener('change', typed);
  logScale.addEventListener('change', draw);
  return {
    set(next) {
      tf = next;
      selected = Math.min(selected, Math.max(0, tf.length - 1));
      draw();
    },
    selected: () => selected,
  };
}
